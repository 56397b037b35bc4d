/*
 * watch.h -- one watched worker: a forked process doing some of the
 * model's work, the record it shares with its parent, and the parent
 * waiting for it, killing it when it is quiet, telling how it ended and
 * taking over its out-of-memory mark.  Every worker the host forks for a
 * model is watched this way: a sweep's pool, an isolated call (plugin
 * info, a manoeuvre, a study's case, the dedicated solves), plugin check.
 *
 * Quiet: a model call has been running and has not returned for
 * `timeout` s.  The worker's call record tells its own calls; with
 * MMD_WATCH_HEARTBEAT the heartbeat (mmd_heartbeat, call.h) tells the
 * calls of its threads and of the workers it forks as well.  The host's
 * own work between model calls (a solver's steps, an analysis, writing a
 * big grid's files) is never quiet, however long it takes.
 *
 * A worker that ran out of memory (mmd_nomem_mark, base/log.h) leaves its
 * mark in the record; reaping it marks this process too, so the run exits
 * MMD_EXIT_NOMEM as if it had happened here.
 */
#ifndef MMD_WATCH_H
#define MMD_WATCH_H

#include <stdatomic.h>
#include <stddef.h>
#include <sys/types.h>

#include "core/point_status.h"
#include "model/call.h"

/* Most workers one mmd_watch_poll() waits for. */
#define MMD_WATCH_MAX 256

/* What a watched worker shares with its parent (in shared memory, made
 * before the fork). */
struct mmd_watch_rec {
    struct mmd_call_rec call;  /* the worker's own model calls          */
    atomic_ulong beats;        /* mmd_heartbeat, if the worker holds it */
    atomic_int returned;       /* mmd_watch_return(): its work is done   */
    int nomem;                 /* it ran out of memory                   */
};

/* How a worker ended. */
enum mmd_watch_end {
    MMD_WATCH_LIVE = 0,     /* not reaped yet                         */
    MMD_WATCH_RETURNED,     /* its work came to its end               */
    MMD_WATCH_CRASHED,      /* a signal: crashed:SIG...               */
    MMD_WATCH_EXITED,       /* it ended before its work did: exited:N */
    MMD_WATCH_HUNG,         /* killed for being quiet                 */
    MMD_WATCH_INTERRUPTED   /* the run's interrupt came first         */
};

/* The parent's side of one worker. */
struct mmd_watch {
    pid_t pid;              /* > 0 while the worker is not reaped       */
    int fd;                 /* from the worker: its words (bytes it
                               writes); end of file once it is gone     */
    int tofd;               /* to the worker (MMD_WATCH_TALK), or -1    */
    struct mmd_watch_rec *rec;
    int ready;              /* mmd_watch_poll(): fd readable or closed  */
    int hung;               /* killed for being quiet                   */
    int interrupted;        /* killed for the run's interrupt           */
    int wstatus;            /* waitpid()'s, once reaped                 */
    enum mmd_watch_end end; /* once reaped                              */
    int own_rec;            /* rec is the watch's own                   */
    unsigned long seen;
    double quiet_since;
    /* The firm timeout, s, when the one given to mmd_watch_poll() is an
     * adaptive guess shorter than it (solve/pool.c): past the guess a
     * quiet worker is a hang only if it is burning CPU in that call (an
     * endless loop); one waiting (on a file, a tool it talks to) or
     * waiting for a core on a busy machine is given the firm timeout.
     * 0: the timeout given is firm. */
    double firm;
    double probe_at;        /* when the guess ran out, 0: not yet       */
    double probe_cpu;       /* the worker's CPU time then, s            */
};

enum {
    /* A pipe from the parent to the worker as well (w->tofd). */
    MMD_WATCH_TALK = 1,
    /* The worker holds mmd_heartbeat unless an outer worker does: the
     * calls of its threads and its own workers count as its progress. */
    MMD_WATCH_HEARTBEAT = 2,
    /* The worker's work is one model call from its start (work that calls
     * the model directly, its calls not recorded one by one): quiet for
     * `timeout` s since the last recorded call, or since the start. */
    MMD_WATCH_ONE_CALL = 4
};

/* Fork a worker reporting into rec (shared memory; NULL: the watch makes
 * one of its own, freed by mmd_watch_reap, which then sets w->rec to
 * NULL).  Returns as fork() does: the worker's pid in the parent, 0 in
 * the worker -- set up by mmd_worker_init(), its end of the pipe to the
 * parent in *wfd and (with MMD_WATCH_TALK) of the pipe from it in *rfd,
 * either may be NULL -- or -1 with a message in err. */
pid_t mmd_watch_fork(struct mmd_watch *w, struct mmd_watch_rec *rec,
                     int flags, int *wfd, int *rfd, char *err,
                     size_t errlen);

/* In the worker, its work done: marks it returned and ends the worker
 * (stdio flushed, none of the parent's exit handlers run). */
_Noreturn void mmd_watch_return(struct mmd_watch_rec *rec);

/* How long one wait of a watcher lasts, ms: a tenth of the timeout,
 * 10..200 ms (200 ms without a timeout), so a hang is seen within about
 * 1.1 timeouts. */
int mmd_watch_poll_ms(double timeout);

/* Wait up to ms for the pipes of the n workers in w (those with pid > 0)
 * and the run's interrupt, then kill every one that has been quiet for
 * more than `timeout` s (<= 0: never).  Sets each worker's ready.
 * Returns 0, or -1 if poll() failed (errno). */
int mmd_watch_poll(struct mmd_watch *w, int n, int ms, double timeout);

/* Wait for one worker to end (its words are read and dropped), killing it
 * when quiet for `timeout` s (<= 0: never) or on the run's interrupt; then
 * reap it.  Returns w->end. */
enum mmd_watch_end mmd_watch_wait(struct mmd_watch *w, double timeout);

/* Kill the worker now (SIGKILL); mmd_watch_reap() still has to follow. */
void mmd_watch_kill(struct mmd_watch *w);

/* Wait for the worker's death, close the pipes and say how it ended
 * (w->end, w->wstatus); its out-of-memory mark becomes this process's. */
enum mmd_watch_end mmd_watch_reap(struct mmd_watch *w);

/* The status the end gives a point: crashed:SIG..., exited:N or hung. */
enum mmd_point_status mmd_watch_status(const struct mmd_watch *w);

/* The end in words: "returned", "interrupted", else mmd_watch_status()'s
 * name ("crashed:SIGSEGV", "exited:0", "hung"). */
const char *mmd_watch_how(const struct mmd_watch *w);

/* fn(ctx) in a watched worker (MMD_WATCH_HEARTBEAT) with rec as its call
 * record, as mmd_isolated_run() with --isolate process; *nomem (if not
 * NULL): 1 if the worker ran out of memory (this process is marked too). */
int mmd_watch_run(double timeout, struct mmd_call_rec *rec,
                  int (*fn)(void *ctx), void *ctx, int *fn_rc, int *nomem,
                  char *buf, size_t len);

/* In a fresh worker (after mmd_worker_fork): no core files, leaves SIGINT
 * and SIGTERM to the parent, and turns an exit() of the model into an
 * immediate _exit() that records the status in rec (so no stdio buffer or
 * atexit handler inherited from the parent runs twice). */
void mmd_worker_init(struct mmd_call_rec *rec);

/* The status a worker's death gives the point it was on: crashed:SIG...,
 * exited:N or hung (killed for no progress). */
enum mmd_point_status mmd_death_status(int wstatus, int timed_out);

/* The status of a death by signal sig (crashed:SIGSEGV, ...), and of an
 * exit() with code (exited:0, exited:1, exited:N). */
enum mmd_point_status mmd_signal_status(int sig);
enum mmd_point_status mmd_exit_status(int code);

#endif
