/*
 * integrator.h -- SUNDIALS CVODE on a model plus the host's own states.
 *
 * The integrated vector is X = [model states x (nx) | host states xh (n)].
 * The host states and the model inputs come from a "law" (the MMD tether
 * and speed hold, or a driver model for manoeuvres).  Each right-hand side
 * evaluation:
 *   1. y = model.velocities(x), or model.outputs(t, x, 0) for a plugin
 *      without it: only vx, vy, r are used, and they depend on x alone
 *   2. u = law.inputs(t, xh, y)
 *   3. xdot = model.derivatives(t, x, u); xh_dot = law.derivs(t, xh, y, u)
 * BDF with Newton and a dense linear solver (the models are stiff: tire
 * lag-free slip, wheel spin, suspension), tolerances rtol and
 * atol_i = rtol * nominal_i.  One integrator per thread: each owns its
 * SUNContext, as SUNDIALS requires for concurrent use.
 */
#ifndef MMD_INTEGRATOR_H
#define MMD_INTEGRATOR_H

#include <stddef.h>

#include "model/model.h"
#include "core/point_status.h"

struct mmd_law {
    size_t n;              /* host states                 */
    const double *nominal; /* n typical magnitudes, > 0   */
    void *ctx;
    void (*inputs)(void *ctx, double t, const double *xh, const double *y,
                   double *u);
    void (*derivs)(void *ctx, double t, const double *xh, const double *y,
                   const double *u, double *xh_dot);
};

struct mmd_integrator;

struct mmd_integrator *mmd_integrator_create(struct mmd_instance *mi,
                                             const struct mmd_law *law,
                                             double rtol, char *err,
                                             size_t errlen);
void mmd_integrator_free(struct mmd_integrator *in);

size_t mmd_integrator_size(const struct mmd_integrator *in);

/* Change rtol (and with it every atol_i) from the next step on. */
void mmd_integrator_tolerance(struct mmd_integrator *in, double rtol);

/* Restart from X0 at t0.  keep_jacobian != 0 lets the first Jacobian of
 * the new run be the last one formed (a neighbouring point's); 0 forms a
 * fresh one, so that a run does not depend on what came before it.  h0 is
 * the first step to try, s; 0 lets CVODE choose from the tolerances. */
int mmd_integrator_reset(struct mmd_integrator *in, double t0,
                         const double *X0, int keep_jacobian, double h0);

/* One internal step, never beyond tstop.  Returns 0, or -1 with the reason
 * in mmd_integrator_failure(): MMD_POINT_MODEL_ERROR, MMD_POINT_MODEL_NAN,
 * MMD_POINT_MODEL_RETRIES (more than a bounded number of recoverable
 * failures), MMD_POINT_OVERWROTE_OUTPUTS, MMD_POINT_INTEGRATOR_FAILURE,
 * MMD_POINT_TOO_MUCH_WORK. */
int mmd_integrator_step(struct mmd_integrator *in, double tstop, double *t);

/* Integrate to tout (interpolated output).  Same returns as _step. */
int mmd_integrator_advance(struct mmd_integrator *in, double tout, double *t);

/* The current state (valid until the next call). */
const double *mmd_integrator_state(const struct mmd_integrator *in);

/* dX/dt at time t in the last step, from the integrator's history. */
int mmd_integrator_rate(struct mmd_integrator *in, double t, double *Xdot);

/* Inputs and outputs (with the true inputs) at state X.  Returns the
 * model's code (0 ok), or MMD_MODEL_OVERWROTE (model/call.h) if the model
 * wrote past its outputs. */
int mmd_integrator_eval(struct mmd_integrator *in, double t, const double *X,
                        double *u, double *y);

enum mmd_point_status mmd_integrator_failure(const struct mmd_integrator *in);

/* Model derivative evaluations since creation (the Jacobian's included). */
long mmd_integrator_rhs_evals(const struct mmd_integrator *in);
long mmd_integrator_steps(const struct mmd_integrator *in);

#endif
