/*
 * sweep.c -- the delta/beta generator on a pool of workers (see sweep.h):
 * threads of this process (--isolate off) or forked worker processes
 * (default).  Both run the same walks into the same shared result slots,
 * so the diagram is the same bit for bit either way and for any number of
 * workers.
 */
#include "solve/sweep.h"
#include "base/log.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "solve/fit.h"
#include "core/limits.h"
#include "model/isolate.h"
#include "base/log.h"
#include "base/progress.h"

#define DEG (M_PI / 180.0)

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
/* Failed points in a row after which the rest of a side of a line is
 * given up ("abandoned").  Each failed point has been tried from the
 * model's own initial state and from the last converged point; a model
 * that fails in a band of sideslip (a tire table with a hole) loses only
 * the band if the band is narrower than this many grid steps (the paper
 * grid's 0.1 deg: 0.8 deg), while a model that fails everywhere past some
 * point costs at most this many points' work per side of a line. */
#define GIVE_UP 8
/* Times a worker may die outside any point before the sweep gives up (a
 * worker that cannot even start would be replaced for ever). */
#define MAX_STRAY_DEATHS 8

/* What a worker does now, in memory shared with the parent. */
struct wrec {
    struct mmd_call_rec call;
    atomic_int busy;    /* a point is in flight at the cursor below      */
    atomic_int active;  /* a line is being walked                        */
    int phase;          /* 0: seed columns, 1: delta-lines               */
    int dir;            /* +1 outwards up, -1 down                       */
    size_t line;
    long k;             /* point along the line                         */
    int failed_run;     /* failed points in a row before k               */
    double cpu_s;       /* CPU time of the walks run in this slot, s     */
};

/* The sweep's shared state: dispensers, counters, results. */
struct shared {
    atomic_size_t next[2];   /* next walk to hand out, per phase       */
    atomic_size_t points_done;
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
    struct mmd_point *pts;   /* total results, y into ys               */
    double *ys;              /* total * n_out                          */
    double *xs;              /* total * n: converged solutions         */
    unsigned char *calls;    /* total: the call a dead worker was in   */
    unsigned char *inside;   /* total: ... and whether it had returned */
    unsigned char *walk_done; /* ncol seed columns, then n_steer lines  */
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

static size_t line_index(const struct sweep *sw, struct line l, size_t k)
{
    return l.along_steer ? k * sw->d->n_beta + l.fixed
                         : l.fixed * sw->d->n_beta + k;
}

/* The point nearest zero: every walk starts there. */
static size_t line_start(const struct sweep *sw, struct line l)
{
    size_t k0 = 0;

    for (size_t k = 1; k < line_len(sw, l); k++)
        if (fabs(line_x(sw, l, k)) < fabs(line_x(sw, l, k0)))
            k0 = k;
    return k0;
}

static struct line line_of(const struct sweep *sw, int phase, size_t k)
{
    struct line l = {phase == 0, phase == 0 ? sw->j0 + k : k};
    return l;
}

static size_t phase_count(const struct sweep *sw, int phase)
{
    return phase == 0 ? sw->ncol : sw->d->n_steer;
}

static double *solution(const struct sweep *sw, size_t p)
{
    return sw->xs + p * sw->n;
}

static int is_seed_column(const struct sweep *sw, size_t j)
{
    return j >= sw->j0 && j < sw->j0 + sw->ncol;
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

static void count_point(struct sweep *sw, struct line l, size_t j)
{
    if (l.along_steer || !is_seed_column(sw, j))
        atomic_fetch_add(&sw->sh->points_done, 1);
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
    }
    atomic_store(&w->rec->busy, 0);
    count_point(sw, l, j);
}

/* One side of a walk, from point k in direction dir to the line's end. */
static void walk_side(struct worker *w, struct line l, int dir, long k,
                      int recovering, int failed_run)
{
    struct sweep *sw = w->sw;
    long len = (long)line_len(sw, l);

    for (; k >= 0 && k < len; k += dir) {
        size_t p = line_index(sw, l, (size_t)k);
        size_t j = l.along_steer ? l.fixed : (size_t)k;
        if (mmd_interrupted())
            return;
        if (failed_run >= GIVE_UP) {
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

/* From the point nearest zero outwards, up then down; or the rest of a
 * walk a dead worker left at (dir, k).  The downward walk is seeded with
 * the leading converged points of the upward one.  The solver starts
 * afresh, so a walk does not depend on what its worker solved before. */
static void walk(struct worker *w, int phase, size_t index, int dir, long k,
                 int recovering, int failed_run)
{
    struct sweep *sw = w->sw;
    struct line l = line_of(sw, phase, index);
    size_t k0 = line_start(sw, l);
    double t0 = mmd_thread_cpu();

    w->rec->phase = phase;
    w->rec->line = index;
    atomic_store(&w->rec->active, 1);
    w->solver.forget(w->solver.ctx);
    rebuild_history(w, l, dir, k);
    if (dir > 0) {
        walk_side(w, l, +1, k, recovering, failed_run);
        if (mmd_interrupted())
            goto out;
        rebuild_history(w, l, -1, (long)k0 - 1);
        walk_side(w, l, -1, (long)k0 - 1, 0, 0);
    } else {
        walk_side(w, l, -1, k, recovering, failed_run);
    }
    sw->walk_done[phase ? sw->ncol + index : index] = 1;
out:
    w->rec->cpu_s += mmd_thread_cpu() - t0;
    atomic_store(&w->rec->active, 0);
}

static void walk_whole(struct worker *w, int phase, size_t index)
{
    struct line l = line_of(w->sw, phase, index);

    walk(w, phase, index, +1, (long)line_start(w->sw, l), 0, 0);
}

/* The next walk of a phase to hand out, or -1. */
static long take(struct sweep *sw, int phase)
{
    for (;;) {
        size_t k = atomic_fetch_add(&sw->sh->next[phase], 1);
        if (k >= phase_count(sw, phase))
            return -1;
        if (phase == 1 && sw->keep_line && sw->keep_line[k])
            continue;
        return (long)k;
    }
}

/* ------------------------------------------------------------------ */
/* Threads (--isolate off) */

struct thread_arg {
    struct worker *w;
    int phase;
};

static void run_phase(struct worker *w, int phase,
                      const struct mmd_sweep_progress *pr)
{
    long k;

    while (!mmd_interrupted() && (k = take(w->sw, phase)) >= 0) {
        walk_whole(w, phase, (size_t)k);
        if (pr)
            if (pr->update)
                pr->update(pr->ctx, atomic_load(&w->sw->sh->points_done),
                           w->sw->total);
    }
}

static void *thread_main(void *arg)
{
    struct thread_arg *a = arg;

    mmd_call_now = &a->w->rec->call;
    run_phase(a->w, a->phase, NULL);
    return NULL;
}

/* One phase on `jobs` threads, this one included; it redraws the
 * progress line between its walks. */
static void run_threads(struct worker *w, int jobs, int phase,
                        const struct mmd_sweep_progress *pr)
{
    struct thread_arg a[MMD_JOBS_MAX];
    struct mmd_call_rec *caller = mmd_call_now;
    int started = 0;

    for (int k = 1; k < jobs && k < MMD_JOBS_MAX; k++) {
        a[k].w = &w[k];
        a[k].phase = phase;
        if (pthread_create(&w[k].thread, NULL, thread_main, &a[k]) != 0)
            break;
        started = k;
    }
    mmd_call_now = &w[0].rec->call;
    run_phase(&w[0], phase, pr);
    mmd_call_now = caller;
    for (int k = 1; k <= started; k++)
        pthread_join(w[k].thread, NULL);
}

/* ------------------------------------------------------------------ */
/* Worker processes (--isolate process) */

struct proc {
    pid_t pid;
    int rfd;          /* from the worker: 'L' per finished walk, 'E' at
                         its end; end of file when it died             */
    int gofd;         /* to the worker: released into phase 1, or -1     */
    int clean;        /* said 'E'                                        */
    int timed_out;
    unsigned long seen_calls;
    double quiet_since;
};

struct resume {
    int phase, dir;
    size_t line;
    long k;
    int failed_run;
};

static void note(int fd, char c)
{
    while (write(fd, &c, 1) < 0 && errno == EINTR)
        ;
}

/* The next byte from the parent, or 0 at end of file. */
static char hear(int fd)
{
    char c;
    ssize_t r;

    while ((r = read(fd, &c, 1)) < 0 && errno == EINTR)
        ;
    return r == 1 ? c : 0;
}

/* The finished diagram as the after-job sees it: the points in the shared
 * results (kept lines of a resumed run were put there too), the states
 * copied out of the solutions. */
static void after_run(struct sweep *sw, struct mmd_instance *mi)
{
    struct mmd_diagram v = *sw->d;
    size_t nx = sw->d->nx;

    v.pt = sw->pts;
    v.x = NULL;
    if (sw->d->x && (v.x = malloc(sw->total * nx * sizeof *v.x)))
        for (size_t p = 0; p < sw->total; p++)
            memcpy(v.x + p * nx, solution(sw, p), nx * sizeof *v.x);
    if (sw->d->x && !v.x)
        v.nx = 0;   /* out of memory: the after-job goes without states */
    sw->opts->after(sw->opts->after_ctx, mi, &v);
    free(v.x);
}

/* A worker: a dead worker's walk first (rs), the walks of `phase` and
 * after (phase 0 waits for the parent's 'G' before phase 1; phase 2 has no
 * walks), then 'E'; with an after-job it waits: 'A' runs it, end of file
 * ends the worker. */
static void worker_main(struct worker *w, int phase, const struct resume *rs,
                        int wfd, int gofd)
{
    int gated = phase == 0;
    long k;

    mmd_worker_init(&w->rec->call);
    mmd_shared_populate(w->sw->map, w->sw->map_size);
    atomic_store(&w->rec->busy, 0);
    atomic_store(&w->rec->active, 0);
    if (rs) {
        walk(w, rs->phase, rs->line, rs->dir, rs->k, 1, rs->failed_run);
        note(wfd, 'L');
    }
    for (; phase < 2; phase++) {
        if (phase == 1 && gated && hear(gofd) != 'G')
            _exit(0);   /* the parent is gone */
        while ((k = take(w->sw, phase)) >= 0) {
            walk_whole(w, phase, (size_t)k);
            note(wfd, 'L');
        }
    }
    note(wfd, 'E');
    if (w->sw->opts && w->sw->opts->after && gofd >= 0 && hear(gofd) == 'A') {
        atomic_store(&w->rec->busy, 1);   /* watched like a point */
        after_run(w->sw, w->sw->after_mi);
        atomic_store(&w->rec->busy, 0);
        note(wfd, 'F');
    }
    _exit(0);
}

/* Fork worker slot k: in `phase` (waiting for the release into phase 1
 * if 0), first finishing a dead worker's walk if rs. */
static int spawn(struct worker *w, struct proc *pr, int phase,
                 const struct resume *rs, char *err, size_t errlen)
{
    int up[2], go[2] = {-1, -1};
    /* the parent's word: 'G' into phase 1, 'A' for the after-job */
    int hears = phase == 0 || (w->sw->opts && w->sw->opts->after);

    if (pipe(up) < 0 || (hears && pipe(go) < 0)) {
        snprintf(err, errlen, "pipe: %s", strerror(errno));
        return -1;
    }
    memset(&w->rec->call, 0, sizeof w->rec->call);
    pr->pid = mmd_worker_fork();
    if (pr->pid < 0) {
        snprintf(err, errlen, "fork: %s", strerror(errno));
        return -1;
    }
    if (pr->pid == 0) {
        close(up[0]);
        if (go[1] >= 0)
            close(go[1]);
        worker_main(w, phase, rs, up[1], go[0]);
    }
    close(up[1]);
    if (go[0] >= 0)
        close(go[0]);
    pr->rfd = up[0];
    pr->gofd = go[1];
    pr->clean = pr->timed_out = 0;
    pr->seen_calls = 0;
    pr->quiet_since = mmd_now();
    return 0;
}

/* A worker died: charge the point it was on, and say where its walk goes
 * on.  Returns 1 if a walk must be resumed (in *rs). */
static int charge(struct sweep *sw, struct worker *w, struct proc *pr,
                  int wstatus, struct resume *rs)
{
    struct wrec *r = w->rec;

    if (!atomic_load(&r->active))
        return 0;
    rs->phase = r->phase;
    rs->line = r->line;
    rs->dir = r->dir;
    rs->failed_run = r->failed_run;
    rs->k = r->k;
    if (atomic_load(&r->busy)) {
        struct line l = line_of(sw, r->phase, r->line);
        size_t p = line_index(sw, l, (size_t)r->k);
        struct mmd_point *pt = &sw->pts[p];
        pt->status = mmd_death_status(wstatus, pr->timed_out);
        pt->converged = 0;
        sw->calls[p] = (unsigned char)atomic_load(&r->call.call);
        sw->inside[p] = (unsigned char)atomic_load(&r->call.inside);
        count_point(sw, l, l.along_steer ? l.fixed : (size_t)r->k);
        rs->failed_run++;
    }
    rs->k += rs->dir;
    return 1;
}

/* Live workers that have not said 'E' (walks left). */
static int unfinished(const struct proc *pr, int jobs)
{
    int n = 0;

    for (int k = 0; k < jobs; k++)
        n += pr[k].pid > 0 && !pr[k].clean;
    return n;
}

/* How long a poll waits: a quarter of the timeout, 10..200 ms. */
static int poll_ms(double timeout)
{
    int ms = (int)(timeout * 250.0);

    return ms > 200 ? 200 : ms < 10 ? 10 : ms;
}

/* The after-job in one worker that said 'E' (the others are let go),
 * watched like a point.  Its death's status into *died (0: it finished)
 * and where into where. */
static void after_in_worker(struct worker *w, struct proc *pr, int jobs,
                            double timeout, int *died, char *where,
                            size_t wlen)
{
    int k = -1, finished = 0, wstatus = 0;

    for (int q = 0; q < jobs; q++)
        if (pr[q].pid > 0 && pr[q].clean && pr[q].gofd >= 0 && k < 0)
            k = q;
    for (int q = 0; q < jobs; q++)
        if (q != k && pr[q].gofd >= 0) {
            close(pr[q].gofd);
            pr[q].gofd = -1;
        }
    if (k < 0) {   /* no worker is left to run it */
        *died = MMD_POINT_CRASHED_OTHER;
        snprintf(where, wlen, "before it started");
        return;
    }
    memset(&w[k].rec->call, 0, sizeof w[k].rec->call);
    note(pr[k].gofd, 'A');
    pr[k].seen_calls = 0;
    pr[k].quiet_since = mmd_now();
    for (;;) {
        struct pollfd p[2] = {{pr[k].rfd, POLLIN, 0},
                              {mmd_interrupt_fd(), POLLIN, 0}};
        unsigned long c;
        char buf[64];
        ssize_t got;
        if (poll(p, p[1].fd >= 0 ? 2 : 1, poll_ms(timeout)) < 0 &&
            errno != EINTR)
            break;
        if (mmd_interrupted()) {
            kill(pr[k].pid, SIGKILL);
            break;
        }
        if (p[0].revents & (POLLIN | POLLHUP | POLLERR)) {
            got = read(pr[k].rfd, buf, sizeof buf);
            for (ssize_t b = 0; b < got; b++)
                finished |= buf[b] == 'F';
            if (got == 0 || (got < 0 && errno != EINTR))
                break;   /* end of file: the worker is gone */
        }
        c = atomic_load(&w[k].rec->call.calls);
        if (c != pr[k].seen_calls) {
            pr[k].seen_calls = c;
            pr[k].quiet_since = mmd_now();
        } else if (!pr[k].timed_out && mmd_now() - pr[k].quiet_since > timeout) {
            pr[k].timed_out = 1;
            kill(pr[k].pid, SIGKILL);
        }
    }
    while (waitpid(pr[k].pid, &wstatus, 0) < 0 && errno == EINTR)
        ;
    close(pr[k].rfd);
    close(pr[k].gofd);
    pr[k].pid = -1;
    pr[k].gofd = -1;
    if (!finished && !mmd_interrupted()) {
        *died = (int)mmd_death_status(wstatus, pr[k].timed_out);
        mmd_call_where(&w[k].rec->call, where, wlen);
    }
}

static int run_processes(struct sweep *sw, struct worker *w, int jobs,
                         double timeout,
                         const struct mmd_sweep_progress *prog,
                         const struct mmd_sweep_opts *o, double *after_t0,
                         int *after_died, char *after_where,
                         size_t after_wlen, char *err, size_t errlen)
{
    struct proc *pr = calloc((size_t)jobs, sizeof *pr);
    struct pollfd *pfd = calloc((size_t)jobs + 1, sizeof *pfd);
    size_t done[1], need[1];
    int phase = 0, alive = 0, stray = 0, rc = 0;

    if (!pr || !pfd) {
        free(pr);
        free(pfd);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    need[0] = sw->ncol;
    for (int k = 0; k < jobs; k++) {
        pr[k].pid = -1;
        if (spawn(&w[k], &pr[k], 0, NULL, err, errlen) < 0) {
            rc = -1;
            break;
        }
        alive++;
    }
    if (rc == 0 && o && o->started)
        o->started(o->started_ctx);
    while (rc == 0 && unfinished(pr, jobs) > 0) {
        int n = 0, wait_ms = poll_ms(timeout);
        int map[257];
        /* Phase 0 done: release every worker into the delta-lines. */
        done[0] = 0;
        for (size_t c = 0; c < sw->ncol; c++)
            done[0] += sw->walk_done[c];
        if (phase == 0 && done[0] >= need[0]) {
            phase = 1;
            for (int k = 0; k < jobs; k++)
                if (pr[k].pid > 0 && pr[k].gofd >= 0) {
                    note(pr[k].gofd, 'G');
                    if (!(o && o->after)) {
                        close(pr[k].gofd);
                        pr[k].gofd = -1;
                    }
                }
        }
        for (int k = 0; k < jobs; k++)
            if (pr[k].pid > 0) {
                pfd[n].fd = pr[k].rfd;
                pfd[n].events = POLLIN;
                map[n++] = k;
            }
        pfd[n].fd = mmd_interrupt_fd();
        pfd[n].events = POLLIN;
        if (poll(pfd, (nfds_t)n + (pfd[n].fd >= 0), wait_ms) < 0 &&
            errno != EINTR) {
            snprintf(err, errlen, "poll: %s", strerror(errno));
            rc = -1;
            break;
        }
        if (mmd_interrupted())
            break;
        for (int q = 0; q < n; q++) {
            int k = map[q], wstatus = 0;
            char buf[64];
            ssize_t got = 0;
            struct resume rs;
            if (!(pfd[q].revents & (POLLIN | POLLHUP | POLLERR)))
                continue;
            if (pfd[q].revents & POLLIN) {
                got = read(pr[k].rfd, buf, sizeof buf);
                for (ssize_t b = 0; b < got; b++)
                    if (buf[b] == 'E')
                        pr[k].clean = 1;
            }
            if (got > 0 || (got < 0 && errno == EINTR))
                continue;
            /* End of file: the worker is gone. */
            while (waitpid(pr[k].pid, &wstatus, 0) < 0 && errno == EINTR)
                ;
            close(pr[k].rfd);
            if (pr[k].gofd >= 0)
                close(pr[k].gofd);
            pr[k].pid = -1;
            pr[k].gofd = -1;
            alive--;
            if (pr[k].clean && WIFEXITED(wstatus) &&
                WEXITSTATUS(wstatus) == 0)
                continue;
            if (charge(sw, &w[k], &pr[k], wstatus, &rs)) {
                if (spawn(&w[k], &pr[k], phase, &rs, err, errlen) < 0) {
                    rc = -1;
                    break;
                }
            } else {
                const char *how = mmd_point_status_name(
                    mmd_death_status(wstatus, pr[k].timed_out));
                if (++stray > MAX_STRAY_DEATHS) {
                    snprintf(err, errlen, "model %s: workers die outside any "
                             "point (%s %s)", sw->d->model, how,
                             "while starting");
                    rc = -1;
                    break;
                }
                if (spawn(&w[k], &pr[k], phase, NULL, err, errlen) < 0) {
                    rc = -1;
                    break;
                }
            }
            alive++;
        }
        /* No returning model call for `timeout` s: kill; the death is
         * charged as a timeout. */
        for (int k = 0; k < jobs; k++) {
            unsigned long c;
            if (pr[k].pid <= 0 || pr[k].timed_out)
                continue;
            c = atomic_load(&w[k].rec->call.calls);
            if (c != pr[k].seen_calls || !atomic_load(&w[k].rec->busy)) {
                pr[k].seen_calls = c;
                pr[k].quiet_since = mmd_now();
            } else if (mmd_now() - pr[k].quiet_since > timeout) {
                pr[k].timed_out = 1;
                kill(pr[k].pid, SIGKILL);
            }
        }
        if (prog && prog->update)
            prog->update(prog->ctx, atomic_load(&sw->sh->points_done),
                         sw->total);
    }
    if (rc == 0 && !mmd_interrupted() && o && o->after) {
        *after_t0 = mmd_now();
        after_in_worker(w, pr, jobs, timeout, after_died, after_where,
                        after_wlen);
    }
    /* Interrupted or failed: stop every worker; their points in flight
     * stay unfinished.  (Done: the idle workers are let go.) */
    for (int k = 0; k < jobs; k++)
        if (pr[k].pid > 0) {
            int wstatus;
            kill(pr[k].pid, SIGKILL);
            while (waitpid(pr[k].pid, &wstatus, 0) < 0 && errno == EINTR)
                ;
            close(pr[k].rfd);
            if (pr[k].gofd >= 0)
                close(pr[k].gofd);
            if (atomic_load(&w[k].rec->busy)) {
                struct wrec *r = w[k].rec;
                struct line l = line_of(sw, r->phase, r->line);
                sw->pts[line_index(sw, l, (size_t)r->k)].status =
                    MMD_POINT_NONE;
                sw->pts[line_index(sw, l, (size_t)r->k)].converged = 0;
            }
        }
    free(pr);
    free(pfd);
    return rc;
}

/* ------------------------------------------------------------------ */

/* The statuses that say a model misbehaved (rather than a point that did
 * not settle): told once per kind even with -q. */
/* The statuses told even with -q: the model misbehaved (rather than a
 * point that did not settle). */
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
        return "failed too often in a row: the rest of the line given up";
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
        size_t p = first[s];
        char where[64] = "";
        if (!all && !is_told((int)s))
            continue;
        if (sw->calls[p] != MMD_CALL_HOST && sw->calls[p] < MMD_CALL_COUNT)
            snprintf(where, sizeof where, " %s %s",
                     sw->inside[p] ? "in" : "after",
                     mmd_call_names[sw->calls[p]]);
        mmd_log(MMD_LOG_WARNING,
                "model %s %s%s (%s) at %zu point%s, first at delta %.4g deg, "
                "beta %.4g deg, %.1f km/h", d->model, describe((int)s), where,
                mmd_point_status_name((int)s), count[s],
                count[s] == 1 ? "" : "s", d->steer[p / d->n_beta] / DEG,
                d->beta[p % d->n_beta] / DEG, d->speed * 3.6);
    }
}

static size_t align(size_t n)
{
    return (n + 63) & ~(size_t)63;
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
    struct worker *w = calloc((size_t)jobs, sizeof *w);
    size_t total = d->n_steer * d->n_beta, off;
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
        wk->X = calloc(wk->solver.n, sizeof *wk->X);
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
        /* Everything a worker hands back, in one shared mapping. */
        sw.n = w[0].solver.n;
        sw.map_size = align(sizeof *sw.sh) + align((size_t)jobs * sizeof *sw.rec) +
                      align(total * sizeof *sw.pts) +
                      align(total * d->n_out * sizeof *sw.ys) +
                      align(total * sw.n * sizeof *sw.xs) + 2 * align(total) +
                      align(sw.ncol + d->n_steer);
        sw.map = mmd_shared_alloc(sw.map_size);
        if (!sw.map) {
            snprintf(err, errlen, "cannot map %zu bytes of shared memory: %s",
                     sw.map_size, strerror(errno));
            rc = -1;
        }
    }
    if (rc == 0) {
        char *m = sw.map;
        sw.sh = (struct shared *)m;
        off = align(sizeof *sw.sh);
        sw.rec = (struct wrec *)(m + off);
        off += align((size_t)jobs * sizeof *sw.rec);
        sw.pts = (struct mmd_point *)(m + off);
        off += align(total * sizeof *sw.pts);
        sw.ys = (double *)(m + off);
        off += align(total * d->n_out * sizeof *sw.ys);
        sw.xs = (double *)(m + off);
        off += align(total * sw.n * sizeof *sw.xs);
        sw.calls = (unsigned char *)(m + off);
        sw.inside = sw.calls + align(total);
        sw.walk_done = sw.inside + align(total);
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
            run_threads(w, jobs, 0, pr);
            atomic_store(&sw.sh->next[1], 0);
            run_threads(w, jobs, 1, pr);
        } else {
            mmd_log_share();
            rc = run_processes(&sw, w, jobs, timeout, pr, opts, &after_t0,
                               &after_died, after_where, sizeof after_where,
                               err, errlen);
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
