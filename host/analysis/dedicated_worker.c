/*
 * dedicated_worker.c -- the dedicated solves in a worker process (see
 * dedicated.h): the worker runs mmd_dedicated_apply() on its own analysis
 * of the diagram and hands back, through shared memory, every value that
 * call changes: the headline and side metrics, the boundary lines, and the
 * struct mmd_dedicated with its arrays (how each boundary was found, the
 * trim levels).  Two ways in: a sweep's after-job (the diagram), or a
 * worker of its own (the manoeuvre, whose MMD may come from a folder).
 */
#include "analysis/dedicated.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/isolate.h"
#include "base/log.h"
#include "base/progress.h"
#include "base/mem.h"

enum { BOX_NOT_RUN = 0, BOX_DONE, BOX_FAILED, BOX_SKIPPED };

/* What comes back, at the head of one shared mapping; the arrays follow. */
struct box {
    int state;                  /* BOX_*                                  */
    char err[1024];             /* BOX_FAILED: why                        */
    struct mmd_metrics headline, side[2];
    struct mmd_dedicated x;     /* its pointers are the worker's: unused */
    size_t n_levels[2];
};

struct mmd_dedicated_job {
    struct box *box;
    size_t size, nf, nr;
    struct mmd_bound_line *front, *rear;
    unsigned char (*how_front)[2], (*how_rear)[2];
    struct mmd_trim_level *levels[2];
    const struct mmd_solver_config *cfg;
    unsigned what;              /* MMD_DED_*                              */
};

static size_t align(size_t n)
{
    return (n + 63) & ~(size_t)63;
}

struct mmd_dedicated_job *mmd_dedicated_job_new(
    const struct mmd_solver_config *cfg, size_t n_steer, size_t n_beta)
{
    struct mmd_dedicated_job *j = mmd_xcalloc(1, sizeof *j);
    size_t nf = n_beta, nr = n_steer, off;
    char *m;

    if (!j)
        return NULL;
    j->nf = nf;
    j->nr = nr;
    j->cfg = cfg;
    j->what = MMD_DED_ALL;
    j->size = align(sizeof(struct box)) +
              align(nf * sizeof(struct mmd_bound_line)) +
              align(nr * sizeof(struct mmd_bound_line)) +
              align((nf + 1) * 2) + align((nr + 1) * 2) +
              2 * align(MMD_TRIM_MAX_LEVELS * sizeof(struct mmd_trim_level));
    if (!(m = mmd_shared_alloc(j->size))) {
        free(j);
        return NULL;
    }
    j->box = (struct box *)m;
    off = align(sizeof(struct box));
    j->front = (struct mmd_bound_line *)(m + off);
    off += align(nf * sizeof *j->front);
    j->rear = (struct mmd_bound_line *)(m + off);
    off += align(nr * sizeof *j->rear);
    j->how_front = (unsigned char (*)[2])(m + off);
    off += align((nf + 1) * 2);
    j->how_rear = (unsigned char (*)[2])(m + off);
    off += align((nr + 1) * 2);
    for (int s = 0; s < 2; s++) {
        j->levels[s] = (struct mmd_trim_level *)(m + off);
        off += align(MMD_TRIM_MAX_LEVELS * sizeof *j->levels[s]);
    }
    return j;
}

void mmd_dedicated_job_free(struct mmd_dedicated_job *j)
{
    if (!j)
        return;
    mmd_shared_free(j->box, j->size);
    free(j);
}

static void fail(struct box *b, const char *msg)
{
    snprintf(b->err, sizeof b->err, "%s", msg);
    b->state = BOX_FAILED;
}

/* In the worker: what mmd_dedicated_apply() put into a, into the box. */
static void pack(struct mmd_dedicated_job *j, const struct mmd_analysis *a)
{
    const struct mmd_dedicated *x = a->dedicated;
    struct box *b = j->box;

    if (a->n_front != j->nf || a->n_rear != j->nr) {
        fail(b, "the analysis' boundary lines do not match the grid");
        return;
    }
    b->headline = a->headline;
    memcpy(b->side, a->side, sizeof b->side);
    b->x = *x;
    if (j->nf)
        memcpy(j->front, a->front, j->nf * sizeof *j->front);
    if (j->nr)
        memcpy(j->rear, a->rear, j->nr * sizeof *j->rear);
    memcpy(j->how_front, x->how_front, (j->nf + 1) * sizeof *j->how_front);
    memcpy(j->how_rear, x->how_rear, (j->nr + 1) * sizeof *j->how_rear);
    for (int s = 0; s < 2; s++) {
        b->n_levels[s] = x->trim.side[s].n;
        if (x->trim.side[s].n)
            memcpy(j->levels[s], x->trim.side[s].lv,
                   x->trim.side[s].n * sizeof *j->levels[s]);
    }
    b->state = BOX_DONE;
}

/* In the worker: the solves on its analysis a of d, into the box. */
static void solve_into_box(struct mmd_dedicated_job *j,
                           struct mmd_instance *mi,
                           const struct mmd_diagram *d,
                           struct mmd_analysis *a)
{
    char err[1024];

    if (mmd_dedicated_apply_what(mi, j->cfg, d, a, j->what, err,
                                 sizeof err) < 0)
        fail(j->box, err);
    else
        pack(j, a);
}

void mmd_dedicated_job_after(void *ctx, struct mmd_instance *mi,
                             const struct mmd_diagram *d)
{
    struct mmd_dedicated_job *j = ctx;
    struct mmd_analysis a;
    char err[1024];

    /* Told already; it would only be told again, or wait out another
     * point timeout. */
    if (mmd_sweep_misconduct(d) > 0) {
        j->box->state = BOX_SKIPPED;
        return;
    }
    double t0 = mmd_now(), t1;

    if (mmd_analyze(d, &a, err, sizeof err) < 0) {
        fail(j->box, err);
        return;
    }
    t1 = mmd_now();
    solve_into_box(j, mi, d, &a);
    mmd_analysis_free(&a);
    mmd_log(MMD_LOG_DEBUG, "dedicated solves %.3f s (after the worker's own "
            "analysis of the diagram, %.3f s)", mmd_now() - t1, t1 - t0);
}

/* The box's struct mmd_dedicated, with arrays of its own. */
static struct mmd_dedicated *unpack(const struct mmd_dedicated_job *j)
{
    struct mmd_dedicated *x = mmd_xcalloc(1, sizeof *x);
    const struct box *b = j->box;

    if (!x)
        return NULL;
    *x = b->x;
    x->trim.side[0].lv = x->trim.side[1].lv = NULL; /* the worker's */
    x->how_front = mmd_xcalloc(j->nf + 1, sizeof *x->how_front);
    x->how_rear = mmd_xcalloc(j->nr + 1, sizeof *x->how_rear);
    for (int s = 0; s < 2; s++)
        x->trim.side[s].lv = mmd_xcalloc(MMD_TRIM_MAX_LEVELS,
                                    sizeof *x->trim.side[s].lv);
    if (!x->how_front || !x->how_rear || !x->trim.side[0].lv ||
        !x->trim.side[1].lv) {
        mmd_dedicated_free(x);
        return NULL;
    }
    memcpy(x->how_front, j->how_front, (j->nf + 1) * sizeof *x->how_front);
    memcpy(x->how_rear, j->how_rear, (j->nr + 1) * sizeof *x->how_rear);
    for (int s = 0; s < 2; s++)
        memcpy(x->trim.side[s].lv, j->levels[s],
               b->n_levels[s] * sizeof *x->trim.side[s].lv);
    return x;
}

/* The box into a: 0, or -1 with err (a unchanged). */
static int take(const struct mmd_dedicated_job *j, struct mmd_analysis *a,
                char *err, size_t errlen)
{
    struct mmd_dedicated *x;

    switch (j->box->state) {
    case BOX_DONE:
        break;
    case BOX_SKIPPED:
        snprintf(err, errlen, "the model misbehaved in the sweep");
        return -1;
    case BOX_FAILED:
        /* out of memory in the worker was marked in this process when
         * the worker was reaped (model/watch.h) */
        snprintf(err, errlen, "%s", j->box->err);
        return -1;
    default:
        snprintf(err, errlen, "the dedicated solves did not run");
        return -1;
    }
    if (a->n_front != j->nf || a->n_rear != j->nr) {
        snprintf(err, errlen, "the analysis' boundary lines do not match "
                 "the grid");
        return -1;
    }
    if (!(x = unpack(j))) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    a->headline = j->box->headline;
    memcpy(a->side, j->box->side, sizeof a->side);
    if (j->nf)
        memcpy(a->front, j->front, j->nf * sizeof *a->front);
    if (j->nr)
        memcpy(a->rear, j->rear, j->nr * sizeof *a->rear);
    a->dedicated = x;
    a->from_model = 1;
    return 0;
}

int mmd_dedicated_job_take(struct mmd_dedicated_job *j,
                           const struct mmd_sweep_stats *st,
                           const char *model, struct mmd_analysis *a,
                           char *err, size_t errlen)
{
    if (st->after_died) {
        snprintf(err, errlen, "model %s %s %s during the dedicated solves",
                 model, mmd_point_status_name(st->after_died),
                 st->after_where);
        return 1;
    }
    return take(j, a, err, errlen);
}

/* ---- a worker of its own ---- */

struct alone {
    struct mmd_dedicated_job *j;
    struct mmd_instance *mi;
    const struct mmd_diagram *d;
    struct mmd_analysis *a;     /* the worker's copy */
};

static int alone_run(void *ctx)
{
    struct alone *w = ctx;

    solve_into_box(w->j, w->mi, w->d, w->a);
    /* In this process (--isolate off) the caller takes the result from
     * the box like a worker's. */
    mmd_dedicated_free(w->a->dedicated);
    w->a->dedicated = NULL;
    return 0;
}

int mmd_dedicated_apply_isolated(int isolate, double timeout,
                                 struct mmd_instance *mi,
                                 const struct mmd_solver_config *cfg,
                                 const struct mmd_diagram *d,
                                 struct mmd_analysis *a, char *err,
                                 size_t errlen)
{
    return mmd_dedicated_apply_isolated_what(isolate, timeout, mi, cfg, d, a,
                                             MMD_DED_ALL, err, errlen);
}

int mmd_dedicated_apply_isolated_what(int isolate, double timeout,
                                      struct mmd_instance *mi,
                                      const struct mmd_solver_config *cfg,
                                      const struct mmd_diagram *d,
                                      struct mmd_analysis *a, unsigned what,
                                      char *err, size_t errlen)
{
    struct mmd_dedicated_job *j = mmd_dedicated_job_new(cfg, d->n_steer,
                                                        d->n_beta);
    struct alone w = {j, mi, d, a};
    struct mmd_call_rec rec = {0};
    char how[64], where[64];
    int fn_rc, rc;

    if (!j) {
        mmd_nomem_printf(err, errlen, "out of memory (shared memory for "
                         "the dedicated solves)");
        return -1;
    }
    j->what = what;
    if (mmd_isolated_run(isolate, timeout, &rec, alone_run, &w, &fn_rc, how,
                         sizeof how) < 0) {
        mmd_call_where(&rec, where, sizeof where);
        snprintf(err, errlen, "model %s %s %s during the dedicated solves",
                 mi->m->name, how, where);
        rc = 1;
    } else {
        rc = take(j, a, err, errlen);
    }
    mmd_dedicated_job_free(j);
    return rc;
}
