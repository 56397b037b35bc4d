/*
 * pool.c -- the sweep's pool of workers (see pool.h): threads of this
 * process (--isolate off) or watched worker processes (model/watch.h,
 * the default).  Both run the same walks into the same shared result
 * slots, so the diagram is the same bit for bit either way and for any
 * number of workers.
 */
#include "solve/pool.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/proc.h"
#include "core/limits.h"
#include "base/log.h"
#include "base/progress.h"
#include "base/mem.h"

/* Times a worker may die outside any point before the sweep gives up (a
 * worker that cannot even start would be replaced for ever). */
#define MAX_STRAY_DEATHS 8
/* Deferred sides at most (a side can be deferred again after a point
 * beyond its hang converged); past that a hung walk goes on at once. */
#define DEFER_MAX(d) (4 * (d)->n_steer)

static size_t align(size_t n)
{
    return (n + 63) & ~(size_t)63;
}

int mmd_pool_map(struct sweep *sw, int jobs, char *err, size_t errlen)
{
    const struct mmd_diagram *d = sw->d;
    size_t total = sw->total, off;
    char *m;

    /* Everything a worker hands back, in one shared mapping. */
    sw->map_size = align(sizeof *sw->sh) +
                   align((size_t)jobs * sizeof *sw->rec) +
                   align(total * sizeof *sw->pts) +
                   align(total * d->n_out * sizeof *sw->ys) +
                   align(total * sw->n * sizeof *sw->xs) + 2 * align(total) +
                   align(sw->ncol + d->n_steer) +
                   align(DEFER_MAX(d) * sizeof *sw->defer);
    sw->map = mmd_shared_alloc(sw->map_size);
    if (!sw->map) {
        snprintf(err, errlen, "cannot map %zu bytes of shared memory: %s",
                 sw->map_size, strerror(errno));
        return -1;
    }
    m = sw->map;
    sw->sh = (struct shared *)m;
    off = align(sizeof *sw->sh);
    sw->rec = (struct wrec *)(m + off);
    sw->n_rec = jobs;
    off += align((size_t)jobs * sizeof *sw->rec);
    sw->pts = (struct mmd_point *)(m + off);
    off += align(total * sizeof *sw->pts);
    sw->ys = (double *)(m + off);
    off += align(total * d->n_out * sizeof *sw->ys);
    sw->xs = (double *)(m + off);
    off += align(total * sw->n * sizeof *sw->xs);
    sw->calls = (unsigned char *)(m + off);
    sw->inside = sw->calls + align(total);
    sw->walk_done = sw->inside + align(total);
    sw->defer = (struct resume *)(sw->walk_done +
                                  align(sw->ncol + d->n_steer));
    return 0;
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

/* The next deferred side to walk, or -1. */
static long take_deferred(struct sweep *sw)
{
    size_t k = atomic_load(&sw->sh->next_defer);

    while (k < atomic_load(&sw->sh->n_defer))
        if (atomic_compare_exchange_weak(&sw->sh->next_defer, &k, k + 1))
            return (long)k;
    return -1;
}

/* Deferred sides not taken yet. */
static size_t deferred_left(struct sweep *sw)
{
    size_t n = atomic_load(&sw->sh->n_defer);
    size_t k = atomic_load(&sw->sh->next_defer);

    return n > k ? n - k : 0;
}

/* The point timeout now: MMD_POINT_TIMEOUT_FACTOR times the slowest point
 * finished so far in any worker, at least MMD_POINT_TIMEOUT_MIN, at most
 * cap (--point-timeout); cap itself before any point finished. */
static double point_timeout(const struct sweep *sw, double cap)
{
    long long ns = 0;
    double t;

    for (int k = 0; k < sw->n_rec; k++) {
        long long s = atomic_load_explicit(&sw->rec[k].slowest_ns,
                                           memory_order_relaxed);
        if (s > ns)
            ns = s;
    }
    if (ns <= 0)
        return cap;
    t = MMD_POINT_TIMEOUT_FACTOR * (double)ns * 1e-9;
    if (t < MMD_POINT_TIMEOUT_MIN)
        t = MMD_POINT_TIMEOUT_MIN;
    return t < cap ? t : cap;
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
        mmd_sweep_walk_whole(w, phase, (size_t)k);
        if (pr)
            if (pr->update)
                pr->update(pr->ctx, atomic_load(&w->sw->sh->points_done),
                           w->sw->total);
    }
}

static void *thread_main(void *arg)
{
    struct thread_arg *a = arg;

    mmd_call_now = &a->w->rec->watch.call;
    run_phase(a->w, a->phase, NULL);
    return NULL;
}

void mmd_pool_run_threads(struct worker *w, int jobs, int phase,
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
    mmd_call_now = &w[0].rec->watch.call;
    run_phase(&w[0], phase, pr);
    mmd_call_now = caller;
    for (int k = 1; k <= started; k++)
        pthread_join(w[k].thread, NULL);
}

/* ------------------------------------------------------------------ */
/* Worker processes (--isolate process) */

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
    if (sw->d->x && (v.x = mmd_xmalloc(sw->total * nx * sizeof *v.x)))
        for (size_t p = 0; p < sw->total; p++)
            memcpy(v.x + p * nx, solution(sw, p), nx * sizeof *v.x);
    if (sw->d->x && !v.x) {
        /* the after-job goes without states; the run exits 7 for it */
        v.nx = 0;
        mmd_nomem_log("out of memory for the sweep's states: the work "
                      "after the sweep starts without them");
    }
    sw->opts->after(sw->opts->after_ctx, mi, &v);
    free(v.x);
}

/* A worker: a dead worker's walk first (rs), the walks of `phase` and
 * after (phase 0 waits for the parent's 'G' before phase 1; phase 2 has no
 * walks), the deferred sides, then 'E'; then it waits for the parent's
 * word: 'D' (more deferred sides) takes them and says 'E' again, 'A' runs
 * the after-job, anything else or end of file ends the worker.  To the
 * parent (wfd): 'L' per finished walk, 'E' when it has no walk left, 'F'
 * when the after-job is done. */
static _Noreturn void worker_main(struct worker *w, int phase,
                                  const struct resume *rs, int wfd, int gofd)
{
    int gated = phase == 0;
    long k;
    char word;

    mmd_shared_populate(w->sw->map, w->sw->map_size);
    atomic_store(&w->rec->busy, 0);
    atomic_store(&w->rec->active, 0);
    if (rs) {
        mmd_sweep_walk(w, rs);
        note(wfd, 'L');
    }
    for (; phase < 2; phase++) {
        if (phase == 1 && gated && hear(gofd) != 'G')
            _exit(0);   /* the parent is gone */
        while ((k = take(w->sw, phase)) >= 0) {
            mmd_sweep_walk_whole(w, phase, (size_t)k);
            note(wfd, 'L');
        }
    }
    do {
        while ((k = take_deferred(w->sw)) >= 0) {
            mmd_sweep_walk(w, &w->sw->defer[k]);
            note(wfd, 'L');
        }
        note(wfd, 'E');
        word = gofd >= 0 ? hear(gofd) : 0;
    } while (word == 'D');
    if (w->sw->opts && w->sw->opts->after && word == 'A') {
        atomic_store(&w->rec->busy, 1);
        after_run(w->sw, w->sw->after_mi);
        atomic_store(&w->rec->busy, 0);
        note(wfd, 'F');
    }
    _exit(0);
}

/* Fork worker slot k of wt[jobs]: in `phase` (waiting for the release
 * into phase 1 if 0), first finishing a walk if rs.  The worker keeps
 * none of its siblings' pipes, so each sees its own pipe's end of file
 * when the parent closes it. */
static int spawn(struct worker *w, struct mmd_watch *wt, int jobs, int k,
                 int phase, const struct resume *rs, char *err,
                 size_t errlen)
{
    int wfd = -1, gofd = -1;
    pid_t pid = mmd_watch_fork(&wt[k], &w[k].rec->watch, MMD_WATCH_TALK,
                               &wfd, &gofd, err, errlen);

    if (pid < 0)
        return -1;
    if (pid == 0) {
        for (int q = 0; q < jobs; q++)
            if (q != k && wt[q].pid > 0) {
                close(wt[q].fd);
                if (wt[q].tofd >= 0)
                    close(wt[q].tofd);
            }
        worker_main(&w[k], phase, rs, wfd, gofd);
    }
    return 0;
}

/* A worker died: charge the point it was on, and say where its walk goes
 * on.  Returns 1 if a walk must be resumed (in *rs). */
static int charge(struct sweep *sw, struct worker *w,
                  const struct mmd_watch *wt, struct resume *rs)
{
    struct wrec *r = w->rec;

    if (!atomic_load(&r->active))
        return 0;
    rs->phase = r->phase;
    rs->line = r->line;
    rs->dir = r->dir;
    rs->failed_run = r->failed_run;
    rs->recovering = 1;
    rs->both = r->both;
    rs->back = r->back;
    rs->k = r->k;
    if (atomic_load(&r->busy)) {
        struct line l = line_of(sw, r->phase, r->line);
        size_t p = line_index(sw, l, (size_t)r->k);
        struct mmd_point *pt = &sw->pts[p];
        pt->status = mmd_watch_status(wt);
        pt->converged = 0;
        sw->calls[p] = (unsigned char)atomic_load(&r->watch.call.call);
        sw->inside[p] = (unsigned char)atomic_load(&r->watch.call.inside);
        count_point(sw, l, l.along_steer ? l.fixed : (size_t)r->k);
        rs->failed_run++;
    }
    rs->k += rs->dir;
    return 1;
}

/* After a hang on a delta-line (a worker killed as hung, charged into
 * rs): the rest of that side, beyond the hung beta, waits in sw->defer
 * until every other delta-line has been handed out, so that a region
 * where the model hangs costs each line its timeouts only at the end.
 * After MMD_SWEEP_GIVE_UP_HUNG hangs in a row the side is given up from
 * that end and deferred once more, to be tried from its far end inwards
 * (resume.back, sweep.c).  Returns the walk to go on with now: the down
 * side, if the up side of a whole walk hung; none (NULL), if a lone side
 * did; rs itself, if nothing is deferred (a seed column, a side tried
 * from its far end, a full queue, the line's end). */
static const struct resume *defer(struct sweep *sw, const struct mmd_watch *wt,
                                  struct resume *rs)
{
    struct line l = line_of(sw, rs->phase, rs->line);
    long len = (long)line_len(sw, l);
    size_t n = atomic_load(&sw->sh->n_defer);
    struct resume *d = &sw->defer[n];

    if (!wt->hung || rs->phase != 1 || rs->back || rs->k < 0 ||
        rs->k >= len || n >= DEFER_MAX(sw->d))
        return rs;
    *d = *rs;
    d->both = 0;
    if (mmd_sweep_hung_before(sw, l, rs->dir, rs->k) >=
        MMD_SWEEP_GIVE_UP_HUNG) {
        d->back = 1;
        d->dir = -rs->dir;
        d->k = rs->dir > 0 ? len - 1 : 0;
        d->failed_run = 0;
    }
    atomic_store(&sw->sh->n_defer, n + 1);
    if (rs->dir < 0 || !rs->both)
        return NULL;
    rs->dir = -1;
    rs->k = (long)line_start(sw, l) - 1;
    rs->recovering = 0;
    rs->failed_run = 0;
    rs->both = 0;
    return rs;
}

/* Live workers that have not said 'E' (walks left). */
static int unfinished(const struct mmd_watch *wt, const int *clean, int jobs)
{
    int n = 0;

    for (int k = 0; k < jobs; k++)
        n += wt[k].pid > 0 && !clean[k];
    return n;
}

/* The after-job in one worker that said 'E' (the others are let go),
 * watched like a point.  Its death's status into *died (0: it finished)
 * and where into where. */
static void after_in_worker(struct worker *w, struct mmd_watch *wt,
                            const int *clean, int jobs, double timeout,
                            int *died, char *where, size_t wlen)
{
    int k = -1, finished = 0, wait_ms = mmd_watch_poll_ms(timeout);

    for (int q = 0; q < jobs; q++)
        if (wt[q].pid > 0 && clean[q] && wt[q].tofd >= 0 && k < 0)
            k = q;
    for (int q = 0; q < jobs; q++)
        if (q != k && wt[q].tofd >= 0) {
            close(wt[q].tofd);
            wt[q].tofd = -1;
        }
    if (k < 0) {   /* no worker is left to run it */
        *died = MMD_POINT_CRASHED_OTHER;
        snprintf(where, wlen, "before it started");
        return;
    }
    memset(&w[k].rec->watch.call, 0, sizeof w[k].rec->watch.call);
    note(wt[k].tofd, 'A');
    for (;;) {
        char buf[64];
        ssize_t got;
        if (mmd_watch_poll(&wt[k], 1, wait_ms, timeout) < 0) {
            mmd_watch_kill(&wt[k]);   /* it could no longer be watched */
            break;
        }
        if (mmd_interrupted()) {
            mmd_watch_kill(&wt[k]);
            break;
        }
        if (!wt[k].ready)
            continue;
        got = read(wt[k].fd, buf, sizeof buf);
        for (ssize_t b = 0; b < got; b++)
            finished |= buf[b] == 'F';
        if (got == 0 || (got < 0 && errno != EINTR))
            break;   /* end of file: the worker is gone */
    }
    mmd_watch_reap(&wt[k]);
    if (!finished && !mmd_interrupted()) {
        *died = (int)mmd_watch_status(&wt[k]);
        mmd_call_where(&w[k].rec->watch.call, where, wlen);
    }
}

int mmd_pool_run_processes(struct sweep *sw, struct worker *w, int jobs,
                           double timeout,
                           const struct mmd_sweep_progress *prog,
                           const struct mmd_sweep_opts *o, double *after_t0,
                           int *after_died, char *after_where,
                           size_t after_wlen, char *err, size_t errlen)
{
    struct mmd_watch *wt = mmd_xcalloc((size_t)jobs, sizeof *wt);
    int *clean = mmd_xcalloc((size_t)jobs, sizeof *clean);  /* said 'E' */
    int phase = 0, stray = 0, rc = 0;

    if (!wt || !clean || jobs > MMD_WATCH_MAX) {
        free(wt);
        free(clean);
        if (jobs > MMD_WATCH_MAX)
            snprintf(err, errlen, "more than %d worker processes",
                     MMD_WATCH_MAX);
        else
            mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    for (int k = 0; k < jobs; k++)
        wt[k].pid = -1;
    for (int k = 0; k < jobs; k++)
        if (spawn(w, wt, jobs, k, 0, NULL, err, errlen) < 0) {
            rc = -1;
            break;
        }
    if (rc == 0 && o && o->started)
        o->started(o->started_ctx);
    while (rc == 0 &&
           (unfinished(wt, clean, jobs) > 0 || deferred_left(sw) > 0)) {
        size_t done = 0;
        double t = point_timeout(sw, timeout);
        /* the adaptive guess t; the firm timeout for a worker that is
         * not burning CPU (model/watch.h) */
        for (int k = 0; k < jobs; k++)
            wt[k].firm = timeout;
        /* Phase 0 done: release every worker into the delta-lines. */
        for (size_t c = 0; c < sw->ncol; c++)
            done += sw->walk_done[c];
        if (phase == 0 && done >= sw->ncol) {
            phase = 1;
            for (int k = 0; k < jobs; k++)
                if (wt[k].pid > 0 && wt[k].tofd >= 0)
                    note(wt[k].tofd, 'G');
        }
        /* Deferred sides wait: wake the workers that have no walk left. */
        if (deferred_left(sw) > 0)
            for (int k = 0; k < jobs; k++)
                if (wt[k].pid > 0 && clean[k] && wt[k].tofd >= 0) {
                    note(wt[k].tofd, 'D');
                    clean[k] = 0;
                }
        /* waits for the workers' words; kills those quiet for t s, whose
         * deaths are then charged as hung */
        if (mmd_watch_poll(wt, jobs, mmd_watch_poll_ms(t), t) < 0) {
            snprintf(err, errlen, "poll: %s", strerror(errno));
            rc = -1;
            break;
        }
        if (mmd_interrupted())
            break;
        for (int k = 0; k < jobs; k++) {
            char buf[64];
            ssize_t got = 0;
            struct resume rs;
            if (wt[k].pid <= 0 || !wt[k].ready)
                continue;
            got = read(wt[k].fd, buf, sizeof buf);
            for (ssize_t b = 0; b < got; b++)
                if (buf[b] == 'E')
                    clean[k] = 1;
            if (got > 0 || (got < 0 && errno == EINTR))
                continue;
            /* End of file: the worker is gone. */
            mmd_watch_reap(&wt[k]);
            if (clean[k] && WIFEXITED(wt[k].wstatus) &&
                WEXITSTATUS(wt[k].wstatus) == 0)
                continue;
            clean[k] = 0;
            if (charge(sw, &w[k], &wt[k], &rs)) {
                const struct resume *now = defer(sw, &wt[k], &rs);
                if (spawn(w, wt, jobs, k, phase, now, err, errlen) < 0) {
                    rc = -1;
                    break;
                }
            } else {
                if (++stray > MAX_STRAY_DEATHS) {
                    snprintf(err, errlen, "model %s: workers die outside any "
                             "point (%s %s)", sw->d->model,
                             mmd_watch_how(&wt[k]), "while starting");
                    rc = -1;
                    break;
                }
                if (spawn(w, wt, jobs, k, phase, NULL, err, errlen) < 0) {
                    rc = -1;
                    break;
                }
            }
        }
        if (prog && prog->update)
            prog->update(prog->ctx, atomic_load(&sw->sh->points_done),
                         sw->total);
    }
    if (rc == 0 && !mmd_interrupted() && o && o->after) {
        *after_t0 = mmd_now();
        after_in_worker(w, wt, clean, jobs, point_timeout(sw, timeout),
                        after_died, after_where, after_wlen);
    }
    /* Interrupted or failed: stop every worker; their points in flight
     * stay unfinished.  (Done: the idle workers are let go.) */
    for (int k = 0; k < jobs; k++)
        if (wt[k].pid > 0) {
            mmd_watch_kill(&wt[k]);
            mmd_watch_reap(&wt[k]);
            if (atomic_load(&w[k].rec->busy)) {
                struct wrec *r = w[k].rec;
                struct line l = line_of(sw, r->phase, r->line);
                sw->pts[line_index(sw, l, (size_t)r->k)].status =
                    MMD_POINT_NONE;
                sw->pts[line_index(sw, l, (size_t)r->k)].converged = 0;
            }
        }
    free(wt);
    free(clean);
    return rc;
}
