/*
 * linearise.h -- dedicated steady solves at chosen (steer, beta), and the
 * derivatives of the steady state there with respect to steer and
 * sideslip.
 *
 * The solve is the steady method's (steady.c: KINSOL on every state
 * derivative = 0, beta = beta_ref, path speed = V; unknowns every state,
 * the tether moment and the drive torque), whatever method swept the
 * grid: the steady state is the same.  The derivatives come from the
 * implicit function theorem on that residual R(z; delta, beta) = 0:
 *
 *     dz/dp = -(dR/dz)^-1 dR/dp,   p = delta or beta,
 *
 * with dR/dz and dR/d(delta) by differences of the residual and
 * dR/d(beta) exact (beta enters only the sideslip equation, with -1);
 * outputs (AY, the axle forces) then by a difference of the
 * model's outputs along (dz/dp, dp).  CN = -mz_ext / (W l), so dCN/dp is
 * the tether moment's row of dz/dp.  The solves and the derivatives are
 * used by analysis/origin.c (metrics at AY -> 0) and analysis/trim.c (the
 * trim line); analysis/boundary.c (axle saturation) uses the solves only,
 * its slopes being differences of solves along the line.
 */
#ifndef MMD_LINEARISE_H
#define MMD_LINEARISE_H

#include <stddef.h>

#include "core/diagram.h"
#include "model/model.h"
#include "solve/solver.h"

enum { MMD_P_STEER = 0, MMD_P_BETA = 1 };

/* Derivatives of a steady state with respect to [MMD_P_STEER] and
 * [MMD_P_BETA], per rad. */
struct mmd_slopes {
    double ay_g[2];      /* g/rad   */
    double cn[2];        /* 1/rad   */
    double fy_front[2];  /* N/rad   */
    double fy_rear[2];   /* N/rad   */
};

struct mmd_lin {
    struct mmd_instance *mi;
    struct mmd_point_solver ps;   /* the steady method's, for this work  */
    size_t n, nx;
    double speed;                 /* m/s                                 */
    double wl;                    /* W l, N.m                            */
    /* The last solution: */
    double steer, beta;           /* rad                                 */
    double *z;                    /* n unknowns                          */
    struct mmd_point pt;          /* AY, CN, outputs (pt.y)              */
    double *dz[2];                /* dz/dp of the last mmd_lin_slopes    */
    /* Work counts, for metrics.json: */
    long solves, failed, rhs_evals;
    double *work;                 /* scratch                             */
    double *y;                    /* outputs, guarded (model/call.h)     */
    int *ipiv;
};

/* A steady solver on mi for dedicated solves.  Returns 0 or -1. */
int mmd_lin_init(struct mmd_lin *l, struct mmd_instance *mi,
                 const struct mmd_solver_config *cfg, char *err,
                 size_t errlen);
void mmd_lin_free(struct mmd_lin *l);

/* Solve at (steer, beta) from z0 (n unknowns; NULL: the model's own
 * initial state).  0: l->z, l->pt hold the solution; -1: not converged
 * (l->pt.status says why; l->z is then undefined). */
int mmd_lin_solve(struct mmd_lin *l, double steer, double beta,
                  const double *z0);

/* The derivatives at the last solution (and l->dz), by central
 * differences (central = 1: ~1e-10 relative, 2 n + 2 residuals) or
 * forward ones (0: ~1e-7, n + 2).  Returns 0, or -1 when the residual
 * fails or its Jacobian is singular. */
int mmd_lin_slopes(struct mmd_lin *l, int central, struct mmd_slopes *s);

/* A start for (steer, beta) from a solution z at (steer0, beta0) and its
 * l->dz: z + dz/dp dp (first-order predictor) into out. */
void mmd_lin_predict(const struct mmd_lin *l, const double *z, double dsteer,
                     double dbeta, double *out);

/* The unknowns of grid point (i, j) as a start (model states from d->x,
 * tether moment and drive torque from the point) into out; -1 if the
 * diagram kept no states or the point did not converge. */
int mmd_lin_grid_start(const struct mmd_lin *l, const struct mmd_diagram *d,
                       size_t i, size_t j, double *out);

#endif
