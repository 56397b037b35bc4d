/*
 * isolate.h -- keeping a misbehaving model from costing more than its own
 * work: which model call is running (for the messages), worker processes
 * that hold nothing the parent needs, how a worker's end is told, and the
 * run's interrupt (SIGINT, SIGTERM).
 *
 * A model runs either in the host process (--isolate off: threads, for
 * debugging under gdb) or in forked worker processes (--isolate process,
 * the default).  A worker writes its results straight into memory shared
 * with the parent (mmap MAP_SHARED | MAP_ANONYMOUS before the fork), and a
 * small record of what it is doing now: which point, which model call,
 * and a counter of model calls the parent watches for progress.  When a
 * worker dies -- a signal (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, a
 * stack overflow), exit() inside the model, or killed by the parent after
 * no model call returned for the point timeout -- the parent reads that
 * record, charges the point in flight, and starts a replacement.
 */
#ifndef MMD_ISOLATE_H
#define MMD_ISOLATE_H

#include <signal.h>
#include <stdatomic.h>
#include <stddef.h>
#include <sys/types.h>

#include "base/proc.h"
#include "core/point_status.h"

enum mmd_isolate { MMD_ISOLATE_PROCESS = 0, MMD_ISOLATE_OFF = 1 };

/* Default --point-timeout, s: a worker is killed when none of its model
 * calls returned for this long.  The slowest whole point of the shipped
 * models on the paper grid (14-DOF, dynamic: 250 evaluations) took about
 * 11 ms on the loaded 2-core development machine, and a single call is a
 * small part of that; ten seconds leave three orders of magnitude for
 * slow machines and sanitizer builds. */
#define MMD_POINT_TIMEOUT_DEFAULT 10.0

/* Model calls, for the messages. */
enum mmd_call {
    MMD_CALL_HOST = 0, /* none: the host's own code */
    MMD_CALL_LOAD,     /* dlopen and mmd_model_get */
    MMD_CALL_CREATE,
    MMD_CALL_SET_PARAM,
    MMD_CALL_GET_PARAM,
    MMD_CALL_SETUP,
    MMD_CALL_GET_CONSTANTS,
    MMD_CALL_INITIAL_STATE,
    MMD_CALL_VELOCITIES,
    MMD_CALL_DERIVATIVES,
    MMD_CALL_OUTPUTS,
    MMD_CALL_DESTROY,
    MMD_CALL_COUNT
};
extern const char *const mmd_call_names[MMD_CALL_COUNT];

/* What a thread or worker is calling now.  `calls` counts model calls
 * made; the parent sees progress when it moves. */
struct mmd_call_rec {
    atomic_int call;        /* enum mmd_call: the last model call entered */
    atomic_int inside;      /* 1 while that call has not returned         */
    atomic_ulong calls;
    atomic_int exit_status; /* exit()'s argument when a model called it */
};

/* The record this thread reports into, or NULL. */
extern _Thread_local struct mmd_call_rec *mmd_call_now;

/* Model calls made anywhere in this process and the workers it forks, in
 * memory the outermost mmd_isolated_run() watches, or NULL: the watcher
 * sees progress however the work inside is laid out (threads with call
 * records of their own, worker processes of their own).  It moves on
 * entry and on return, so it is odd while a call runs: the watcher
 * counts quiet time only then, and a long stretch of the host's own work
 * (writing a big grid's mmd.csv) is never a hang.  That holds while one
 * caller at a time calls the model, as in the work it watches (a study's
 * case on one thread, plugin info, a manoeuvre). */
extern atomic_ulong *mmd_heartbeat;

static inline void mmd_heartbeat_tick(void)
{
    if (mmd_heartbeat)
        atomic_store_explicit(
            mmd_heartbeat,
            atomic_load_explicit(mmd_heartbeat, memory_order_relaxed) + 1,
            memory_order_relaxed);
}

/* Before a model call; mmd_call_done() after it returned. */
static inline void mmd_call_enter(int call)
{
    struct mmd_call_rec *r = mmd_call_now;

    if (r) {
        atomic_store_explicit(&r->call, call, memory_order_relaxed);
        atomic_store_explicit(&r->inside, 1, memory_order_relaxed);
        /* one writer: a plain increment, no locked instruction */
        atomic_store_explicit(
            &r->calls,
            atomic_load_explicit(&r->calls, memory_order_relaxed) + 1,
            memory_order_relaxed);
    }
    mmd_heartbeat_tick();
}

static inline void mmd_call_done(void)
{
    struct mmd_call_rec *r = mmd_call_now;

    if (r)
        atomic_store_explicit(&r->inside, 0, memory_order_relaxed);
    mmd_heartbeat_tick();
}

/* "in derivatives" while the call runs, "after outputs" once it returned
 * (a fault found later, e.g. a heap the model damaged). */
void mmd_call_where(const struct mmd_call_rec *r, char *buf, size_t len);

/* Output buffers for outputs(): n doubles followed by a guard the model
 * must leave alone (a model that writes past its outputs would otherwise
 * damage the host's heap unseen).  NULL when out of memory; free() it. */
double *mmd_outputs_alloc(size_t n);
/* 1 if the guard behind y[n] is intact; 0 if the model wrote into it
 * (the guard is then restored for the next call). */
int mmd_outputs_intact(double *y, size_t n);

/* In a fresh worker (after mmd_worker_fork): no core files, leaves SIGINT
 * and SIGTERM to the parent, and turns an exit() of the model into an
 * immediate _exit() that records the status in rec (so no stdio buffer or
 * atexit handler inherited from the parent runs twice). */
void mmd_worker_init(struct mmd_call_rec *rec);

/* The status a worker's death gives the point it was on: crashed:SIG...,
 * exited:N or hung (killed for no progress). */
enum mmd_point_status mmd_death_status(int wstatus, int timed_out);

/* ---- The model's setup in this process ---- */

/* From mmd_setup_guard_begin() to _end(), the model's load and setup run
 * in this process (before any worker exists, so nothing is lost if they
 * fail) under a guard: a crash (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT,
 * a stack overflow), an exit() or a hang (no return for `timeout` s) ends
 * the process at once with the line
 *   mmd: error: model M: crashed:SIGSEGV in setup while being set up
 * and exit code 3 (MMD_EXIT_PLUGIN) if it died loading the plugin, else 4
 * (MMD_EXIT_MODEL); SIGINT or SIGTERM ends it the same way ("interrupted",
 * exit 130 or 143), as there is nothing to save yet.  It costs nothing; a trial setup in a worker first
 * cost ~6 ms of every run.  A process that must live on (a study's case)
 * tries the setup in a worker instead (run.h: setup_trial). */
void mmd_setup_guard_begin(const char *model, double timeout);
void mmd_setup_guard_end(void);

/* ---- One isolated call (plugin info/list, maneuvers) ---- */

/* Run fn(ctx) in a forked worker with rec as its call record; what fn
 * must hand back it writes into memory from mmd_shared_alloc().  Waits
 * for it, killing it when a model call (in it, its threads or its own
 * workers: mmd_heartbeat) has not returned for `timeout` s (<= 0: no
 * limit) or on the run's interrupt.  Returns 0 if fn returned (its
 * return value in *fn_rc), else -1 with the death's status in buf
 * ("crashed:SIGSEGV", "exited:0", "hung", "interrupted"); rec->call
 * then tells the call it died in.  With isolate == MMD_ISOLATE_OFF, calls
 * fn in this process. */
int mmd_isolated_run(int isolate, double timeout, struct mmd_call_rec *rec,
                     int (*fn)(void *ctx), void *ctx, int *fn_rc, char *buf,
                     size_t len);

#endif
