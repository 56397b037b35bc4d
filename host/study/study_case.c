/*
 * study_case.c -- one case of a study: the diagram job into the case's
 * folder, then case.json, written last (see study.h).
 */
#include "study/study.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "base/atomic.h"
#include "analysis/analysis.h"
#include "analysis/metrics_json.h"
#include "core/diagram.h"
#include "model/isolate.h"
#include "model/watch.h"
#include "base/infile.h"
#include "base/json.h"
#include "base/log.h"
#include "base/mem.h"
#include "picture/plot.h"
#include "base/outdir.h"
#include "base/progress.h"
#include "run/run.h"
#include "core/status.h"

const char *const mmd_study_metric_names[MMD_SM_COUNT] = {
    "steer_gradient_deg_per_g", "understeer_gradient_deg_per_g",
    "stability_index_per_g",    "control_per_deg",
    "max_ay_trim_g",            "max_ay_g",
    "cn_at_max_ay"};

/* PLplot keeps global state: one case draws at a time. */
static pthread_mutex_t picture_lock = PTHREAD_MUTEX_INITIALIZER;

/* A JSON file a case wrote, or NULL (missing, unreadable, not JSON). */
static cJSON *read_json(const char *path)
{
    char err[64];
    char *text = mmd_infile_read(path, MMD_JSON_MAX_BYTES, NULL, err,
                                 sizeof err);
    cJSON *j = text ? cJSON_Parse(text) : NULL;

    free(text);
    return j;
}

static double number_at(const cJSON *o, const char *a, const char *b)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, a);
    if (b)
        v = cJSON_GetObjectItemCaseSensitive(v, b);
    return cJSON_IsNumber(v) ? v->valuedouble : (double)NAN;
}

static void result_clear(struct mmd_study_result *r)
{
    memset(r, 0, sizeof *r);
    r->points = r->converged = r->ackermann_deg_per_g = NAN;
    r->time_s = r->cpu_s = NAN;
    for (int m = 0; m < MMD_SM_COUNT; m++)
        r->metric[m] = NAN;
    r->max_ay_side[0] = r->max_ay_side[1] = NAN;
}

/* case.json's (and study.json's) names of the sides' max AY. */
const char *const mmd_study_side_max_ay_names[2] = {"negative.max_ay_g",
                                                    "positive.max_ay_g"};

/* Options that run.c reads from its own fields rather than --set (so
 * that grid.steer replaces a scenario's grid.handwheel, as --steer does). */
static int option_field(struct mmd_run_options *o, const char *key,
                        const char *value)
{
    if (strcmp(key, "scenario.model") == 0)
        o->model = value;
    else if (strcmp(key, "scenario.speed_kph") == 0)
        o->speed = value;
    else if (strcmp(key, "grid.steer") == 0)
        o->steer = value, o->handwheel = NULL;
    else if (strcmp(key, "grid.handwheel") == 0)
        o->handwheel = value, o->steer = NULL;
    else if (strcmp(key, "grid.beta") == 0)
        o->beta = value;
    else if (strcmp(key, "scenario.method") == 0)
        o->method = value;
    else
        return 0;
    return 1;
}

static int put_option(struct mmd_run_options *o, const struct mmd_setting *st,
                      char (*paths)[4096], int *n_paths)
{
    if (strcmp(st->key, "scenario.vehicle") == 0) {
        mmd_setting_path(st, paths[*n_paths], sizeof paths[0]);
        o->vehicle = paths[(*n_paths)++];
        return 0;
    }
    if (strcmp(st->key, "scenario.model") == 0 && strchr(st->value, '/') &&
        st->file[0]) {
        mmd_setting_path(st, paths[*n_paths], sizeof paths[0]);
        o->model = paths[(*n_paths)++];
        return 0;
    }
    if (option_field(o, st->key, st->value))
        return 0;
    return mmd_settings_put(&o->cli, st->key, st->value, st->file, st->line);
}

static const char *status_of(int rc, const struct mmd_study_result *r,
                             double min_converged, int have_metrics)
{
    switch (rc) {
    case MMD_EXIT_OK:
        return have_metrics ? "ok" : "no_metrics";
    case MMD_EXIT_CONFIG:
    case MMD_EXIT_USAGE:
        return "bad_value";
    case MMD_EXIT_PLUGIN:
        return "plugin_error";
    case MMD_EXIT_IO:
        return "io_error";
    default:
        return isfinite(r->converged) &&
                       r->converged < min_converged * r->points
                   ? "few_converged"
                   : "model_error";
    }
}

/* DIR/mmd.svg and mmd.png from the case's own mmd.csv and metrics.json
 * (the boundaries the case's model found), one case at a time (PLplot). */
static int draw_case(const char *cdir, char *err, size_t errlen)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    char stem[4300];
    int rc;

    snprintf(stem, sizeof stem, "%s/mmd", cdir);
    if (mmd_analysis_read(cdir, &d, &a, NULL, err, errlen) != MMD_EXIT_OK)
        return -1;
    pthread_mutex_lock(&picture_lock);
    rc = mmd_plot_diagram(&d, &a, stem, err, errlen);
    pthread_mutex_unlock(&picture_lock);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
    return rc;
}

static int write_case_json(const char *path, const struct mmd_study_case *c,
                           const struct mmd_study_result *r,
                           const char *message, char *err, size_t errlen)
{
    cJSON *root = cJSON_CreateObject(), *o;

    if (!root) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    cJSON_AddStringToObject(root, "id", c->id);
    o = cJSON_AddObjectToObject(root, "settings");
    for (size_t k = 0; o && k < c->n; k++) {
        const char *key, *val;
        mmd_study_case_own(c, k, &key, &val);
        cJSON_AddStringToObject(o, key, val);
    }
    cJSON_AddStringToObject(root, "status", r->status);
    cJSON_AddStringToObject(root, "message", message);
    cJSON_AddNumberToObject(root, "exit_code", r->exit_code);
    cJSON_AddNumberToObject(root, "points", r->points);
    cJSON_AddNumberToObject(root, "converged", r->converged);
    o = cJSON_AddObjectToObject(root, "metrics");
    for (int m = 0; o && m < MMD_SM_COUNT; m++)
        cJSON_AddNumberToObject(o, mmd_study_metric_names[m], r->metric[m]);
    for (int s = 0; o && s < 2; s++)
        cJSON_AddNumberToObject(o, mmd_study_side_max_ay_names[s],
                                r->max_ay_side[s]);
    cJSON_AddStringToObject(root, "limit_balance", r->limit_balance);
    cJSON_AddNumberToObject(root, "ackermann_deg_per_g",
                            r->ackermann_deg_per_g);
    cJSON_AddNumberToObject(root, "time_s", r->time_s);
    cJSON_AddNumberToObject(root, "cpu_s", r->cpu_s);
    return mmd_json_write(root, path, err, errlen);
}

/* What a case's process hands back (shared memory). */
struct case_box {
    struct mmd_study_result r;
    char message[MMD_STUDY_MESSAGE_MAX];
    int rc, have_metrics;
};

struct case_job {
    const struct mmd_study *s;
    size_t i;
    const char *cdir;
    const char *isolate;   /* --isolate: off or process */
    struct case_box *box;
};

static double cpu_seconds(int who)
{
    struct rusage ru;

    if (getrusage(who, &ru) < 0)
        return (double)NAN;
    return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
           1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/* The diagram job of the case into its folder, and its outcome read back
 * from the files it wrote; in the case's own process. */
static int case_compute(void *ctx)
{
    struct case_job *j = ctx;
    const struct mmd_study *s = j->s;
    const struct mmd_study_case *c = &s->cases[j->i];
    struct mmd_study_result *r = &j->box->r;
    struct mmd_run_options o;
    struct mmd_run run;
    char path[4300], mc[32], paths[4][4096];
    struct mmd_setting *own;
    int n_paths = 0, rc;
    cJSON *js;

    mmd_log_capture(j->box->message, sizeof j->box->message);
    mmd_run_options_init(&o);
    o.scenario = s->scenario;
    o.out_dir = j->cdir;
    o.jobs = "1";
    o.quiet = 1;
    o.no_plot = 1;
    o.isolate = j->isolate;
    /* the second try: a crash in setup becomes the case's message */
    o.setup_trial = strcmp(j->isolate, "process") == 0;
    snprintf(mc, sizeof mc, "%.17g", s->min_converged);
    o.min_converged = mc;
    rc = MMD_EXIT_OK;
    for (size_t k = 0; k < s->over.n && rc == MMD_EXIT_OK; k++)
        if (put_option(&o, &s->over.v[k], paths, &n_paths) < 0)
            rc = MMD_EXIT_CONFIG;
    /* the case's values as settings, kept while o points into them */
    own = mmd_xcalloc(c->n ? c->n : 1, sizeof *own);
    if (!own)
        rc = MMD_EXIT_NOMEM;
    for (size_t k = 0; k < c->n && rc == MMD_EXIT_OK; k++) {
        mmd_study_case_setting(s, c, k, &own[k]);
        if (put_option(&o, &own[k], paths, &n_paths) < 0)
            rc = MMD_EXIT_CONFIG;
    }
    if (rc == MMD_EXIT_OK)
        rc = mmd_run_prepare(&run, &o); /* takes o.cli */
    else
        mmd_settings_free(&o.cli);
    if (rc == MMD_EXIT_OK) {
        struct mmd_outdir od; /* the case's folder: one run, whole */
        rc = mmd_run_outdir_begin(&run, &od);
        if (rc == MMD_EXIT_OK) {
            rc = mmd_run_diagram(&run);
            rc = mmd_run_outdir_end(&run, &od, rc,
                                    rc == MMD_EXIT_OK ||
                                        (rc == MMD_EXIT_MODEL && run.wrote));
        }
        mmd_run_free(&run);
    }
    free(own);
    r->exit_code = rc;
    mmd_log_capture(NULL, 0);

    snprintf(path, sizeof path, "%s/run.json", j->cdir);
    if ((js = read_json(path))) {
        r->points = number_at(js, "grid", "points");
        r->converged = number_at(js, "counts", "converged");
        cJSON_Delete(js);
    }
    snprintf(path, sizeof path, "%s/metrics.json", j->cdir);
    if ((js = read_json(path))) {
        const cJSON *lb = cJSON_GetObjectItemCaseSensitive(js, "limit_balance");
        j->box->have_metrics = 1;
        for (int m = 0; m < MMD_SM_COUNT; m++)
            r->metric[m] = number_at(js, mmd_study_metric_names[m], NULL);
        r->max_ay_side[1] = number_at(js, "positive", "max_ay_g");
        r->max_ay_side[0] = number_at(js, "negative", "max_ay_g");
        r->ackermann_deg_per_g = number_at(js, "ackermann_deg_per_g", NULL);
        if (cJSON_IsString(lb))
            snprintf(r->limit_balance, sizeof r->limit_balance, "%s",
                     lb->valuestring);
        cJSON_Delete(js);
    }
    j->box->rc = rc;
    /* this process and the workers it reaped: the case's CPU time */
    r->cpu_s = cpu_seconds(RUSAGE_SELF) + cpu_seconds(RUSAGE_CHILDREN);
    return 0;
}

/* A case runs in a process of its own, first with the model called in
 * that process (--isolate off: no worker is forked, so a case costs what
 * its diagram does); a model that crashes, exits or hangs there costs
 * only that process, and the case is run again with every model call in
 * worker processes (--isolate process), where it costs its own points as
 * in `mmd diagram`.  A case whose process dies even so is a row with the
 * death for its status.  The picture (if the study wants it) is drawn
 * here, case.json written last. */
int mmd_study_run_case(const struct mmd_study *s, size_t i, const char *dir,
                       struct mmd_study_result *r)
{
    static const char *const modes[2] = {"off", "process"};
    const struct mmd_study_case *c = &s->cases[i];
    struct case_box *box = NULL;
    struct case_job j;
    char cdir[4200], path[4300], err[2048], how[64];
    char message[MMD_STUDY_MESSAGE_MAX] = "";
    int rc = MMD_EXIT_MODEL, done = 0, fn_rc, nomem;
    double t0 = mmd_now();

    result_clear(r);
    snprintf(cdir, sizeof cdir, "%s/cases/%s", dir, c->id);
    if (mmd_make_dirs(cdir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "case %s: %s", c->id, err);
        snprintf(r->status, sizeof r->status, "io_error");
        r->exit_code = MMD_EXIT_IO;
        return MMD_EXIT_IO;
    }
    /* Whatever a half-written earlier run left must not be read back. */
    for (int k = 0; k < 3; k++) {
        static const char *const stale[] = {"case.json", "metrics.json",
                                            "run.json"};
        snprintf(path, sizeof path, "%s/%s", cdir, stale[k]);
        if (unlink(path) < 0 && errno != ENOENT)
            mmd_log(MMD_LOG_WARNING, "unlink %s: %s", path, strerror(errno));
    }
    mmd_log_share(); /* a model's message told once, not once a case */
    if (!(box = mmd_shared_alloc(sizeof *box))) {
        mmd_nomem_printf(message, sizeof message, "out of memory");
        snprintf(r->status, sizeof r->status, "model_error");
        r->exit_code = MMD_EXIT_NOMEM;
        return MMD_EXIT_NOMEM;
    }
    for (int attempt = 0; attempt < 2 && !done; attempt++) {
        struct mmd_call_rec rec = {0};
        /* the second try's own workers tell a hang first */
        double timeout = attempt == 0 ? MMD_POINT_TIMEOUT_DEFAULT
                                      : 3 * MMD_POINT_TIMEOUT_DEFAULT;
        memset(box, 0, sizeof *box);
        result_clear(&box->r);
        j = (struct case_job){s, i, cdir, modes[attempt], box};
        if (mmd_watch_run(timeout, &rec, case_compute, &j, &fn_rc, &nomem,
                          how, sizeof how) == 0) {
            *r = box->r;
            memcpy(message, box->message, sizeof message);
            message[sizeof message - 1] = '\0';
            rc = box->rc;
            done = 1;
            if (nomem) /* the study exits 7 for it, as in-process */
                mmd_nomem_log("case %s: out of memory", c->id);
        } else if (attempt == 0) {
            mmd_log(MMD_LOG_INFO, "case %s: the model %s in the case's "
                    "process; running the case again with every model call "
                    "in worker processes", c->id, how);
        } else {
            snprintf(r->status, sizeof r->status, "%.31s", how);
            snprintf(message, sizeof message, "the case's process %s "
                     "even with every model call in worker processes", how);
            r->exit_code = rc = MMD_EXIT_MODEL;
        }
    }
    if (done)
        snprintf(r->status, sizeof r->status, "%s",
                 status_of(rc, r, s->min_converged, box->have_metrics));
    if (done && s->pictures && box->have_metrics &&
        draw_case(cdir, err, sizeof err) < 0)
        mmd_log(MMD_LOG_WARNING, "case %s: no picture: %s", c->id, err);
    mmd_shared_free(box, sizeof *box);
    r->time_s = mmd_now() - t0;
    r->found = 1;
    snprintf(path, sizeof path, "%s/case.json", cdir);
    if (write_case_json(path, c, r, message, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "case %s: %s", c->id, err);
        snprintf(r->status, sizeof r->status, "io_error");
        r->exit_code = MMD_EXIT_IO;
        return MMD_EXIT_IO;
    }
    if (rc != MMD_EXIT_OK)
        mmd_log(MMD_LOG_WARNING, "case %s: %s%s%s", c->id, r->status,
                message[0] ? ": " : "", message);
    return rc;
}

int mmd_study_read_case(const char *dir, const char *id,
                        struct mmd_study_result *r)
{
    return mmd_study_read_case_message(dir, id, r, NULL, 0);
}

int mmd_study_read_case_message(const char *dir, const char *id,
                                struct mmd_study_result *r, char *message,
                                size_t len)
{
    char path[4300];
    cJSON *j;
    const cJSON *v, *m;

    result_clear(r);
    if (len > 0)
        message[0] = '\0';
    if (len > MMD_STUDY_MESSAGE_MAX)
        len = MMD_STUDY_MESSAGE_MAX;
    snprintf(path, sizeof path, "%s/cases/%s/case.json", dir, id);
    if (!(j = read_json(path)))
        return 0;
    /* Its schema before any of it is used: the id, the status and the exit
     * code are there; anything else is read where it is of its kind. */
    v = cJSON_GetObjectItemCaseSensitive(j, "id");
    m = cJSON_GetObjectItemCaseSensitive(j, "exit_code");
    if (!cJSON_IsString(v) || strcmp(v->valuestring, id) != 0 ||
        !cJSON_IsString(cJSON_GetObjectItemCaseSensitive(j, "status")) ||
        !cJSON_IsNumber(m) || !(m->valuedouble >= 0 &&
                                m->valuedouble <= 255) ||
        m->valuedouble != floor(m->valuedouble)) {
        cJSON_Delete(j);
        return 0;
    }
    v = cJSON_GetObjectItemCaseSensitive(j, "status");
    snprintf(r->status, sizeof r->status, "%s", v->valuestring);
    r->exit_code = (int)m->valuedouble;
    v = cJSON_GetObjectItemCaseSensitive(j, "message");
    if (cJSON_IsString(v) && len > 0)
        snprintf(message, len, "%s", v->valuestring);
    r->points = number_at(j, "points", NULL);
    r->converged = number_at(j, "converged", NULL);
    m = cJSON_GetObjectItemCaseSensitive(j, "metrics");
    for (int k = 0; k < MMD_SM_COUNT; k++)
        r->metric[k] = number_at(m, mmd_study_metric_names[k], NULL);
    for (int s = 0; s < 2; s++)
        r->max_ay_side[s] = number_at(m, mmd_study_side_max_ay_names[s], NULL);
    v = cJSON_GetObjectItemCaseSensitive(j, "limit_balance");
    if (cJSON_IsString(v))
        snprintf(r->limit_balance, sizeof r->limit_balance, "%s",
                 v->valuestring);
    r->ackermann_deg_per_g = number_at(j, "ackermann_deg_per_g", NULL);
    r->time_s = number_at(j, "time_s", NULL);
    r->cpu_s = number_at(j, "cpu_s", NULL);
    r->found = 1;
    cJSON_Delete(j);
    return 1;
}

int mmd_study_case_done(const char *dir, const char *id)
{
    struct mmd_study_result r;

    return mmd_study_read_case(dir, id, &r) && strcmp(r.status, "io_error") != 0;
}
