/*
 * sweep.h -- the delta/beta generator: walks every delta-line of the grid
 * through its beta range, each point starting from an extrapolation of its
 * converged neighbours (the paper's generator "increments upon
 * convergence"), on N threads.
 *
 * First a few beta columns next to beta = 0 are solved as chains along
 * delta, each from the steer nearest zero (the model's own initial state)
 * outwards; then each delta-line takes those points as its first
 * neighbours and walks outwards in beta both ways, so the hard points near
 * the limits are reached by continuation.  No walk depends on the thread
 * that runs it or what that thread ran before, so the diagram is identical
 * for any N.
 */
#ifndef MMD_SWEEP_H
#define MMD_SWEEP_H

#include <stddef.h>

#include "diagram.h"
#include "solver.h"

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
    double wall_time;   /* s */
    double cpu_time;    /* s, CPU time of the sweep's threads */
    long rhs_evals;     /* summed over points */
    long steps;         /* summed over points */
};

/* Progress of a sweep: update(ctx, done, total) is called on the thread
 * that called mmd_sweep_run, between the walks it runs itself, with the
 * points finished so far. */
struct mmd_sweep_progress {
    void (*update)(void *ctx, size_t done, size_t total);
    void *ctx;
};

/* Fill d->pt for every (steer, beta) of the grid already in d, at speed
 * cfg->speed, with one instance per thread from `instances` (jobs of them,
 * all configured the same).  progress may be NULL.  Returns 0, or -1 with
 * a message if a solver could not be created. */
int mmd_sweep_run(struct mmd_diagram *d, struct mmd_instance *instances,
                  int jobs, mmd_solver_factory factory,
                  const struct mmd_solver_config *cfg,
                  const struct mmd_sweep_progress *progress,
                  struct mmd_sweep_stats *stats, char *err, size_t errlen);

#endif
