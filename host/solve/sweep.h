/*
 * sweep.h -- the delta/beta generator: walks every delta-line of the grid
 * through its beta range, each point starting from an extrapolation of its
 * converged neighbours (the paper's generator "increments upon
 * convergence"), on a pool of N workers: forked worker processes, or
 * threads of this process with --isolate off.
 *
 * First a few beta columns next to beta = 0 are solved as chains along
 * delta, each from the steer nearest zero (the model's own initial state)
 * outwards; then each delta-line takes those points as its first
 * neighbours and walks outwards in beta both ways, so the hard points near
 * the limits are reached by continuation.  No walk depends on the worker
 * that runs it or what that worker ran before, so the diagram is identical
 * for any N.
 */
#ifndef MMD_SWEEP_H
#define MMD_SWEEP_H

#include <stddef.h>

#include "core/diagram.h"
#include "solve/solver.h"

/* How a point is solved (solver.h).  MMD_METHOD_BOTH is a run's choice
 * (run.h: each method in turn, cross-checked); a sweep takes one. */
enum mmd_method {
    MMD_METHOD_DYNAMIC = 0,
    MMD_METHOD_STEADY = 1,
    MMD_METHOD_BOTH = 2
};

typedef int (*mmd_solver_factory)(struct mmd_instance *mi,
                                  const struct mmd_solver_config *cfg,
                                  struct mmd_point_solver *s, char *err,
                                  size_t errlen);

struct mmd_sweep_stats {
    size_t converged, failed;
    int interrupted;    /* the signal that stopped the sweep, or 0      */
    size_t misconduct;  /* points whose model crashed, exited, hung or
                           wrote past its outputs                       */
    double wall_time;   /* s, the points (not the after-job)            */
    double cpu_time;    /* s, CPU time of the sweep's walks, summed over
                           its workers                                  */
    double after_time;  /* s, wall time of the after-job                */
    long rhs_evals;     /* summed over points */
    long steps;         /* summed over points */
    /* The after-job (mmd_sweep_opts.after): 0 if it ran to its end (or
     * there is none), else the status of the death that stopped it
     * (enum mmd_point_status: crashed:..., exited:..., hung) and where
     * ("in derivatives"). */
    int after_died;
    char after_where[64];
};

/* Progress of a sweep: update(ctx, done, total) is called on the thread
 * that called mmd_sweep_run, between the walks it runs itself (or, with
 * worker processes, while it waits for them), with the points finished so
 * far. */
struct mmd_sweep_progress {
    void (*update)(void *ctx, size_t done, size_t total);
    void *ctx;
};

/* How a sweep runs (all zero: in worker processes, default timeout). */
struct mmd_sweep_opts {
    int isolate;            /* enum mmd_isolate (isolate.h)               */
    double point_timeout;   /* s a model call may run at most before its
                               worker is killed as hung (model/watch.h;
                               the timeout adapts below it, pool.c); <= 0:
                               MMD_POINT_TIMEOUT_DEFAULT                 */
    int quiet;              /* tell only the kinds of misbehaviour, not
                               every kind of failed point                */
    /* n_steer flags, or NULL: delta-lines to leave as they are in d (a
     * resumed run keeps its complete lines). */
    const unsigned char *keep_line;
    /* Called once the workers exist (before the first point), e.g. to
     * start threads of the caller's own only after the fork. */
    void (*started)(void *ctx);
    void *started_ctx;
    /* Work on the model once every point is in, or NULL: after(ctx, mi,
     * d) with the finished diagram (the analysis' dedicated solves).  With
     * worker processes it runs in one of the sweep's workers (forked while
     * this process was small: a fork later, with the pictures' libraries
     * loaded, cost the paper grid ~25 ms), watched like a point; what it
     * hands back it writes into shared memory (isolate.h).  A death is in
     * stats->after_died.  Not run after an interrupt. */
    void (*after)(void *ctx, struct mmd_instance *mi,
                  const struct mmd_diagram *d);
    void *after_ctx;
};

/* Fill d->pt for every (steer, beta) of the grid already in d, at speed
 * cfg->speed, on `jobs` workers.  Threads (MMD_ISOLATE_OFF) take one
 * instance each from `instances` (jobs of them, all configured the same);
 * worker processes each take their own copy of instances[0], the only one
 * read then: a model that allows one instance per process
 * (canBeInstantiatedOnlyOncePerProcess) still runs in parallel, and setup
 * is paid once.  progress and opts may be NULL.
 *
 * A point whose model crashed, exited, hung or failed costs that point;
 * its line tries the next point from the model's own initial state at
 * that target and, failing that, from the converged points before the
 * gap, and goes on; after GIVE_UP (sweep.c) failed points in a row the
 * rest of that side of the line is "abandoned".  With worker processes a
 * hang (no model call returned within the point timeout, which adapts to
 * the model: pool.c) defers the rest of that side of the line until every
 * other line has been handed out; after MMD_SWEEP_GIVE_UP_HUNG (pool.h)
 * hangs in a row the side is given up from there and tried once more from
 * its far end inwards, up to its first failure.  On SIGINT or SIGTERM
 * (mmd_interrupt_install) the sweep stops: unfinished points get status
 * "interrupted" and stats->interrupted the signal.  Failures are told
 * once per kind (status) on stderr, naming the model, the call and the
 * first operating point.  Returns 0, or -1 with a message if a solver or
 * a worker could not be created. */
int mmd_sweep_run(struct mmd_diagram *d, struct mmd_instance *instances,
                  int jobs, mmd_solver_factory factory,
                  const struct mmd_solver_config *cfg,
                  const struct mmd_sweep_progress *progress,
                  const struct mmd_sweep_opts *opts,
                  struct mmd_sweep_stats *stats, char *err, size_t errlen);

/* Points of d whose model crashed, exited, hung or wrote past its outputs
 * (mmd_point_status_misconduct).  After such a sweep the analysis'
 * dedicated solves are left out. */
size_t mmd_sweep_misconduct(const struct mmd_diagram *d);

#endif
