/*
 * dedicated_worker.c -- the dedicated solves in a worker process (see
 * dedicated.h): the worker runs mmd_dedicated_apply() on its copy of the
 * analysis and hands back, through shared memory, every value that call
 * changes: the headline and side metrics, the boundary lines, and the
 * struct mmd_dedicated with its arrays (how each boundary was found, the
 * trim levels).
 */
#include "dedicated.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isolate.h"
#include "log.h"

/* What comes back; the arrays follow it in the same mapping. */
struct box {
    int rc;
    char err[1024];
    struct mmd_metrics headline, side[2];
    struct mmd_dedicated x;     /* its pointers are the worker's: unused */
    size_t n_levels[2];
};

struct job {
    struct mmd_instance *mi;
    const struct mmd_solver_config *cfg;
    const struct mmd_diagram *d;
    struct mmd_analysis *a;     /* the worker's copy */
    struct box *box;
    struct mmd_bound_line *front, *rear;
    unsigned char (*how_front)[2], (*how_rear)[2];
    struct mmd_trim_level *levels[2];
};

static size_t align(size_t n)
{
    return (n + 63) & ~(size_t)63;
}

static int job_run(void *ctx)
{
    struct job *j = ctx;
    struct box *b = j->box;
    const struct mmd_dedicated *x;

    b->rc = mmd_dedicated_apply(j->mi, j->cfg, j->d, j->a, b->err,
                                sizeof b->err);
    if (b->rc < 0)
        return 0;
    x = j->a->dedicated;
    b->headline = j->a->headline;
    memcpy(b->side, j->a->side, sizeof b->side);
    b->x = *x;
    memcpy(j->front, j->a->front, j->a->n_front * sizeof *j->front);
    memcpy(j->rear, j->a->rear, j->a->n_rear * sizeof *j->rear);
    memcpy(j->how_front, x->how_front, (x->n_front + 1) * sizeof *j->how_front);
    memcpy(j->how_rear, x->how_rear, (x->n_rear + 1) * sizeof *j->how_rear);
    for (int s = 0; s < 2; s++) {
        b->n_levels[s] = x->trim.side[s].n;
        memcpy(j->levels[s], x->trim.side[s].lv,
               x->trim.side[s].n * sizeof *j->levels[s]);
    }
    /* In this process (--isolate off) the caller takes the result from
     * the box like a worker's. */
    mmd_dedicated_free(j->a->dedicated);
    j->a->dedicated = NULL;
    return 0;
}

/* The struct mmd_dedicated of the box, with arrays of its own. */
static struct mmd_dedicated *unpack(const struct job *j)
{
    struct mmd_dedicated *x = calloc(1, sizeof *x);
    const struct box *b = j->box;

    if (!x)
        return NULL;
    *x = b->x;
    x->trim.side[0].lv = x->trim.side[1].lv = NULL; /* the worker's */
    x->how_front = calloc(b->x.n_front + 1, sizeof *x->how_front);
    x->how_rear = calloc(b->x.n_rear + 1, sizeof *x->how_rear);
    for (int s = 0; s < 2; s++)
        x->trim.side[s].lv = calloc(MMD_TRIM_MAX_LEVELS,
                                    sizeof *x->trim.side[s].lv);
    if (!x->how_front || !x->how_rear || !x->trim.side[0].lv ||
        !x->trim.side[1].lv) {
        mmd_dedicated_free(x);
        return NULL;
    }
    memcpy(x->how_front, j->how_front, (b->x.n_front + 1) * sizeof *x->how_front);
    memcpy(x->how_rear, j->how_rear, (b->x.n_rear + 1) * sizeof *x->how_rear);
    for (int s = 0; s < 2; s++)
        memcpy(x->trim.side[s].lv, j->levels[s],
               b->n_levels[s] * sizeof *x->trim.side[s].lv);
    return x;
}

int mmd_dedicated_apply_isolated(int isolate, double timeout,
                                 struct mmd_instance *mi,
                                 const struct mmd_solver_config *cfg,
                                 const struct mmd_diagram *d,
                                 struct mmd_analysis *a, char *err,
                                 size_t errlen)
{
    size_t nf = a->n_front, nr = a->n_rear;
    size_t size = align(sizeof(struct box)) +
                  align(nf * sizeof(struct mmd_bound_line)) +
                  align(nr * sizeof(struct mmd_bound_line)) +
                  align((nf + 1) * 2) + align((nr + 1) * 2) +
                  2 * align(MMD_TRIM_MAX_LEVELS * sizeof(struct mmd_trim_level));
    char *m = mmd_shared_alloc(size), how[64], where[64];
    struct mmd_call_rec rec = {0};
    struct mmd_dedicated *x;
    struct job j;
    size_t off;
    int fn_rc;

    if (!m) {
        mmd_nomem_printf(err, errlen, "out of memory (shared memory for "
                         "the dedicated solves)");
        return -1;
    }
    j.mi = mi;
    j.cfg = cfg;
    j.d = d;
    j.a = a;
    j.box = (struct box *)m;
    off = align(sizeof(struct box));
    j.front = (struct mmd_bound_line *)(m + off);
    off += align(nf * sizeof *j.front);
    j.rear = (struct mmd_bound_line *)(m + off);
    off += align(nr * sizeof *j.rear);
    j.how_front = (unsigned char (*)[2])(m + off);
    off += align((nf + 1) * 2);
    j.how_rear = (unsigned char (*)[2])(m + off);
    off += align((nr + 1) * 2);
    for (int s = 0; s < 2; s++) {
        j.levels[s] = (struct mmd_trim_level *)(m + off);
        off += align(MMD_TRIM_MAX_LEVELS * sizeof *j.levels[s]);
    }
    j.box->rc = -1;
    snprintf(j.box->err, sizeof j.box->err, "the worker gave no result");
    if (mmd_isolated_run(isolate, timeout, &rec, job_run, &j, &fn_rc, how,
                         sizeof how) < 0) {
        mmd_call_where(&rec, where, sizeof where);
        snprintf(err, errlen, "model %s %s %s during the dedicated solves",
                 mi->m->name, how, where);
        mmd_shared_free(m, size);
        return 1;
    }
    if (j.box->rc < 0) {
        snprintf(err, errlen, "%s", j.box->err);
        mmd_shared_free(m, size);
        return -1;
    }
    if (!(x = unpack(&j))) {
        mmd_nomem_printf(err, errlen, "out of memory");
        mmd_shared_free(m, size);
        return -1;
    }
    a->headline = j.box->headline;
    memcpy(a->side, j.box->side, sizeof a->side);
    memcpy(a->front, j.front, nf * sizeof *a->front);
    memcpy(a->rear, j.rear, nr * sizeof *a->rear);
    a->dedicated = x;
    mmd_shared_free(m, size);
    return 0;
}
