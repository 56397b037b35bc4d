/*
 * study_case.c -- one case of a study: the diagram job into the case's
 * folder, then case.json, written last (see study.h).
 */
#include "study.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "atomic.h"
#include "analysis.h"
#include "diagram.h"
#include "json.h"
#include "log.h"
#include "plot.h"
#include "outdir.h"
#include "progress.h"
#include "run.h"
#include "status.h"

const char *const mmd_study_metric_names[MMD_SM_COUNT] = {
    "steer_gradient_deg_per_g", "understeer_gradient_deg_per_g",
    "stability_index_per_g",    "control_per_deg",
    "max_ay_trim_g",            "max_ay_g",
    "cn_at_max_ay"};

/* PLplot keeps global state: one case draws at a time. */
static pthread_mutex_t picture_lock = PTHREAD_MUTEX_INITIALIZER;

static cJSON *read_json(const char *path)
{
    FILE *fp = fopen(path, "rb");
    char *text = NULL;
    long len;
    cJSON *j = NULL;

    if (!fp)
        return NULL;
    if (fseek(fp, 0, SEEK_END) == 0 && (len = ftell(fp)) >= 0 &&
        fseek(fp, 0, SEEK_SET) == 0 && (text = malloc((size_t)len + 1)) &&
        fread(text, 1, (size_t)len, fp) == (size_t)len) {
        text[len] = '\0';
        j = cJSON_Parse(text);
    }
    free(text);
    fclose(fp);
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
}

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

/* DIR/mmd.svg and mmd.png from the case's own mmd.csv, one case at a
 * time (PLplot). */
static int draw_case(const char *cdir, char *err, size_t errlen)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    char stem[4300];
    int rc = -1;

    snprintf(stem, sizeof stem, "%s/mmd", cdir);
    if (mmd_diagram_read(&d, cdir, err, errlen) < 0)
        return -1;
    if (mmd_analyze(&d, &a, err, errlen) == 0) {
        pthread_mutex_lock(&picture_lock);
        rc = mmd_plot_diagram(&d, &a, stem, err, errlen);
        pthread_mutex_unlock(&picture_lock);
        mmd_analysis_free(&a);
    }
    mmd_diagram_free(&d);
    return rc;
}

static int write_case_json(const char *path, const struct mmd_study_case *c,
                           const struct mmd_study_result *r, char *err,
                           size_t errlen)
{
    cJSON *root = cJSON_CreateObject(), *o;

    if (!root) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    cJSON_AddStringToObject(root, "id", c->id);
    o = cJSON_AddObjectToObject(root, "settings");
    for (size_t k = 0; o && k < c->set.n; k++)
        cJSON_AddStringToObject(o, c->set.v[k].key, c->set.v[k].value);
    cJSON_AddStringToObject(root, "status", r->status);
    cJSON_AddStringToObject(root, "message", r->message);
    cJSON_AddNumberToObject(root, "exit_code", r->exit_code);
    cJSON_AddNumberToObject(root, "points", r->points);
    cJSON_AddNumberToObject(root, "converged", r->converged);
    o = cJSON_AddObjectToObject(root, "metrics");
    for (int m = 0; o && m < MMD_SM_COUNT; m++)
        cJSON_AddNumberToObject(o, mmd_study_metric_names[m], r->metric[m]);
    cJSON_AddStringToObject(root, "limit_balance", r->limit_balance);
    cJSON_AddNumberToObject(root, "ackermann_deg_per_g",
                            r->ackermann_deg_per_g);
    cJSON_AddNumberToObject(root, "time_s", r->time_s);
    cJSON_AddNumberToObject(root, "cpu_s", r->cpu_s);
    return mmd_json_write(root, path, err, errlen);
}

int mmd_study_run_case(const struct mmd_study *s, size_t i, const char *dir,
                       struct mmd_study_result *r)
{
    const struct mmd_study_case *c = &s->cases[i];
    struct mmd_run_options o;
    struct mmd_run run;
    char cdir[4200], path[4300], mc[32], err[2048], paths[4][4096];
    int n_paths = 0, rc, have_metrics = 0;
    double t0 = mmd_now(), c0 = mmd_thread_cpu();
    cJSON *j;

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

    mmd_log_capture(r->message, sizeof r->message);
    mmd_run_options_init(&o);
    o.scenario = s->scenario;
    o.out_dir = cdir;
    o.jobs = "1";
    o.quiet = 1;
    o.no_plot = 1;
    snprintf(mc, sizeof mc, "%.17g", s->min_converged);
    o.min_converged = mc;
    rc = MMD_EXIT_OK;
    for (size_t k = 0; k < s->over.n && rc == MMD_EXIT_OK; k++)
        if (put_option(&o, &s->over.v[k], paths, &n_paths) < 0)
            rc = MMD_EXIT_CONFIG;
    for (size_t k = 0; k < c->set.n && rc == MMD_EXIT_OK; k++)
        if (put_option(&o, &c->set.v[k], paths, &n_paths) < 0)
            rc = MMD_EXIT_CONFIG;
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
    r->exit_code = rc;
    mmd_log_capture(NULL, 0);

    snprintf(path, sizeof path, "%s/run.json", cdir);
    if ((j = read_json(path))) {
        r->points = number_at(j, "grid", "points");
        r->converged = number_at(j, "counts", "converged");
        cJSON_Delete(j);
    }
    snprintf(path, sizeof path, "%s/metrics.json", cdir);
    if ((j = read_json(path))) {
        const cJSON *lb = cJSON_GetObjectItemCaseSensitive(j, "limit_balance");
        have_metrics = 1;
        for (int m = 0; m < MMD_SM_COUNT; m++)
            r->metric[m] = number_at(j, mmd_study_metric_names[m], NULL);
        r->ackermann_deg_per_g = number_at(j, "ackermann_deg_per_g", NULL);
        if (cJSON_IsString(lb))
            snprintf(r->limit_balance, sizeof r->limit_balance, "%s",
                     lb->valuestring);
        cJSON_Delete(j);
    }
    snprintf(r->status, sizeof r->status, "%s",
             status_of(rc, r, s->min_converged, have_metrics));
    if (s->pictures && have_metrics && draw_case(cdir, err, sizeof err) < 0)
        mmd_log(MMD_LOG_WARNING, "case %s: no picture: %s", c->id, err);
    r->time_s = mmd_now() - t0;
    r->cpu_s = mmd_thread_cpu() - c0;
    r->found = 1;
    snprintf(path, sizeof path, "%s/case.json", cdir);
    if (write_case_json(path, c, r, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "case %s: %s", c->id, err);
        snprintf(r->status, sizeof r->status, "io_error");
        r->exit_code = MMD_EXIT_IO;
        return MMD_EXIT_IO;
    }
    return rc;
}

int mmd_study_read_case(const char *dir, const char *id,
                        struct mmd_study_result *r)
{
    char path[4300];
    cJSON *j;
    const cJSON *v, *m;

    result_clear(r);
    snprintf(path, sizeof path, "%s/cases/%s/case.json", dir, id);
    if (!(j = read_json(path)))
        return 0;
    v = cJSON_GetObjectItemCaseSensitive(j, "id");
    if (!cJSON_IsString(v) || strcmp(v->valuestring, id) != 0) {
        cJSON_Delete(j);
        return 0;
    }
    v = cJSON_GetObjectItemCaseSensitive(j, "status");
    snprintf(r->status, sizeof r->status, "%s",
             cJSON_IsString(v) ? v->valuestring : "?");
    r->exit_code = (int)number_at(j, "exit_code", NULL);
    v = cJSON_GetObjectItemCaseSensitive(j, "message");
    if (cJSON_IsString(v))
        snprintf(r->message, sizeof r->message, "%s", v->valuestring);
    r->points = number_at(j, "points", NULL);
    r->converged = number_at(j, "converged", NULL);
    m = cJSON_GetObjectItemCaseSensitive(j, "metrics");
    for (int k = 0; k < MMD_SM_COUNT; k++)
        r->metric[k] = number_at(m, mmd_study_metric_names[k], NULL);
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
