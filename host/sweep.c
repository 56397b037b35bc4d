/*
 * sweep.c -- the delta/beta generator on a pool of threads (see sweep.h).
 */
#include "sweep.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fit.h"
#include "progress.h"

/* Most converged neighbours a solver may ask to extrapolate from. */
#define NHIST MMD_FIT_MAX

struct sweep {
    struct mmd_diagram *d;
    const struct mmd_solver_config *cfg;
    atomic_size_t next_line;
    atomic_size_t points_done;
};

struct worker {
    struct sweep *sw;
    struct mmd_point_solver solver;
    double *hist[NHIST]; /* solver.history last converged solutions on this
                          * line, newest first */
    double hbeta[NHIST];
    int nh;
    double *X;
    double *seed;      /* as many: the first of a line's upward walk */
    pthread_t thread;
};

/* Start vector for beta from the converged neighbours on this line (see
 * mmd_point_solver.history), else the last solution as it is. */
static void extrapolate(struct worker *w, double beta, size_t n)
{
    const struct mmd_point_solver *s = &w->solver;
    int k = w->nh < s->history ? w->nh : s->history;
    double c[NHIST];

    if (k == 0)
        return;
    mmd_fit_weights(w->hbeta, k, s->degree < k - 1 ? s->degree : k - 1, beta,
                    c);
    for (size_t i = 0; i < n; i++) {
        double v = 0.0;
        for (int p = 0; p < k; p++)
            v += c[p] * w->hist[p][i];
        w->X[i] = v;
    }
}

static void remember(struct worker *w, double beta, size_t n)
{
    int last = w->solver.history - 1;
    double *oldest = w->hist[last];

    for (int k = last; k > 0; k--) {
        w->hist[k] = w->hist[k - 1];
        w->hbeta[k] = w->hbeta[k - 1];
    }
    w->hist[0] = oldest;
    memcpy(w->hist[0], w->X, n * sizeof *w->X);
    w->hbeta[0] = beta;
    if (w->nh < w->solver.history)
        w->nh++;
}

static void solve_point(struct worker *w, size_t i, size_t j)
{
    struct mmd_diagram *d = w->sw->d;
    struct mmd_point_solver *s = &w->solver;
    struct mmd_point *pt = mmd_diagram_at(d, i, j);
    double steer = d->steer[i], beta = d->beta[j];

    if (w->nh == 0) {
        if (s->guess(s->ctx, steer, beta, w->X) != 0) {
            snprintf(pt->status, sizeof pt->status, "model_error");
            return;
        }
    } else {
        extrapolate(w, beta, s->n);
    }
    if (s->solve(s->ctx, steer, beta, w->X, pt) == 0)
        remember(w, beta, s->n);
    else if (w->nh > 0)
        w->nh = 1;   /* restart the next point from the last good one */
}

/* One delta-line: from the beta nearest zero outwards, up then down.  The
 * downward walk is seeded with the first solutions of the upward one
 * (seed[k] = solution at j0 + k). */
static void run_line(struct worker *w, size_t i)
{
    struct mmd_diagram *d = w->sw->d;
    size_t j0 = 0, n = w->solver.n;
    double *seed[NHIST];
    int nseed = 0;

    for (size_t j = 1; j < d->n_beta; j++)
        if (fabs(d->beta[j]) < fabs(d->beta[j0]))
            j0 = j;
    for (int k = 0; k < w->solver.history; k++)
        seed[k] = w->seed + (size_t)k * n;
    w->nh = 0;
    for (size_t j = j0; j < d->n_beta; j++) {
        solve_point(w, i, j);
        if ((int)(j - j0) == nseed && nseed < w->solver.history &&
            mmd_diagram_at(d, i, j)->converged)
            memcpy(seed[nseed++], w->X, n * sizeof *w->X);
        atomic_fetch_add(&w->sw->points_done, 1);
    }
    w->nh = 0;
    for (int k = nseed - 1; k >= 0; k--) {
        memcpy(w->X, seed[k], n * sizeof *w->X);
        remember(w, d->beta[j0 + (size_t)k], n);
    }
    for (size_t j = j0; j-- > 0;) {
        solve_point(w, i, j);
        atomic_fetch_add(&w->sw->points_done, 1);
    }
}

static void *worker_main(void *arg)
{
    struct worker *w = arg;
    struct sweep *sw = w->sw;

    for (;;) {
        size_t i = atomic_fetch_add(&sw->next_line, 1);
        if (i >= sw->d->n_steer)
            break;
        run_line(w, i);
    }
    return NULL;
}

int mmd_sweep_run(struct mmd_diagram *d, struct mmd_instance *instances,
                  int jobs, mmd_solver_factory factory,
                  const struct mmd_solver_config *cfg, int progress,
                  struct mmd_sweep_stats *stats, char *err, size_t errlen)
{
    struct sweep sw;
    struct worker *w = calloc((size_t)jobs, sizeof *w);
    struct mmd_progress pr;
    size_t total = d->n_steer * d->n_beta;
    double t0 = mmd_now();
    int made = 0, rc = 0, missing;

    if (!w) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    sw.d = d;
    sw.cfg = cfg;
    atomic_init(&sw.next_line, 0);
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
            snprintf(err, errlen, "out of memory");
            made++;
            rc = -1;
            break;
        }
    }
    if (rc == 0) {
        int started = 0;
        mmd_progress_start(&pr, "mmd", total);
        if (!progress)
            pr.enabled = 0;
        for (int k = 1; k < jobs; k++)
            if (pthread_create(&w[k].thread, NULL, worker_main, &w[k]) == 0)
                started = k;
            else
                break;
        /* The main thread works too, and redraws between its lines. */
        for (;;) {
            size_t i = atomic_fetch_add(&sw.next_line, 1);
            if (i >= d->n_steer)
                break;
            run_line(&w[0], i);
            mmd_progress_update(&pr, atomic_load(&sw.points_done));
        }
        for (int k = 1; k <= started; k++)
            pthread_join(w[k].thread, NULL);
        mmd_progress_end(&pr);
    }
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
    return 0;
}
