/*
 * optimize.c -- an optimisation from start to finish (see optimize.h): the
 * output folder, NLopt on the objective and constraints of the metrics
 * (each evaluation optimize_eval.c's), the history as it grows, the
 * optimum, the convergence plot and the start's and the optimum's full
 * diagrams, compared.
 *
 * Every evaluation is kept (the history) and NLopt's calls are answered
 * from it when they ask for a point already evaluated: the objective and
 * the constraints of one point share an evaluation, a gradient's points
 * are evaluated together (in parallel across the variables), and
 * --resume answers a deterministic method's calls from the old history
 * until it goes past it.
 */
#include "optimize/optimize_int.h"

#include <errno.h>
#include <math.h>
#include <nlopt.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "base/atomic.h"
#include "base/infile.h"
#include "base/json.h"
#include "base/log.h"
#include "base/mem.h"
#include "base/num.h"
#include "base/outdir.h"
#include "base/proc.h"
#include "base/progress.h"
#include "core/status.h"
#include "model/loader.h"
#include "picture/compare.h"
#include "run/run.h"

/* ---- the history ---------------------------------------------------- */

struct hist {
    const struct mmd_opt *o;
    pthread_mutex_t mu;
    struct mmd_opt_eval **e;    /* each its own allocation: a pointer
                                   handed out stays valid as it grows   */
    size_t n, cap;
    long next_id;
    FILE *csv;                  /* history.csv, a row as each is done   */
    long evaluated, failed;     /* this run's own evaluations           */
    struct mmd_progress pr;
    int stop;                   /* interrupted                          */
};

static const struct mmd_opt_eval *hist_find(struct hist *h, const double *x)
{
    const struct mmd_opt_eval *r = NULL;

    pthread_mutex_lock(&h->mu);
    for (size_t k = 0; k < h->n && !r; k++)
        if (memcmp(h->e[k]->x, x, h->o->n_var * sizeof *x) == 0)
            r = h->e[k];
    pthread_mutex_unlock(&h->mu);
    return r;
}

/* The objective and constraints of e's metrics. */
static void score(const struct mmd_opt *o, struct mmd_opt_eval *e)
{
    int ok = strcmp(e->status, "ok") == 0;

    e->f = 0;
    if (o->objective == MMD_OPT_TARGETS) {
        for (size_t k = 0; k < o->n_term; k++) {
            const struct mmd_opt_term *t = &o->term[k];
            double d = e->m[t->speed][t->metric] - t->value;
            e->f += t->weight * d * d;
        }
    } else {
        double sign = o->objective == MMD_OPT_MAXIMISE ? -1.0 : 1.0;
        for (size_t s = 0; s < o->n_speed; s++)
            e->f += sign * e->m[s][o->obj_metric];
    }
    e->feasible = 1;
    for (size_t k = 0; k < o->n_con; k++) {
        const struct mmd_opt_term *t = &o->con[k];
        double m = e->m[t->speed][t->metric];
        /* g(x) <= 0: bound - m for >=, m - bound for <= */
        e->c[k] = t->sense > 0 ? t->value - m : m - t->value;
        if (!isfinite(e->c[k]) && ok) {
            snprintf(e->status, sizeof e->status, "no_value");
            snprintf(e->message, sizeof e->message, "%s at %g km/h, which "
                     "a constraint needs, was not found (the dedicated "
                     "solves did not converge or found no maximum)",
                     mmd_opt_metric_names[t->metric],
                     o->speed_kph[t->speed]);
            ok = 0;
        }
        if (!(e->c[k] <= t->tol))
            e->feasible = 0;
    }
    /* A metric the objective or a constraint needs was not found: no
     * convergence, said so, and the step is penalised, never a silent
     * number. */
    if (ok && !isfinite(e->f)) {
        snprintf(e->status, sizeof e->status, "no_value");
        snprintf(e->message, sizeof e->message, "a metric the objective "
                 "needs was not found (the dedicated solves did not "
                 "converge or found no maximum)");
        ok = 0;
    }
    if (!ok) {
        e->f = o->penalty;
        e->feasible = 0;
        for (size_t k = 0; k < o->n_con; k++)
            e->c[k] = o->penalty;
    }
}

static void csv_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, ",%.17g", v);
    else
        fputs(",", f);
}

static void csv_header(const struct mmd_opt *o, FILE *f)
{
    fputs("id,start,kind", f);
    for (size_t k = 0; k < o->n_var; k++)
        fprintf(f, ",%s%s%s", o->var[k].key, o->var[k].unit[0] ? "_" : "",
                o->var[k].unit);
    for (size_t s = 0; s < o->n_speed; s++)
        for (int m = 0; m < MMD_OM_COUNT; m++)
            fprintf(f, ",%s_at_%g_kph", mmd_opt_metric_names[m],
                    o->speed_kph[s]);
    fputs(",objective", f);
    for (size_t k = 0; k < o->n_con; k++)
        fprintf(f, ",%s", o->con[k].name);
    fputs(",feasible,status,time_s,message\n", f);
}

static void csv_row(const struct mmd_opt *o, FILE *f,
                    const struct mmd_opt_eval *e)
{
    int ok = strcmp(e->status, "ok") == 0;

    fprintf(f, "%ld,%d,%s", e->id, e->start, e->gradient ? "gradient" : "point");
    for (size_t k = 0; k < o->n_var; k++)
        csv_num(f, e->x[k]);
    for (size_t s = 0; s < o->n_speed; s++)
        for (int m = 0; m < MMD_OM_COUNT; m++)
            csv_num(f, e->m[s][m]);
    /* a failed evaluation's objective and constraints are the penalty
     * NLopt was given: empty here, the status says why */
    csv_num(f, ok ? e->f : (double)NAN);
    for (size_t k = 0; k < o->n_con; k++)
        csv_num(f, ok ? e->c[k] : (double)NAN);
    fprintf(f, ",%d,%s", e->feasible, e->status);
    csv_num(f, e->time_s);
    fprintf(f, ",%s\n", e->message);
    fflush(f);
}

static const struct mmd_opt_eval *hist_add(struct hist *h,
                                           struct mmd_opt_eval *e)
{
    struct mmd_opt_eval *r = mmd_xmalloc(sizeof *r);

    if (!r)
        return NULL;
    pthread_mutex_lock(&h->mu);
    if (h->n == h->cap) {
        size_t cap = h->cap ? 2 * h->cap : 256;
        struct mmd_opt_eval **ne = mmd_xrealloc(h->e, cap * sizeof *ne);
        if (!ne) {
            pthread_mutex_unlock(&h->mu);
            free(r);
            return NULL;
        }
        h->e = ne;
        h->cap = cap;
    }
    if (!e->resumed)
        e->id = h->next_id;
    if (e->id >= h->next_id)
        h->next_id = e->id + 1;
    *r = *e;
    h->e[h->n++] = r;
    if (h->csv)
        csv_row(h->o, h->csv, r);
    if (!e->resumed) {
        h->evaluated++;
        h->failed += strcmp(e->status, "ok") != 0;
        mmd_progress_update(&h->pr, (size_t)h->evaluated);
    }
    pthread_mutex_unlock(&h->mu);
    return r;
}

/* ---- NLopt's side -------------------------------------------------- */

struct start {
    struct hist *h;
    int index;
    nlopt_opt nl;
    double x[MMD_OPT_MAX_VARS];
    double f;
    nlopt_result result;
    int ok;                     /* nlopt_optimize ran                    */
    char err[512];              /* a failed NLopt call, by name          */
};

struct point_job {
    struct start *st;
    double x[MMD_OPT_MAX_VARS];
    int gradient;
    const struct mmd_opt_eval *r;
};

static void *point_thread(void *arg)
{
    struct point_job *p = arg;
    struct hist *h = p->st->h;
    struct mmd_opt_eval e;

    if ((p->r = hist_find(h, p->x)))
        return NULL;
    mmd_opt_evaluate(h->o, p->x, &e);
    e.start = p->st->index;
    e.gradient = p->gradient;
    score(h->o, &e);
    p->r = hist_add(h, &e);
    return NULL;
}

/* The forward-difference step of variable k at x: a fraction of its
 * range, backwards where forwards would leave the bounds. */
static double fd_step(const struct mmd_opt *o, const double *x, size_t k)
{
    const struct mmd_opt_var *v = &o->var[k];
    double h = o->fd_step * (v->hi - v->lo);

    return x[k] + h <= v->hi ? h : -h;
}

/* x, and with fd its n forward-difference points, evaluated (those not
 * in the history, in parallel); into r[0..n]. */
static int need(struct start *st, const double *x, int fd,
                const struct mmd_opt_eval **r)
{
    const struct mmd_opt *o = st->h->o;
    size_t n = fd ? o->n_var + 1 : 1;
    struct point_job p[MMD_OPT_MAX_VARS + 1];
    pthread_t th[MMD_OPT_MAX_VARS + 1];
    int started[MMD_OPT_MAX_VARS + 1] = {0};

    for (size_t k = 0; k < n; k++) {
        p[k].st = st;
        memcpy(p[k].x, x, o->n_var * sizeof *x);
        p[k].gradient = k > 0;
        p[k].r = NULL;
        if (k > 0)
            p[k].x[k - 1] += fd_step(o, x, k - 1);
        if (!(p[k].r = hist_find(st->h, p[k].x)))
            started[k] = n > 1 && pthread_create(&th[k], NULL, point_thread,
                                                 &p[k]) == 0;
        if (!p[k].r && !started[k])
            point_thread(&p[k]);
    }
    for (size_t k = 0; k < n; k++) {
        if (started[k])
            pthread_join(th[k], NULL);
        if (!p[k].r)
            return -1;
        r[k] = p[k].r;
    }
    return 0;
}

static void check_stop(struct start *st)
{
    if (mmd_interrupted() && !st->h->stop) {
        st->h->stop = 1;
    }
    if (st->h->stop)
        nlopt_force_stop(st->nl);
}

/* A forward difference is taken only between two evaluations that
 * succeeded: with a failed one (the penalty) that slope is 0, the
 * failure said in the history. */
static int usable(const struct mmd_opt_eval *a, const struct mmd_opt_eval *b)
{
    return strcmp(a->status, "ok") == 0 && strcmp(b->status, "ok") == 0;
}

static double obj_cb(unsigned n, const double *x, double *grad, void *data)
{
    struct start *st = data;
    const struct mmd_opt_eval *r[MMD_OPT_MAX_VARS + 1];

    check_stop(st);
    if (need(st, x, grad != NULL, r) < 0) {
        st->h->stop = 1;
        nlopt_force_stop(st->nl);
        return HUGE_VAL;
    }
    for (unsigned k = 0; grad && k < n; k++)
        grad[k] = usable(r[0], r[k + 1])
                      ? (r[k + 1]->f - r[0]->f) / (r[k + 1]->x[k] - x[k])
                      : 0.0;
    return r[0]->f;
}

static void con_cb(unsigned m, double *res, unsigned n, const double *x,
                   double *grad, void *data)
{
    struct start *st = data;
    const struct mmd_opt_eval *r[MMD_OPT_MAX_VARS + 1];

    check_stop(st);
    if (need(st, x, grad != NULL, r) < 0) {
        st->h->stop = 1;
        nlopt_force_stop(st->nl);
        for (unsigned i = 0; i < m; i++)
            res[i] = HUGE_VAL;
        return;
    }
    for (unsigned i = 0; i < m; i++) {
        res[i] = r[0]->c[i];
        for (unsigned k = 0; grad && k < n; k++)
            grad[i * n + k] = usable(r[0], r[k + 1])
                                  ? (r[k + 1]->c[i] - r[0]->c[i]) /
                                        (r[k + 1]->x[k] - x[k])
                                  : 0.0;
    }
}

/* An NLopt call's result, checked: < 0 is a failure told by name. */
#define NLCHK(st, call)                                                    \
    do {                                                                   \
        nlopt_result nr_ = (call);                                         \
        if (nr_ < 0 && !(st)->err[0])                                      \
            snprintf((st)->err, sizeof (st)->err, "%s: %s", #call,         \
                     nlopt_result_to_string(nr_));                         \
    } while (0)

static nlopt_algorithm algorithm_of(int method)
{
    switch (method) {
    case MMD_OPT_COBYLA:
        return NLOPT_LN_COBYLA;
    case MMD_OPT_SLSQP:
        return NLOPT_LD_SLSQP;
    case MMD_OPT_ISRES:
        return NLOPT_GN_ISRES;
    default:
        return NLOPT_LN_BOBYQA;
    }
}

static void *start_thread(void *arg)
{
    struct start *st = arg;
    const struct mmd_opt *o = st->h->o;
    int method = o->method == MMD_OPT_MULTISTART ? o->local : o->method;
    unsigned n = (unsigned)o->n_var;
    double lb[MMD_OPT_MAX_VARS], ub[MMD_OPT_MAX_VARS], dx[MMD_OPT_MAX_VARS];
    double tol[MMD_OPT_MAX_TERMS];
    long maxeval = o->method == MMD_OPT_MULTISTART
                       ? (o->max_eval + o->starts - 1) / o->starts
                       : o->max_eval;

    st->nl = nlopt_create(algorithm_of(method), n);
    if (!st->nl) {
        snprintf(st->err, sizeof st->err, "nlopt_create(%s, %u): failed",
                 mmd_opt_method_names[method], n);
        return NULL;
    }
    for (unsigned k = 0; k < n; k++) {
        lb[k] = o->var[k].lo;
        ub[k] = o->var[k].hi;
        dx[k] = 0.1 * (ub[k] - lb[k]);
    }
    for (size_t k = 0; k < o->n_con; k++)
        tol[k] = o->con[k].tol;
    NLCHK(st, nlopt_set_min_objective(st->nl, obj_cb, st));
    NLCHK(st, nlopt_set_lower_bounds(st->nl, lb));
    NLCHK(st, nlopt_set_upper_bounds(st->nl, ub));
    if (o->n_con)
        NLCHK(st, nlopt_add_inequality_mconstraint(st->nl, (unsigned)o->n_con,
                                                   con_cb, st, tol));
    NLCHK(st, nlopt_set_xtol_rel(st->nl, o->xtol_rel));
    NLCHK(st, nlopt_set_ftol_abs(st->nl, o->ftol_abs));
    NLCHK(st, nlopt_set_maxeval(st->nl, (int)maxeval));
    if (method != MMD_OPT_SLSQP && method != MMD_OPT_ISRES)
        NLCHK(st, nlopt_set_initial_step(st->nl, dx));
    if (!st->err[0]) {
        st->result = nlopt_optimize(st->nl, st->x, &st->f);
        st->ok = 1;
    }
    nlopt_destroy(st->nl);
    st->nl = NULL;
    return NULL;
}

/* ---- resume --------------------------------------------------------- */

/* The rows of the old history.csv with the same columns, into h (kept in
 * the new history as they were).  0, or -1 with a message. */
static int resume_read(struct hist *h, const char *dir, char *err,
                       size_t errlen)
{
    const struct mmd_opt *o = h->o;
    char path[4200], want[16384], *text, *line, *save = NULL;
    FILE *mf;
    size_t len = 0;

    snprintf(path, sizeof path, "%s/history.csv", dir);
    if (!(text = mmd_infile_read(path, (size_t)1 << 30, &len, err, errlen)))
        return -1;
    memset(want, 0, sizeof want);
    if (!(mf = fmemopen(want, sizeof want - 1, "w"))) {
        free(text);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    csv_header(o, mf);
    fclose(mf);
    want[strcspn(want, "\n")] = '\0';
    line = strtok_r(text, "\n", &save);
    if (!line || strcmp(line, want) != 0) {
        snprintf(err, errlen, "%.1024s: its columns are not this optimisation's "
                 "(other variables, speeds or constraints): --resume goes on "
                 "with the same problem only; run without --resume to start "
                 "again", path);
        free(text);
        return -1;
    }
    while ((line = strtok_r(NULL, "\n", &save))) {
        struct mmd_opt_eval e;
        char *cell[4 + MMD_OPT_MAX_VARS + MMD_OPT_MAX_SPEEDS * MMD_OM_COUNT +
                   MMD_OPT_MAX_TERMS + 8];
        size_t nc = 0, need_c = 3 + o->n_var + o->n_speed * MMD_OM_COUNT + 1 +
                                o->n_con + 4;
        char *p = line;
        memset(&e, 0, sizeof e);
        while (nc < sizeof cell / sizeof cell[0]) {
            cell[nc++] = p;
            char *c = strchr(p, ',');
            if (!c)
                break;
            *c = '\0';
            p = c + 1;
        }
        if (nc != need_c)
            continue; /* a row cut short by an interrupt */
        double v;
        size_t c = 0;
        e.id = strtol(cell[c++], NULL, 10);
        e.start = (int)strtol(cell[c++], NULL, 10);
        e.gradient = strcmp(cell[c++], "gradient") == 0;
        for (size_t k = 0; k < o->n_var; k++)
            e.x[k] = mmd_num_parse(cell[c++], &v) == 0 ? v : (double)NAN;
        for (size_t s = 0; s < o->n_speed; s++)
            for (int m = 0; m < MMD_OM_COUNT; m++)
                e.m[s][m] = mmd_num_parse(cell[c++], &v) == 0 ? v : (double)NAN;
        c += 1 + o->n_con + 1; /* objective, constraints, feasible: again */
        snprintf(e.status, sizeof e.status, "%s", cell[c++]);
        e.time_s = mmd_num_parse(cell[c++], &v) == 0 ? v : (double)NAN;
        snprintf(e.message, sizeof e.message, "%s", cell[c]);
        e.resumed = 1;
        /* an evaluation cut off by the interrupt is done again */
        if (strcmp(e.status, "interrupted") == 0)
            continue;
        score(o, &e);
        if (!hist_add(h, &e)) {
            free(text);
            mmd_nomem_printf(err, errlen, "out of memory");
            return -1;
        }
    }
    free(text);
    return 0;
}

/* ---- outputs -------------------------------------------------------- */

static cJSON *vars_json(const struct mmd_opt *o, const double *x)
{
    cJSON *v = cJSON_CreateObject();

    for (size_t k = 0; k < o->n_var; k++)
        mmd_json_num(v, o->var[k].key, x[k]);
    return v;
}

static cJSON *eval_json(const struct mmd_opt *o, const struct mmd_opt_eval *e)
{
    cJSON *j = cJSON_CreateObject(), *arr;

    cJSON_AddNumberToObject(j, "evaluation", (double)e->id);
    cJSON_AddItemToObject(j, "variables", vars_json(o, e->x));
    cJSON_AddStringToObject(j, "status", e->status);
    if (strcmp(e->status, "ok") == 0)
        mmd_json_num(j, "objective", e->f);
    else
        cJSON_AddNullToObject(j, "objective");
    cJSON_AddBoolToObject(j, "feasible", e->feasible);
    arr = cJSON_AddArrayToObject(j, "operating_points");
    for (size_t s = 0; s < o->n_speed; s++) {
        cJSON *p = cJSON_CreateObject(), *m;
        mmd_json_num(p, "speed_kph", o->speed_kph[s]);
        m = cJSON_AddObjectToObject(p, "metrics");
        for (int k = 0; k < MMD_OM_COUNT; k++)
            mmd_json_num(m, mmd_opt_metric_names[k], e->m[s][k]);
        cJSON_AddItemToArray(arr, p);
    }
    arr = cJSON_AddArrayToObject(j, "constraints");
    for (size_t k = 0; k < o->n_con; k++) {
        const struct mmd_opt_term *t = &o->con[k];
        cJSON *c = cJSON_CreateObject();
        double m = e->m[t->speed][t->metric];
        cJSON_AddStringToObject(c, "metric", mmd_opt_metric_names[t->metric]);
        mmd_json_num(c, "speed_kph", o->speed_kph[t->speed]);
        cJSON_AddStringToObject(c, "sense", t->sense > 0 ? ">=" : "<=");
        mmd_json_num(c, "bound", t->value);
        mmd_json_num(c, "value", m);
        mmd_json_num(c, "tolerance", t->tol);
        cJSON_AddBoolToObject(c, "satisfied", isfinite(m) && e->c[k] <= t->tol);
        /* active: on its bound, within 1000 tolerances */
        cJSON_AddBoolToObject(c, "active",
                              isfinite(m) && fabs(e->c[k]) <= 1e3 * t->tol);
        cJSON_AddItemToArray(arr, c);
    }
    return j;
}

/* The best evaluation: the lowest objective among the feasible ones that
 * succeeded, or NULL. */
static const struct mmd_opt_eval *best_of(const struct hist *h)
{
    const struct mmd_opt_eval *b = NULL;

    for (size_t k = 0; k < h->n; k++) {
        const struct mmd_opt_eval *e = h->e[k];
        if (strcmp(e->status, "ok") == 0 && e->feasible &&
            (!b || e->f < b->f))
            b = e;
    }
    return b;
}

/* A full diagram of design x at the first speed into dir. */
static int diagram_of(const struct mmd_opt *o, const double *x,
                      const char *dir, const char *shown, int no_plot,
                      int jobs)
{
    struct mmd_run_options ro;
    struct mmd_run run;
    char speed[32], val[MMD_OPT_MAX_VARS][40], paths[4][4096], j[16];
    int n_paths = 0, rc;

    mmd_run_options_init(&ro);
    ro.scenario = o->scenario;
    ro.quiet = 1;
    ro.no_plot = no_plot;
    snprintf(j, sizeof j, "%d", jobs);
    ro.jobs = j;
    snprintf(speed, sizeof speed, "%.17g", o->speed_kph[0]);
    ro.speed = speed;
    for (size_t k = 0; k < o->over.n; k++)
        if (mmd_opt_put_over(&ro, &o->over.v[k], paths, &n_paths) < 0)
            return MMD_EXIT_NOMEM;
    for (size_t k = 0; k < o->n_var; k++) {
        snprintf(val[k], sizeof val[k], "%.17g", x[k]);
        if (mmd_settings_put(&ro.cli, o->var[k].key, val[k], o->var[k].file,
                             o->var[k].line) < 0)
            return MMD_EXIT_NOMEM;
    }
    if ((rc = mmd_run_prepare(&run, &ro)) != MMD_EXIT_OK)
        return rc;
    snprintf(run.out_dir, sizeof run.out_dir, "%s", shown);
    snprintf(run.write_dir, sizeof run.write_dir, "%s", dir);
    rc = mmd_run_diagram(&run);
    mmd_run_free(&run);
    return rc;
}

static int write_optimum(const struct mmd_opt *o, const struct hist *h,
                         const struct start *st, int n_st, double wall,
                         int jobs, const char *path, const char *result,
                         int diagrams, char *err, size_t errlen)
{
    cJSON *root = cJSON_CreateObject(), *a;
    const struct mmd_opt_eval *b = best_of(h), *s0 = NULL;
    double x0[MMD_OPT_MAX_VARS];

    for (size_t k = 0; k < o->n_var; k++)
        x0[k] = o->var[k].x0;
    for (size_t k = 0; k < h->n && !s0; k++)
        if (memcmp(h->e[k]->x, x0, o->n_var * sizeof *x0) == 0)
            s0 = h->e[k];
    cJSON_AddStringToObject(root, "name", o->name);
    cJSON_AddStringToObject(root, "file", o->file);
    cJSON_AddStringToObject(root, "scenario", o->scenario);
    cJSON_AddStringToObject(root, "model", o->model);
    cJSON_AddStringToObject(root, "method", mmd_opt_method_names[o->method]);
    if (o->method == MMD_OPT_MULTISTART) {
        cJSON_AddStringToObject(root, "local", mmd_opt_method_names[o->local]);
        cJSON_AddNumberToObject(root, "starts", o->starts);
    }
    if (o->method == MMD_OPT_MULTISTART || o->method == MMD_OPT_ISRES)
        cJSON_AddNumberToObject(root, "seed", (double)o->seed);
    cJSON_AddStringToObject(root, "objective",
                            o->objective == MMD_OPT_TARGETS ? "targets"
                            : o->objective == MMD_OPT_MAXIMISE
                                ? "maximise" : "minimise");
    if (o->objective != MMD_OPT_TARGETS)
        cJSON_AddStringToObject(root, "objective_metric",
                                mmd_opt_metric_names[o->obj_metric]);
    a = cJSON_AddArrayToObject(root, "targets");
    for (size_t k = 0; k < o->n_term; k++) {
        cJSON *t = cJSON_CreateObject();
        cJSON_AddStringToObject(t, "metric",
                                mmd_opt_metric_names[o->term[k].metric]);
        mmd_json_num(t, "speed_kph", o->speed_kph[o->term[k].speed]);
        mmd_json_num(t, "target", o->term[k].value);
        mmd_json_num(t, "weight", o->term[k].weight);
        cJSON_AddItemToArray(a, t);
    }
    a = cJSON_AddArrayToObject(root, "variables");
    for (size_t k = 0; k < o->n_var; k++) {
        cJSON *v = cJSON_CreateObject();
        cJSON_AddStringToObject(v, "key", o->var[k].key);
        cJSON_AddStringToObject(v, "unit", o->var[k].unit);
        mmd_json_num(v, "lower", o->var[k].lo);
        mmd_json_num(v, "upper", o->var[k].hi);
        mmd_json_num(v, "start", o->var[k].x0);
        cJSON_AddItemToArray(a, v);
    }
    a = cJSON_AddArrayToObject(root, "speeds_kph");
    for (size_t s = 0; s < o->n_speed; s++)
        cJSON_AddItemToArray(a, cJSON_CreateNumber(o->speed_kph[s]));
    cJSON *stop = cJSON_AddObjectToObject(root, "stopping");
    mmd_json_num(stop, "xtol_rel", o->xtol_rel);
    mmd_json_num(stop, "ftol_abs", o->ftol_abs);
    cJSON_AddNumberToObject(stop, "max_evaluations", (double)o->max_eval);
    if (o->method == MMD_OPT_SLSQP ||
        (o->method == MMD_OPT_MULTISTART && o->local == MMD_OPT_SLSQP))
        mmd_json_num(stop, "fd_step", o->fd_step);
    cJSON_AddStringToObject(root, "result", result);
    a = cJSON_AddArrayToObject(root, "starts_run");
    for (int k = 0; k < n_st; k++) {
        cJSON *r = cJSON_CreateObject();
        cJSON_AddNumberToObject(r, "start", k);
        cJSON_AddStringToObject(r, "nlopt_result",
                                st[k].err[0] ? st[k].err
                                : st[k].ok ? nlopt_result_to_string(st[k].result)
                                           : "not run");
        cJSON_AddItemToArray(a, r);
    }
    cJSON_AddNumberToObject(root, "evaluations", (double)h->n);
    cJSON_AddNumberToObject(root, "evaluations_this_run", (double)h->evaluated);
    long failed = 0;
    for (size_t k = 0; k < h->n; k++)
        failed += strcmp(h->e[k]->status, "ok") != 0;
    cJSON_AddNumberToObject(root, "evaluations_failed", (double)failed);
    mmd_json_num(root, "wall_time_s", wall);
    cJSON_AddNumberToObject(root, "jobs", jobs);
    if (b)
        cJSON_AddItemToObject(root, "optimum", eval_json(o, b));
    else
        cJSON_AddNullToObject(root, "optimum");
    if (s0)
        cJSON_AddItemToObject(root, "start", eval_json(o, s0));
    else
        cJSON_AddNullToObject(root, "start");
    cJSON_AddStringToObject(root, "history", "history.csv");
    if (diagrams && b) {
        cJSON *d = cJSON_AddObjectToObject(root, "diagrams");
        cJSON_AddStringToObject(d, "start", "diagrams/start");
        cJSON_AddStringToObject(d, "optimum", "diagrams/optimum");
        cJSON_AddStringToObject(d, "compare", "diagrams/compare.md");
        mmd_json_num(d, "speed_kph", o->speed_kph[0]);
    }
    return mmd_json_write(root, path, err, errlen);
}

int mmd_opt_run(struct mmd_opt *o, const struct mmd_opt_run_opts *ro)
{
    struct hist h = {.o = o, .next_id = 1};
    struct mmd_outdir od;
    char base[4096], path[4300], err[2048];
    struct start *st;
    int n_st, busy, rc = MMD_EXIT_OK, jobs = ro->jobs < 1 ? 1 : ro->jobs;
    double t0 = mmd_now();

    pthread_mutex_init(&h.mu, NULL);
    if (ro->out_dir)
        snprintf(base, sizeof base, "%s", ro->out_dir);
    else
        snprintf(base, sizeof base, "out/%.255s", o->name);
    if (mmd_outdir_begin(&od, base, &busy, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    snprintf(path, sizeof path, "%s/history.csv", od.aside);
    if (!(h.csv = fopen(path, "w"))) {
        mmd_log(MMD_LOG_ERROR, "%s: %s", path, strerror(errno));
        mmd_outdir_abort(&od);
        return MMD_EXIT_IO;
    }
    csv_header(o, h.csv);
    if (ro->resume && resume_read(&h, base, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "--resume: %s", err);
        fclose(h.csv);
        mmd_outdir_abort(&od);
        return MMD_EXIT_CONFIG;
    }
    if (ro->resume && !ro->quiet)
        mmd_log(MMD_LOG_INFO, "--resume: %zu evaluations from %s/history.csv",
                h.n, base);
    mmd_opt_slots(jobs);
    /* The model stays loaded for the whole run, so each evaluation's
     * process inherits it and its own open is dlopen's reference count,
     * not a reload (as a study's cases). */
    struct mmd_plugin pl = {0};
    if (mmd_plugin_open(&pl, o->model, err, sizeof err) < 0)
        pl.handle = NULL; /* an evaluation will report it */
    mmd_progress_start_unit(&h.pr, "mmd optimize", "evaluations",
                            (size_t)o->max_eval);
    if (ro->quiet)
        h.pr.enabled = 0;

    n_st = o->method == MMD_OPT_MULTISTART ? o->starts : 1;
    st = mmd_xcalloc((size_t)n_st, sizeof *st);
    if (!st) {
        fclose(h.csv);
        mmd_outdir_abort(&od);
        if (pl.handle)
            mmd_plugin_close(&pl);
        mmd_nomem_log("out of memory");
        return MMD_EXIT_NOMEM;
    }
    {
        /* the starts: [start] (or mid-range), then uniform in the bounds
         * from a generator of the seed's (splitmix64), the same every run */
        unsigned long long z = o->seed * 0x9E3779B97F4A7C15ull + 1;
        for (int k = 0; k < n_st; k++) {
            st[k].h = &h;
            st[k].index = k;
            for (size_t i = 0; i < o->n_var; i++) {
                double u;
                z += 0x9E3779B97F4A7C15ull;
                unsigned long long w = z;
                w = (w ^ (w >> 30)) * 0xBF58476D1CE4E5B9ull;
                w = (w ^ (w >> 27)) * 0x94D049BB133111EBull;
                w ^= w >> 31;
                u = (double)(w >> 11) / 9007199254740992.0;
                st[k].x[i] = k == 0 ? o->var[i].x0
                                    : o->var[i].lo + u * (o->var[i].hi -
                                                          o->var[i].lo);
            }
        }
    }
    if (o->method == MMD_OPT_ISRES)
        nlopt_srand(o->seed);
    {
        /* the starts side by side (multistart), each evaluating in the
         * slots the others leave */
        pthread_t th[64];
        int running = 0;
        for (int k = 0; k < n_st; k++) {
            if (running == 64 || running == jobs) {
                for (int i = 0; i < running; i++)
                    pthread_join(th[i], NULL);
                running = 0;
            }
            if (n_st > 1 &&
                pthread_create(&th[running], NULL, start_thread, &st[k]) == 0)
                running++;
            else
                start_thread(&st[k]);
        }
        for (int i = 0; i < running; i++)
            pthread_join(th[i], NULL);
    }
    mmd_progress_end(&h.pr);
    fclose(h.csv);
    h.csv = NULL;

    /* the outcome */
    const struct mmd_opt_eval *b = best_of(&h);
    char result[256] = "";
    for (int k = 0; k < n_st; k++)
        if (st[k].err[0]) {
            mmd_log(MMD_LOG_ERROR, "NLopt: %s", st[k].err);
            snprintf(result, sizeof result, "%s", st[k].err);
            rc = MMD_EXIT_USAGE;
        }
    if (!result[0])
        snprintf(result, sizeof result, "%s",
                 h.stop ? "interrupted"
                        : nlopt_result_to_string(st[0].result));
    int diagrams = ro->diagrams && b && !h.stop;
    if (diagrams) {
        char d0[4420], d1[4420], s0[4420], s1[4420], dd[4400], sd[4400];
        snprintf(dd, sizeof dd, "%s/diagrams", od.aside);
        snprintf(sd, sizeof sd, "%s/diagrams", base);
        snprintf(d0, sizeof d0, "%s/start", dd);
        snprintf(d1, sizeof d1, "%s/optimum", dd);
        snprintf(s0, sizeof s0, "%s/start", sd);
        snprintf(s1, sizeof s1, "%s/optimum", sd);
        double x0[MMD_OPT_MAX_VARS];
        for (size_t k = 0; k < o->n_var; k++)
            x0[k] = o->var[k].x0;
        int r0 = MMD_EXIT_IO, r1 = MMD_EXIT_IO;
        if (mmd_make_dirs(dd, err, sizeof err) == 0) {
            r0 = diagram_of(o, x0, d0, s0, ro->no_plot, jobs);
            r1 = diagram_of(o, b->x, d1, s1, ro->no_plot, jobs);
        }
        if ((r0 == MMD_EXIT_OK || r0 == MMD_EXIT_MODEL) &&
            (r1 == MMD_EXIT_OK || r1 == MMD_EXIT_MODEL)) {
            const char *dirs[2] = {d0, d1}, *shown[2] = {s0, s1};
            if (mmd_compare_into(dirs, shown, 2, sd, dd, 0, !ro->no_plot) ==
                MMD_EXIT_IO)
                rc = MMD_EXIT_IO;
        } else {
            mmd_log(MMD_LOG_WARNING, "the start's or the optimum's diagram "
                    "could not be made (exit %d, %d)", r0, r1);
            diagrams = 0;
        }
    }
    snprintf(path, sizeof path, "%s/optimum.json", od.aside);
    if (write_optimum(o, &h, st, n_st, mmd_now() - t0, jobs, path, result,
                      diagrams, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        rc = MMD_EXIT_IO;
    }
    if (!ro->no_plot && h.n) {
        snprintf(path, sizeof path, "%s/convergence", od.aside);
        if (mmd_opt_plot(o, (const struct mmd_opt_eval *const *)h.e, h.n,
                         path, err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            rc = MMD_EXIT_IO;
        }
    }
    if (rc == MMD_EXIT_IO) {
        mmd_outdir_abort(&od);
    } else if (mmd_outdir_commit(&od, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        rc = MMD_EXIT_IO;
    }
    if (rc == MMD_EXIT_OK && !ro->quiet) {
        mmd_log(MMD_LOG_INFO, "%s: %s after %zu evaluations (%ld failed) in "
                "%.2f s (%d at once); wrote %s/", o->name, result, h.n,
                h.failed, mmd_now() - t0, jobs, base);
        if (b) {
            char line[2048];
            size_t n = 0;
            for (size_t k = 0; k < o->n_var && n < sizeof line; k++)
                n += (size_t)snprintf(line + n, sizeof line - n, "%s%s = %.6g",
                                      k ? ", " : "", o->var[k].key, b->x[k]);
            mmd_log(MMD_LOG_INFO, "optimum (evaluation %ld): %s; objective "
                    "%.6g", b->id, line, b->f);
        }
    }
    if (rc == MMD_EXIT_OK && !b) {
        mmd_log(MMD_LOG_ERROR, "no feasible evaluation succeeded (see "
                "%s/history.csv, status and message)", base);
        rc = MMD_EXIT_MODEL;
    }
    if (rc == MMD_EXIT_OK && h.stop)
        rc = mmd_interrupt_exit_code();
    if (pl.handle)
        mmd_plugin_close(&pl);
    free(st);
    for (size_t k = 0; k < h.n; k++)
        free(h.e[k]);
    free(h.e);
    pthread_mutex_destroy(&h.mu);
    return rc;
}
