/*
 * test_isolate.c -- a misbehaving model costs its own points, not the run.
 *
 * Each fault-injection plugin of tests/plugins/fault_*.c makes one common
 * mistake where |beta| > 5 deg (fault.h).  On a grid whose beta values
 * stay well clear of 5 deg (-7.5..7.5 by 1.5: the transients between
 * neighbours do not reach across), exactly the points with |beta| > 5 deg
 * must be lost, with the status that says what happened, one message per
 * kind naming the model, the call and the first operating point, and the
 * exit code of a model failure; every other point must be the same as
 * the well-behaved linear bicycle's (good.so: the same model without the
 * fault).  Runs go through BUILD/mmd, as a user would run them.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "core/diagram.h"
#include "core/point_status.h"
#include "core/scales.h"
#include "base/progress.h"
#include "model/call.h"
#include "cli.h"

#define TP BUILD_DIR "/tests/plugins/"
#define MMD BUILD_DIR "/mmd"
#define GRID "--steer -2:2:2 --beta -7.5:7.5:1.5"

static char out[1 << 16];

/* Under AddressSanitizer (make san) a fault in a worker would be caught
 * and turned into exit(1) by the sanitizer; the host must see the
 * signal, as it does in a normal build. */
static void no_sanitizer_handlers(void)
{
    setenv("ASAN_OPTIONS", "handle_segv=0:handle_sigbus=0:handle_sigfpe=0:"
           "handle_sigill=0:handle_abort=0", 1);
}

TestSuite(isolate, .init = no_sanitizer_handlers);

/* Run a shell command, both streams into out; returns the exit status. */
static int run(const char *cmd)
{
    int st;

    cr_assert_eq(access(MMD, X_OK), 0, "%s is not built", MMD);
    st = cli_pipe(cmd, 1, out, sizeof out);
    cr_assert(st >= 0, "%s did not exit normally", cmd);
    return st;
}

static void temp_dir(char *dir, size_t len, const char *tag)
{
    snprintf(dir, len, "/tmp/mmd-isolate-%s-XXXXXX", tag);
    cr_assert_not_null(mkdtemp(dir));
}

static void remove_dir(const char *dir)
{
    char cmd[512];

    json_check_dir(dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    cr_assert_eq(system(cmd), 0);
}

/* mmd diagram with the plugin and options into a fresh folder; the exit
 * code, the diagram read back into d. */
static int diagram(const char *plugin, const char *opts, char *dir,
                   size_t dirlen, struct mmd_diagram *d)
{
    char cmd[2048], err[1024];
    int rc;

    temp_dir(dir, dirlen, "run");
    snprintf(cmd, sizeof cmd, "%s diagram --model %s%s.so -o %s --no-plot "
             "-q %s", MMD, TP, plugin, dir, opts);
    rc = run(cmd);
    cr_assert_eq(mmd_diagram_read(d, dir, err, sizeof err), 0, "%s\n%s", err,
                 out);
    return rc;
}

static size_t count(const char *text, const char *what)
{
    size_t n = 0;

    for (const char *p = strstr(text, what); p; p = strstr(p + 1, what))
        n++;
    return n;
}

/* Every point with |beta| > 5 deg has `status`; every other point is the
 * good plugin's within the convergence tolerance (tol_cn = 3e-7; the
 * walks after a failure start from other Jacobians, so not bit for bit). */
static void expect_lost_beyond_5(const struct mmd_diagram *d,
                                 const struct mmd_diagram *good,
                                 const char *status)
{
    size_t lost = 0;

    cr_assert_eq(d->n_steer * d->n_beta, good->n_steer * good->n_beta);
    for (size_t i = 0; i < d->n_steer; i++)
        for (size_t j = 0; j < d->n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            const struct mmd_point *g = mmd_diagram_at(good, i, j);
            if (fabs(d->beta[j]) > 5.0 * MMD_RAD_PER_DEG) {
                cr_expect_str_eq(mmd_point_status_name(p->status), status, "delta %g beta %g",
                                 d->steer[i] / MMD_RAD_PER_DEG, d->beta[j] / MMD_RAD_PER_DEG);
                cr_expect_eq(p->converged, 0);
                lost++;
            } else {
                cr_expect_str_eq(mmd_point_status_name(p->status), "ok", "delta %g beta %g",
                                 d->steer[i] / MMD_RAD_PER_DEG, d->beta[j] / MMD_RAD_PER_DEG);
                cr_expect_lt(fabs(p->cn - g->cn), 1e-6, "delta %g beta %g",
                             d->steer[i] / MMD_RAD_PER_DEG, d->beta[j] / MMD_RAD_PER_DEG);
                cr_expect_lt(fabs(p->ay_g - g->ay_g), 1e-6);
            }
        }
    cr_expect_eq(lost, 12);   /* 3 lines x 4 betas beyond 5 deg */
}

static void good_reference(struct mmd_diagram *good)
{
    char dir[128];

    cr_assert_eq(diagram("good", GRID " -j 2", dir, sizeof dir, good), 0,
                 "%s", out);
    remove_dir(dir);
}

/* One plugin that kills its worker: exit 4, the points beyond 5 deg lost
 * with `status`, one message naming model, call and operating point. */
static void expect_worker_death(const char *plugin, const char *status)
{
    struct mmd_diagram d, good;
    char dir[128], line[256];

    good_reference(&good);
    cr_expect_eq(diagram(plugin, GRID " -j 2", dir, sizeof dir, &d), 4, "%s",
                 out);
    expect_lost_beyond_5(&d, &good, status);
    snprintf(line, sizeof line, "model %s ", plugin);
    cr_expect_eq(count(out, line), 1, "%s", out);
    snprintf(line, sizeof line, "in derivatives (%s) at 12 points, first at "
             "delta -2 deg, beta -7.5 deg, 70.0 km/h", status);
    cr_expect(strstr(out, line), "no '%s' in:\n%s", line, out);
    mmd_diagram_free(&d);
    mmd_diagram_free(&good);
    remove_dir(dir);
}

Test(isolate, null_dereference_costs_its_points)
{
    expect_worker_death("fault_null", "crashed:SIGSEGV");
}

Test(isolate, abort_costs_its_points)
{
    expect_worker_death("fault_abort", "crashed:SIGABRT");
}

Test(isolate, exit_in_the_model_is_never_a_success)
{
    expect_worker_death("fault_exit", "exited:0");
}

Test(isolate, stack_overflow_costs_its_points)
{
    expect_worker_death("fault_stack", "crashed:SIGSEGV");
}

/* An endless loop: killed after --point-timeout without a returning call
 * (status hung),
 * the line goes on.  One delta-line: 4 points beyond 5 deg, each costs the
 * timeout (0.3 s), so the run takes about 1.2 s, not for ever. */
Test(isolate, endless_loop_is_hung, .timeout = 60)
{
    struct mmd_diagram d;
    char dir[128];
    double t0 = mmd_now();
    size_t lost = 0;

    cr_expect_eq(diagram("fault_hang", "--steer 0:0:1 --beta -7.5:7.5:1.5 "
                         "--point-timeout 0.3 -j 2", dir, sizeof dir, &d),
                 4, "%s", out);
    for (size_t j = 0; j < d.n_beta; j++) {
        const struct mmd_point *p = mmd_diagram_at(&d, 0, j);
        int beyond = fabs(d.beta[j]) > 5.0 * MMD_RAD_PER_DEG;
        cr_expect_str_eq(mmd_point_status_name(p->status), beyond ? "hung" : "ok", "beta %g",
                         d.beta[j] / MMD_RAD_PER_DEG);
        lost += (size_t)beyond;
    }
    cr_expect_eq(lost, 4);
    cr_expect(strstr(out, "model fault_hang hung") &&
                  strstr(out, "in derivatives (hung) at 4 points"),
              "%s", out);
    cr_expect_lt(mmd_now() - t0, 20.0);
    mmd_diagram_free(&d);
    remove_dir(dir);
}

/* Hangs in seconds, at default settings (no --point-timeout): a model
 * that hangs wherever |beta| > 5 deg, over the paper's whole sideslip
 * range (-9..9 by 0.1, 80 points beyond 5 deg per side of a line) on
 * three of its delta-lines.  Each side costs at most three timeouts (a
 * hang defers the rest of the side, a second in a row gives it up from
 * there, a last try comes from its far end), each about 0.2 s (the
 * adaptive timeout: 50 times the slowest point, at least 0.2 s), so the
 * run takes seconds where the fixed 10 s timeout and eight failures per
 * side took 8 minutes.  Every point inside 5 deg converges; every point
 * beyond it says why it has no values (hung or abandoned), and has none. */
Test(isolate, hangs_cost_seconds_at_default_settings, .timeout = 120)
{
    struct mmd_diagram d;
    char dir[128];
    double t0 = mmd_now(), took;
    size_t hung = 0, abandoned = 0;

    diagram("fault_hang", "--handwheel -320:320:320 --beta -9:9:0.1 -j 2",
            dir, sizeof dir, &d);
    took = mmd_now() - t0;
    cr_assert_eq(d.n_steer, 3);
    for (size_t i = 0; i < d.n_steer; i++)
        for (size_t j = 0; j < d.n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(&d, i, j);
            double b = fabs(d.beta[j]) / MMD_RAD_PER_DEG;
            if (b < 5.0 - 1e-9) {
                cr_expect(p->converged, "delta %g beta %g: %s",
                          d.steer[i] / MMD_RAD_PER_DEG, d.beta[j] /
                          MMD_RAD_PER_DEG, mmd_point_status_name(p->status));
            } else if (b > 5.0 + 1e-9) {
                cr_expect(!p->converged && (p->status == MMD_POINT_HUNG ||
                                            p->status == MMD_POINT_ABANDONED),
                          "beta %g: %s", d.beta[j] / MMD_RAD_PER_DEG,
                          mmd_point_status_name(p->status));
                cr_expect(isnan(p->ay_g) && isnan(p->cn),
                          "beta %g: values %g %g", d.beta[j] / MMD_RAD_PER_DEG,
                          p->ay_g, p->cn);
            }
            hung += p->status == MMD_POINT_HUNG;
            abandoned += p->status == MMD_POINT_ABANDONED;
        }
    /* at most three per side, the point at exactly 5 deg included */
    cr_expect(hung >= 6 && hung <= 3 * 2 * d.n_steer, "%zu hung", hung);
    cr_expect_gt(abandoned, 0);
    cr_expect(strstr(out, "model fault_hang hung"), "%s", out);
    cr_expect_lt(took, 30.0, "%.1f s", took);
    mmd_diagram_free(&d);
    remove_dir(dir);
}

/* No wait on a model's helper program: spawn_helper starts `sleep 6` in
 * every worker (and leaves it running), which would hold the worker's
 * pipe to mmd open -- and mmd waiting for its end of file -- had the
 * pipe not been closed on exec.  The run, dedicated solves included,
 * takes well under the helper's 6 s. */
Test(isolate, a_models_helper_program_holds_no_worker_pipe, .timeout = 60)
{
    struct mmd_diagram d;
    char dir[128];
    double t0 = mmd_now(), took;

    cr_expect_eq(diagram("spawn_helper", "--steer -2:2:1 --beta -4:4:1 -j 2",
                         dir, sizeof dir, &d), 0, "%s", out);
    took = mmd_now() - t0;
    cr_expect_lt(took, 4.0, "%.2f s: waited for the helper", took);
    mmd_diagram_free(&d);
    remove_dir(dir);
}

/* The adaptive point timeout follows wall time where a model waits:
 * slow_start's first call in each process waits 0.4 s (its points' CPU
 * time is a millisecond), and it aborts beyond 5 deg, so replaced
 * workers wait again on their first call.  None of those waits is a
 * hang: the points beyond 5 deg crashed, every other converged. */
Test(isolate, a_model_that_waits_is_not_hung_by_the_adaptive_timeout,
     .timeout = 60)
{
    struct mmd_diagram d;
    char dir[128];

    cr_expect_eq(diagram("slow_start", "--steer 0:0:1 --beta -7.5:7.5:1.5 "
                         "-j 2", dir, sizeof dir, &d), 4, "%s", out);
    for (size_t j = 0; j < d.n_beta; j++) {
        const struct mmd_point *p = mmd_diagram_at(&d, 0, j);
        int beyond = fabs(d.beta[j]) > 5.0 * MMD_RAD_PER_DEG;
        cr_expect_str_eq(mmd_point_status_name(p->status),
                         beyond ? "crashed:SIGABRT" : "ok", "beta %g",
                         d.beta[j] / MMD_RAD_PER_DEG);
    }
    mmd_diagram_free(&d);
    remove_dir(dir);
}

/* Past the adaptive point timeout a quiet worker is a hang only if it
 * burns CPU (an endless loop): slow_wait waits 0.6 s, asleep, once in
 * each worker, beyond 3 deg, after the points before set the adaptive
 * timeout to its 0.2 s floor.  A wait is not a hang, and on a busy
 * machine a worker waiting for a core is not one either: every point
 * converges, in one worker each (no worker was replaced). */
Test(isolate, a_wait_past_the_adaptive_timeout_is_not_a_hang,
     .timeout = 60)
{
    struct mmd_diagram d;
    char dir[128];

    cr_expect_eq(diagram("slow_wait", "--steer -2:2:2 --beta -6:6:0.5 "
                         "-j 2", dir, sizeof dir, &d), 0, "%s", out);
    for (size_t p = 0; p < d.n_steer * d.n_beta; p++)
        cr_expect_str_eq(mmd_point_status_name(d.pt[p].status), "ok",
                         "point %zu", p);
    mmd_diagram_free(&d);
    remove_dir(dir);
}

/* A run killed outright (SIGKILL: no handler runs) takes its workers with
 * it, whenever it is killed: before, while and after they are forked.
 * The run is in a process group of its own, which its workers share; one
 * second after the kill no process may be left in it.  The model hangs
 * beyond 5 deg and the point timeout is long, so a surviving worker would
 * spin for ever (as one did for 74 minutes before mmd_worker_fork). */
Test(isolate, killed_run_leaves_no_worker, .timeout = 120)
{
    static const int delay_ms[] = {0, 1, 2, 3, 5, 8, 12, 20, 30, 50, 100, 300};
    char dir[128];

    /* Orphans come to this process, which reaps them (no zombie is left
     * to count). */
    cr_assert_eq(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
    temp_dir(dir, sizeof dir, "kill");
    for (size_t k = 0; k < sizeof delay_ms / sizeof delay_ms[0]; k++) {
        pid_t pid = fork();
        int st, left = 1;
        cr_assert_geq(pid, 0);
        if (pid == 0) {
            setpgid(0, 0);
            if (!freopen("/dev/null", "w", stderr))
                _exit(126);
            execl(MMD, "mmd", "diagram", "--model", TP "fault_hang.so",
                  "--steer", "-2:2:2", "--beta", "-7.5:7.5:1.5", "-j", "2",
                  "--point-timeout", "1000", "--no-plot", "-q", "-o", dir,
                  (char *)NULL);
            _exit(127);
        }
        setpgid(pid, pid); /* as the child does: no race with the kill */
        usleep((useconds_t)delay_ms[k] * 1000);
        kill(pid, SIGKILL);
        cr_assert_eq(waitpid(pid, &st, 0), pid);
        for (int t = 0; t < 100 && left; t++) {
            usleep(10000);
            while (waitpid(-pid, &st, WNOHANG) > 0)
                ;
            left = kill(-pid, 0) == 0;
        }
        if (left)
            kill(-pid, SIGKILL); /* leave no spinning process behind */
        cr_expect(!left, "a worker outlived its run killed after %d ms",
                  delay_ms[k]);
    }
    remove_dir(dir);
}
/* A model that misbehaves only where the dedicated solves of the analysis
 * go (past the grid: |beta| > 5 deg on a grid of +-4) costs their values,
 * not the run: every point converges, metrics.json holds the grid's
 * values (no dedicated_solves), one message names the model, the call and
 * the death, and the run exits 4 after writing everything.  Crash and
 * hang alike. */
static void expect_dedicated_fault(const char *plugin, const char *opts,
                                   const char *what)
{
    struct mmd_diagram d;
    char dir[128], path[256], cmd[512];
    size_t conv = 0;

    cr_expect_eq(diagram(plugin, opts, dir, sizeof dir, &d), 4, "%s", out);
    for (size_t p = 0; p < d.n_steer * d.n_beta; p++)
        conv += (size_t)d.pt[p].converged;
    cr_expect_eq(conv, d.n_steer * d.n_beta, "%s", out);
    cr_expect(strstr(out, what), "expected \"%s\" in:\n%s", what, out);
    cr_expect_eq(count(out, "during the dedicated solves"), 1, "%s", out);
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    cr_expect_eq(access(path, R_OK), 0, "no metrics.json");
    snprintf(cmd, sizeof cmd, "grep -q dedicated_solves %s", path);
    cr_expect_neq(run(cmd), 0, "metrics.json claims dedicated solves");
    mmd_diagram_free(&d);
    remove_dir(dir);
}

Test(isolate, crash_in_the_dedicated_solves_costs_their_values)
{
    expect_dedicated_fault("fault_null", "--steer -2:2:1 --beta -4:4:0.5",
                           "model fault_null crashed:SIGSEGV in derivatives "
                           "during the dedicated solves");
}

Test(isolate, hang_in_the_dedicated_solves_costs_their_values, .timeout = 60)
{
    expect_dedicated_fault("fault_hang", "--steer -2:2:1 --beta -4:4:0.5 "
                           "--point-timeout 0.3",
                           "model fault_hang hung in derivatives during the "
                           "dedicated solves");
}

/* A fault only in the outputs() calls of the dedicated solves' slopes
 * (slopes_fault.h; the steady method, whose sweep never calls outputs()
 * that way) is told as a fault in outputs: those calls go through the
 * call record like every other model call (model/call.h). */
Test(isolate, crash_in_the_slopes_outputs_is_told_as_outputs)
{
    expect_dedicated_fault("fault_slopes_null", "--steer -2:2:1 --beta "
                           "-4:4:0.5 --method steady",
                           "model fault_slopes_null crashed:SIGSEGV in "
                           "outputs during the dedicated solves");
}

Test(isolate, hang_in_the_slopes_outputs_is_told_as_outputs, .timeout = 60)
{
    expect_dedicated_fault("fault_slopes_hang", "--steer -2:2:1 --beta "
                           "-4:4:0.5 --method steady --point-timeout 0.3",
                           "model fault_slopes_hang hung in outputs during "
                           "the dedicated solves");
}

/* No host code outside host/model/ calls a model's functions through the
 * descriptor itself: every call goes through model/call.h, whose
 * wrappers keep the call record, the heartbeat and the output guard.
 * The same patterns do find the wrappers' own calls (the search works). */
#define MODEL_CALL_RE                                                      \
    "(->(derivatives|outputs|velocities|initial_state|set_param|"         \
    "get_param|setup|get_constants)|(\\<m|->m|model)->(create|destroy))"   \
    "[[:space:]]*\\("

Test(isolate, model_calls_only_through_the_call_layer)
{
    cr_expect_eq(run("grep -rnE '" MODEL_CALL_RE "' host "
                     "--include='*.c' --include='*.h' | grep -v '^host/model/'"),
                 1, "model functions called outside host/model/ "
                 "(use model/call.h):\n%s", out);
    cr_expect_eq(run("test $(grep -cE '" MODEL_CALL_RE "' "
                     "host/model/call.h) -ge 11"),
                 0, "the search finds no wrapper in host/model/call.h: %s",
                 out);
}

/* A stand-in model for the wrappers of model/call.h: outputs() writes
 * one entry past its outputs when `overrun` is set. */
static int overrun;

static int stub_outputs(void *inst, double t, const double *x,
                        const double *u, double *y)
{
    size_t n = MMD_NUM_STD_OUTPUTS + (overrun ? 1 : 0);

    (void)inst;
    (void)t;
    (void)x;
    (void)u;
    for (size_t k = 0; k < n; k++)
        y[k] = 1.0;
    return 0;
}

static int stub_derivatives(void *inst, double t, const double *x,
                            const double *u, double *xdot)
{
    (void)inst;
    (void)t;
    (void)u;
    xdot[0] = x[0];
    return 3;   /* the model's own status comes back as it is */
}

/* Each wrapper enters the call record, leaves it and moves the heartbeat
 * twice (odd only while the call runs); mmd_model_outputs() tells a write
 * past the outputs. */
Test(isolate, a_wrapped_call_is_recorded_and_guarded)
{
    struct mmd_model m;
    struct mmd_instance mi;
    struct mmd_call_rec rec = {0};
    atomic_ulong beats = 0;
    double x[1] = {2.0}, xdot[1], u[MMD_NUM_INPUTS] = {0};
    double *y = mmd_outputs_alloc(MMD_NUM_STD_OUTPUTS);

    cr_assert_not_null(y);
    memset(&m, 0, sizeof m);
    m.struct_size = sizeof m;
    m.outputs = stub_outputs;
    m.derivatives = stub_derivatives;
    memset(&mi, 0, sizeof mi);
    mi.m = &m;
    mi.nx = 1;
    mi.ny = MMD_NUM_STD_OUTPUTS;
    mmd_call_now = &rec;
    mmd_heartbeat = &beats;

    cr_expect_eq(mmd_model_derivatives(&mi, 0.0, x, u, xdot), 3);
    cr_expect_eq(xdot[0], 2.0);
    cr_expect_eq(atomic_load(&rec.call), MMD_CALL_DERIVATIVES);
    cr_expect_eq(atomic_load(&rec.inside), 0);
    cr_expect_eq(atomic_load(&rec.calls), 1);
    cr_expect_eq(atomic_load(&beats), 2);

    overrun = 0;
    cr_expect_eq(mmd_model_outputs(&mi, 0.0, x, u, y), 0);
    overrun = 1;
    cr_expect_eq(mmd_model_outputs(&mi, 0.0, x, u, y), MMD_MODEL_OVERWROTE);
    overrun = 0;
    cr_expect_eq(mmd_model_outputs(&mi, 0.0, x, u, y), 0,
                 "the guard is armed again after an overrun");
    cr_expect_eq(atomic_load(&rec.call), MMD_CALL_OUTPUTS);
    cr_expect_eq(atomic_load(&rec.inside), 0);
    cr_expect_eq(atomic_load(&rec.calls), 4);
    cr_expect_eq(atomic_load(&beats), 8);

    mmd_call_now = NULL;
    mmd_heartbeat = NULL;
    free(y);
}

/* A model that is slow but whose calls return is never a hang, however
 * long a point takes in all: 2 ms a call, points of ~100 calls, a point
 * timeout of 0.15 s. */
Test(isolate, slow_model_is_not_a_hang, .timeout = 60)
{
    struct mmd_diagram d;
    char dir[128];
    long most = 0;

    cr_expect_eq(diagram("slow", "--steer 0:2:2 --beta -2:2:1 "
                         "--point-timeout 0.15 -j 2", dir, sizeof dir, &d),
                 0, "%s", out);
    for (size_t p = 0; p < d.n_steer * d.n_beta; p++) {
        cr_expect_str_eq(mmd_point_status_name(d.pt[p].status), "ok", "point %zu", p);
        if (d.pt[p].rhs_evals > most)
            most = d.pt[p].rhs_evals;
    }
    /* Some point spent longer than the timeout in its model calls. */
    cr_expect_gt(most * 2e-3, 0.15, "most calls a point %ld", most);
    mmd_diagram_free(&d);
    remove_dir(dir);
}

/* The faults a worker survives are the same in both modes, bit for bit,
 * and for any number of workers. */
static void expect_same_files(const char *a, const char *b)
{
    char cmd[512];

    snprintf(cmd, sizeof cmd, "cmp %s/mmd.csv %s/mmd.csv", a, b);
    cr_expect_eq(run(cmd), 0, "%s vs %s: %s", a, b, out);
}

/* metrics.json too: the dedicated solves' values come back from their
 * worker through shared memory exactly as computed in this process. */
static void expect_same_metrics(const char *a, const char *b)
{
    char cmd[512];

    snprintf(cmd, sizeof cmd, "cmp %s/metrics.json %s/metrics.json", a, b);
    cr_expect_eq(run(cmd), 0, "%s vs %s: %s", a, b, out);
}

static void both_modes(const char *plugin, const char *grid, int exit_code,
                       struct mmd_diagram *d, char *dir, size_t dirlen)
{
    struct mmd_diagram off, one;
    char dir_off[128], dir_one[128], opts[512], *saved = NULL;

    snprintf(opts, sizeof opts, "%s -j 2", grid);
    cr_expect_eq(diagram(plugin, opts, dir, dirlen, d), exit_code, "%s", out);
    saved = strdup(out);
    snprintf(opts, sizeof opts, "%s -j 3 --isolate off", grid);
    cr_expect_eq(diagram(plugin, opts, dir_off, sizeof dir_off, &off),
                 exit_code, "%s", out);
    snprintf(opts, sizeof opts, "%s -j 1", grid);
    cr_expect_eq(diagram(plugin, opts, dir_one, sizeof dir_one, &one),
                 exit_code, "%s", out);
    expect_same_files(dir, dir_off);
    expect_same_files(dir, dir_one);
    snprintf(out, sizeof out, "%s", saved);
    free(saved);
    mmd_diagram_free(&off);
    mmd_diagram_free(&one);
    remove_dir(dir_off);
    remove_dir(dir_one);
}

/* NaN derivatives with return 0: given up after a bounded number of
 * failed attempts (not 20,000 steps), told once. */
Test(isolate, nan_derivatives_are_given_up_quickly)
{
    struct mmd_diagram d, good;
    char dir[128];

    good_reference(&good);
    both_modes("fault_nan", GRID " --min-converged 0", 0, &d, dir,
               sizeof dir);
    expect_lost_beyond_5(&d, &good, "model_nan");
    for (size_t p = 0; p < d.n_steer * d.n_beta; p++)
        if (!d.pt[p].converged)
            cr_expect_lt(d.pt[p].rhs_evals, 400, "point %zu: %ld evaluations",
                         p, d.pt[p].rhs_evals);
    cr_expect_eq(count(out, "\n"), 1, "%s", out);
    cr_expect(strstr(out, "model fault_nan returned non-finite values "
                          "(model_nan) at 12 points"), "%s", out);
    mmd_diagram_free(&d);
    mmd_diagram_free(&good);
    remove_dir(dir);
}

/* Four outputs past the buffer: caught by the guard behind it, the point
 * lost, the host's memory intact (the other points are the good model's). */
Test(isolate, writing_past_the_outputs_costs_the_point)
{
    struct mmd_diagram d, good;
    char dir[128];

    good_reference(&good);
    both_modes("fault_overflow", GRID, 4, &d, dir, sizeof dir);
    expect_lost_beyond_5(&d, &good, "overwrote_outputs");
    cr_expect(strstr(out, "model fault_overflow wrote past its outputs"),
              "%s", out);
    mmd_diagram_free(&d);
    mmd_diagram_free(&good);
    remove_dir(dir);
}

/* A model that fails only for 5 < |beta| < 5.5 deg loses only the points
 * in the band (beta = +-5.2 on this grid), not the rest of the line. */
Test(isolate, a_failing_band_loses_only_the_band)
{
    struct mmd_diagram d, good;
    char dir[128], gdir[128];
    size_t lost = 0;

    cr_assert_eq(diagram("good", "--steer -2:2:2 --beta -7.2:7.2:0.4 -j 2",
                         gdir, sizeof gdir, &good), 0, "%s", out);
    both_modes("fault_band", "--steer -2:2:2 --beta -7.2:7.2:0.4", 0, &d, dir,
               sizeof dir);
    for (size_t i = 0; i < d.n_steer; i++)
        for (size_t j = 0; j < d.n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(&d, i, j);
            double b = fabs(d.beta[j]) / MMD_RAD_PER_DEG;
            int in_band = b > 5.0 && b < 5.5;
            cr_expect_str_eq(mmd_point_status_name(p->status), in_band ? "model_error" : "ok",
                             "delta %g beta %g", d.steer[i] / MMD_RAD_PER_DEG,
                             d.beta[j] / MMD_RAD_PER_DEG);
            lost += (size_t)in_band;
        }
    cr_expect_eq(lost, 6);
    /* The model's own message once, and one line for the kind. */
    cr_expect_eq(count(out, "sideslip in the hole"), 1, "%s", out);
    cr_expect(strstr(out, "model fault_band returned an error (model_error) "
                          "at 6 points"), "%s", out);
    mmd_diagram_free(&d);
    mmd_diagram_free(&good);
    remove_dir(dir);
    remove_dir(gdir);
}

/* The shipped 3-DOF on a small grid: both isolation modes and 1 or 3
 * workers give the same mmd.csv and metrics.json, bit for bit. */
Test(isolate, same_result_in_both_modes_for_any_worker_count)
{
    static const char *const modes[] = {"--isolate process -j 1",
                                        "--isolate process -j 3",
                                        "--isolate off -j 1",
                                        "--isolate off -j 3"};
    char dirs[4][128], cmd[1024];

    for (int m = 0; m < 4; m++) {
        temp_dir(dirs[m], sizeof dirs[m], "mode");
        snprintf(cmd, sizeof cmd, "%s diagram --handwheel -160:160:32 "
                 "--beta -9:9:0.75 --no-plot -q -o %s %s", MMD, dirs[m],
                 modes[m]);
        cr_assert_eq(run(cmd), 0, "%s", out);
        if (m > 0) {
            expect_same_files(dirs[0], dirs[m]);
            expect_same_metrics(dirs[0], dirs[m]);
        }
    }
    for (int m = 0; m < 4; m++)
        remove_dir(dirs[m]);
}

/* SIGTERM stops a run within a second and leaves a complete, consistent
 * output set; --resume computes the rest and gives the uninterrupted
 * run's mmd.csv, bit for bit. */
Test(isolate, sigterm_writes_what_was_finished_and_resume_completes, .timeout = 120)
{
    const char *grid = "--steer -2:2:2 --beta -3:3:1 -j 2";
    char dir[128], ref[128], cmd[1024], err[512];
    struct mmd_diagram d, r;
    size_t interrupted = 0, done = 0;
    double t_kill, t_end;
    pid_t pid;
    int st;

    temp_dir(dir, sizeof dir, "int");
    pid = fork();
    cr_assert_geq(pid, 0);
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stderr))
            _exit(126);
        execl(MMD, "mmd", "diagram", "--model", TP "slow.so", "--steer",
              "-2:2:2", "--beta", "-3:3:1", "-j", "2", "--no-plot", "-q",
              "-o", dir, (char *)NULL);
        _exit(127);
    }
    /* Started (its handler is installed before its first worker is
     * forked), then some points done. */
    {
        char path[64], kids[64] = "";
        snprintf(path, sizeof path, "/proc/%d/task/%d/children", (int)pid,
                 (int)pid);
        for (int k = 0; k < 2000 && !kids[0]; k++) {
            FILE *f = fopen(path, "r");
            if (f) {
                if (!fgets(kids, sizeof kids, f))
                    kids[0] = '\0';
                fclose(f);
            }
            usleep(5000);
        }
        cr_assert(kids[0], "the run never started a worker");
    }
    usleep(400 * 1000);
    t_kill = mmd_now();
    kill(pid, SIGTERM);
    cr_assert_eq(waitpid(pid, &st, 0), pid);
    t_end = mmd_now();
    cr_assert(WIFEXITED(st));
    cr_expect_eq(WEXITSTATUS(st), 143);
    cr_expect_lt(t_end - t_kill, 1.0);
    cr_assert_eq(mmd_diagram_read(&d, dir, err, sizeof err), 0, "%s", err);
    for (size_t p = 0; p < d.n_steer * d.n_beta; p++) {
        if (d.pt[p].status == MMD_POINT_INTERRUPTED) {
            interrupted++;
            cr_expect_eq(d.pt[p].converged, 0);
        } else {
            cr_expect_str_eq(mmd_point_status_name(d.pt[p].status), "ok");
            done++;
        }
    }
    cr_expect_gt(interrupted, 0);
    mmd_diagram_free(&d);

    snprintf(cmd, sizeof cmd, "%s diagram --resume %s", MMD, dir);
    cr_expect_eq(run(cmd), 0, "%s", out);
    temp_dir(ref, sizeof ref, "ref");
    snprintf(cmd, sizeof cmd, "%s diagram --model %sslow.so %s --no-plot -q "
             "-o %s", MMD, TP, grid, ref);
    cr_assert_eq(run(cmd), 0, "%s", out);
    expect_same_files(dir, ref);
    cr_assert_eq(mmd_diagram_read(&r, dir, err, sizeof err), 0, "%s", err);
    for (size_t p = 0; p < r.n_steer * r.n_beta; p++)
        cr_expect_str_eq(mmd_point_status_name(r.pt[p].status), "ok");
    mmd_diagram_free(&r);
    (void)done;
    remove_dir(dir);
    remove_dir(ref);
}

/* A plugin that crashes while it is loaded: plugin info exits 3 naming
 * the crash, plugin list reports and skips it and lists the rest. */
Test(isolate, plugin_crashing_on_load_is_reported_and_skipped)
{
    cr_expect_eq(run(MMD " plugin info " TP "fault_load.so"), 3, "%s", out);
    cr_expect(strstr(out, "fault_load.so: crashed:SIGSEGV in load"), "%s",
              out);
    cr_expect_eq(run("MMD_PLUGIN_PATH=" TP " " MMD " plugin list"), 0, "%s",
                 out);
    cr_expect(strstr(out, "fault_load.so: crashed:SIGSEGV in load while "
                          "being listed; skipped"), "%s", out);
    cr_expect(strstr(out, "org.mmd.test.good"), "%s", out);
    cr_expect_eq(run(MMD " diagram --model " TP "fault_load.so -o /tmp/x-none"),
                 3, "%s", out);
    cr_expect(strstr(out, "crashed:SIGSEGV in load while being set up"), "%s",
              out);
}

/* A model that crashes, exits or hangs while it is set up (the test
 * bicycle's create() calls its setup()) ends `mmd diagram` at once with
 * exit 4 and one line naming the model, the death and the call; nothing
 * is written, and no worker is left behind. */
static void expect_setup_death(const char *plugin, const char *how)
{
    char dir[128], cmd[1024], line[512];
    double t0 = mmd_now();

    temp_dir(dir, sizeof dir, "setup");
    remove_dir(dir);
    snprintf(cmd, sizeof cmd, "%s diagram --model %s%s.so --point-timeout 0.5 "
             "-o %s", MMD, TP, plugin, dir);
    cr_expect_eq(run(cmd), 4, "%s", out);
    snprintf(line, sizeof line, "mmd: error: model %s%s.so: %s in create "
             "while being set up\n", TP, plugin, how);
    cr_expect_str_eq(out, line);
    cr_expect_neq(access(dir, F_OK), 0, "%s was written", dir);
    cr_expect_lt(mmd_now() - t0, 10.0);
}

Test(isolate, crash_in_setup_is_told_and_ends_the_run)
{
    expect_setup_death("fault_setup_abort", "crashed:SIGABRT");
}

Test(isolate, exit_in_setup_is_never_a_success)
{
    expect_setup_death("fault_setup_exit", "exited:0");
}

Test(isolate, hang_in_setup_is_told_and_ends_the_run, .timeout = 60)
{
    expect_setup_death("fault_setup_hang", "hung");
}

/* A model that waits in setup on a file the user named (a FIFO with no
 * writer: a plain open() blocks, and the run's SA_RESTART handler would
 * restart it) still ends on SIGTERM, at once: exit 143, one line, nothing
 * written.  The point timeout of 60 s keeps the hang guard out of it. */
Test(isolate, sigterm_ends_a_setup_waiting_on_a_fifo, .timeout = 60)
{
    char dir[128], fifo[160], errf[160], line[512], wchan[64] = "";
    double t_kill, t_end = 0;
    pid_t pid;
    int st = 0, ended = 0;
    FILE *f;
    size_t n;

    temp_dir(dir, sizeof dir, "fifo");
    snprintf(fifo, sizeof fifo, "%s.fifo", dir);
    snprintf(errf, sizeof errf, "%s.err", dir);
    remove_dir(dir);
    cr_assert_eq(mkfifo(fifo, 0600), 0);
    pid = fork();
    cr_assert_geq(pid, 0);
    if (pid == 0) {
        setenv("MMD_TEST_FIFO", fifo, 1);
        if (!freopen(errf, "w", stderr))
            _exit(126);
        execl(MMD, "mmd", "diagram", "--model", TP "fifo_setup.so",
              "--point-timeout", "60", "--steer", "0", "--beta", "0", "-q",
              "--no-plot", "-o", dir, (char *)NULL);
        _exit(127);
    }
    /* Until it waits in the FIFO's open (or 5 s). */
    for (int k = 0; k < 500 && !strstr(wchan, "fifo"); k++) {
        char path[64];
        snprintf(path, sizeof path, "/proc/%d/wchan", (int)pid);
        if ((f = fopen(path, "r"))) {
            n = fread(wchan, 1, sizeof wchan - 1, f);
            wchan[n] = '\0';
            fclose(f);
        }
        usleep(10000);
    }
    t_kill = mmd_now();
    kill(pid, SIGTERM);
    while (!ended && mmd_now() - t_kill < 10.0) {
        ended = waitpid(pid, &st, WNOHANG) == pid;
        if (!ended)
            usleep(10000);
    }
    t_end = mmd_now();
    if (!ended) {
        kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
    }
    f = fopen(errf, "r");
    n = f ? fread(line, 1, sizeof line - 1, f) : 0;
    line[n] = '\0';
    if (f)
        fclose(f);
    unlink(fifo);
    unlink(errf);
    cr_assert(ended, "mmd lived on 10 s after SIGTERM: %s", line);
    cr_expect_lt(t_end - t_kill, 2.0);
    cr_assert(WIFEXITED(st));
    cr_expect_eq(WEXITSTATUS(st), 143, "%s", line);
    cr_expect(strstr(line, "fifo_setup.so: interrupted in create while being "
                           "set up"), "%s", line);
    cr_expect_neq(access(dir, F_OK), 0, "%s was written", dir);
}

/* A manoeuvre whose model crashes half way keeps the samples before it
 * and says why it stopped (exit 4).  (Its MMD loses the points beyond
 * 5 deg, so the analysis leaves out the dedicated solves, which would
 * run the model in the host process.) */
Test(isolate, maneuver_crash_keeps_the_samples_before_it, .timeout = 60)
{
    char dir[128], cmd[1024], path[256];
    FILE *f;
    char json[1 << 14];
    size_t n;

    temp_dir(dir, sizeof dir, "man");
    /* an empty vehicle file: the model's own defaults */
    snprintf(path, sizeof path, "%s-vehicle.ini", dir);
    f = fopen(path, "w");
    cr_assert_not_null(f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "%s maneuver scenarios/step-steer-70kph.ini "
             "--model %sfault_null.so --vehicle %s --steer -10:10:5 "
             "--beta -7.5:7.5:1.5 --set maneuver.handwheel_deg=900 --no-plot -q "
             "-o %s/out", MMD, TP, path, dir);
    cr_expect_eq(run(cmd), 4, "%s", out);
    cr_expect(strstr(out, "the manoeuvre stopped: crashed:SIGSEGV in "
                          "derivatives after t = "), "%s", out);
    remove(path);
    snprintf(path, sizeof path, "%s/out/maneuver.json", dir);
    f = fopen(path, "r");
    cr_assert_not_null(f, "%s", out);
    n = fread(json, 1, sizeof json - 1, f);
    json[n] = '\0';
    fclose(f);
    cr_expect(strstr(json, "\"completed\":\tfalse"), "%s", json);
    cr_expect(strstr(json, "crashed:SIGSEGV"), "%s", json);
    remove_dir(dir);
}
