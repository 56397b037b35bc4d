/*
 * run.c -- layered settings, plugin and instances for a run (see run.h);
 * its command line is read in run_args.c, its grid and sweep are in
 * run_sweep.c, the diagram job in diagram_job.c, run.json in run_json.c.
 */
#include "run/run.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "maneuver/maneuver.h" /* mmd_maneuver_keys */
#include "model/call.h"
#include "model/fmu/fmu.h"
#include "model/isolate.h"
#include "base/datadir.h"
#include "base/log.h"
#include "core/args.h"
#include "core/limits.h"
#include "base/num.h"
#include "base/progress.h"
#include "core/status.h"
#include "base/mem.h"

/* The host keys run/ reads itself, with what they mean; the other host
 * sections' keys are listed beside their readers (host_key_tables). */
static const char *const run_keys[] = {
    "scenario.name",           /* label, and the default output folder    */
    "scenario.description",    /* free text                               */
    "scenario.model",          /* plugin path or name                     */
    "scenario.models",         /* several models: run each, then compare  */
    "scenario.vehicle",        /* vehicle INI, relative to the scenario   */
    "scenario.speed_kph",      /* km/h                                    */
    "scenario.method",         /* dynamic | steady | both                 */
    "grid.steer",              /* road-wheel deg FROM:TO:STEP             */
    "grid.handwheel",          /* steering-wheel deg FROM:TO:STEP         */
    "grid.beta",               /* sideslip deg FROM:TO:STEP               */
    "grid.max_points",         /* cap on steer x beta points (memory)     */
    "grid.max_angle_deg",      /* plausibility cap on |beta|, |delta|     */
    "controller.bandwidth",    /* sideslip loop triple pole, 1/s          */
    "controller.filter_ratio", /* derivative filter / bandwidth           */
    "controller.speed_bandwidth", /* speed loop double pole, 1/s          */
    "controller.tol_beta_deg", /* sideslip error at convergence, deg      */
    "controller.tol_rate",     /* scaled state rates at convergence, 1/s  */
    "controller.tol_cn",       /* CN change over a step at convergence    */
    "controller.t_first",      /* simulated time before the first check, s */
    "controller.t_max",        /* simulated time limit per point, s       */
    "controller.rtol",         /* integrator relative tolerance           */
    "controller.rtol_transient", /* ... while the rates are > 10 tol_rate */
    NULL,
};

/* Every host key's table, NULL-terminated each: run/'s own and those of
 * the layers below that read a host section. */
static const char *const *const host_key_tables[] = {run_keys,
                                                     mmd_maneuver_keys};

const struct mmd_setting *mmd_run_setting(const struct mmd_run *run,
                                          const char *key)
{
    struct mmd_setting *st = mmd_settings_find(&run->settings, key);

    if (st)
        st->used = 1;
    return st;
}

/* Every host key, from host_key_tables, into one malloc'd list; *n is
 * its length.  NULL when out of memory. */
static const char **all_host_keys(size_t *n)
{
    const size_t n_tables = sizeof host_key_tables / sizeof host_key_tables[0];
    const char **all;

    *n = 0;
    for (size_t t = 0; t < n_tables; t++)
        for (const char *const *k = host_key_tables[t]; *k; k++)
            (*n)++;
    all = mmd_xmalloc(*n * sizeof *all);
    if (!all)
        return NULL;
    *n = 0;
    for (size_t t = 0; t < n_tables; t++)
        for (const char *const *k = host_key_tables[t]; *k; k++)
            all[(*n)++] = *k;
    return all;
}

/* Every key in a host section must be a known host key.  Returns 0, -1
 * with err, or -2 when out of memory. */
static int check_host_keys(const struct mmd_settings *s, char *err,
                           size_t errlen)
{
    size_t n_keys;
    const char **keys = all_host_keys(&n_keys);
    int rc = 0;

    if (!keys)
        return -2;
    for (size_t i = 0; i < s->n && rc == 0; i++) {
        const struct mmd_setting *st = &s->v[i];
        int known = 0;
        char where[1100];

        if (!mmd_is_host_key(st->key, mmd_host_sections))
            continue;
        for (size_t k = 0; k < n_keys && !known; k++)
            known = strcmp(st->key, keys[k]) == 0;
        if (!known) {
            const char *near = mmd_nearest(st->key, keys, n_keys);
            mmd_setting_where(st, where, sizeof where);
            snprintf(err, errlen, "%sunknown key '%s'%s%s%s", where, st->key,
                     near ? " (did you mean '" : "", near ? near : "",
                     near ? "'?)" : "");
            rc = -1;
        }
    }
    free(keys);
    return rc;
}

/* Drop key if a file set it (not the command line). */
static void remove_from_file(struct mmd_settings *s, const char *key)
{
    const struct mmd_setting *st = mmd_settings_find(s, key);

    if (st && st->file[0])
        mmd_settings_remove(s, key);
}

/* The option that sets a host key from the command line, or NULL. */
static const char *key_flag(const char *key)
{
    static const struct {
        const char *key, *flag;
    } flags[] = {{"scenario.model", "--model"},
                 {"scenario.speed_kph", "--speed"},
                 {"grid.steer", "--steer"},
                 {"grid.handwheel", "--handwheel"},
                 {"grid.beta", "--beta"},
                 {"scenario.method", "--method"},
                 {"grid.max_points", "--max-points"},
                 {"grid.max_angle_deg", "--max-angle"}};

    for (size_t i = 0; i < sizeof flags / sizeof flags[0]; i++)
        if (strcmp(key, flags[i].key) == 0)
            return flags[i].flag;
    return NULL;
}

/* Where a setting came from, for the start of a message about it:
 * "file:line: ", the option that set it ("--beta: ") or "command line: "
 * (--set). */
static void setting_origin(const struct mmd_setting *st, char *buf,
                           size_t len)
{
    const char *flag = key_flag(st->key);

    if (!st->file[0] && flag)
        snprintf(buf, len, "%s: ", flag);
    else
        mmd_setting_where(st, buf, len);
}

/* The vehicle label (run.json's "vehicle", which every picture and
 * message shows) names what the run changed from the vehicle: the vehicle
 * file's stem or "model defaults", then every model key a scenario file
 * or --set gave, "KEY = VALUE", in the order given, as far as it fits. */
static void label_changes(struct mmd_run *run)
{
    size_t len = strlen(run->vehicle);

    for (size_t i = 0; i < run->settings.n; i++) {
        const struct mmd_setting *s = &run->settings.v[i];
        if (s->vehicle || mmd_is_host_key(s->key, mmd_host_sections))
            continue;
        int w = snprintf(run->vehicle + len, sizeof run->vehicle - len,
                         ", %s = %s", s->key, s->value);
        if (w < 0 || (size_t)w >= sizeof run->vehicle - len) {
            run->vehicle[len] = '\0'; /* no half a setting */
            snprintf(run->vehicle + len, sizeof run->vehicle - len, ", ...");
            return;
        }
        len += (size_t)w;
    }
}

/* Command-line options as settings, so they share the checks and the
 * override order. */
static int put_options(struct mmd_settings *s, const struct mmd_run_options *o)
{
    const struct {
        const char *key, *value;
    } map[] = {{"scenario.model", o->model},   {"scenario.speed_kph", o->speed},
               {"grid.steer", o->steer},       {"grid.handwheel", o->handwheel},
               {"grid.beta", o->beta},         {"scenario.method", o->method},
               {"grid.max_points", o->max_points},
               {"grid.max_angle_deg", o->max_angle}};

    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++) {
        if (!map[i].value)
            continue;
        /* --steer replaces a file's handwheel grid and vice versa; the
         * two given on the command line are refused as in a file. */
        if (strcmp(map[i].key, "grid.steer") == 0)
            remove_from_file(s, "grid.handwheel");
        else if (strcmp(map[i].key, "grid.handwheel") == 0)
            remove_from_file(s, "grid.steer");
        if (mmd_settings_put(s, map[i].key, map[i].value, "", 0) < 0)
            return -1;
    }
    return 0;
}

/* The range `key`, or the fallback when it is not set (a key given
 * without a fallback must be set). */
static int read_range(const struct mmd_run *run, const char *key,
                      const struct mmd_range *fallback, struct mmd_range *r,
                      char *err, size_t errlen)
{
    const struct mmd_setting *st = mmd_run_setting(run, key);
    char where[1100], e[256];

    if (!st && fallback) {
        *r = *fallback;
        return 0;
    }
    if (!st) {
        snprintf(err, errlen, "%s: not set", key);
        return -1;
    }
    if (mmd_range_parse(st->value, r, e, sizeof e) < 0) {
        setting_origin(st, where, sizeof where);
        snprintf(err, errlen, "%s%s: %s", where, key, e);
        return -1;
    }
    return 0;
}

static int read_number(const struct mmd_run *run, const char *key, double min,
                       double max, double *v, char *err, size_t errlen)
{
    const struct mmd_setting *st = mmd_run_setting(run, key);

    return st ? mmd_setting_number(st, min, max, v, err, errlen) : 0;
}

static void label_from_path(const char *path, char *out, size_t len)
{
    const char *base = strrchr(path, '/');
    size_t n;

    base = base ? base + 1 : path;
    n = strcspn(base, ".");
    snprintf(out, len, "%.*s", (int)n, base);
    if (!mmd_run_name_ok(out))
        snprintf(out, len, "run"); /* the folder out/<label> stays in out/ */
}

/* The largest |angle| of a range, deg. */
static double range_extent(const struct mmd_range *r)
{
    return fmax(fabs(r->from), fabs(r->to));
}

/* The caps on the grid (core/limits.h): its size and the plausibility of
 * its angles. */
static int check_grid(struct mmd_run *run, char *err, size_t errlen)
{
    const struct mmd_setting *st;
    double max_points = MMD_DEFAULT_MAX_POINTS;
    double max_angle = MMD_DEFAULT_MAX_ANGLE_DEG;
    double ns, nb, bytes, worst;
    const char *grid_key;
    char where[1100] = "";

    if (read_number(run, "grid.max_points", 1, 1e12, &max_points, err, errlen) ||
        read_number(run, "grid.max_angle_deg", 0.1, MMD_HARD_MAX_ANGLE_DEG,
                    &max_angle, err, errlen))
        return -1;
    ns = floor((run->steer_deg.to - run->steer_deg.from) / run->steer_deg.step +
               1e-9) + 1;
    nb = floor((run->beta_deg.to - run->beta_deg.from) / run->beta_deg.step +
               1e-9) + 1;
    if (ns * nb > max_points) {
        bytes = ns * nb * (sizeof(struct mmd_point) +
                           (double)run->inst[0].ny * sizeof(double));
        snprintf(err, errlen, "the grid has %.0f steer x %.0f beta = %.4g "
                 "points (%.3g GB of results), more than the cap of %.4g: "
                 "coarsen it, or raise the cap with --max-points N (or "
                 "grid.max_points)", ns, nb, ns * nb, bytes / 1e9, max_points);
        return -1;
    }
    grid_key = mmd_run_setting(run, "grid.steer") ? "grid.steer" : "grid.handwheel";
    worst = range_extent(&run->steer_deg);
    if (worst > max_angle) {
        if ((st = mmd_run_setting(run, grid_key)))
            mmd_setting_where(st, where, sizeof where);
        snprintf(err, errlen, "%s%s: the road-wheel steer reaches %.4g deg, "
                 "past the plausibility limit of %.4g deg (--max-angle DEG or "
                 "grid.max_angle_deg raises it, up to %.0f)", where, grid_key,
                 worst, max_angle, MMD_HARD_MAX_ANGLE_DEG);
        return -1;
    }
    worst = range_extent(&run->beta_deg);
    if (worst > max_angle) {
        if ((st = mmd_run_setting(run, "grid.beta")))
            mmd_setting_where(st, where, sizeof where);
        snprintf(err, errlen, "%sgrid.beta: the sideslip reaches %.4g deg, "
                 "past the plausibility limit of %.4g deg (--max-angle DEG or "
                 "grid.max_angle_deg raises it, up to %.0f)", where, worst,
                 max_angle, MMD_HARD_MAX_ANGLE_DEG);
        return -1;
    }
    return 0;
}

/* The default grid's ranges, deg (core/limits.h). */
static const struct mmd_range default_handwheel = {
    -MMD_DEFAULT_HANDWHEEL_MAX_DEG, MMD_DEFAULT_HANDWHEEL_MAX_DEG,
    MMD_DEFAULT_HANDWHEEL_STEP_DEG};
static const struct mmd_range default_beta = {
    -MMD_DEFAULT_BETA_MAX_DEG, MMD_DEFAULT_BETA_MAX_DEG,
    MMD_DEFAULT_BETA_STEP_DEG};

/* Host settings into run fields. */
static int read_host(struct mmd_run *run, char *err, size_t errlen)
{
    const struct mmd_setting *st;
    double kph = MMD_DEFAULT_SPEED_KPH, tol_beta_deg;
    struct mmd_solver_config *sc = &run->solver;

    if (read_number(run, "scenario.speed_kph", 1.0, 500.0, &kph, err, errlen))
        return -1;
    run->speed = kph * MMD_MPS_PER_KPH;
    {
        double l = run->inst[0].k.wheelbase;
        double v_min = sqrt(MMD_MIN_SPEED_RADIUS_WHEELBASES * l * MMD_GRAVITY);

        if (run->speed < v_min) {
            char who[1100] = "";

            st = mmd_run_setting(run, "scenario.speed_kph");
            if (st)
                setting_origin(st, who, sizeof who);
            snprintf(err, errlen, "%sscenario.speed_kph: %.4g km/h is below the slowest speed "
                     "for this car, %.1f km/h (where a 1 g turn's radius is "
                     "its wheelbase, %.3g m: slower, the diagram cannot reach "
                     "the tires' limit)", who, kph,
                     ceil(v_min / MMD_MPS_PER_KPH * 10) / 10, l);
            return -1;
        }
    }

    if (mmd_run_setting(run, "grid.steer") && mmd_run_setting(run, "grid.handwheel")) {
        char who[1100];

        st = mmd_run_setting(run, "grid.handwheel");
        setting_origin(st, who, sizeof who);
        snprintf(err, errlen, "%sgive grid.steer (--steer, road-wheel deg) "
                 "or grid.handwheel (--handwheel, steering-wheel deg), not "
                 "both", who);
        return -1;
    }
    if (mmd_run_setting(run, "grid.steer")) {
        if (read_range(run, "grid.steer", NULL, &run->steer_deg, err, errlen))
            return -1;
    } else {
        struct mmd_range hw;
        double ratio = run->inst[0].k.steering_ratio;
        if (read_range(run, "grid.handwheel", &default_handwheel, &hw, err,
                       errlen))
            return -1;
        run->steer_deg.from = hw.from / ratio;
        run->steer_deg.to = hw.to / ratio;
        run->steer_deg.step = hw.step / ratio;
    }
    if (read_range(run, "grid.beta", &default_beta, &run->beta_deg, err,
                   errlen))
        return -1;

    run->method = MMD_METHOD_DYNAMIC;
    if ((st = mmd_run_setting(run, "scenario.method"))) {
        if (strcmp(st->value, "dynamic") == 0)
            run->method = MMD_METHOD_DYNAMIC;
        else if (strcmp(st->value, "steady") == 0)
            run->method = MMD_METHOD_STEADY;
        else if (strcmp(st->value, "both") == 0)
            run->method = MMD_METHOD_BOTH;
        else {
            mmd_setting_where(st, err, errlen);
            snprintf(err + strlen(err), errlen - strlen(err),
                     "method '%s' is not dynamic, steady or both", st->value);
            return -1;
        }
    }

    if (mmd_model_steps(run->inst[0].m) && run->method != MMD_METHOD_DYNAMIC) {
        snprintf(err, errlen,
                 "--method %s: model %s steps itself (a Co-Simulation FMU), "
                 "and the steady method needs a Model Exchange FMU or a "
                 "plugin; the dynamic method (--method dynamic, the "
                 "default) runs it",
                 run->method == MMD_METHOD_STEADY ? "steady" : "both",
                 run->inst[0].m->name);
        return -1;
    }

    mmd_solver_config_default(sc, run->speed);
    if (run->opt.comm_step) {
        if (!mmd_model_steps(run->inst[0].m)) {
            snprintf(err, errlen, "--comm-step: model %s is integrated by "
                     "mmd (it is not a Co-Simulation FMU), so it has no "
                     "communication step; leave the option out",
                     run->inst[0].m->name);
            return -1;
        }
        if (mmd_num_parse(run->opt.comm_step, &sc->comm_step) < 0 ||
            !(sc->comm_step >= MMD_COMM_STEP_MIN &&
              sc->comm_step <= MMD_COMM_STEP_MAX)) {
            snprintf(err, errlen, "--comm-step '%s': expects seconds in "
                     "[%g, %g]", run->opt.comm_step, MMD_COMM_STEP_MIN,
                     MMD_COMM_STEP_MAX);
            return -1;
        }
    }
    tol_beta_deg = sc->converge.tol_beta / MMD_RAD_PER_DEG;
    if (read_number(run, "controller.bandwidth", 0.1, 1000, &sc->tuning.bandwidth, err, errlen) ||
        read_number(run, "controller.filter_ratio", 1, 1000, &sc->tuning.filter_ratio, err, errlen) ||
        read_number(run, "controller.speed_bandwidth", 0.01, 1000, &sc->tuning.speed_bandwidth, err, errlen) ||
        read_number(run, "controller.tol_beta_deg", 1e-12, 1, &tol_beta_deg, err, errlen) ||
        read_number(run, "controller.tol_rate", 1e-12, 1, &sc->converge.tol_rate, err, errlen) ||
        read_number(run, "controller.tol_cn", 1e-14, 1, &sc->converge.tol_cn, err, errlen) ||
        read_number(run, "controller.t_first", 0, 100, &sc->converge.t_first, err, errlen) ||
        read_number(run, "controller.t_max", 0.01, 1e4, &sc->converge.t_max, err, errlen) ||
        read_number(run, "controller.rtol", 1e-12, 1e-2, &sc->rtol, err, errlen) ||
        read_number(run, "controller.rtol_transient", 1e-12, 1e-2, &sc->rtol_transient, err, errlen))
        return -1;
    sc->converge.tol_beta = tol_beta_deg * MMD_RAD_PER_DEG;

    run->sweep.isolate = MMD_ISOLATE_PROCESS;
    if (run->opt.isolate) {
        if (strcmp(run->opt.isolate, "process") == 0)
            run->sweep.isolate = MMD_ISOLATE_PROCESS;
        else if (strcmp(run->opt.isolate, "off") == 0)
            run->sweep.isolate = MMD_ISOLATE_OFF;
        else {
            snprintf(err, errlen, "--isolate expects process or off");
            return -1;
        }
    }
    run->sweep.point_timeout = MMD_POINT_TIMEOUT_DEFAULT;
    if (run->opt.point_timeout) {
        if (mmd_num_parse(run->opt.point_timeout,
                          &run->sweep.point_timeout) < 0 ||
            !(run->sweep.point_timeout > 0 &&
              run->sweep.point_timeout <= 86400)) {
            snprintf(err, errlen, "--point-timeout expects seconds, > 0");
            return -1;
        }
    }
    if (check_grid(run, err, errlen) < 0)
        return -1;

    run->min_converged = MMD_DEFAULT_MIN_CONVERGED;
    if (run->opt.min_converged &&
        (mmd_num_parse(run->opt.min_converged, &run->min_converged) < 0 ||
         !(run->min_converged >= 0 && run->min_converged <= 1))) {
        snprintf(err, errlen, "--min-converged '%s': expects a fraction 0..1",
                 run->opt.min_converged);
        return -1;
    }

    if ((st = mmd_run_setting(run, "scenario.name"))) {
        if (!mmd_run_name_ok(st->value)) {
            mmd_setting_where(st, err, errlen);
            snprintf(err + strlen(err), errlen - strlen(err),
                     "scenario.name '%s' must be a plain name (letters, "
                     "digits, space, '-_.+', not starting with '.'): "
                     "it names the folder out/<name>", st->value);
            return -1;
        }
        snprintf(run->name, sizeof run->name, "%.255s", st->value);
    } else if (run->opt.scenario) {
        label_from_path(run->opt.scenario, run->name, sizeof run->name);
    } else {
        snprintf(run->name, sizeof run->name, MMD_DEFAULT_RUN_NAME);
    }
    if (run->opt.out_dir)
        snprintf(run->out_dir, sizeof run->out_dir, "%s", run->opt.out_dir);
    else
        snprintf(run->out_dir, sizeof run->out_dir, "out/%s", run->name);
    snprintf(run->write_dir, sizeof run->write_dir, "%s", run->out_dir);
    return 0;
}

static int parse_jobs(const char *s)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);

    if (!s)
        return n > 0 ? (int)(n > MMD_JOBS_DEFAULT_MAX ? MMD_JOBS_DEFAULT_MAX
                                                      : n)
                     : 1;
    return mmd_num_parse_long(s, 1, MMD_JOBS_MAX, &n) < 0 ? -1 : (int)n;
}

/* Loading the plugin and setting up one instance, first in a worker
 * process (opt->setup_trial): a model that crashes, exits or hangs there
 * is an error this process reports (with the call) and lives on.  A
 * clean failure is left to the real attempt below, which reports it in
 * full. */
struct trial_job {
    struct mmd_run *run;
    const char *model;
};

static int trial_run(void *ctx)
{
    struct trial_job *t = ctx;
    struct mmd_plugin pl;
    struct mmd_instance mi;
    char err[2048];
    int code;

    mmd_call_enter(MMD_CALL_LOAD);
    if (mmd_plugin_open(&pl, t->model, err, sizeof err) < 0)
        return 0;
    mmd_call_done();
    if (mmd_instance_create(&mi, &pl, &t->run->settings, mmd_host_sections,
                            &code, err, sizeof err) == 0)
        mmd_instance_destroy(&mi);
    return 0;
}

/* --point-timeout, if it is a valid one (read_host checks it), for the
 * setup guard. */
static double guard_timeout(const struct mmd_run_options *opt)
{
    double t;

    return opt->point_timeout && mmd_num_parse(opt->point_timeout, &t) == 0 &&
                   t > 0 && t <= 86400
               ? t
               : MMD_POINT_TIMEOUT_DEFAULT;
}

static int trial(struct mmd_run *run, const char *model, int *code,
                 char *err, size_t errlen)
{
    struct trial_job t = {run, model};
    struct mmd_call_rec rec = {0};
    char how[64], where[64];
    int fn_rc;

    if (mmd_isolated_run(MMD_ISOLATE_PROCESS, MMD_POINT_TIMEOUT_DEFAULT, &rec,
                         trial_run, &t, &fn_rc, how, sizeof how) == 0)
        return 0;
    mmd_call_where(&rec, where, sizeof where);
    snprintf(err, errlen, "model %.1024s: %s %s while being set up", model, how,
             where);
    *code = atomic_load(&rec.call) == MMD_CALL_LOAD ? MMD_EXIT_PLUGIN
                                                    : MMD_EXIT_MODEL;
    return -1;
}

int mmd_run_prepare(struct mmd_run *run, const struct mmd_run_options *opt)
{
    struct mmd_settings scen = {0};
    char err[2048] = "";
    const struct mmd_setting *st;
    const char *model = MMD_DEFAULT_MODEL;
    char model_path[4096];
    int code = MMD_EXIT_CONFIG, threads;

    memset(run, 0, sizeof *run);
    run->opt = *opt;
    run->started = time(NULL);
    if (opt->bad_set)
        return MMD_EXIT_USAGE;
    run->jobs = parse_jobs(opt->jobs);
    if (run->jobs < 0) {
        mmd_log(MMD_LOG_ERROR, "-j expects 1..%d workers, got '%s'",
                MMD_JOBS_MAX, opt->jobs);
        return MMD_EXIT_USAGE;
    }
    if (opt->scenario && mmd_settings_read_kind(&scen, opt->scenario, "scenario", err,
                                                  sizeof err) < 0)
        goto fail;

    /* The vehicle file: --vehicle, else the scenario's, else none. */
    if (opt->vehicle && strcmp(opt->vehicle, "none") == 0) {
        /* The model's defaults, whatever the scenario names. */
    } else if (opt->vehicle) {
        snprintf(run->vehicle_file, sizeof run->vehicle_file, "%s", opt->vehicle);
    } else if ((st = mmd_settings_find(&scen, "scenario.vehicle"))) {
        mmd_setting_path(st, run->vehicle_file, sizeof run->vehicle_file);
    }
    if (run->vehicle_file[0]) {
        if (mmd_settings_read_kind(&run->settings, run->vehicle_file,
                                   "vehicle", err, sizeof err) < 0)
            goto fail;
        mmd_settings_mark_vehicle(&run->settings);
        for (size_t i = 0; i < run->settings.n; i++)
            if (mmd_is_host_key(run->settings.v[i].key, mmd_host_sections)) {
                mmd_setting_where(&run->settings.v[i], err, sizeof err);
                snprintf(err + strlen(err), sizeof err - strlen(err),
                         "'%s' belongs in a scenario file, not a vehicle file",
                         run->settings.v[i].key);
                goto fail;
            }
        label_from_path(run->vehicle_file, run->vehicle, sizeof run->vehicle);
    } else {
        snprintf(run->vehicle, sizeof run->vehicle, "model defaults");
    }
    for (size_t i = 0; i < scen.n; i++)
        if (mmd_settings_put(&run->settings, scen.v[i].key, scen.v[i].value,
                             scen.v[i].file, scen.v[i].line) < 0)
            goto oom;
    for (size_t i = 0; i < opt->cli.n; i++)
        if (mmd_settings_put(&run->settings, opt->cli.v[i].key,
                             opt->cli.v[i].value, "", 0) < 0)
            goto oom;
    if (put_options(&run->settings, opt) < 0)
        goto oom;
    label_changes(run);
    mmd_settings_free(&scen);
    switch (check_host_keys(&run->settings, err, sizeof err)) {
    case -1:
        goto fail;
    case -2:
        goto oom;
    }

    if ((st = mmd_run_setting(run, "scenario.model"))) {
        /* A model named by a path in a scenario is relative to it. */
        if (strchr(st->value, '/') || mmd_fmu_is_fmu_name(st->value)) {
            mmd_setting_path(st, model_path, sizeof model_path);
            model = model_path;
        } else {
            model = st->value;
        }
    }
    /* Threads (--isolate off, for gdb): a crash ends the run. */
    threads = opt->isolate && strcmp(opt->isolate, "off") == 0;
    if (!threads && opt->setup_trial &&
        trial(run, model, &code, err, sizeof err) < 0)
        goto fail;
    if (!threads && !opt->setup_trial)
        mmd_setup_guard_begin(model, guard_timeout(opt));
    if (opt->fmu_interface) {
        int iface = strcmp(opt->fmu_interface, "me") == 0   ? MMD_FMU_IFACE_ME
                    : strcmp(opt->fmu_interface, "cs") == 0 ? MMD_FMU_IFACE_CS
                                                            : -1;
        if (iface < 0) {
            snprintf(err, sizeof err, "--fmu-interface '%s': expects me "
                     "(Model Exchange) or cs (Co-Simulation)",
                     opt->fmu_interface);
            code = MMD_EXIT_USAGE;
            goto fail;
        }
        if (!mmd_fmu_is_fmu_name(model)) {
            snprintf(err, sizeof err, "--fmu-interface: model %.200s is not an "
                     "FMU; leave the option out", model);
            code = MMD_EXIT_CONFIG;
            goto fail;
        }
        mmd_fmu_set_interface(iface);
    }
    mmd_call_enter(MMD_CALL_LOAD);
    if (mmd_plugin_open(&run->plugin, model, err, sizeof err) < 0) {
        mmd_call_done();
        code = MMD_EXIT_PLUGIN;
        goto fail;
    }
    mmd_call_done();
    /* Threads need an instance each; worker processes each use their own
     * copy of one (sweep.h). */
    run->n_inst = threads ? run->jobs : 1;
    if (run->plugin.once_per_process && run->n_inst > 1) {
        mmd_log(MMD_LOG_INFO, "%s: one instance per process "
                "(canBeInstantiatedOnlyOncePerProcess), and --isolate off "
                "runs in threads of one process: running on 1 thread (worker "
                "processes, the default, run it in parallel)",
                run->plugin.path);
        run->jobs = run->n_inst = 1;
    }
    run->inst = mmd_xcalloc((size_t)run->n_inst, sizeof *run->inst);
    if (!run->inst)
        goto oom;
    for (int k = 0; k < run->n_inst; k++)
        if (mmd_instance_create(&run->inst[k], &run->plugin, &run->settings,
                                mmd_host_sections, &code, err, sizeof err) < 0) {
            run->n_inst = k;
            goto fail;
        }
    mmd_setup_guard_end();
    if (read_host(run, err, sizeof err) < 0) {
        code = MMD_EXIT_CONFIG;
        goto fail;
    }
    return MMD_EXIT_OK;
oom:
    mmd_nomem_printf(err, sizeof err, "out of memory");
    code = MMD_EXIT_NOMEM;
fail:
    mmd_setup_guard_end();
    mmd_log(MMD_LOG_ERROR, "%s", err);
    mmd_settings_free(&scen);
    mmd_run_free(run);
    return code;
}

void mmd_run_free(struct mmd_run *run)
{
    for (int k = 0; k < run->n_inst && run->inst; k++)
        mmd_instance_destroy(&run->inst[k]);
    free(run->inst);
    run->inst = NULL;
    run->n_inst = 0;
    run->jobs = 0;
    if (run->plugin.handle)
        mmd_plugin_close(&run->plugin);
    mmd_settings_free(&run->settings);
    mmd_settings_free(&run->opt.cli);
}
