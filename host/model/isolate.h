/*
 * isolate.h -- keeping a misbehaving model from costing more than its own
 * work: worker processes that hold nothing the parent needs, how a
 * worker's end is told, and the run's interrupt (SIGINT, SIGTERM).  Which
 * model call is running is the call record of call.h.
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
#include "model/call.h"

enum mmd_isolate { MMD_ISOLATE_PROCESS = 0, MMD_ISOLATE_OFF = 1 };

/* Default --point-timeout: MMD_POINT_TIMEOUT_DEFAULT (core/limits.h). */
#include "core/limits.h"

/* ---- The model's setup in this process ---- */

/* From mmd_setup_guard_begin() to _end(), the model's load and setup run
 * in this process (before any worker exists, so nothing is lost if they
 * fail) under a guard: a crash (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT,
 * a stack overflow), an exit() or a hang (no return for `timeout` s) ends
 * the process at once with the line
 *   mmd: error: model M: crashed:SIGSEGV in setup while being set up
 * and exit code 3 (MMD_EXIT_PLUGIN) if it died loading the plugin, else 4
 * (MMD_EXIT_MODEL); SIGINT or SIGTERM ends it the same way ("interrupted",
 * exit 130 or 143), as there is nothing to save yet.  It costs nothing,
 * where a trial setup in a worker costs a fork (docs/performance.md).  A
 * process that must live on (a study's case) tries the setup in a worker
 * instead (run.h: setup_trial). */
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
 * then tells the call it died in.  The worker is a watched one
 * (model/watch.h: mmd_watch_run), so its out-of-memory mark becomes this
 * process's.  With isolate == MMD_ISOLATE_OFF, calls fn in this process. */
int mmd_isolated_run(int isolate, double timeout, struct mmd_call_rec *rec,
                     int (*fn)(void *ctx), void *ctx, int *fn_rc, char *buf,
                     size_t len);

#endif
