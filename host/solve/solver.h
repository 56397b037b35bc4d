/*
 * solver.h -- how one MMD grid point is brought to steady state.
 *
 * The sweep (sweep.c) walks the grid and hands each point to a point
 * solver with a starting vector extrapolated from the converged neighbours
 * on its delta-line.  Two solvers share this interface: the controlled
 * simulation of the paper (dynamic.c) and, in steady.c, a direct solve of
 * the steady state.  Each solver instance belongs to one thread.
 */
#ifndef MMD_SOLVER_H
#define MMD_SOLVER_H

#include <stddef.h>

#include "solve/controller.h"
#include "core/diagram.h"
#include "model/model.h"

/* When a point counts as converged (scenario [controller] section). */
struct mmd_converge {
    double tol_beta;  /* |beta - beta_ref| at the end, rad                  */
    double tol_rate;  /* max |dx_i/dt| / nominal_i over all states, 1/s     */
    double tol_cn;    /* change of CN and of AY (g) over the last step       */
    double t_first;   /* simulated time before the first check, s           */
    double t_max;     /* simulated time after which the point is abandoned  */
};

struct mmd_solver_config {
    double speed;                         /* m/s                        */
    struct mmd_controller_tuning tuning;  /* dynamic method             */
    struct mmd_converge converge;
    double rtol;                          /* integrator tolerance       */
    double rtol_transient;                /* ... until nearly settled   */
    double comm_step;  /* a stepping model's communication step, s; 0: the
                          model's own, else MMD_COMM_STEP_DEFAULT         */
};

/* The defaults at speed (m/s). */
void mmd_solver_config_default(struct mmd_solver_config *c, double speed);

/* Record a converged point, the same for every solver: status ok, the
 * tether moment mz_ext and drive torque (N.m) at the solution, CN =
 * -mz_ext / wl (wl = W l, scales.h) and AY in g from pt->y, which must
 * already hold the model's outputs there. */
void mmd_point_accept(struct mmd_point *pt, double mz_ext, double drive,
                      double wl);

struct mmd_point_solver {
    size_t n;     /* length of the solution vector (warm-start unit)   */
    /* The warm start: a least-squares polynomial of this degree in beta
     * through the last `history` converged solutions of the delta-line
     * (degree history - 1 interpolates).  A solver whose solutions carry
     * a residual of their own wants a smoothing fit. */
    int history, degree;
    void *ctx;
    /* A starting vector at the operating point (speed, beta, steer) from
     * the model's own guess; with a converged neighbour `near` (or NULL),
     * its yaw rate, tether moment and drive torque are the guess's (a
     * point retried after a failure starts at its own sideslip, with the
     * loops near their neighbour's values; else the yaw-rate guess is 0). */
    int (*guess)(void *ctx, const struct mmd_op *op,
                 const struct mmd_point *near, double *X);
    /* The next solve does not follow the last one (a new line): keep
     * nothing from it, e.g. form fresh Jacobians, so results do not depend
     * on which thread ran what before. */
    void (*forget)(void *ctx);
    /* Converge from X (in: start, out: the solution).  Fills *pt,
     * including pt->y (the model's outputs at the solution).  Returns 0 if
     * converged, else -1 with pt->status saying why. */
    int (*solve)(void *ctx, const struct mmd_op *op, double *X,
                 struct mmd_point *pt);
    void (*destroy)(void *ctx);
};

/* The controlled simulation (dynamic.c). */
int mmd_dynamic_solver(struct mmd_instance *mi,
                       const struct mmd_solver_config *cfg,
                       struct mmd_point_solver *s, char *err, size_t errlen);

/* The controlled simulation of a model that steps itself (stepping.c;
 * mmd_dynamic_solver hands such a model to it). */
int mmd_stepping_solver(struct mmd_instance *mi,
                        const struct mmd_solver_config *cfg,
                        struct mmd_point_solver *s, char *err, size_t errlen);
/* The communication step a stepping model gets: `asked` (> 0), else its
 * own step_size, else MMD_COMM_STEP_DEFAULT. */
double mmd_stepping_comm_step(const struct mmd_model *m, double asked);

/* The direct steady-state solve with KINSOL (steady.c). */
int mmd_steady_solver(struct mmd_instance *mi,
                      const struct mmd_solver_config *cfg,
                      struct mmd_point_solver *s, char *err, size_t errlen);

/* For the dedicated solves at chosen points (linearise.c): the residual
 * the steady method solves, F(z) at (steer, beta) for its n unknowns z
 * (every model state, the tether moment, the drive torque), unscaled;
 * 0, or the model's code (> 0 recoverable, < 0 fatal).  And KINSOL's
 * unit scale of each unknown (1 / its typical magnitude).  ctx is the
 * ctx of a mmd_steady_solver. */
int mmd_steady_residual(void *ctx, double steer, double beta, const double *z,
                        double *F);
const double *mmd_steady_unit_scale(void *ctx);
/* Hand the steady solver dR/dz (n x n, column-major, unscaled) formed at
 * a nearby point: its next solve starts with it instead of a Jacobian of
 * its own (a 14-DOF's costs n residuals).  Returns 0 or -1. */
int mmd_steady_set_jacobian(void *ctx, const double *J);

#endif
