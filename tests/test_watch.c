/*
 * test_watch.c -- the watched worker (model/watch.h) as its callers see
 * it: mmd_isolated_run() and a sweep's pool of worker processes.  How a
 * worker ended is told (returned, crashed, exited, hung), quiet is only a
 * model call that has not returned (never the host's own work, however
 * long), and a worker's out-of-memory mark reaches the parent, which then
 * exits MMD_EXIT_NOMEM (main.c) -- also when the worker dies after it.
 *
 * The sweep runs on a stand-in solver (no model): each point "calls the
 * model" once (mmd_call_enter/done) and converges at once, except where a
 * test makes it misbehave.  Each Criterion test runs in a process of its
 * own, so the out-of-memory mark of one test is not seen by another.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "base/log.h"
#include "core/diagram.h"
#include "core/point_status.h"
#include "model/isolate.h"
#include "model/watch.h"
#include "solve/sweep.h"

TestSuite(watch, .timeout = 60);

static void pause_s(double s)
{
    struct timespec t = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};

    while (nanosleep(&t, &t) < 0)
        ;
}

/* ---- mmd_isolated_run ---- */

enum job { J_RETURN, J_NOMEM, J_NOMEM_THEN_CRASH, J_CRASH, J_EXIT, J_HANG,
           J_HOST_WORK };

static int job_run(void *ctx)
{
    switch (*(const enum job *)ctx) {
    case J_NOMEM:
        mmd_nomem_mark();
        break;
    case J_NOMEM_THEN_CRASH:
        mmd_nomem_mark();
        raise(SIGSEGV);
        break;
    case J_CRASH:
        raise(SIGSEGV);
        break;
    case J_EXIT:
        exit(3);
    case J_HANG:   /* a model call that does not return */
        mmd_call_enter(MMD_CALL_DERIVATIVES);
        for (;;)
            pause_s(1.0);
    case J_HOST_WORK:   /* long, but outside any model call */
        mmd_call_enter(MMD_CALL_DERIVATIVES);
        mmd_call_done();
        pause_s(1.0);
        break;
    default:
        break;
    }
    return 42;
}

/* The job in a worker with a 0.3 s timeout: mmd_isolated_run's result,
 * fn's return value in *fn_rc and how it died in how. */
static int isolated(enum job j, int *fn_rc, char *how, size_t len)
{
    struct mmd_call_rec rec = {0};

    *fn_rc = -1;
    how[0] = '\0';
    return mmd_isolated_run(MMD_ISOLATE_PROCESS, 0.3, &rec, job_run, &j,
                            fn_rc, how, len);
}

Test(watch, isolated_run_returns_and_marks_nothing)
{
    char how[64];
    int fn_rc;

    cr_assert_eq(isolated(J_RETURN, &fn_rc, how, sizeof how), 0, "%s", how);
    cr_expect_eq(fn_rc, 42);
    cr_expect_eq(mmd_nomem_seen(), 0);
}

Test(watch, out_of_memory_in_an_isolated_worker_reaches_the_parent)
{
    char how[64];
    int fn_rc;

    cr_assert_eq(mmd_nomem_seen(), 0);
    cr_assert_eq(isolated(J_NOMEM, &fn_rc, how, sizeof how), 0, "%s", how);
    cr_expect_eq(fn_rc, 42);
    cr_expect_eq(mmd_nomem_seen(), 1, "the worker's out-of-memory mark was "
                 "lost with it: the run would exit 0");
}

Test(watch, out_of_memory_mark_outlives_the_worker)
{
    char how[64];
    int fn_rc;

    cr_assert_eq(isolated(J_NOMEM_THEN_CRASH, &fn_rc, how, sizeof how), -1);
    cr_expect_str_eq(how, "crashed:SIGSEGV");
    cr_expect_eq(mmd_nomem_seen(), 1);
}

Test(watch, isolated_run_tells_how_the_worker_died)
{
    char how[64];
    int fn_rc;

    cr_expect_eq(isolated(J_CRASH, &fn_rc, how, sizeof how), -1);
    cr_expect_str_eq(how, "crashed:SIGSEGV");
    cr_expect_eq(isolated(J_EXIT, &fn_rc, how, sizeof how), -1);
    cr_expect_str_eq(how, mmd_point_status_name(MMD_POINT_EXITED_OTHER));
    cr_expect_eq(isolated(J_HANG, &fn_rc, how, sizeof how), -1);
    cr_expect_str_eq(how, "hung");
    cr_expect_eq(mmd_nomem_seen(), 0);
}

Test(watch, host_work_is_never_quiet)
{
    char how[64];
    int fn_rc;

    cr_expect_eq(isolated(J_HOST_WORK, &fn_rc, how, sizeof how), 0,
                 "1 s of the host's own work with a 0.3 s timeout: %s", how);
    cr_expect_eq(fn_rc, 42);
}

/* ---- a sweep's pool ---- */

#define N_STEER 3
#define N_BETA 7

/* What the point at (steer index 2, beta index 6) does. */
static enum job odd_point = J_RETURN;

static int stub_guess(void *ctx, const struct mmd_op *op,
                      const struct mmd_point *near, double *X)
{
    (void)ctx;
    (void)near;
    X[0] = op->beta;
    return 0;
}

static void stub_forget(void *ctx)
{
    (void)ctx;
}

static int stub_solve(void *ctx, const struct mmd_op *op, double *X,
                      struct mmd_point *pt)
{
    int odd = fabs(op->steer - 0.02) < 1e-9 && fabs(op->beta - 0.04) < 1e-9;

    (void)ctx;
    if (odd && odd_point == J_HOST_WORK)
        pause_s(1.0);
    mmd_call_enter(MMD_CALL_DERIVATIVES);
    if (odd && odd_point == J_HANG)
        for (;;)
            pause_s(1.0);
    if (odd && (odd_point == J_NOMEM || odd_point == J_NOMEM_THEN_CRASH))
        mmd_nomem_mark();
    if (odd && (odd_point == J_CRASH || odd_point == J_NOMEM_THEN_CRASH))
        raise(SIGSEGV);
    mmd_call_done();
    X[0] = op->beta;
    pt->converged = 1;
    pt->status = MMD_POINT_OK;
    pt->rhs_evals = 1;
    pt->y[0] = op->beta;
    return 0;
}

static int stub_factory(struct mmd_instance *mi,
                        const struct mmd_solver_config *cfg,
                        struct mmd_point_solver *s, char *err, size_t errlen)
{
    (void)mi;
    (void)cfg;
    (void)err;
    (void)errlen;
    memset(s, 0, sizeof *s);
    s->n = 1;
    s->history = 1;
    s->guess = stub_guess;
    s->forget = stub_forget;
    s->solve = stub_solve;
    return 0;
}

/* A 3 x 7 grid (steer 0, 0.01, 0.02; beta -0.02..0.04) on two worker
 * processes, the odd point doing `what`, the point timeout 0.3 s; the
 * odd point's status. */
static enum mmd_point_status sweep(enum job what, struct mmd_sweep_stats *st)
{
    struct mmd_diagram d;
    struct mmd_instance mi[2];
    struct mmd_solver_config cfg;
    struct mmd_sweep_opts o;
    enum mmd_point_status odd;
    char err[256];

    odd_point = what;
    memset(&d, 0, sizeof d);
    memset(mi, 0, sizeof mi);
    memset(&cfg, 0, sizeof cfg);
    memset(&o, 0, sizeof o);
    cr_assert_eq(mmd_diagram_alloc(&d, N_STEER, N_BETA, 1), 0);
    snprintf(d.model, sizeof d.model, "stub");
    for (size_t i = 0; i < N_STEER; i++)
        d.steer[i] = 0.01 * (double)i;
    for (size_t j = 0; j < N_BETA; j++)
        d.beta[j] = 0.01 * (double)j - 0.02;
    cfg.speed = d.speed = 20.0;
    o.isolate = MMD_ISOLATE_PROCESS;
    o.point_timeout = 0.3;
    o.quiet = 1;
    cr_assert_eq(mmd_sweep_run(&d, mi, 2, stub_factory, &cfg, NULL, &o, st,
                               err, sizeof err), 0, "%s", err);
    for (size_t p = 0; p < N_STEER * N_BETA; p++)
        if (p != 2 * N_BETA + 6)
            cr_expect(d.pt[p].converged, "point %zu lost: %s", p,
                      mmd_point_status_name(d.pt[p].status));
    odd = d.pt[2 * N_BETA + 6].status;
    mmd_diagram_free(&d);
    return odd;
}

Test(watch, sweep_workers_mark_nothing_by_themselves)
{
    struct mmd_sweep_stats st;

    cr_expect_eq(sweep(J_RETURN, &st), MMD_POINT_OK);
    cr_expect_eq(st.converged, (size_t)(N_STEER * N_BETA));
    cr_expect_eq(mmd_nomem_seen(), 0);
}

Test(watch, out_of_memory_in_a_sweep_worker_reaches_the_parent)
{
    struct mmd_sweep_stats st;

    cr_assert_eq(mmd_nomem_seen(), 0);
    cr_expect_eq(sweep(J_NOMEM, &st), MMD_POINT_OK);
    cr_expect_eq(mmd_nomem_seen(), 1, "the sweep worker's out-of-memory "
                 "mark was lost: the run would exit 0");
}

Test(watch, out_of_memory_before_a_sweep_worker_crashed_reaches_the_parent)
{
    struct mmd_sweep_stats st;

    cr_expect_eq(sweep(J_NOMEM_THEN_CRASH, &st), MMD_POINT_CRASHED_SIGSEGV);
    cr_expect_eq(mmd_nomem_seen(), 1);
    cr_expect_eq(st.misconduct, 1);
}

Test(watch, a_call_that_does_not_return_is_hung_in_a_sweep)
{
    struct mmd_sweep_stats st;

    cr_expect_eq(sweep(J_HANG, &st), MMD_POINT_HUNG);
    cr_expect_eq(mmd_nomem_seen(), 0);
}

Test(watch, host_work_in_a_sweep_point_is_never_quiet)
{
    struct mmd_sweep_stats st;

    cr_expect_eq(sweep(J_HOST_WORK, &st), MMD_POINT_OK,
                 "1 s outside any model call with a 0.3 s timeout");
}
