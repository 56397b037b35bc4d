/*
 * watch.c -- watched workers (see watch.h).
 */
#define _GNU_SOURCE /* pipe2 */
#include "model/watch.h"

#include <errno.h>
#include <time.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <stdlib.h>
#include <stdatomic.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/log.h"
#include "base/proc.h"
#include "base/progress.h"

/* ---- a worker's own side, and how its end is told ---- */

static struct mmd_call_rec *exit_rec;

/* exit() called by a model: record the status, skip every handler the
 * worker inherited (they belong to the parent). */
static void exit_trap(int status, void *arg)
{
    (void)arg;
    if (exit_rec)
        atomic_store(&exit_rec->exit_status, status);
    _exit(status);
}

void mmd_worker_init(struct mmd_call_rec *rec)
{
    struct rlimit no_core = {0, 0};
    struct sigaction dfl;

    exit_rec = rec;
    mmd_call_now = rec;
    if (rec)
        atomic_store(&rec->exit_status, -1);
    /* A crashing model is expected here: no core file per point. */
    setrlimit(RLIMIT_CORE, &no_core);
    signal(SIGINT, SIG_IGN);
    signal(SIGTERM, SIG_IGN);
    /* A model's own abort() or fault must end the worker, not be caught
     * by a handler the parent installed. */
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    for (int s = 1; s < 32; s++)
        if (s != SIGINT && s != SIGTERM && s != SIGKILL && s != SIGSTOP)
            sigaction(s, &dfl, NULL);
    on_exit(exit_trap, NULL);
}

enum mmd_point_status mmd_signal_status(int sig)
{
    switch (sig) {
    case SIGSEGV: return MMD_POINT_CRASHED_SIGSEGV;
    case SIGBUS: return MMD_POINT_CRASHED_SIGBUS;
    case SIGFPE: return MMD_POINT_CRASHED_SIGFPE;
    case SIGILL: return MMD_POINT_CRASHED_SIGILL;
    case SIGABRT: return MMD_POINT_CRASHED_SIGABRT;
    case SIGKILL: return MMD_POINT_CRASHED_SIGKILL;
    default: return MMD_POINT_CRASHED_OTHER;
    }
}

enum mmd_point_status mmd_exit_status(int code)
{
    return code == 0 ? MMD_POINT_EXITED_0
           : code == 1 ? MMD_POINT_EXITED_1 : MMD_POINT_EXITED_OTHER;
}

enum mmd_point_status mmd_death_status(int wstatus, int timed_out)
{
    if (timed_out)
        return MMD_POINT_HUNG;
    if (WIFSIGNALED(wstatus))
        return mmd_signal_status(WTERMSIG(wstatus));
    if (WIFEXITED(wstatus))
        return mmd_exit_status(WEXITSTATUS(wstatus));
    return MMD_POINT_CRASHED_OTHER;
}

static void close_fd(int *fd)
{
    if (*fd >= 0)
        close(*fd);
    *fd = -1;
}

pid_t mmd_watch_fork(struct mmd_watch *w, struct mmd_watch_rec *rec,
                     int flags, int *wfd, int *rfd, char *err,
                     size_t errlen)
{
    int up[2] = {-1, -1}, down[2] = {-1, -1};

    memset(w, 0, sizeof *w);
    w->pid = -1;
    w->fd = w->tofd = -1;
    if (!rec) {
        if (!(rec = mmd_shared_alloc(sizeof *rec))) {
            mmd_errf(err, errlen, "cannot start a worker: %s",
                     strerror(errno));
            return -1;
        }
        w->own_rec = 1;
    } else {
        memset(rec, 0, sizeof *rec);
    }
    w->rec = rec;
    /* close-on-exec: a program the model runs (system(), a tool of its
     * own) does not hold a pipe open past the worker's end */
    if (pipe2(up, O_CLOEXEC) < 0 ||
        ((flags & MMD_WATCH_TALK) && pipe2(down, O_CLOEXEC) < 0)) {
        mmd_errf(err, errlen, "pipe: %s", strerror(errno));
        goto fail;
    }
    w->pid = mmd_worker_fork();
    if (w->pid < 0) {
        mmd_errf(err, errlen, "fork: %s", strerror(errno));
        goto fail;
    }
    if (w->pid == 0) {
        close(up[0]);
        close_fd(&down[1]);
        mmd_worker_init(&rec->call);
        mmd_nomem_share(&rec->nomem);
        if (flags & MMD_WATCH_ONE_CALL) {
            mmd_heartbeat = &rec->beats;
            mmd_heartbeat_tick();   /* odd: a call is running */
        } else if ((flags & MMD_WATCH_HEARTBEAT) && !mmd_heartbeat) {
            mmd_heartbeat = &rec->beats;
        }
        if (wfd)
            *wfd = up[1];
        if (rfd)
            *rfd = down[0];
        return 0;
    }
    close(up[1]);
    close_fd(&down[0]);
    w->fd = up[0];
    w->tofd = down[1];
    w->quiet_since = mmd_now();
    return w->pid;
fail:
    close_fd(&up[0]);
    close_fd(&up[1]);
    close_fd(&down[0]);
    close_fd(&down[1]);
    if (w->own_rec)
        mmd_shared_free(rec, sizeof *rec);
    w->rec = NULL;
    w->own_rec = 0;
    w->pid = -1;
    return -1;
}

_Noreturn void mmd_watch_return(struct mmd_watch_rec *rec)
{
    fflush(NULL);
    atomic_store(&rec->returned, 1);
    _exit(0);
}

int mmd_watch_poll_ms(double timeout)
{
    int ms = (int)(timeout * 100.0);

    if (timeout <= 0)
        return 200;
    return ms > 200 ? 200 : ms < 10 ? 10 : ms;
}

void mmd_watch_kill(struct mmd_watch *w)
{
    if (w->pid > 0)
        kill(w->pid, SIGKILL);
}

/* The worker's CPU time, s, or -1 where it cannot be read. */
static double worker_cpu(pid_t pid)
{
    clockid_t id;
    struct timespec ts;

    if (clock_getcpuclockid(pid, &id) != 0 || clock_gettime(id, &ts) != 0)
        return -1.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Past an adaptive timeout (w->firm > timeout): is the quiet worker
 * burning CPU, as a model in an endless loop does?  It is watched for
 * half the timeout (at least 50 ms) from when the timeout ran out; a
 * worker that got at least a fifth of that window's CPU time is hung. */
static int burning(struct mmd_watch *w, double timeout, double now)
{
    double cpu, window = timeout > 0.1 ? 0.5 * timeout : 0.05;

    if (w->probe_at <= 0.0) {
        w->probe_at = now;
        w->probe_cpu = worker_cpu(w->pid);
        return w->probe_cpu < 0.0;   /* unreadable: the timeout is firm */
    }
    if (now - w->probe_at < window)
        return 0;
    cpu = worker_cpu(w->pid);
    if (cpu < 0.0)
        return 1;
    if (cpu - w->probe_cpu >= 0.2 * (now - w->probe_at))
        return 1;
    /* not burning: look again over the next window */
    w->probe_at = now;
    w->probe_cpu = cpu;
    return 0;
}

/* Progress is a model call entered or returned; the clock runs only while
 * a call is running. */
static void check_quiet(struct mmd_watch *w, double timeout, double now)
{
    const struct mmd_watch_rec *r = w->rec;
    unsigned long beats = atomic_load_explicit(&r->beats,
                                               memory_order_relaxed);
    unsigned long c = atomic_load_explicit(&r->call.calls,
                                           memory_order_relaxed) + beats;
    int running = atomic_load_explicit(&r->call.inside,
                                       memory_order_relaxed) || (beats & 1);

    if (c != w->seen || !running) {
        w->seen = c;
        w->quiet_since = now;
        w->probe_at = 0.0;
    } else if (timeout > 0 && now - w->quiet_since > timeout &&
               (w->firm <= timeout || now - w->quiet_since > w->firm ||
                burning(w, timeout, now))) {
        w->hung = 1;
        mmd_watch_kill(w);
    }
}

int mmd_watch_poll(struct mmd_watch *w, int n, int ms, double timeout)
{
    struct pollfd p[MMD_WATCH_MAX + 1];
    int map[MMD_WATCH_MAX], m = 0, rc;
    double now;

    for (int k = 0; k < n; k++) {
        w[k].ready = 0;
        if (w[k].pid > 0 && m < MMD_WATCH_MAX) {
            p[m].fd = w[k].fd;
            p[m].events = POLLIN;
            p[m].revents = 0;
            map[m++] = k;
        }
    }
    p[m].fd = mmd_interrupt_fd();
    p[m].events = POLLIN;
    p[m].revents = 0;
    rc = poll(p, (nfds_t)m + (p[m].fd >= 0), ms);
    if (rc < 0 && errno != EINTR)
        return -1;
    for (int q = 0; q < m && rc > 0; q++)
        w[map[q]].ready = (p[q].revents & (POLLIN | POLLHUP | POLLERR)) != 0;
    now = mmd_now();
    for (int q = 0; q < m; q++)
        if (!w[map[q]].hung)
            check_quiet(&w[map[q]], timeout, now);
    return 0;
}

enum mmd_watch_end mmd_watch_wait(struct mmd_watch *w, double timeout)
{
    int ms = mmd_watch_poll_ms(timeout);

    while (w->pid > 0) {
        char buf[64];
        ssize_t got;
        if (mmd_watch_poll(w, 1, ms, timeout) < 0) {
            mmd_watch_kill(w);   /* it could no longer be watched */
            break;
        }
        if (mmd_interrupted()) {
            w->interrupted = 1;
            mmd_watch_kill(w);
            break;
        }
        if (!w->ready)
            continue;
        got = read(w->fd, buf, sizeof buf);
        if (got == 0 || (got < 0 && errno != EINTR && errno != EAGAIN))
            break;   /* end of file: the worker is gone */
    }
    return mmd_watch_reap(w);
}

enum mmd_watch_end mmd_watch_reap(struct mmd_watch *w)
{
    int st = 0;

    if (w->pid <= 0)
        return w->end;
    while (waitpid(w->pid, &st, 0) < 0 && errno == EINTR)
        ;
    w->wstatus = st;
    w->pid = -1;
    close_fd(&w->fd);
    close_fd(&w->tofd);
    if (__atomic_load_n(&w->rec->nomem, __ATOMIC_RELAXED))
        mmd_nomem_mark();
    if (atomic_load(&w->rec->returned) && !w->hung)
        w->end = MMD_WATCH_RETURNED;
    else if ((w->interrupted || mmd_interrupted()) && !w->hung)
        w->end = MMD_WATCH_INTERRUPTED;
    else if (w->hung)
        w->end = MMD_WATCH_HUNG;
    else if (WIFSIGNALED(st))
        w->end = MMD_WATCH_CRASHED;
    else
        w->end = MMD_WATCH_EXITED;
    if (w->own_rec) {
        mmd_shared_free(w->rec, sizeof *w->rec);
        w->rec = NULL;
        w->own_rec = 0;
    }
    return w->end;
}

enum mmd_point_status mmd_watch_status(const struct mmd_watch *w)
{
    return mmd_death_status(w->wstatus, w->hung);
}

const char *mmd_watch_how(const struct mmd_watch *w)
{
    switch (w->end) {
    case MMD_WATCH_RETURNED: return "returned";
    case MMD_WATCH_INTERRUPTED: return "interrupted";
    default: return mmd_point_status_name(mmd_watch_status(w));
    }
}

/* ---- one call in a watched worker ---- */

struct run_box {
    struct mmd_watch_rec rec;
    int rc;
};

int mmd_watch_run(double timeout, struct mmd_call_rec *rec,
                  int (*fn)(void *ctx), void *ctx, int *fn_rc, int *nomem,
                  char *buf, size_t len)
{
    struct run_box *box = mmd_shared_alloc(sizeof *box);
    struct mmd_watch w;
    pid_t pid;
    int rc = -1;

    if (nomem)
        *nomem = 0;
    if (!box) {
        mmd_errf(buf, len, "cannot start a worker: %s", strerror(errno));
        return -1;
    }
    pid = mmd_watch_fork(&w, &box->rec, MMD_WATCH_HEARTBEAT, NULL, NULL, buf,
                         len);
    if (pid < 0) {
        mmd_shared_free(box, sizeof *box);
        return -1;
    }
    if (pid == 0) {
        box->rc = fn(ctx);
        mmd_watch_return(&box->rec);
    }
    if (mmd_watch_wait(&w, timeout) == MMD_WATCH_RETURNED) {
        *fn_rc = box->rc;
        rc = 0;
    } else {
        snprintf(buf, len, "%s", mmd_watch_how(&w));
    }
    if (nomem)
        *nomem = box->rec.nomem;
    if (rec) {
        atomic_store(&rec->call, atomic_load(&box->rec.call.call));
        atomic_store(&rec->inside, atomic_load(&box->rec.call.inside));
        atomic_store(&rec->calls, atomic_load(&box->rec.call.calls));
        atomic_store(&rec->exit_status,
                     atomic_load(&box->rec.call.exit_status));
    }
    mmd_shared_free(box, sizeof *box);
    return rc;
}
