/*
 * optimize_eval.c -- one evaluation of a design (optimize_int.h): for each
 * speed, the scenario with the study's overrides and the design's values,
 * prepared as `mmd metrics` prepares it and its dedicated solves run
 * (run.h: mmd_run_metrics_compute), all in one process of its own
 * (model/isolate.h), so that a model that crashes, exits or hangs costs
 * this evaluation only.  Several run at once, at most `jobs`.
 */
#include "optimize/optimize_int.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "base/log.h"
#include "base/mem.h"
#include "base/proc.h"
#include "base/progress.h"
#include "core/status.h"
#include "model/isolate.h"
#include "run/run.h"

/* What the evaluation's process hands back (shared memory). */
struct box {
    int rc;                        /* enum mmd_exit of the first failure */
    int speed;                     /* the speed it failed at             */
    double m[MMD_OPT_MAX_SPEEDS][MMD_OM_COUNT];
    char message[512];
};

struct job {
    const struct mmd_opt *o;
    const double *x;
    struct box *box;
};

/* A setting of the study's overrides where the run takes it: paths
 * relative to the file that set them. */
int mmd_opt_put_over(struct mmd_run_options *ro, const struct mmd_setting *st,
                     char (*paths)[4096], int *n)
{
    if (strcmp(st->key, "scenario.vehicle") == 0) {
        mmd_setting_path(st, paths[*n], sizeof paths[0]);
        ro->vehicle = paths[(*n)++];
        return 0;
    }
    if (strcmp(st->key, "scenario.model") == 0) {
        if (strchr(st->value, '/')) {
            mmd_setting_path(st, paths[*n], sizeof paths[0]);
            ro->model = paths[(*n)++];
        } else {
            ro->model = st->value;
        }
        return 0;
    }
    if (strcmp(st->key, "scenario.method") == 0) {
        ro->method = st->value;
        return 0;
    }
    return mmd_settings_put(&ro->cli, st->key, st->value, st->file, st->line);
}

static void take_metrics(const struct mmd_analysis *a, double *m)
{
    const struct mmd_metrics *h = &a->headline;

    m[MMD_OM_STEER_GRADIENT] = h->steer_gradient_deg_per_g;
    m[MMD_OM_UNDERSTEER_GRADIENT] = h->understeer_gradient_deg_per_g;
    m[MMD_OM_STABILITY] = h->stability_index_per_g;
    m[MMD_OM_CONTROL] = h->control_per_deg;
    m[MMD_OM_MAX_AY_TRIM] = h->max_ay_trim_g;
    m[MMD_OM_MAX_AY] = h->max_ay_g;
    m[MMD_OM_CN_AT_MAX_AY] = h->cn_at_max_ay;
    m[MMD_OM_MAX_AY_POS] = a->side[MMD_SIDE_POS].max_ay_g;
    m[MMD_OM_MAX_AY_NEG] = a->side[MMD_SIDE_NEG].max_ay_g;
}

/* In the evaluation's process. */
static int eval_child(void *ctx)
{
    struct job *j = ctx;
    const struct mmd_opt *o = j->o;
    struct box *b = j->box;
    char err[2048];

    mmd_log_capture(b->message, sizeof b->message);
    for (size_t s = 0; s < o->n_speed && b->rc == MMD_EXIT_OK; s++) {
        struct mmd_run_options ro;
        struct mmd_run run;
        struct mmd_diagram d;
        struct mmd_analysis a;
        char speed[32], val[MMD_OPT_MAX_VARS][40], paths[4][4096];
        int n_paths = 0, rc = MMD_EXIT_OK;

        mmd_run_options_init(&ro);
        ro.scenario = o->scenario;
        ro.quiet = 1;
        ro.jobs = "1";
        ro.isolate = "off";   /* this process is the isolation */
        snprintf(speed, sizeof speed, "%.17g", o->speed_kph[s]);
        ro.speed = speed;
        for (size_t k = 0; k < o->over.n && rc == MMD_EXIT_OK; k++)
            if (mmd_opt_put_over(&ro, &o->over.v[k], paths, &n_paths) < 0)
                rc = MMD_EXIT_NOMEM;
        for (size_t k = 0; k < o->n_var && rc == MMD_EXIT_OK; k++) {
            snprintf(val[k], sizeof val[k], "%.17g", j->x[k]);
            if (mmd_settings_put(&ro.cli, o->var[k].key, val[k],
                                 o->var[k].file, o->var[k].line) < 0)
                rc = MMD_EXIT_NOMEM;
        }
        if (rc != MMD_EXIT_OK) {
            mmd_settings_free(&ro.cli);
            b->rc = rc;
            b->speed = (int)s;
            break;
        }
        rc = mmd_run_prepare(&run, &ro); /* takes ro.cli */
        if (rc == MMD_EXIT_OK) {
            rc = mmd_run_metrics_compute(&run, o->what, &d, &a, err,
                                         sizeof err);
            take_metrics(&a, b->m[s]);
            if (rc != MMD_EXIT_OK)
                mmd_log(MMD_LOG_ERROR, "%s", err);
            mmd_analysis_free(&a);
            mmd_diagram_free(&d);
            mmd_run_free(&run);
        }
        if (rc != MMD_EXIT_OK) {
            b->rc = rc;
            b->speed = (int)s;
        }
    }
    mmd_log_capture(NULL, 0);
    return 0;
}

/* ---- at most `jobs` at once ---- */

static pthread_mutex_t slot_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t slot_cv = PTHREAD_COND_INITIALIZER;
static int slots_free = 1;

void mmd_opt_slots(int jobs)
{
    pthread_mutex_lock(&slot_mu);
    slots_free = jobs < 1 ? 1 : jobs;
    pthread_mutex_unlock(&slot_mu);
}

static void slot_take(void)
{
    pthread_mutex_lock(&slot_mu);
    while (slots_free == 0)
        pthread_cond_wait(&slot_cv, &slot_mu);
    slots_free--;
    pthread_mutex_unlock(&slot_mu);
}

static void slot_give(void)
{
    pthread_mutex_lock(&slot_mu);
    slots_free++;
    pthread_cond_signal(&slot_cv);
    pthread_mutex_unlock(&slot_mu);
}

/* One line of text for a CSV cell: no comma, quote or line break. */
static void one_line(char *s)
{
    for (; *s; s++)
        if (*s == ',' || *s == '"' || *s == '\n' || *s == '\r')
            *s = *s == ',' ? ';' : *s == '"' ? '\'' : ' ';
}

void mmd_opt_evaluate(const struct mmd_opt *o, const double *x,
                      struct mmd_opt_eval *e)
{
    struct box *b = mmd_shared_alloc(sizeof *b);
    struct mmd_call_rec rec = {0};
    struct job j = {o, x, b};
    char how[64], where[64];
    int fn_rc;
    double t0;

    memset(e, 0, sizeof *e);
    memcpy(e->x, x, o->n_var * sizeof *x);
    for (size_t s = 0; s < MMD_OPT_MAX_SPEEDS; s++)
        for (int m = 0; m < MMD_OM_COUNT; m++)
            e->m[s][m] = NAN;
    if (!b) {
        snprintf(e->status, sizeof e->status, "out_of_memory");
        mmd_nomem_printf(e->message, sizeof e->message, "out of memory");
        return;
    }
    memset(b, 0, sizeof *b);
    /* what the evaluation does not find stays NaN, never 0 */
    for (size_t s = 0; s < MMD_OPT_MAX_SPEEDS; s++)
        for (int m = 0; m < MMD_OM_COUNT; m++)
            b->m[s][m] = NAN;
    slot_take();
    t0 = mmd_now();
    int died = mmd_isolated_run(MMD_ISOLATE_PROCESS, MMD_POINT_TIMEOUT_DEFAULT,
                                &rec, eval_child, &j, &fn_rc, how,
                                sizeof how) < 0;
    e->time_s = mmd_now() - t0;
    slot_give();
    memcpy(e->m, b->m, sizeof e->m);
    if (died) {
        mmd_call_where(&rec, where, sizeof where);
        snprintf(e->status, sizeof e->status, "%.47s", how);
        snprintf(e->message, sizeof e->message, "model %.100s %s %s during the "
                 "evaluation", o->model, how, where);
        if (strcmp(how, "interrupted") == 0)
            snprintf(e->message, sizeof e->message, "interrupted");
    } else if (b->rc != MMD_EXIT_OK) {
        snprintf(e->status, sizeof e->status, "%s",
                 b->rc == MMD_EXIT_CONFIG || b->rc == MMD_EXIT_USAGE
                     ? "bad_value"
                 : b->rc == MMD_EXIT_PLUGIN ? "plugin_error"
                 : b->rc == MMD_EXIT_NOMEM  ? "out_of_memory"
                                            : "model_error");
        snprintf(e->message, sizeof e->message, "at %g km/h: %.400s",
                 o->speed_kph[b->speed], b->message[0] ? b->message
                                                       : "failed");
        /* mmd_log's "mmd: error: " prefix and line ends, off */
        char *p;
        while ((p = strstr(e->message, "mmd: error: ")))
            memmove(p, p + 12, strlen(p + 12) + 1);
    } else {
        snprintf(e->status, sizeof e->status, "ok");
    }
    one_line(e->message);
    mmd_shared_free(b, sizeof *b);
}
