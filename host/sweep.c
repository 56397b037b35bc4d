/*
 * sweep.c -- the delta/beta generator on a pool of threads (see sweep.h).
 */
#include "sweep.h"
#include "log.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit.h"
#include "progress.h"

/* Most converged neighbours a solver may ask to extrapolate from. */
#define NHIST MMD_FIT_MAX
/* Beta columns solved first, each as a chain along delta from the steer
 * nearest zero: the first points of every delta-line then start from
 * their delta-neighbours instead of the model's guess (a cold start and
 * the short histories after it were a fifth of a sweep's work).  A chain's
 * steps in delta are large, so its points cost several times a point
 * extrapolated along beta: two columns did best (8% fewer evaluations on
 * the 14-DOF paper grid than none; one or six, 4% and 0%). */
#define SEED_COLUMNS 2

struct sweep {
    struct mmd_diagram *d;
    double speed;       /* m/s, of every operating point                  */
    size_t j0;          /* the beta nearest zero                          */
    size_t ncol;        /* seed columns j0 .. j0 + ncol - 1                */
    double *col_x;      /* their solutions, [column][steer][n]             */
    size_t n;           /* solution length                                 */
    atomic_size_t next; /* next column or line to take                     */
    atomic_size_t points_done;
};

/* One walk: a delta-line (steer index `fixed`, along beta) or a seed
 * column (beta index `fixed`, along delta). */
struct line {
    int along_steer;
    size_t fixed;
};

struct worker {
    struct sweep *sw;
    double cpu_s;        /* CPU time of this worker's walks, s */
    struct mmd_point_solver solver;
    double *hist[NHIST]; /* solver.history last converged solutions on this
                          * line, newest first, at abscissae hx */
    double hx[NHIST];
    int nh;
    double *X;
    double *seed;      /* as many: the first of a line's upward walk */
    pthread_t thread;
};

static size_t line_len(const struct sweep *sw, struct line l)
{
    return l.along_steer ? sw->d->n_steer : sw->d->n_beta;
}

static double line_x(const struct sweep *sw, struct line l, size_t k)
{
    return l.along_steer ? sw->d->steer[k] : sw->d->beta[k];
}

static struct mmd_point *line_point(const struct sweep *sw, struct line l,
                                    size_t k)
{
    return l.along_steer ? mmd_diagram_at(sw->d, k, l.fixed)
                         : mmd_diagram_at(sw->d, l.fixed, k);
}

/* Where a seed column's solution at steer i is kept, or NULL. */
static double *column_slot(const struct sweep *sw, size_t i, size_t j)
{
    if (j < sw->j0 || j >= sw->j0 + sw->ncol)
        return NULL;
    return sw->col_x + ((j - sw->j0) * sw->d->n_steer + i) * sw->n;
}

/* Start vector at x from the converged neighbours on this line (see
 * mmd_point_solver.history), else the last solution as it is. */
static void extrapolate(struct worker *w, double x, size_t n)
{
    const struct mmd_point_solver *s = &w->solver;
    int k = w->nh < s->history ? w->nh : s->history;
    double c[NHIST];

    if (k == 0)
        return;
    mmd_fit_weights(w->hx, k, s->degree < k - 1 ? s->degree : k - 1, x, c);
    for (size_t i = 0; i < n; i++) {
        double v = 0.0;
        for (int p = 0; p < k; p++)
            v += c[p] * w->hist[p][i];
        w->X[i] = v;
    }
}

static void remember(struct worker *w, double x, size_t n)
{
    int last = w->solver.history - 1;
    double *oldest = w->hist[last];

    for (int k = last; k > 0; k--) {
        w->hist[k] = w->hist[k - 1];
        w->hx[k] = w->hx[k - 1];
    }
    w->hist[0] = oldest;
    memcpy(w->hist[0], w->X, n * sizeof *w->X);
    w->hx[0] = x;
    if (w->nh < w->solver.history)
        w->nh++;
}

static void solve_point(struct worker *w, struct line l, size_t k)
{
    struct sweep *sw = w->sw;
    struct mmd_point_solver *s = &w->solver;
    struct mmd_point *pt = line_point(sw, l, k);
    size_t i = l.along_steer ? k : l.fixed, j = l.along_steer ? l.fixed : k;
    double x = line_x(sw, l, k);
    double *slot = column_slot(sw, i, j);
    struct mmd_op op = {sw->speed, 0.0, 0.0, 0.0};

    /* A delta-line takes a seed column's converged point as it is, and
     * tries one that failed again from its own neighbours. */
    if (!l.along_steer && slot && pt->converged) {
        memcpy(w->X, slot, sw->n * sizeof *w->X);
        remember(w, x, s->n);
        return;
    }
    op.steer = sw->d->steer[i];
    op.beta = sw->d->beta[j];
    if (w->nh == 0) {
        if (s->guess(s->ctx, &op, w->X) != 0) {
            pt->status = MMD_POINT_MODEL_ERROR;
            goto done;
        }
    } else {
        extrapolate(w, x, s->n);
    }
    {
        long evals = pt->rhs_evals, steps = pt->steps;  /* a retry's too */
        int ok = s->solve(s->ctx, &op, w->X, pt) == 0;
        pt->rhs_evals += evals;
        pt->steps += steps;
        if (ok) {
            remember(w, x, s->n);
            if (slot)
                memcpy(slot, w->X, sw->n * sizeof *w->X);
            if (sw->d->x)   /* both solvers' X begin with the model states */
                memcpy(sw->d->x + (i * sw->d->n_beta + j) * sw->d->nx, w->X,
                       sw->d->nx * sizeof *w->X);
        } else if (w->nh > 0) {
            w->nh = 1;   /* restart the next point from the last good one */
        }
    }
done:
    if (l.along_steer || !slot)
        atomic_fetch_add(&sw->points_done, 1);
}

/* From the point nearest zero outwards, up then down.  The downward walk
 * is seeded with the first solutions of the upward one (seed[k] = solution
 * at k0 + k).  The solver starts afresh, so a walk does not depend on what
 * its thread solved before. */
static void walk(struct worker *w, struct line l)
{
    struct sweep *sw = w->sw;
    size_t k0 = 0, n = w->solver.n, len = line_len(sw, l);
    double *seed[NHIST];
    int nseed = 0;

    for (size_t k = 1; k < len; k++)
        if (fabs(line_x(sw, l, k)) < fabs(line_x(sw, l, k0)))
            k0 = k;
    for (int k = 0; k < w->solver.history; k++)
        seed[k] = w->seed + (size_t)k * n;
    w->solver.forget(w->solver.ctx);
    w->nh = 0;
    for (size_t k = k0; k < len; k++) {
        solve_point(w, l, k);
        if ((int)(k - k0) == nseed && nseed < w->solver.history &&
            line_point(sw, l, k)->converged)
            memcpy(seed[nseed++], w->X, n * sizeof *w->X);
    }
    w->nh = 0;
    for (int k = nseed - 1; k >= 0; k--) {
        memcpy(w->X, seed[k], n * sizeof *w->X);
        remember(w, line_x(sw, l, k0 + (size_t)k), n);
    }
    for (size_t k = k0; k-- > 0;)
        solve_point(w, l, k);
}

/* Seed columns first, then the delta-lines: each phase hands out its walks
 * to the threads as they come free. */
static void run_phase(struct worker *w, int along_steer,
                      const struct mmd_sweep_progress *pr)
{
    struct sweep *sw = w->sw;
    size_t count = along_steer ? sw->ncol : sw->d->n_steer;
    double t0 = mmd_thread_cpu();

    for (;;) {
        size_t k = atomic_fetch_add(&sw->next, 1);
        struct line l = {along_steer, along_steer ? sw->j0 + k : k};
        if (k >= count)
            break;
        walk(w, l);
        if (pr && pr->update)
            pr->update(pr->ctx, atomic_load(&sw->points_done),
                       sw->d->n_steer * sw->d->n_beta);
    }
    w->cpu_s += mmd_thread_cpu() - t0;
}

static void *seed_main(void *arg)
{
    run_phase(arg, 1, NULL);
    return NULL;
}

static void *line_main(void *arg)
{
    run_phase(arg, 0, NULL);
    return NULL;
}

/* Runs one phase on `jobs` threads, this one included; it reports
 * progress between its walks. */
static void run_pool(struct worker *w, int jobs, int along_steer,
                     const struct mmd_sweep_progress *pr)
{
    int started = 0;

    atomic_store(&w[0].sw->next, 0);
    for (int k = 1; k < jobs; k++)
        if (pthread_create(&w[k].thread, NULL,
                           along_steer ? seed_main : line_main, &w[k]) == 0)
            started = k;
        else
            break;
    run_phase(&w[0], along_steer, pr);
    for (int k = 1; k <= started; k++)
        pthread_join(w[k].thread, NULL);
}

int mmd_sweep_run(struct mmd_diagram *d, struct mmd_instance *instances,
                  int jobs, mmd_solver_factory factory,
                  const struct mmd_solver_config *cfg,
                  const struct mmd_sweep_progress *progress,
                  struct mmd_sweep_stats *stats, char *err, size_t errlen)
{
    struct sweep sw;
    struct worker *w = calloc((size_t)jobs, sizeof *w);
    size_t total = d->n_steer * d->n_beta;
    double t0 = mmd_now();
    int made = 0, rc = 0, missing;
    double cpu = 0.0;

    if (!w) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    memset(&sw, 0, sizeof sw);
    sw.d = d;
    sw.speed = cfg->speed;
    for (size_t j = 1; j < d->n_beta; j++)
        if (fabs(d->beta[j]) < fabs(d->beta[sw.j0]))
            sw.j0 = j;
    sw.ncol = d->n_beta - sw.j0 < SEED_COLUMNS ? d->n_beta - sw.j0
                                                 : SEED_COLUMNS;
    atomic_init(&sw.next, 0);
    atomic_init(&sw.points_done, 0);
    for (; made < jobs; made++) {
        struct worker *wk = &w[made];
        wk->sw = &sw;
        if (factory(&instances[made], cfg, &wk->solver, err, errlen) < 0) {
            rc = -1;
            break;
        }
        wk->X = calloc(wk->solver.n, sizeof *wk->X);
        if (wk->solver.history < 1 || wk->solver.history > NHIST ||
            wk->solver.degree < 0) {
            snprintf(err, errlen, "solver asks for a warm start from %d "
                     "points (1..%d)", wk->solver.history, NHIST);
            made++;
            rc = -1;
            break;
        }
        wk->seed = calloc((size_t)wk->solver.history * wk->solver.n,
                          sizeof *wk->seed);
        missing = !wk->X || !wk->seed;
        for (int h = 0; h < wk->solver.history; h++) {
            wk->hist[h] = calloc(wk->solver.n, sizeof *wk->hist[h]);
            missing |= !wk->hist[h];
        }
        if (missing) {
            mmd_nomem_printf(err, errlen, "out of memory");
            made++;
            rc = -1;
            break;
        }
    }
    if (rc == 0) {
        sw.n = w[0].solver.n;
        sw.col_x = calloc(sw.ncol * d->n_steer * sw.n, sizeof *sw.col_x);
        if (!sw.col_x) {
            mmd_nomem_printf(err, errlen, "out of memory");
            rc = -1;
        }
    }
    if (rc == 0) {
        run_pool(w, jobs, 1, progress);
        run_pool(w, jobs, 0, progress);
    }
    free(sw.col_x);
    for (int k = 0; k < made; k++)
        cpu += w[k].cpu_s;
    for (int k = 0; k < made; k++) {
        if (w[k].solver.destroy)
            w[k].solver.destroy(w[k].solver.ctx);
        free(w[k].X);
        free(w[k].seed);
        for (int h = 0; h < NHIST; h++)
            free(w[k].hist[h]);
    }
    free(w);
    if (rc < 0)
        return -1;
    memset(stats, 0, sizeof *stats);
    for (size_t p = 0; p < total; p++) {
        if (d->pt[p].converged)
            stats->converged++;
        else
            stats->failed++;
        stats->rhs_evals += d->pt[p].rhs_evals;
        stats->steps += d->pt[p].steps;
    }
    stats->wall_time = mmd_now() - t0;
    stats->cpu_time = cpu;
    return 0;
}
