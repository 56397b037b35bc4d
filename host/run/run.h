/*
 * run.h -- what every simulating command shares: options, the layered
 * settings, the loaded plugin, the configured model instances (one per
 * thread with --isolate off, else one that each worker process copies),
 * and run.json.
 *
 * Host keys live in the sections listed in mmd_host_sections (scenario,
 * grid, controller, ...; core/reserved.h); every other key goes to the
 * model.  Each section's keys are listed beside the code that reads them
 * (run.c's own, mmd_maneuver_keys); a host key in none of the lists is an
 * error at its file:line with the nearest valid key.
 */
#ifndef MMD_RUN_H
#define MMD_RUN_H

#include <stddef.h>
#include <stdio.h>
#include <time.h>

#include "core/diagram.h"
#include "model/loader.h"
#include "model/model.h"
#include "core/reserved.h" /* mmd_host_sections */
#include "core/settings.h"
#include "solve/solver.h"
#include "solve/sweep.h"

struct mmd_run_options {
    const char *scenario, *model, *vehicle, *out_dir;
    const char *speed, *steer, *handwheel, *beta, *method;
    const char *jobs, *min_converged;
    const char *isolate;       /* --isolate process|off               */
    const char *point_timeout; /* --point-timeout S                   */
    const char *fmu_interface; /* --fmu-interface me|cs               */
    const char *comm_step;     /* --comm-step S                       */
    const char *resume;        /* --resume DIR (diagram)              */
    int argc;                  /* the command's arguments as given    */
    char **argv;               /* (argv[0] = the command), for run.json */
    const char *max_points, *max_angle; /* caps on the grid              */
    int quiet;
    int no_plot;               /* --no-plot: tables only, no pictures */
    int no_report;             /* --no-report: no report.html (the
                                  command writes it, report/report.h) */
    int setup_trial;           /* try the model's setup in a worker
                                  first, so that a crash there is an
                                  error this process reports and lives
                                  on (a study's case); else a crash
                                  there ends the process with the
                                  message (mmd_setup_guard_begin)      */
    struct mmd_settings cli;   /* --set KEY=VALUE, in order */
    int bad_set;               /* a malformed --set was seen */
    char scenario_path[4096];  /* a shipped scenario or vehicle file */
    char vehicle_path[4096];   /* named by name (base/datadir.h)     */
};

void mmd_run_options_init(struct mmd_run_options *o);
/* Take "--flag value".  Returns 0 if the flag is known, -1 if not. */
int mmd_run_option(struct mmd_run_options *o, const char *flag,
                   const char *value);

/* Parse a simulating command's arguments (argv[0] is the command): one
 * optional scenario, -q, -v, --no-plot, --no-report, --help, the shared options of
 * mmd_run_option(), and the command's own flags through `own` (may be
 * NULL), which is asked first and returns 0 if it took the flag and its
 * value, 1 if it took the flag alone, -1 if the flag is not its own.
 * own_names lists those flags (NULL-terminated, or NULL), for the
 * nearest one to an unknown option.
 * Returns -1 to go on, or the exit code to return now (after --help, or a
 * usage error already reported); o->cli is freed when it returns one. */
int mmd_run_parse_args(struct mmd_run_options *o, int argc, char **argv,
                       void (*usage)(FILE *out),
                       int (*own)(void *ctx, const char *flag,
                                  const char *value),
                       void *ctx, const char *const *own_names);

struct mmd_run {
    struct mmd_run_options opt;
    struct mmd_settings settings;   /* vehicle < scenario < command line */
    struct mmd_plugin plugin;
    struct mmd_instance *inst;      /* n_inst of them: jobs with threads
                                       (--isolate off), else one (each
                                       worker process has its own copy) */
    int n_inst;
    int jobs;                       /* workers                          */
    char name[256];                 /* scenario name, for the out dir   */
    char vehicle[256];              /* vehicle label                    */
    char vehicle_file[4096];        /* "" when the model defaults ran   */
    char out_dir[4096];             /* the output folder, for messages  */
    char write_dir[4096];           /* where files go: out_dir, or the
                                     * aside folder of an mmd_outdir    */
    int wrote;                      /* the diagram's tables were written */
    time_t started;                 /* when mmd_run_prepare() began     */
    double speed;                   /* m/s                              */
    struct mmd_range steer_deg;     /* road wheel                       */
    struct mmd_range beta_deg;
    int method;                     /* enum mmd_method                  */
    double min_converged;
    struct mmd_solver_config solver;
    struct mmd_sweep_opts sweep;    /* isolation, timeout; the diagram
                                       job adds its hooks              */
};

/* Read files, check every host key, load the plugin, make the instances.
 * Returns an enum mmd_exit code; on failure the message is printed and
 * *run is freed. */
int mmd_run_prepare(struct mmd_run *run, const struct mmd_run_options *opt);
void mmd_run_free(struct mmd_run *run);

/* A scenario name that is a safe single folder name under out/:
 * [A-Za-z0-9 _.+-], not starting with '.'.  Returns 1 or 0. */
int mmd_run_name_ok(const char *name);

/* The folder of one model's diagram inside a multi-model run's folder:
 * the model's descriptor name (never the path that named the model) with
 * every character outside [A-Za-z0-9._-] made '_' and a leading '.' made
 * '_', so it is one plain component; "-2", "-3", ... appended when one of
 * the n names in taken[] has it already.  Into out (len bytes). */
void mmd_run_model_folder(const char *model_name, const char *const *taken,
                          int n, char *out, size_t len);

/* Host setting by key, or NULL. */
const struct mmd_setting *mmd_run_setting(const struct mmd_run *run,
                                          const char *key);

/* The run's output folder, whole (outdir.h): lock run->out_dir, point
 * run->write_dir at the aside folder.  Returns an enum mmd_exit code
 * (MMD_EXIT_IO when the folder is in use by another run), with the message
 * printed. */
struct mmd_outdir;
int mmd_run_outdir_begin(struct mmd_run *run, struct mmd_outdir *od);
/* Switch the new set in when `keep` (the outputs are complete), else
 * drop it and keep the old set.  Returns rc, or MMD_EXIT_IO if the
 * switch failed. */
int mmd_run_outdir_end(struct mmd_run *run, struct mmd_outdir *od, int rc,
                       int keep);

/* The MMD of the run into run->write_dir (mmd.csv, run.json, metrics.json,
 * mmd.svg/png).  Returns an enum mmd_exit code. */
int mmd_run_diagram(struct mmd_run *run);

/* Allocate d for the run's grid and fill the header fields (model,
 * vehicle, speed, constants, outputs). */
int mmd_run_alloc_diagram(const struct mmd_run *run, struct mmd_diagram *d);
/* The same without points (the grid's header alone: mmd metrics). */
int mmd_run_alloc_header(const struct mmd_run *run, struct mmd_diagram *d);

/* ---- mmd metrics: the headline from the dedicated solves alone ------ */

/* --only's names and what each asks (MMD_DED_* of analysis/dedicated.h):
 * K (the understeer and steer gradients), SI (stability index), control
 * (origin), max_ay_trim (trim), max_ay (max AY, CN there, limit balance). */
#define MMD_METRICS_ONLY_NAMES "K, SI, control, max_ay_trim, max_ay"
/* Parse a comma list into *what.  Returns 0, or -1 with a message naming
 * the unknown word and the nearest known one. */
int mmd_run_metrics_only(const char *list, unsigned *what, char *err,
                         size_t errlen);

struct mmd_analysis;
/* The dedicated solves `what` on the run's model at its speed, isolated
 * as the diagram's (--isolate): d gets the diagram's header (no points),
 * a the values (mmd_analysis_free it; a->dedicated NULL when they did
 * not run).  Returns an enum mmd_exit code: MMD_EXIT_MODEL with err
 * when the model misbehaved ("model X crashed:SIGSEGV in derivatives
 * during the dedicated solves at 100 km/h") or no value asked for was
 * found; MMD_EXIT_NOMEM. */
int mmd_run_metrics_compute(struct mmd_run *run, unsigned what,
                            struct mmd_diagram *d, struct mmd_analysis *a,
                            char *err, size_t errlen);

/* mmd metrics' job: the values into run->write_dir/metrics.json and
 * run.json, the headline on stderr.  Returns an enum mmd_exit code. */
int mmd_run_metrics(struct mmd_run *run, unsigned what);

/* --resume DIR: the interrupted run's arguments from DIR/run.json, as a
 * command's argv (argv[0] "diagram"; strings the caller may keep).
 * Returns 0 or -1 after a message. */
int mmd_run_resume_args(const char *dir, int *argc, char ***argv);

/* The delta-lines of run->opt.resume's mmd.csv that are complete, copied
 * into d, with *keep (n_steer flags, malloc'd) saying which.  Returns 0 or
 * -1 after a message. */
int mmd_run_resume_keep(const struct mmd_run *run, struct mmd_diagram *d,
                        unsigned char **keep);

/* Run the sweep with a method into d.  Returns an enum mmd_exit code. */
int mmd_run_sweep(struct mmd_run *run, int method, struct mmd_diagram *d,
                  struct mmd_sweep_stats *stats);

/* run.json for a diagram (d, stats) or, with d == NULL, for another job.
 * Returns 0 or -1 with a message. */
int mmd_run_write_json(const struct mmd_run *run, const char *method,
                       const struct mmd_diagram *d,
                       const struct mmd_sweep_stats *stats, const char *path,
                       char *err, size_t errlen);

#endif
