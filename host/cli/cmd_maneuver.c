/*
 * cmd_maneuver.c -- `mmd maneuver`: one plugin, one set of parameter
 * values, a manoeuvre and its MMD (SAE 2005-01-0417: the margins read off
 * the diagram hold for the manoeuvre only if both come from one model).
 *
 * The MMD is computed on the fly on the run's grid (the scenario's [grid],
 * --steer/--handwheel/--beta; default the paper's) and saved in DIR/mmd/
 * for reuse, or read with --mmd from a folder written by `mmd diagram` (or
 * by an earlier manoeuvre), which must match the model, every parameter
 * value (run.json "parameters") and the speed: otherwise exit 6 unless
 * --force.
 */
#include <cjson/cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/analysis.h"
#include "analysis/dedicated.h"
#include "base/atomic.h"
#include "cli/commands.h"
#include "core/diagram.h"
#include "core/limits.h"
#include "model/isolate.h"
#include "base/fmt.h"
#include "base/infile.h"
#include "base/log.h"
#include "base/num.h"
#include "maneuver/maneuver.h"
#include "maneuver/maneuver_out.h"
#include "base/outdir.h"
#include "report/report.h"
#include "maneuver/plot_maneuver.h"
#include "model/call.h"
#include "run/run.h"
#include "analysis/ssab.h"
#include "core/status.h"
#include "base/mem.h"


static void usage(FILE *out)
{
    fprintf(out,
"usage: mmd maneuver [SCENARIO.ini] [options]\n"
"\n"
"Simulate a manoeuvre with the same plugin and parameter values as an MMD,\n"
"and read the stability and control margins of every sample off the MMD.\n"
"[maneuver] type = lane_change (ISO 3888-1 with a preview driver, default),\n"
"step_steer or sine_steer (open loop); see the scenarios/ folder.\n"
"\n"
"  --model M          plugin path or name (default %s)\n"
"  --vehicle FILE     vehicle INI (default: the scenario's, else the model's\n"
"                     own defaults, the Big Car for the shipped models;\n"
"                     none: the model's defaults whatever the scenario says)\n"
"  --set KEY=VALUE    override any model or scenario key (repeatable)\n"
"  --speed KPH        speed, km/h (manoeuvre and MMD)\n"
"  --steer F:T:S      MMD road-wheel steer grid, deg\n"
"  --handwheel F:T:S  MMD steering-wheel grid, deg\n"
"  --beta F:T:S       MMD sideslip grid, deg\n"
"  --method M         MMD method: dynamic (default) or steady\n"
"  --mmd DIR          use the MMD in DIR (mmd.csv, run.json) instead of\n"
"                     computing one; refused (exit 6) unless model,\n"
"                     parameters and speed match\n"
"  --force            use --mmd DIR even if it does not match\n"
"  -j N               threads for the MMD (default: all cores)\n"
"  --max-points N     refuse MMD grids of more points (default 10000000)\n"
"  --max-angle DEG    refuse MMD |beta| or |steer| beyond (45, < 90)\n"
"  -o DIR             output folder (default out/<scenario name>)\n"
"  --no-plot          tables only, no pictures\n"
"  --no-report        no report.html (write it later with mmd report DIR)\n"
"  -q                 no progress line or summary\n"
"\n"
"Writes DIR/trajectory.csv, DIR/maneuver.json, DIR/ssab.json, DIR/run.json,\n"
"DIR/mmd-with-trajectory.svg/png, DIR/margins.svg/png, DIR/report.html (the\n"
"trajectory on the MMD in a browser) and, when computed, the MMD in\n"
"DIR/mmd/.  Exit codes: 0 ok (also when a cone was hit: see\n"
"maneuver.json), 1 usage, 2 config, 3 plugin load, 4 model failure,\n"
"5 output not written or DIR in use by another run, 6 --mmd does not match.\n",
            MMD_DEFAULT_MODEL);
}

/* Two values of a parameter are the same when their strings are, or, for
 * a file, when they name the same file (a scenario may reach it by another
 * relative path than the diagram's did). */
static int same_value(const struct mmd_param *p, const char *a, const char *b)
{
    char ra[PATH_MAX], rb[PATH_MAX];

    if (strcmp(a, b) == 0)
        return 1;
    return p->kind == MMD_PARAM_PATH && realpath(a, ra) && realpath(b, rb) &&
           strcmp(ra, rb) == 0;
}

/* Everything that must agree between the run and the diagram in dir: the
 * model, every parameter value as a string, the speed.  Each difference is
 * logged.  Returns the number of differences, or -1 with a message when
 * run.json cannot be read. */
static int mismatches(const struct mmd_run *run, const struct mmd_diagram *d,
                      int dirfd, const char *dir, char *err, size_t errlen)
{
    const struct mmd_instance *mi = &run->inst[0];
    const struct mmd_model *m = mi->m;
    char path[4200], buf[4096], *text;
    cJSON *root, *params, *e;
    int bad = 0;

    snprintf(path, sizeof path, "%s/run.json", dir);
    if (!(text = mmd_infile_readat(dirfd, "run.json", path,
                                   MMD_JSON_MAX_BYTES, NULL, err, errlen)))
        return -1;
    root = cJSON_Parse(text);
    free(text);
    params = cJSON_GetObjectItemCaseSensitive(root, "parameters");
    if (!cJSON_IsObject(params)) {
        snprintf(err, errlen, "%.1024s: no \"parameters\" object", path);
        cJSON_Delete(root);
        return -1;
    }
    if (strcmp(d->model, m->name) != 0) {
        mmd_log(MMD_LOG_ERROR, "--mmd %s: model '%s', this run '%s'", dir,
                d->model, m->name);
        bad++;
    }
    if (!(fabs(d->speed - run->speed) <= 1e-6 * run->speed)) {
        mmd_log(MMD_LOG_ERROR, "--mmd %s: speed %.6g km/h, this run %.6g km/h",
                dir, d->speed * MMD_KPH_PER_MPS, run->speed * MMD_KPH_PER_MPS);
        bad++;
    }
    for (uint32_t i = 0; i < m->n_params; i++) {
        const char *name = m->params[i].name;
        if (mmd_model_get_param(m, mi->inst, name, buf, sizeof buf) != 0)
            continue;
        e = cJSON_GetObjectItemCaseSensitive(params, name);
        if (cJSON_IsNumber(e)) {
            /* a real parameter: the same double as this run's */
            double v;
            char was[64];
            if (mmd_num_parse(buf, &v) < 0 || v != e->valuedouble) {
                mmd_fmt_g(was, e->valuedouble, 15);
                mmd_log(MMD_LOG_ERROR, "--mmd %s: parameter %s = %s, this "
                        "run %s", dir, name, was, buf);
                bad++;
            }
        } else if (!cJSON_IsString(e)) {
            mmd_log(MMD_LOG_ERROR, "--mmd %s: parameter %s missing (this run "
                    "%s)", dir, name, buf);
            bad++;
        } else if (!same_value(&m->params[i], e->valuestring, buf)) {
            mmd_log(MMD_LOG_ERROR, "--mmd %s: parameter %s = %s, this run %s",
                    dir, name, e->valuestring, buf);
            bad++;
        }
    }
    cJSON_ArrayForEach(e, params)
    {
        int known = 0;
        for (uint32_t i = 0; i < m->n_params && !known; i++)
            known = e->string && strcmp(e->string, m->params[i].name) == 0;
        if (!known) {
            mmd_log(MMD_LOG_ERROR, "--mmd %s: parameter %s unknown to %s",
                    dir, e->string ? e->string : "?", m->name);
            bad++;
        }
    }
    cJSON_Delete(root);
    return bad;
}

/* The MMD computed for this run, in DIR/mmd/ (mmd.csv, run.json), so a
 * later run can take it with --mmd.  Returns 0 or -1 with a message. */
static int save_mmd(const struct mmd_run *run, const struct mmd_diagram *d,
                    const struct mmd_sweep_stats *stats, char *err,
                    size_t errlen)
{
    char path[4300], dir[4200];

    snprintf(dir, sizeof dir, "%s/mmd", run->write_dir);
    if (mmd_make_dirs(dir, err, errlen) < 0)
        return -1;
    snprintf(path, sizeof path, "%s/mmd.csv", dir);
    if (mmd_diagram_write_csv(d, path, err, errlen) < 0)
        return -1;
    snprintf(path, sizeof path, "%s/run.json", dir);
    return mmd_run_write_json(run, d->method, d, stats, path, err, errlen);
}

/* The MMD the margins come from: read and checked, or computed on the run's
 * grid and saved in DIR/mmd/.  Returns an exit code. */
static int get_mmd(struct mmd_run *run, const char *mmd_dir, int force,
                   struct mmd_diagram *d, int *forced)
{
    struct mmd_sweep_stats stats;
    char err[2048];
    size_t total;
    int rc, bad;

    *forced = 0;
    if (mmd_dir) {
        /* The table and the parameters through one handle: one run's. */
        int dirfd = open(mmd_dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (dirfd < 0) {
            mmd_log(MMD_LOG_ERROR, "--mmd: %s: %s", mmd_dir, strerror(errno));
            return MMD_EXIT_CONFIG;
        }
        if (mmd_diagram_readat(d, dirfd, mmd_dir, err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "--mmd: %s", err);
            close(dirfd);
            return MMD_EXIT_CONFIG;
        }
        bad = mismatches(run, d, dirfd, mmd_dir, err, sizeof err);
        close(dirfd);
        if (bad < 0) {
            mmd_log(MMD_LOG_ERROR, "--mmd: %s", err);
            mmd_diagram_free(d);
            return MMD_EXIT_CONFIG;
        }
        if (bad > 0 && !force) {
            mmd_log(MMD_LOG_ERROR,
                    "--mmd %s is not an MMD of this model, parameters and "
                    "speed (%d difference%s); its margins would not hold for "
                    "this manoeuvre (--force to use it anyway)",
                    mmd_dir, bad, bad == 1 ? "" : "s");
            mmd_diagram_free(d);
            return MMD_EXIT_MISMATCH;
        }
        if (bad > 0)
            mmd_log(MMD_LOG_WARNING, "--force: using %s despite %d "
                    "difference%s", mmd_dir, bad, bad == 1 ? "" : "s");
        *forced = bad > 0;
        return MMD_EXIT_OK;
    }
    if (mmd_run_alloc_diagram(run, d) < 0 ||
        mmd_diagram_alloc_states(d, run->inst[0].nx) < 0) {
        mmd_nomem_log("out of memory for the grid");
        return MMD_EXIT_NOMEM;
    }
    rc = mmd_run_sweep(run, run->method == MMD_METHOD_STEADY
                                ? MMD_METHOD_STEADY : MMD_METHOD_DYNAMIC,
                       d, &stats);
    if (rc != MMD_EXIT_OK) {
        mmd_diagram_free(d);
        return rc;
    }
    /* Unconverged points only thin the boundaries (samples near them are
     * flagged no_bound), so a poor diagram is worth a warning, not a stop. */
    total = d->n_steer * d->n_beta;
    if ((double)stats.converged < run->min_converged * (double)total)
        mmd_log(MMD_LOG_WARNING, "only %zu of %zu MMD points converged",
                stats.converged, total);
    if (save_mmd(run, d, &stats, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_diagram_free(d);
        return MMD_EXIT_IO;
    }
    return MMD_EXIT_OK;
}

struct outputs {
    const struct mmd_maneuver_config *cfg;
    const struct mmd_trajectory *tr;
    const struct mmd_margins *m;
    const struct mmd_ssab_summary *sum;
    const struct mmd_gate_result *gates;
    const struct mmd_footprint *fp;
    const struct mmd_diagram *d;
    const struct mmd_analysis *an;
    const char *source;
    int forced;
};

static int write_outputs(const struct mmd_run *run, const struct outputs *o)
{
    const char *dir = run->write_dir;
    char err[2048], path[4200], title[512];
    int lc = o->cfg->type == MMD_MAN_LANE_CHANGE;

    snprintf(title, sizeof title, "%.120s, %.200s: %s at %.0f km/h", o->d->model,
             run->vehicle, mmd_maneuver_type_name(o->cfg->type),
             run->speed * MMD_KPH_PER_MPS);
#define TRY(expr)                                       \
    do {                                                \
        if ((expr) < 0) {                               \
            mmd_log(MMD_LOG_ERROR, "%s", err);          \
            return MMD_EXIT_IO;                         \
        }                                               \
    } while (0)
    TRY(mmd_make_dirs(dir, err, sizeof err));
    snprintf(path, sizeof path, "%s/trajectory.csv", dir);
    TRY(mmd_maneuver_write_csv(o->tr, o->m, path, err, sizeof err));
    snprintf(path, sizeof path, "%s/run.json", dir);
    TRY(mmd_run_write_json(run, mmd_maneuver_type_name(o->cfg->type), NULL,
                           NULL, path, err, sizeof err));
    snprintf(path, sizeof path, "%s/maneuver.json", dir);
    TRY(mmd_maneuver_write_json(o->cfg, &run->inst[0], o->tr,
                                lc ? o->gates : NULL, o->fp, path, err,
                                sizeof err));
    snprintf(path, sizeof path, "%s/ssab.json", dir);
    TRY(mmd_ssab_write_json(o->d, o->source, o->forced, o->tr, o->m, o->sum,
                            path, err, sizeof err));
    if (run->opt.no_plot)
        return MMD_EXIT_OK;
    snprintf(path, sizeof path, "%s/mmd-with-trajectory", dir);
    TRY(mmd_plot_maneuver_mmd(o->d, o->an, o->tr, o->sum, title, path, err,
                              sizeof err));
    snprintf(path, sizeof path, "%s/margins", dir);
    TRY(mmd_plot_margins(o->tr, o->m, o->sum, title, path, err, sizeof err));
    if (lc) {
        snprintf(path, sizeof path, "%s/course", dir);
        TRY(mmd_plot_course(o->tr, &o->cfg->course, o->fp, o->gates, title,
                            path, err, sizeof err));
    }
#undef TRY
    return MMD_EXIT_OK;
}

static void summary(const struct mmd_run *run, const struct outputs *o)
{
    const struct mmd_course *c = &o->cfg->course;
    const struct mmd_ssab_summary *s = o->sum;

    if (o->cfg->type == MMD_MAN_LANE_CHANGE) {
        size_t passed = 0, reached = 0;
        double least = INFINITY;
        for (size_t g = 0; g < c->n_gates; g++) {
            passed += (size_t)mmd_gate_passed(&o->gates[g]);
            if (o->gates[g].crossed) {
                reached++;
                least = fmin(least, o->gates[g].clearance);
            }
        }
        mmd_log(passed == c->n_gates ? MMD_LOG_INFO : MMD_LOG_WARNING,
                "ISO 3888-1: %zu of %zu gates passed (%zu reached), least "
                "clearance %.3f m",
                passed, c->n_gates, reached, least);
    }
    mmd_log(MMD_LOG_INFO, "speed within %.3f%% of %.2f km/h",
            mmd_trajectory_speed_deviation(o->tr, o->cfg->speed),
            o->cfg->speed * MMD_KPH_PER_MPS);
    if (s->stability.found)
        mmd_log(MMD_LOG_INFO, "least stability margin %.2f deg at t = %.2f s",
                s->stability.value / MMD_RAD_PER_DEG, o->tr->s[s->stability.index].t);
    if (s->control.found)
        mmd_log(MMD_LOG_INFO, "least control margin %.2f deg at t = %.2f s",
                s->control.value / MMD_RAD_PER_DEG, o->tr->s[s->control.index].t);
    mmd_log(MMD_LOG_INFO, "wrote %s/", run->out_dir);
}

/* The manoeuvre on the run's first instance, with margins off d. */
static int simulate(struct mmd_run *run, struct mmd_maneuver_config *cfg,
                    const struct mmd_diagram *d, const char *source,
                    int forced)
{
    const struct mmd_constants *k = &run->inst[0].k;
    struct mmd_footprint fp = {k->cg_to_front, k->wheelbase - k->cg_to_front,
                               0.5 * cfg->course.width};
    struct mmd_gate_result gates[MMD_COURSE_MAX_GATES];
    struct mmd_trajectory tr;
    struct mmd_analysis an;
    struct mmd_ssab_summary sum;
    struct mmd_margins *m;
    char err[2048];
    int rc, code;

    if (mmd_analyze(d, &an, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "the MMD gives no boundaries: %s", err);
        return MMD_EXIT_MODEL;
    }
    /* Boundaries and the steer gradient from dedicated solves of this
     * model (the same model, parameters and speed as the MMD's). */
    if (mmd_sweep_misconduct(d) > 0)
        mmd_log(MMD_LOG_WARNING, "boundaries from the grid only: the model "
                "misbehaved in the MMD");
    else if (mmd_model_steps(run->inst[0].m))
        mmd_log(MMD_LOG_INFO, "boundaries from the grid: the dedicated "
                "solves are the steady method's, which a model that steps "
                "itself (a Co-Simulation FMU) cannot run");
    else if (mmd_dedicated_apply_isolated(run->sweep.isolate,
                                     run->sweep.point_timeout, &run->inst[0],
                                     &run->solver, d, &an, err,
                                     sizeof err) != 0)
        mmd_log(MMD_LOG_WARNING, "boundaries from the grid only: %s", err);
    /* The driver's internal model from the MMD: steer per curvature of
     * path in a steady turn, from the steer gradient at the origin. */
    if (isnan(cfg->driver.curvature_gain) &&
        an.headline.steer_gradient_deg_per_g > 0.0)
        cfg->driver.curvature_gain = an.headline.steer_gradient_deg_per_g *
                                     MMD_RAD_PER_DEG * cfg->speed * cfg->speed /
                                     MMD_GRAVITY;
    rc = mmd_maneuver_run_isolated(run->sweep.isolate,
                                   run->sweep.point_timeout, &run->inst[0],
                                   cfg, &tr, err, sizeof err);
    if (rc < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_analysis_free(&an);
        return MMD_EXIT_NOMEM;
    }
    if (rc > 0)
        mmd_log(MMD_LOG_ERROR, "%s: the manoeuvre stopped: %s",
                run->inst[0].m->name, tr.failure);
    m = mmd_xcalloc(tr.n ? tr.n : 1, sizeof *m);
    if (!m) {
        mmd_nomem_log("out of memory for the margins");
        mmd_trajectory_free(&tr);
        mmd_analysis_free(&an);
        return MMD_EXIT_NOMEM;
    }
    for (size_t i = 0; i < tr.n; i++)
        mmd_ssab_margins(&an, tr.s[i].beta, tr.s[i].delta,
                         tr.s[i].ay / MMD_GRAVITY, &m[i]);
    mmd_ssab_summarize(m, tr.n, &sum);
    if (cfg->type == MMD_MAN_LANE_CHANGE)
        mmd_trajectory_check_course(&tr, &cfg->course, &fp, 8, gates);

    struct outputs o = {cfg, &tr, m, &sum, gates, &fp, d, &an, source, forced};
    code = write_outputs(run, &o);
    run->wrote = code == MMD_EXIT_OK;
    if (code == MMD_EXIT_OK && !run->opt.quiet)
        summary(run, &o);
    if (code == MMD_EXIT_OK && rc > 0)
        code = MMD_EXIT_MODEL;
    free(m);
    mmd_trajectory_free(&tr);
    mmd_analysis_free(&an);
    return code;
}

/* maneuver's own flags: --mmd DIR, --force. */
struct maneuver_flags {
    const char *mmd_dir;
    int force;
};

static int own_flag(void *ctx, const char *flag, const char *value)
{
    struct maneuver_flags *f = ctx;

    if (strcmp(flag, "--force") == 0) {
        f->force = 1;
        return 1;
    }
    if (strcmp(flag, "--mmd") == 0 && value) {
        f->mmd_dir = value;
        return 0;
    }
    return -1;
}

static const char *const own_names[] = {"--mmd", "--force", NULL};

int cmd_maneuver(int argc, char **argv)
{
    struct mmd_run run;
    struct mmd_run_options opt;
    struct mmd_maneuver_config cfg;
    struct mmd_diagram d;
    const char *mmd_dir = NULL;
    char err[2048];
    struct maneuver_flags flags = {NULL, 0};
    struct mmd_outdir od;
    int force = 0, forced, rc;

    mmd_interrupt_install();
    rc = mmd_run_parse_args(&opt, argc, argv, usage, own_flag, &flags,
                            own_names);
    if (rc >= 0)
        return rc;
    force = flags.force;
    mmd_dir = flags.mmd_dir;
    rc = mmd_run_prepare(&run, &opt);
    if (rc != MMD_EXIT_OK)
        return rc;
    if (mmd_maneuver_configure(&run.settings, run.inst[0].k.width, run.speed,
                               run.solver.rtol, &cfg, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_run_free(&run);
        return MMD_EXIT_CONFIG;
    }
    cfg.comm_step = run.solver.comm_step;
    /* The whole set, DIR/mmd/ included, is written aside and switched in
     * together; an --mmd inside DIR is carried over into it. */
    rc = mmd_run_outdir_begin(&run, &od);
    if (rc != MMD_EXIT_OK) {
        mmd_run_free(&run);
        return rc;
    }
    if (mmd_dir && mmd_outdir_keep(&od, mmd_dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        rc = mmd_run_outdir_end(&run, &od, MMD_EXIT_IO, 0);
        mmd_run_free(&run);
        return rc;
    }
    rc = get_mmd(&run, mmd_dir, force, &d, &forced);
    if (rc == MMD_EXIT_OK) {
        /* Interrupted while the MMD was computed: that is written, the
         * manoeuvre is not started. */
        if (!mmd_interrupted())
            rc = simulate(&run, &cfg, &d, mmd_dir ? mmd_dir : "built", forced);
        mmd_diagram_free(&d);
    }
    /* The report reads the files just written, the MMD from --mmd DIR or
     * DIR/mmd. */
    if (run.wrote && !opt.no_report &&
        mmd_report_maneuver(run.write_dir, run.out_dir, mmd_dir, err,
                            sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        run.wrote = 0;
        rc = MMD_EXIT_IO;
    }
    rc = mmd_run_outdir_end(&run, &od, rc, run.wrote);
    mmd_run_free(&run);
    return mmd_interrupted() ? mmd_interrupt_exit_code() : rc;
}
