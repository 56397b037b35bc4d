/*
 * pool.h -- inside the sweep (sweep.h): the state its two halves share.
 * sweep.c walks a line (warm starts along beta, the chains along delta)
 * and holds the public entry; pool.c runs the walks on a pool of workers
 * (threads of this process, or watched worker processes replaced when
 * they die) into results in shared memory.  Not for use outside solve/.
 */
#ifndef MMD_SOLVE_POOL_H
#define MMD_SOLVE_POOL_H

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>

#include "solve/fit.h"
#include "solve/sweep.h"
#include "model/watch.h"
#include "base/log.h"
#include "core/point_status.h"

/* Most converged neighbours a solver may ask to extrapolate from. */
#define NHIST MMD_FIT_MAX

/* Hung points in a row after which the rest of a side of a line is
 * abandoned: each costs a point timeout, and a model that hung at two
 * neighbouring points of a line hangs at the next one as a rule. */
#define MMD_SWEEP_GIVE_UP_HUNG 2

/* What a worker does now, in memory shared with the parent. */
struct wrec {
    struct mmd_watch_rec watch; /* its model calls, its out-of-memory mark */
    atomic_int busy;    /* a point is in flight at the cursor below      */
    atomic_int active;  /* a line is being walked                        */
    int phase;          /* 0: seed columns, 1: delta-lines               */
    int dir;            /* +1 outwards up, -1 down                       */
    size_t line;
    long k;             /* point along the line                         */
    int failed_run;     /* failed points in a row before k               */
    int both;           /* the walk goes on to the down side after the
                           up side (0: a deferred up side, alone)       */
    int back;           /* a side given up, tried from its far end      */
    double cpu_s;       /* CPU time of the walks run in this slot, s     */
    atomic_llong slowest_ns; /* wall time of the slowest point this slot
                                finished (converged or not), ns         */
    /* Per point status: the model's last message at the earliest failed
     * point of that status this slot solved (point index + 1, 0: none),
     * for the sweep's report. */
    struct {
        atomic_size_t p1;
        char msg[MMD_LOG_MODEL_LAST_MAX];
    } why[MMD_POINT_NUM_STATUSES];
};

/* Where a walk goes on: the rest of a walk a dead worker left, or of a
 * side deferred after a hang. */
struct resume {
    int phase, dir;
    size_t line;
    long k;
    int failed_run;
    int recovering;     /* the point before k failed                     */
    int both;           /* dir > 0: the down side after the up side      */
    int back;           /* a side given up after hangs in a row, tried
                           from its far end k inwards (dir) while its
                           points are untried, up to its first failure  */
};

/* The sweep's shared state: dispensers, counters, results. */
struct shared {
    atomic_size_t next[2];   /* next walk to hand out, per phase       */
    atomic_size_t points_done;
    /* Sides of delta-lines deferred after a hang (sweep.defer): the
     * parent appends (n_defer counts them), workers take (next_defer)
     * once every delta-line has been handed out. */
    atomic_size_t n_defer, next_defer;
};

struct sweep {
    struct mmd_diagram *d;
    double speed;       /* m/s, of every operating point                  */
    const struct mmd_sweep_progress *progress;
    const unsigned char *keep_line;
    size_t j0;          /* the beta nearest zero                          */
    size_t ncol;        /* seed columns j0 .. j0 + ncol - 1                */
    size_t n;           /* solution length                                 */
    size_t total;
    struct shared *sh;
    struct wrec *rec;        /* one per worker                         */
    int n_rec;
    struct mmd_point *pts;   /* total results, y into ys               */
    double *ys;              /* total * n_out                          */
    double *xs;              /* total * n: converged solutions         */
    unsigned char *calls;    /* total: the call a dead worker was in   */
    unsigned char *inside;   /* total: ... and whether it had returned */
    unsigned char *walk_done; /* ncol seed columns, then n_steer lines  */
    struct resume *defer;    /* 2 * n_steer: the deferred sides        */
    void *map;
    size_t map_size;
    int isolate;
    const struct mmd_sweep_opts *opts;
    struct mmd_instance *after_mi;  /* the after-job's instance */
};

/* One walk: a delta-line (steer index `fixed`, along beta) or a seed
 * column (beta index `fixed`, along delta). */
struct line {
    int along_steer;
    size_t fixed;
};

struct worker {
    struct sweep *sw;
    struct wrec *rec;
    struct mmd_point_solver solver;
    double *hist[NHIST]; /* solver.history last converged solutions on this
                          * line, newest first, at abscissae hx */
    double hx[NHIST];
    int nh;
    double *X;
    /* its thread at the last mark (sweep.c, the point timeout): voluntary
     * context switches, CPU time (s), points since */
    long nvcsw;
    double cpu_mark;
    int since_mark;
    pthread_t thread;
};

static inline size_t line_len(const struct sweep *sw, struct line l)
{
    return l.along_steer ? sw->d->n_steer : sw->d->n_beta;
}

static inline double line_x(const struct sweep *sw, struct line l, size_t k)
{
    return l.along_steer ? sw->d->steer[k] : sw->d->beta[k];
}

static inline size_t line_index(const struct sweep *sw, struct line l,
                                size_t k)
{
    return l.along_steer ? k * sw->d->n_beta + l.fixed
                         : l.fixed * sw->d->n_beta + k;
}

static inline struct line line_of(const struct sweep *sw, int phase,
                                  size_t k)
{
    struct line l = {phase == 0, phase == 0 ? sw->j0 + k : k};
    return l;
}

/* The point nearest zero: every walk starts there. */
static inline size_t line_start(const struct sweep *sw, struct line l)
{
    size_t k0 = 0;

    for (size_t k = 1; k < line_len(sw, l); k++)
        if (fabs(line_x(sw, l, k)) < fabs(line_x(sw, l, k0)))
            k0 = k;
    return k0;
}

static inline size_t phase_count(const struct sweep *sw, int phase)
{
    return phase == 0 ? sw->ncol : sw->d->n_steer;
}

static inline double *solution(const struct sweep *sw, size_t p)
{
    return sw->xs + p * sw->n;
}

static inline int is_seed_column(const struct sweep *sw, size_t j)
{
    return j >= sw->j0 && j < sw->j0 + sw->ncol;
}

/* A point of line l (at beta index j, if a delta-line) is finished; the
 * seed columns' points are counted by the delta-lines that take them. */
static inline void count_point(struct sweep *sw, struct line l, size_t j)
{
    if (l.along_steer || !is_seed_column(sw, j))
        atomic_fetch_add(&sw->sh->points_done, 1);
}

/* ---- sweep.c: the walks ---- */

/* From the point nearest zero outwards, up then down; or the rest of a
 * walk a dead worker left, or a deferred side, as rs says. */
void mmd_sweep_walk(struct worker *w, const struct resume *rs);
/* Hung points in a row just before point k of the side of line l walked
 * in direction dir (that side's points only: from the start point up,
 * from the one below it down). */
int mmd_sweep_hung_before(const struct sweep *sw, struct line l, int dir,
                          long k);
/* A whole walk, from the point nearest zero. */
void mmd_sweep_walk_whole(struct worker *w, int phase, size_t index);

/* ---- pool.c: the workers ---- */

/* The shared results of sw for `jobs` workers (sw->d, total, n and ncol
 * set): sw->map and the pointers into it.  0, or -1 with err. */
int mmd_pool_map(struct sweep *sw, int jobs, char *err, size_t errlen);

/* One phase (0: seed columns, 1: delta-lines) on `jobs` threads, this
 * one included; it redraws the progress line between its walks. */
void mmd_pool_run_threads(struct worker *w, int jobs, int phase,
                          const struct mmd_sweep_progress *pr);

/* Both phases and the after-job (o->after) on `jobs` watched worker
 * processes, each killed when a model call has not returned for
 * `timeout` s and replaced, its walk resumed after the point it died on.
 * The after-job's start time into *after_t0, its death into *after_died
 * and *after_where.  0, or -1 with err. */
int mmd_pool_run_processes(struct sweep *sw, struct worker *w, int jobs,
                           double timeout,
                           const struct mmd_sweep_progress *prog,
                           const struct mmd_sweep_opts *o, double *after_t0,
                           int *after_died, char *after_where,
                           size_t after_wlen, char *err, size_t errlen);

#endif
