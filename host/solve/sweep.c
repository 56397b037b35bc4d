/*
 * sweep.c -- the delta/beta generator (see sweep.h): the walk along a
 * line -- warm starts extrapolated from the converged neighbours, the
 * seed columns' chains along delta, continuation along beta both ways,
 * recovery after a failed point -- and the public entry, which lays out
 * the work and reads the results back.  The pool of workers that runs
 * the walks is pool.c.
 */
#define _GNU_SOURCE /* RUSAGE_THREAD */
#include "solve/sweep.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "solve/pool.h"
#include "solve/fit.h"
#include "model/isolate.h"
#include "core/scales.h"
#include "base/log.h"
#include "base/progress.h"
#include "base/mem.h"

/* Beta columns solved first, each as a chain along delta from the steer
 * nearest zero: the first points of every delta-line then start from
 * their delta-neighbours instead of the model's guess (a cold start and
 * the short histories after it were a fifth of a sweep's work).  A chain's
 * steps in delta are large, so its points cost several times a point
 * extrapolated along beta: two columns did best (8% fewer evaluations on
 * the 14-DOF paper grid than none; one or six, 4% and 0%). */
#define SEED_COLUMNS 2
/* Failed points in a row after which the rest of a side of a line is
 * given up ("abandoned").  Each failed point has been tried from the
 * model's own initial state and from the last converged point; a model
 * that fails in a band of sideslip (a tire table with a hole) loses only
 * the band if the band is narrower than this many grid steps (the paper
 * grid's 0.1 deg: 0.8 deg), while a model that fails everywhere past some
 * point costs at most this many points' work per side of a line. */
#define GIVE_UP 8
#define STR2(x) #x
#define STR(x) STR2(x)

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

/* One try at point (i, j) from w->X, or from the model's own guess (with
 * the loops' values of the converged point `near`, if not NULL). */
static int attempt(struct worker *w, struct mmd_point *pt, size_t i, size_t j,
                   int from_guess, const struct mmd_point *near)
{
    struct mmd_point_solver *s = &w->solver;
    const struct mmd_diagram *d = w->sw->d;
    struct mmd_op op = {w->sw->speed, d->beta[j], d->steer[i], 0.0};
    long evals = pt->rhs_evals, steps = pt->steps;  /* earlier tries' too */
    int ok;

    if (from_guess && s->guess(s->ctx, &op, near, w->X) != 0) {
        pt->status = MMD_POINT_MODEL_ERROR;
        return 0;
    }
    ok = s->solve(s->ctx, &op, w->X, pt) == 0;
    pt->rhs_evals += evals;
    pt->steps += steps;
    return ok;
}

/* The last converged point before k on this side of the walk, back to its
 * start (the neighbour on the far side of the gap); -1 if none. */
static long far_side(const struct sweep *sw, struct line l, int dir, long k)
{
    long k0 = (long)line_start(sw, l);

    for (long m = k - dir; dir > 0 ? m >= k0 : m <= k0; m -= dir) {
        size_t p = line_index(sw, l, (size_t)m);
        if (sw->pts[p].converged)
            return (long)p;
    }
    return -1;
}

/* The model's last message, with failed point p of status s, if it is
 * the earliest such point this worker's slot has seen. */
static void keep_why(struct worker *w, size_t p, int s)
{
    const char *msg = mmd_log_model_last();
    size_t cur;

    if (!msg[0] || s < 0 || s >= MMD_POINT_NUM_STATUSES)
        return;
    cur = atomic_load(&w->rec->why[s].p1);
    if (cur != 0 && cur <= p + 1)
        return;
    atomic_store(&w->rec->why[s].p1, 0); /* torn while written: none */
    snprintf(w->rec->why[s].msg, sizeof w->rec->why[s].msg, "%s", msg);
    atomic_store(&w->rec->why[s].p1, p + 1);
}

/* This thread's CPU time from ru, s. */
static double ru_cpu(const struct rusage *ru)
{
    return (double)(ru->ru_utime.tv_sec + ru->ru_stime.tv_sec) +
           1e-6 * (double)(ru->ru_utime.tv_usec + ru->ru_stime.tv_usec);
}

/* The thread's voluntary context switches and CPU time now, as the mark
 * note_time() measures from (every MARK_EVERY points: getrusage costs a
 * system call, a few microseconds, on this machine class). */
#define MARK_EVERY 16
static void mark(struct worker *w, const struct rusage *now)
{
    struct rusage ru;

    if (!now) {
        if (getrusage(RUSAGE_THREAD, &ru) != 0)
            return;
        now = &ru;
    }
    w->nvcsw = now->ru_nvcsw;
    w->cpu_mark = ru_cpu(now);
    w->since_mark = 0;
}

/* A point that began at wall time t0 is finished: the slowest point so
 * far sets the adaptive point timeout (pool.c).  Its wall time, as the
 * timeout's own clock runs (CPU time alone would miss a model whose calls
 * wait, on a tool it talks to or a file, and kill it as hung) -- unless
 * the thread has not blocked since the mark (no voluntary context
 * switch): then the rest of its wall time was spent waiting for a core on
 * a busy machine, which would make the timeout several times longer, and
 * the CPU time since the mark (this point's and the few before it, at
 * most MARK_EVERY) counts if it is less.  getrusage only for a point
 * slower than the slowest so far, which is rare. */
static void note_time(struct worker *w, double t0)
{
    double wall = mmd_now() - t0;
    long long ns = (long long)(wall * 1e9);
    struct rusage ru;

    if (ns <= atomic_load_explicit(&w->rec->slowest_ns, memory_order_relaxed))
        return;
    if (getrusage(RUSAGE_THREAD, &ru) == 0) {
        double cpu = ru_cpu(&ru) - w->cpu_mark;
        if (ru.ru_nvcsw == w->nvcsw && cpu >= 0 && cpu < wall)
            ns = (long long)(cpu * 1e9);
        mark(w, &ru);
    }
    if (ns > atomic_load_explicit(&w->rec->slowest_ns, memory_order_relaxed))
        atomic_store(&w->rec->slowest_ns, ns);
}

/* Solve point k of line l, walking in direction dir.  *recovering: the
 * point before failed (or the walk was resumed after a worker died), so
 * this one starts afresh: from the model's own initial state, then from
 * the last converged point before the gap. */
static void solve_point(struct worker *w, struct line l, int dir, long k,
                        int *recovering, int *failed_run)
{
    struct sweep *sw = w->sw;
    struct mmd_point_solver *s = &w->solver;
    size_t p = line_index(sw, l, (size_t)k);
    struct mmd_point *pt = &sw->pts[p];
    size_t i = l.along_steer ? (size_t)k : l.fixed;
    size_t j = l.along_steer ? l.fixed : (size_t)k;
    double x = line_x(sw, l, (size_t)k);
    double t0;
    int ok;

    /* A delta-line takes a seed column's converged point as it is, and
     * tries one that failed again from its own neighbours. */
    if (!l.along_steer && is_seed_column(sw, j) && pt->converged) {
        memcpy(w->X, solution(sw, p), sw->n * sizeof *w->X);
        *recovering = 0;
        *failed_run = 0;
        remember(w, x, s->n);
        return;
    }
    w->rec->dir = dir;
    w->rec->k = k;
    w->rec->failed_run = *failed_run;
    atomic_store(&w->rec->busy, 1);
    mmd_log_model_clear();
    if (++w->since_mark >= MARK_EVERY)
        mark(w, NULL);
    t0 = mmd_now();
    if (!*recovering) {
        if (w->nh > 0)
            extrapolate(w, x, s->n);
        ok = attempt(w, pt, i, j, w->nh == 0, NULL);
    } else {
        long far = far_side(sw, l, dir, k);
        const struct mmd_point *near = far >= 0 ? &sw->pts[far] : NULL;
        s->forget(s->ctx);
        ok = attempt(w, pt, i, j, 1, near);
        if (!ok && w->nh > 0) {
            /* from the converged points before the gap, extrapolated
             * across it (the last one as it is, if it is alone) */
            s->forget(s->ctx);
            extrapolate(w, x, s->n);
            ok = attempt(w, pt, i, j, 0, NULL);
        }
    }
    if (ok) {
        remember(w, x, s->n);
        memcpy(solution(sw, p), w->X, sw->n * sizeof *w->X);
        *recovering = 0;
        *failed_run = 0;
    } else {
        pt->converged = 0;
        *recovering = 1;
        (*failed_run)++;
        keep_why(w, p, pt->status);
    }
    note_time(w, t0);
    atomic_store(&w->rec->busy, 0);
    count_point(sw, l, j);
}

int mmd_sweep_hung_before(const struct sweep *sw, struct line l, int dir,
                          long k)
{
    long first = (long)line_start(sw, l) - (dir < 0);
    int n = 0;

    for (long m = k - dir; dir > 0 ? m >= first : m <= first; m -= dir) {
        if (sw->pts[line_index(sw, l, (size_t)m)].status != MMD_POINT_HUNG)
            break;
        n++;
    }
    return n;
}

/* One side of a walk, from point k in direction dir to the line's end. */
static void walk_side(struct worker *w, struct line l, int dir, long k,
                      int recovering, int failed_run)
{
    struct sweep *sw = w->sw;
    long len = (long)line_len(sw, l);
    int hung = k >= 0 && k < len && mmd_sweep_hung_before(sw, l, dir, k) >=
                                          MMD_SWEEP_GIVE_UP_HUNG;

    for (; k >= 0 && k < len; k += dir) {
        size_t p = line_index(sw, l, (size_t)k);
        size_t j = l.along_steer ? l.fixed : (size_t)k;
        if (mmd_interrupted())
            return;
        if (failed_run >= GIVE_UP || hung) {
            if (!sw->pts[p].converged) {
                sw->pts[p].status = MMD_POINT_ABANDONED;
                count_point(sw, l, j);
            }
            continue;
        }
        solve_point(w, l, dir, k, &recovering, &failed_run);
    }
}

/* The history at point k of a walk in direction dir from the results so
 * far: the last converged points before k in the walk's order, which for
 * the downward walk ends in the leading converged points of the upward
 * one.  The same points the walk itself remembered. */
static void rebuild_history(struct worker *w, struct line l, int dir, long k)
{
    struct sweep *sw = w->sw;
    long k0 = (long)line_start(sw, l), len = (long)line_len(sw, l), m;
    size_t idx[NHIST];
    long at[NHIST];
    int c = 0, h = w->solver.history;

    if (dir > 0) {
        for (m = k - 1; m >= k0 && c < h; m--)
            if (sw->pts[line_index(sw, l, (size_t)m)].converged) {
                at[c] = m;
                idx[c++] = line_index(sw, l, (size_t)m);
            }
    } else {
        for (m = k + 1; m < k0 && c < h; m++)
            if (sw->pts[line_index(sw, l, (size_t)m)].converged) {
                at[c] = m;
                idx[c++] = line_index(sw, l, (size_t)m);
            }
        for (m = k0; m < len && c < h &&
                     sw->pts[line_index(sw, l, (size_t)m)].converged; m++) {
            at[c] = m;
            idx[c++] = line_index(sw, l, (size_t)m);
        }
    }
    w->nh = 0;
    for (int q = c - 1; q >= 0; q--) {
        memcpy(w->X, solution(sw, idx[q]), sw->n * sizeof *w->X);
        remember(w, line_x(sw, l, (size_t)at[q]), sw->n);
    }
}

/* A side given up after hung points in a row, tried once more from its
 * far end k inwards (in direction dir), each point from the model's own
 * initial state or its converged neighbours on this walk, while the
 * points are untried: the walk stops at the hung points.  From its first
 * failure on (failed_run > 0: also a death before k) the untried points
 * left are abandoned.  So points beyond a band where the model hangs are
 * not lost, and a model that hangs everywhere past some sideslip costs
 * the side one more timeout. */
static void walk_back(struct worker *w, struct line l, int dir, long k,
                      int failed_run)
{
    struct sweep *sw = w->sw;
    long len = (long)line_len(sw, l);
    int recovering = 1;

    w->nh = 0;
    for (; k >= 0 && k < len; k += dir) {
        size_t p = line_index(sw, l, (size_t)k);
        size_t j = l.along_steer ? l.fixed : (size_t)k;
        if (sw->pts[p].status != MMD_POINT_NONE || mmd_interrupted())
            return;
        if (failed_run > 0) {
            sw->pts[p].status = MMD_POINT_ABANDONED;
            sw->pts[p].converged = 0;
            count_point(sw, l, j);
            continue;
        }
        solve_point(w, l, dir, k, &recovering, &failed_run);
    }
}

/* From the point nearest zero outwards, up then down; or the rest of a
 * walk a dead worker left, or a deferred side (rs).  The downward walk is
 * seeded with the leading converged points of the upward one.  The solver
 * starts afresh, so a walk does not depend on what its worker solved
 * before. */
void mmd_sweep_walk(struct worker *w, const struct resume *rs)
{
    struct sweep *sw = w->sw;
    struct line l = line_of(sw, rs->phase, rs->line);
    size_t k0 = line_start(sw, l);
    double t0 = mmd_thread_cpu();

    w->rec->phase = rs->phase;
    w->rec->line = rs->line;
    w->rec->both = rs->both;
    w->rec->back = rs->back;
    atomic_store(&w->rec->active, 1);
    w->solver.forget(w->solver.ctx);
    if (rs->back) {
        walk_back(w, l, rs->dir, rs->k, rs->failed_run);
        goto out;
    }
    rebuild_history(w, l, rs->dir, rs->k);
    if (rs->dir > 0) {
        walk_side(w, l, +1, rs->k, rs->recovering, rs->failed_run);
        if (mmd_interrupted() || !rs->both)
            goto out;
        rebuild_history(w, l, -1, (long)k0 - 1);
        walk_side(w, l, -1, (long)k0 - 1, 0, 0);
    } else {
        walk_side(w, l, -1, rs->k, rs->recovering, rs->failed_run);
    }
    sw->walk_done[rs->phase ? sw->ncol + rs->line : rs->line] = 1;
out:
    w->rec->cpu_s += mmd_thread_cpu() - t0;
    atomic_store(&w->rec->active, 0);
}

void mmd_sweep_walk_whole(struct worker *w, int phase, size_t index)
{
    struct line l = line_of(w->sw, phase, index);
    struct resume rs = {phase, +1, index, (long)line_start(w->sw, l), 0, 0, 1,
                        0};

    mmd_sweep_walk(w, &rs);
}

/* ------------------------------------------------------------------ */

/* The statuses told once per kind even with -q: the model misbehaved
 * (rather than a point that did not settle). */
static int is_told(int s)
{
    return mmd_point_status_misconduct(s) || s == MMD_POINT_MODEL_ERROR ||
           s == MMD_POINT_MODEL_NAN || s == MMD_POINT_MODEL_RETRIES;
}

static const char *describe(int s)
{
    if (s >= MMD_POINT_CRASHED_SIGSEGV && s <= MMD_POINT_CRASHED_OTHER)
        return "crashed";
    if (s >= MMD_POINT_EXITED_0 && s <= MMD_POINT_EXITED_OTHER)
        return "called exit()";
    switch (s) {
    case MMD_POINT_HUNG:
        return "hung (no model call returned within the point timeout)";
    case MMD_POINT_MODEL_NAN: return "returned non-finite values";
    case MMD_POINT_MODEL_RETRIES:
        return "kept asking for smaller steps (returned > 0 or non-finite "
               "values)";
    case MMD_POINT_OVERWROTE_OUTPUTS: return "wrote past its outputs";
    case MMD_POINT_MODEL_ERROR: return "returned an error";
    case MMD_POINT_ABANDONED:
        return "failed too often in a row (" STR(GIVE_UP) " points, or "
               STR(MMD_SWEEP_GIVE_UP_HUNG) " hung): the rest of that side of the line "
               "given up";
    default: return "did not converge";
    }
}

/* One line per kind of failure, in grid order: the count and the first
 * operating point (with the call, for a dead worker). */
static void report(const struct sweep *sw, const struct mmd_diagram *d,
                   int all)
{
    size_t first[MMD_POINT_NUM_STATUSES], count[MMD_POINT_NUM_STATUSES] = {0};
    enum mmd_point_status order[MMD_POINT_NUM_STATUSES];
    size_t nk = 0;

    for (size_t p = 0; p < sw->total; p++) {
        enum mmd_point_status s = d->pt[p].status;
        if (d->pt[p].converged || (unsigned)s >= MMD_POINT_NUM_STATUSES ||
            s == MMD_POINT_NONE || s == MMD_POINT_INTERRUPTED)
            continue;
        if (count[s]++ == 0) {
            first[s] = p;
            order[nk++] = s;
        }
    }
    for (size_t r = 0; r < nk; r++) {
        enum mmd_point_status s = order[r];
        size_t p = first[s], best = 0;
        char where[64] = "", why[MMD_LOG_MODEL_LAST_MAX + 32] = "";
        if (!all && !is_told((int)s))
            continue;
        /* the model's own word, at the earliest point that has one */
        for (int k = 0; k < sw->n_rec; k++) {
            size_t p1 = atomic_load(&sw->rec[k].why[s].p1);
            if (p1 != 0 && (best == 0 || p1 < best)) {
                best = p1;
                snprintf(why, sizeof why, "; the model says: %s",
                         sw->rec[k].why[s].msg);
            }
        }
        if (sw->calls[p] != MMD_CALL_HOST && sw->calls[p] < MMD_CALL_COUNT)
            snprintf(where, sizeof where, " %s %s",
                     sw->inside[p] ? "in" : "after",
                     mmd_call_names[sw->calls[p]]);
        mmd_log(MMD_LOG_WARNING,
                "model %s %s%s (%s) at %zu point%s, first at delta %.4g deg, "
                "beta %.4g deg, %.1f km/h%s", d->model, describe((int)s),
                where, mmd_point_status_name((int)s), count[s],
                count[s] == 1 ? "" : "s",
                d->steer[p / d->n_beta] / MMD_RAD_PER_DEG,
                d->beta[p % d->n_beta] / MMD_RAD_PER_DEG,
                d->speed * MMD_KPH_PER_MPS, why);
    }
}

int mmd_sweep_run(struct mmd_diagram *d, struct mmd_instance *instances,
                  int jobs, mmd_solver_factory factory,
                  const struct mmd_solver_config *cfg,
                  const struct mmd_sweep_progress *progress,
                  const struct mmd_sweep_opts *opts,
                  struct mmd_sweep_stats *stats, char *err, size_t errlen)
{
    static const struct mmd_sweep_progress none = {NULL, NULL};
    const struct mmd_sweep_progress *pr = progress ? progress : &none;
    struct sweep sw;
    struct worker *w = mmd_xcalloc((size_t)jobs, sizeof *w);
    size_t total = d->n_steer * d->n_beta;
    double t0 = mmd_now();
    double timeout = opts && opts->point_timeout > 0
                         ? opts->point_timeout
                         : MMD_POINT_TIMEOUT_DEFAULT;
    int made = 0, rc = 0, missing, after_died = 0;
    double after_t0 = 0.0, t_end;
    char after_where[64] = "";
    double cpu = 0.0;

    if (!w) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    memset(&sw, 0, sizeof sw);
    sw.d = d;
    sw.speed = cfg->speed;
    sw.total = total;
    sw.keep_line = opts ? opts->keep_line : NULL;
    sw.isolate = opts ? opts->isolate : MMD_ISOLATE_PROCESS;
    sw.opts = opts;
    sw.after_mi = &instances[0];
    for (size_t j = 1; j < d->n_beta; j++)
        if (fabs(d->beta[j]) < fabs(d->beta[sw.j0]))
            sw.j0 = j;
    sw.ncol = d->n_beta - sw.j0 < SEED_COLUMNS ? d->n_beta - sw.j0
                                                 : SEED_COLUMNS;
    for (; made < jobs; made++) {
        struct worker *wk = &w[made];
        wk->sw = &sw;
        struct mmd_instance *mi =
            &instances[sw.isolate == MMD_ISOLATE_OFF ? made : 0];
        if (factory(mi, cfg, &wk->solver, err, errlen) < 0) {
            rc = -1;
            break;
        }
        wk->X = mmd_xcalloc(wk->solver.n, sizeof *wk->X);
        if (wk->solver.history < 1 || wk->solver.history > NHIST ||
            wk->solver.degree < 0) {
            snprintf(err, errlen, "solver asks for a warm start from %d "
                     "points (1..%d)", wk->solver.history, NHIST);
            made++;
            rc = -1;
            break;
        }
        missing = !wk->X;
        for (int h = 0; h < wk->solver.history; h++) {
            wk->hist[h] = mmd_xcalloc(wk->solver.n, sizeof *wk->hist[h]);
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
        rc = mmd_pool_map(&sw, jobs, err, errlen);
    }
    if (rc == 0) {
        for (size_t p = 0; p < total; p++) {
            /* a resumed run's kept lines, for the after-job's view */
            if (sw.keep_line && sw.keep_line[p / d->n_beta]) {
                sw.pts[p] = d->pt[p];
                memcpy(sw.ys + p * d->n_out, d->pt[p].y,
                       d->n_out * sizeof *sw.ys);
                if (d->x)
                    memcpy(solution(&sw, p), d->x + p * d->nx,
                           d->nx * sizeof *sw.xs);
            }
            sw.pts[p].y = sw.ys + p * d->n_out;
        }
        for (int k = 0; k < jobs; k++)
            w[k].rec = &sw.rec[k];
        if (sw.isolate == MMD_ISOLATE_OFF) {
            if (opts && opts->started)
                opts->started(opts->started_ctx);
            mmd_pool_run_threads(w, jobs, 0, pr);
            atomic_store(&sw.sh->next[1], 0);
            mmd_pool_run_threads(w, jobs, 1, pr);
        } else {
            mmd_log_share();
            rc = mmd_pool_run_processes(&sw, w, jobs, timeout, pr, opts,
                                        &after_t0, &after_died, after_where,
                                        sizeof after_where, err, errlen);
        }
    }
    for (int k = 0; k < jobs && sw.rec; k++)
        cpu += sw.rec[k].cpu_s;
    for (int k = 0; k < made; k++) {
        if (w[k].solver.destroy)
            w[k].solver.destroy(w[k].solver.ctx);
        free(w[k].X);
        for (int h = 0; h < NHIST; h++)
            free(w[k].hist[h]);
    }
    free(w);
    if (rc < 0) {
        mmd_shared_free(sw.map, sw.map_size);
        return -1;
    }
    memset(stats, 0, sizeof *stats);
    stats->interrupted = mmd_interrupted();
    /* the diagram is written all over */
    mmd_populate(d->pt, total * sizeof *d->pt);
    mmd_populate(d->pt[0].y, total * d->n_out * sizeof *d->pt[0].y);
    if (d->x)
        mmd_populate(d->x, total * d->nx * sizeof *d->x);
    for (size_t p = 0; p < total; p++) {
        double *y = d->pt[p].y;
        if (sw.keep_line && sw.keep_line[p / d->n_beta])
            continue;
        d->pt[p] = sw.pts[p];
        d->pt[p].y = y;
        memcpy(y, sw.ys + p * d->n_out, d->n_out * sizeof *y);
        /* both solvers' X begin with the model states */
        if (d->x && d->pt[p].converged)
            memcpy(d->x + p * d->nx, solution(&sw, p), d->nx * sizeof *d->x);
        if (d->pt[p].status == MMD_POINT_NONE) {
            d->pt[p].status = MMD_POINT_INTERRUPTED;
            d->pt[p].converged = 0;
        }
    }
    for (size_t p = 0; p < total; p++) {
        if (d->pt[p].converged)
            stats->converged++;
        else
            stats->failed++;
        if (mmd_point_status_misconduct(d->pt[p].status))
            stats->misconduct++;
        stats->rhs_evals += d->pt[p].rhs_evals;
        stats->steps += d->pt[p].steps;
    }
    /* In this process (threads), the after-job on the diagram itself. */
    t_end = mmd_now();
    if (sw.isolate == MMD_ISOLATE_OFF && opts && opts->after &&
        !mmd_interrupted()) {
        after_t0 = t_end;
        opts->after(opts->after_ctx, &instances[0], d);
        t_end = mmd_now();
    }
    if (after_t0 > 0.0)
        stats->after_time = t_end - after_t0;
    stats->after_died = after_died;
    snprintf(stats->after_where, sizeof stats->after_where, "%s",
             after_where);
    report(&sw, d, opts && !opts->quiet);
    mmd_shared_free(sw.map, sw.map_size);
    stats->wall_time = (after_t0 > 0.0 ? after_t0 : mmd_now()) - t0;
    stats->cpu_time = cpu;
    return 0;
}

size_t mmd_sweep_misconduct(const struct mmd_diagram *d)
{
    size_t n = 0;

    for (size_t p = 0; p < d->n_steer * d->n_beta; p++)
        n += (size_t)mmd_point_status_misconduct(d->pt[p].status);
    return n;
}

