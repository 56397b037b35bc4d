/*
 * check_repeat.c -- `mmd plugin check`: the sample's calls made again
 * (check.h): in another order, on a second instance, on two threads at
 * once, and timed.
 */
#include "plugin/check.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>

#include "core/status.h"
#include "base/mem.h"

/* Cost per call above which the check warns: 100 us makes a 7,421-point
 * diagram (about 10^5 calls) take over 10 s per thread. */
#define COST_WARN_NS 1e5
/* The thread-safety check runs its two threads until THREAD_OVERLAPS calls
 * on one have seen the other complete a call while they ran (on two cores
 * that is nearly every call; on one shared core, only a call that was
 * preempted), at least THREAD_MIN_S and at most THREAD_MAX_S seconds: a
 * model with scratch state shared between instances then corrupts about
 * as many results.  Short of the overlaps (a busy machine), the check says
 * so with a WARN rather than pass. */
#define THREAD_OVERLAPS 200
#define THREAD_MIN_S 0.1
#define THREAD_MAX_S 3.0
/* CPU time per function for the cost measurement, s. */
#define COST_SECONDS 0.05

/* One sample point's outputs and derivatives into y and xdot; 0 if both
 * returned what the reference calls did. */
static int call_point(const struct mmd_instance *mi,
                      const struct check_sample *p, double *y, double *xdot)
{
    return mmd_model_outputs_unguarded(mi, 0.0, p->x, p->u, y) == p->rc_y &&
                   mmd_model_derivatives(mi, 0.0, p->x, p->u, xdot) ==
                       p->rc_xdot
               ? 0
               : -1;
}

/* Whether point k's results on mi are the reference, bit for bit. */
static int matches(const struct check_ctx *c, const struct mmd_instance *mi,
                   int k, double *y, double *xdot)
{
    const struct check_sample *p = &c->pt[k];

    if (!p->usable)
        return 1;
    return call_point(mi, p, y, xdot) == 0 &&
           same_vec(y, p->y, c->ny) && same_vec(xdot, p->xdot, c->nx);
}

void mmd_plugin_check_pure(struct check_ctx *c, struct mmd_check_result *r)
{
    struct mmd_instance other;
    double *y = mmd_xmalloc((c->ny + c->nx) * sizeof *y), *xdot = y + c->ny;
    char err[2048], at[96];
    int code;

    if (!y) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    /* the references were made in grid order; now each twice in a row,
     * in reverse order */
    for (int k = N_SAMPLE - 1; k >= 0; k--)
        for (int rep = 0; rep < 2; rep++)
            if (!matches(c, &c->mi, k, y, xdot)) {
                say(r, MMD_CHECK_FAIL, "outputs()/derivatives() at %s give a "
                    "different result when called again after other calls: "
                    "they must be pure functions of (t, x, u) and the "
                    "parameters, keeping nothing between calls",
                    where(&c->pt[k], at, sizeof at));
                free(y);
                return;
            }
    if (mmd_instance_create(&other, c->pl, c->settings, mmd_host_sections,
                            &code, err, sizeof err) < 0) {
        say(r, MMD_CHECK_FAIL, "a second instance could not be made: %s", err);
        free(y);
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++)
        if (!matches(c, &other, k, y, xdot)) {
            say(r, MMD_CHECK_FAIL, "a second instance with the same "
                "parameters gives a different result at %s: results must "
                "depend only on the arguments and the parameters",
                where(&c->pt[k], at, sizeof at));
            mmd_instance_destroy(&other);
            free(y);
            return;
        }
    mmd_instance_destroy(&other);
    free(y);
    say(r, MMD_CHECK_PASS, "bit-identical results when called again, in "
        "another order and on a second instance (%d points)", N_SAMPLE);
}

struct worker {
    const struct check_ctx *c;
    struct mmd_instance mi;
    pthread_barrier_t *start;
    atomic_long *done;       /* [2]: calls each thread has completed      */
    atomic_long *overlaps;   /* calls during which the other completed one */
    int me;
    long calls, mismatches;
    int first;          /* sample index of the first mismatch, or -1 */
    double seconds;
};

static void *worker_run(void *arg)
{
    struct worker *w = arg;
    const struct check_ctx *c = w->c;
    double *y = mmd_xmalloc((c->ny + c->nx) * sizeof *y), t0;

    w->first = -1;
    pthread_barrier_wait(w->start);
    if (!y)
        return NULL;
    t0 = now(CLOCK_MONOTONIC);
    do {
        long overlapped = 0;
        for (int i = 0; i < N_SAMPLE; i++) {
            int k = w->me ? N_SAMPLE - 1 - i : i, ok;
            long other;
            if (!c->pt[k].usable)
                continue;
            other = atomic_load(&w->done[1 - w->me]);
            ok = matches(c, &w->mi, k, y, y + c->ny);
            overlapped += atomic_load(&w->done[1 - w->me]) != other;
            atomic_fetch_add(&w->done[w->me], 1);
            w->calls += 2;
            if (!ok) {
                if (w->first < 0)
                    w->first = k;
                w->mismatches++;
            }
        }
        atomic_fetch_add(w->overlaps, overlapped);
        w->seconds = now(CLOCK_MONOTONIC) - t0;
    } while (w->seconds < THREAD_MIN_S ||
             (w->seconds < THREAD_MAX_S &&
              atomic_load(w->overlaps) < THREAD_OVERLAPS));
    free(y);
    return NULL;
}

void mmd_plugin_check_thread_safe(struct check_ctx *c,
                                  struct mmd_check_result *r)
{
    struct worker w[2];
    pthread_t th[2];
    pthread_barrier_t start;
    atomic_long done[2];
    atomic_long overlaps;
    char err[2048], at[96];
    int code, made = 0, started = 0;
    long calls = 0, bad = 0;

    memset(w, 0, sizeof w);
    atomic_init(&done[0], 0);
    atomic_init(&done[1], 0);
    atomic_init(&overlaps, 0);
    if (pthread_barrier_init(&start, NULL, 2) != 0) {
        say(r, MMD_CHECK_FAIL, "pthread_barrier_init failed");
        return;
    }
    for (; made < 2; made++) {
        w[made].c = c;
        w[made].start = &start;
        w[made].done = done;
        w[made].overlaps = &overlaps;
        w[made].me = made;
        if (mmd_instance_create(&w[made].mi, c->pl, c->settings,
                                mmd_host_sections, &code, err,
                                sizeof err) < 0) {
            say(r, MMD_CHECK_FAIL, "instance %d could not be made: %s",
                made + 1, err);
            goto done;
        }
    }
    for (; started < 2; started++)
        if (pthread_create(&th[started], NULL, worker_run, &w[started]) != 0) {
            say(r, MMD_CHECK_FAIL, "pthread_create failed");
            break;
        }
    if (started < 2) {
        /* the one thread started waits at the barrier: release it */
        if (started == 1) {
            pthread_barrier_wait(&start);
            pthread_join(th[0], NULL);
        }
        goto done;
    }
    for (int k = 0; k < 2; k++) {
        pthread_join(th[k], NULL);
        calls += w[k].calls;
        bad += w[k].mismatches;
    }
    if (bad > 0) {
        int k = w[0].first >= 0 ? w[0].first : w[1].first;
        say(r, MMD_CHECK_FAIL, "%ld of %ld calls on two instances on two "
            "threads differed from the same call made alone (first at %s): "
            "the model shares mutable state between instances (a global or "
            "static variable, a shared cache or scratch buffer); keep all of "
            "it in the instance", bad, calls,
            where(&c->pt[k], at, sizeof at));
    } else if (atomic_load(&overlaps) < THREAD_OVERLAPS) {
        say(r, MMD_CHECK_WARN, "no difference in %ld calls on two threads, "
            "but they overlapped only %ld times in %.1f s (the machine is "
            "busy): thread safety not shown; run the check again on a quieter "
            "machine", calls, (long)atomic_load(&overlaps),
            fmax(w[0].seconds, w[1].seconds));
    } else {
        say(r, MMD_CHECK_PASS, "%ld calls on two instances on two threads "
            "(%ld of them overlapping) in %.2f s: all bit-identical to the "
            "serial results", calls, (long)atomic_load(&overlaps),
            fmax(w[0].seconds, w[1].seconds));
    }
done:
    for (int k = 0; k < made; k++)
        mmd_instance_destroy(&w[k].mi);
    pthread_barrier_destroy(&start);
}

/* CPU ns per call of one function over the sample. */
static double cost_of(const struct check_ctx *c, int which, double *y)
{
    const clockid_t clk = CLOCK_THREAD_CPUTIME_ID;
    double t0 = now(clk), t;
    long calls = 0;

    do {
        for (int k = 0; k < N_SAMPLE; k++) {
            const struct check_sample *p = &c->pt[k];
            if (!p->usable)
                continue;
            if (which == 0)
                mmd_model_derivatives(&c->mi, 0.0, p->x, p->u, y);
            else if (which == 1)
                mmd_model_outputs_unguarded(&c->mi, 0.0, p->x, p->u, y);
            else
                mmd_model_velocities(&c->mi, p->x, y);
            calls++;
        }
    } while ((t = now(clk) - t0) < COST_SECONDS);
    return 1e9 * t / (double)calls;
}

void mmd_plugin_check_cost(struct check_ctx *c, struct mmd_check_result *r)
{
    double *y = mmd_xmalloc((c->ny + c->nx) * sizeof *y), worst;
    struct mmd_check_report *rep = c->rep;
    char vel[64] = "";

    if (!y) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    rep->ns_derivatives = cost_of(c, 0, y);
    rep->ns_outputs = cost_of(c, 1, y);
    rep->ns_velocities = c->has_vel ? cost_of(c, 2, y) : (double)NAN;
    free(y);
    worst = fmax(rep->ns_derivatives, rep->ns_outputs);
    if (c->has_vel)
        snprintf(vel, sizeof vel, ", velocities %.0f ns", rep->ns_velocities);
    say(r, worst > COST_WARN_NS ? MMD_CHECK_WARN : MMD_CHECK_PASS,
        "CPU time per call: derivatives %.0f ns, outputs %.0f ns%s%s",
        rep->ns_derivatives, rep->ns_outputs, vel,
        worst > COST_WARN_NS ? ": over 100 us, a 7,421-point diagram "
                               "takes minutes per thread" : "");
}
