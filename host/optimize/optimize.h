/*
 * optimize.h -- optimal design (`mmd optimize STUDY.ini`): design
 * variables with bounds, an objective on the headline metrics, constraints
 * on them, at one or several speeds, solved with NLopt; every evaluation
 * is `mmd metrics`' work (run.h: mmd_run_metrics_compute, no grid) in a
 * process of its own, several at once (-j).
 *
 * The file is a study file (study.h): INI, paths relative to it, every
 * section but the five below an override of the scenario.
 *
 *   [optimize]
 *   name = bigcar-balance          ; default: the file's name
 *   scenario = paper-70kph.ini     ; relative to this file
 *   speed_kph = 100                ; one or several operating points
 *   objective = targets            ; or: maximise METRIC, minimise METRIC
 *   method = bobyqa                ; bobyqa cobyla slsqp isres multistart
 *   local = cobyla                 ; multistart's local method
 *   starts = 4                     ; multistart's starts (the first: [start])
 *   seed = 1                       ; isres, multistart
 *   max_evaluations = 200
 *   xtol_rel = 1e-6                ; stop: relative change of every variable
 *   ftol_abs = 1e-12               ; stop: change of the objective
 *   fd_step = 1e-6                 ; slsqp: forward-difference step, a
 *                                  ; fraction of each variable's range
 *   penalty = 1e6                  ; objective of an evaluation that failed
 *   [variables]                    ; KEY = LO:HI, any model or scenario key
 *   vehicle.cg_to_front_axle = 0.9:1.6
 *   [start]                        ; KEY = VALUE (default: mid-range)
 *   [target]                       ; METRIC = VALUE (objective = targets)
 *   understeer_gradient_deg_per_g = 1.0
 *   [weight]                       ; METRIC = W (default 1)
 *   [constraint]                   ; METRIC = >= VALUE  or  <= VALUE
 *   max_ay_g = >= 0.9              ; [tolerance: METRIC = TOL, default 1e-6]
 *
 * METRIC is a headline name of metrics.json (understeer_gradient_deg_per_g,
 * stability_index_per_g, control_per_deg, steer_gradient_deg_per_g,
 * max_ay_trim_g, max_ay_g, cn_at_max_ay), positive.max_ay_g or
 * negative.max_ay_g, or one of the short names K, SI, control,
 * max_ay_trim, max_ay; METRIC@KPH applies at that speed only, else at
 * every speed.
 */
#ifndef MMD_OPTIMIZE_H
#define MMD_OPTIMIZE_H

#include <stddef.h>

#include "core/settings.h"

#define MMD_OPT_MAX_VARS 16
#define MMD_OPT_MAX_SPEEDS 8
#define MMD_OPT_MAX_TERMS 32

/* The metrics an evaluation gives, per speed. */
enum mmd_opt_metric {
    MMD_OM_STEER_GRADIENT, MMD_OM_UNDERSTEER_GRADIENT, MMD_OM_STABILITY,
    MMD_OM_CONTROL, MMD_OM_MAX_AY_TRIM, MMD_OM_MAX_AY, MMD_OM_CN_AT_MAX_AY,
    MMD_OM_MAX_AY_POS, MMD_OM_MAX_AY_NEG, MMD_OM_COUNT
};
extern const char *const mmd_opt_metric_names[MMD_OM_COUNT];

enum mmd_opt_method {
    MMD_OPT_BOBYQA, MMD_OPT_COBYLA, MMD_OPT_SLSQP, MMD_OPT_ISRES,
    MMD_OPT_MULTISTART
};
extern const char *const mmd_opt_method_names[5];

enum mmd_opt_objective { MMD_OPT_TARGETS, MMD_OPT_MAXIMISE, MMD_OPT_MINIMISE };

struct mmd_opt_var {
    char key[128];
    char unit[32];              /* the model's ("" if none)              */
    double lo, hi, x0;
    char file[1024];            /* where [variables] names it            */
    int line;
};

/* A term of the objective or a constraint: a metric at one speed. */
struct mmd_opt_term {
    int metric;                 /* enum mmd_opt_metric                   */
    int speed;                  /* index into speed_kph                  */
    double value;               /* target, or the constraint's bound     */
    double weight;              /* targets: the term's weight            */
    int sense;                  /* constraint: +1 metric >= value, -1 <= */
    double tol;                 /* constraint: its tolerance             */
    char name[160];             /* history.csv's column (with the unit)  */
};

struct mmd_opt {
    char file[4096], name[256], scenario[4096], model[4096];
    struct mmd_settings over;   /* overrides of the scenario             */
    size_t n_var;
    struct mmd_opt_var var[MMD_OPT_MAX_VARS];
    size_t n_speed;
    double speed_kph[MMD_OPT_MAX_SPEEDS];
    int objective;              /* enum mmd_opt_objective                */
    int obj_metric;             /* maximise/minimise: the metric         */
    size_t n_term, n_con;
    struct mmd_opt_term term[MMD_OPT_MAX_TERMS], con[MMD_OPT_MAX_TERMS];
    int method, local;          /* enum mmd_opt_method                   */
    int starts;
    unsigned long seed;
    long max_eval;
    double xtol_rel, ftol_abs, fd_step, penalty;
    unsigned what;              /* the dedicated solves (MMD_DED_*)      */
};

/* Read and check an optimisation file.  Returns 0, or -1 with
 * "file:line: reason" and a suggestion (*code an enum mmd_exit code). */
int mmd_opt_load(struct mmd_opt *o, const char *path, int *code, char *err,
                 size_t errlen);
void mmd_opt_free(struct mmd_opt *o);

struct mmd_opt_run_opts {
    const char *out_dir;        /* NULL: out/<name>                      */
    int jobs;                   /* evaluations at once                   */
    int resume;                 /* reuse out_dir's history.csv           */
    int quiet, no_plot;
    int diagrams;               /* the start's and optimum's diagrams    */
};

/* The optimisation into its folder.  Returns an enum mmd_exit code. */
int mmd_opt_run(struct mmd_opt *o, const struct mmd_opt_run_opts *ro);

#endif
