/*
 * isolate.c -- the model's setup under a guard, and one isolated call
 * (see isolate.h); workers themselves are watch.c's.
 */
#include "model/isolate.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include "model/watch.h"

/* ---- the model's setup in this process ---- */

#define GUARD_STACK (64 * 1024)   /* for the handler after a stack overflow */

/* SIGINT and SIGTERM too: nothing is computed yet, so the run ends at
 * once, even where the model waits in a restarted call (open() of a FIFO
 * the user named, which SA_RESTART of the run's own handler restarts). */
static const int guard_signals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT,
                                    SIGALRM, SIGINT, SIGTERM};
#define N_GUARD_SIGNALS (sizeof guard_signals / sizeof guard_signals[0])

static struct {
    volatile sig_atomic_t on;
    char prefix[1200];          /* "mmd: error: model M: "             */
    struct mmd_call_rec rec;    /* the calls of the setup              */
    struct mmd_call_rec *saved_rec;
    struct sigaction old[N_GUARD_SIGNALS];
    stack_t old_stack;
    int registered;             /* on_exit(guard_exit) done            */
} guard;
static char guard_stack[GUARD_STACK];

static void say(const char *s)
{
    ssize_t w = write(2, s, strlen(s));
    (void)w;
}

/* Async-signal-safe: the line, then the end (exit code `code`, or by
 * the call: 3 loading the plugin, else 4). */
static void guard_die(const char *how, int code)
{
    int c = atomic_load(&guard.rec.call);

    say(guard.prefix);
    say(how);
    if (c > MMD_CALL_HOST && c < MMD_CALL_COUNT) {
        say(atomic_load(&guard.rec.inside) ? " in " : " after ");
        say(mmd_call_names[c]);
    } else {
        say(" in the host, before any model call");
    }
    say(" while being set up\n");
    _exit(code ? code
               : c == MMD_CALL_LOAD ? 3 : 4); /* MMD_EXIT_PLUGIN, _MODEL */
}

static void guard_signal(int sig)
{
    if (sig == SIGINT || sig == SIGTERM)
        guard_die(mmd_point_status_name(MMD_POINT_INTERRUPTED), 128 + sig);
    guard_die(sig == SIGALRM ? mmd_point_status_name(MMD_POINT_HUNG)
                             : mmd_point_status_name(mmd_signal_status(sig)),
              0);
}

static void guard_exit(int status, void *arg)
{
    (void)arg;
    if (guard.on)
        guard_die(mmd_point_status_name(mmd_exit_status(status)), 0);
}

void mmd_setup_guard_begin(const char *model, double timeout)
{
    struct sigaction sa;
    stack_t st = {.ss_sp = guard_stack, .ss_size = GUARD_STACK};
    struct itimerval it = {{0, 0}, {0, 0}};

    snprintf(guard.prefix, sizeof guard.prefix, "mmd: error: model %.1024s: ",
             model);
    memset(&guard.rec, 0, sizeof guard.rec);
    guard.saved_rec = mmd_call_now;
    mmd_call_now = &guard.rec;
    if (sigaltstack(&st, &guard.old_stack) < 0)
        guard.old_stack.ss_flags = SS_DISABLE;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = guard_signal;
    sa.sa_flags = SA_ONSTACK;
    sigemptyset(&sa.sa_mask);
    for (size_t k = 0; k < N_GUARD_SIGNALS; k++)
        sigaction(guard_signals[k], &sa, &guard.old[k]);
    if (!guard.registered)
        guard.registered = on_exit(guard_exit, NULL) == 0;
    it.it_value.tv_sec = (time_t)timeout;
    it.it_value.tv_usec = (suseconds_t)((timeout - (double)(time_t)timeout) * 1e6);
    setitimer(ITIMER_REAL, &it, NULL);
    guard.on = 1;
}

void mmd_setup_guard_end(void)
{
    struct itimerval off = {{0, 0}, {0, 0}};

    if (!guard.on)
        return;
    guard.on = 0;
    setitimer(ITIMER_REAL, &off, NULL);
    for (size_t k = 0; k < N_GUARD_SIGNALS; k++)
        sigaction(guard_signals[k], &guard.old[k], NULL);
    if (!(guard.old_stack.ss_flags & SS_DISABLE))
        sigaltstack(&guard.old_stack, NULL);
    else {
        stack_t none = {.ss_flags = SS_DISABLE};
        sigaltstack(&none, NULL);
    }
    mmd_call_now = guard.saved_rec;
}

/* ---- one isolated call ---- */

int mmd_isolated_run(int isolate, double timeout, struct mmd_call_rec *rec,
                     int (*fn)(void *ctx), void *ctx, int *fn_rc, char *buf,
                     size_t len)
{
    if (isolate == MMD_ISOLATE_OFF) {
        struct mmd_call_rec *saved = mmd_call_now;
        mmd_call_now = rec;
        *fn_rc = fn(ctx);
        mmd_call_now = saved;
        return 0;
    }
    return mmd_watch_run(timeout, rec, fn, ctx, fn_rc, NULL, buf, len);
}
