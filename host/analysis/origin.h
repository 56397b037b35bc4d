/*
 * origin.h -- the metrics at AY -> 0 from the model at the origin:
 * the derivatives of the steady state with respect to steer and sideslip
 * at (delta, beta) = (0, 0), from the linearised steady-state equations
 * (linearise.h), cross-checked by central differences of dedicated
 * solves at (+-h, 0) and (0, +-h).  Nothing here depends on the grid.
 *
 * With Ab = dAY/d(beta), Ad = dAY/d(delta), Cb = dCN/d(beta),
 * Cd = dCN/d(delta) (per rad, AY in g) the Table 1 metrics are
 *   stability index  dCN/dAY at constant delta          = Cb / Ab
 *   control          dCN/d(delta) at constant beta      = Cd
 *   control at constant AY  dCN/d(delta) on an AY line  = Cd - Cb Ad / Ab
 *   steer gradient   d(delta)/dAY on the trim line CN = 0
 *                                                       = Cb / (Ad Cb - Ab Cd)
 *   understeer gradient  steer gradient - l g / V^2 (the Ackermann part).
 */
#ifndef MMD_ORIGIN_H
#define MMD_ORIGIN_H

#include "analysis/analysis.h"
#include "solve/linearise.h"

struct mmd_origin {
    int ok;                   /* 0: could not be computed (status says why) */
    char status[96];
    struct mmd_slopes lin;    /* from the linearisation                     */
    struct mmd_slopes fd;     /* from central differences of solves         */
    double h;                 /* their step, rad                            */
    double crosscheck_rel;    /* largest |fd - lin| / |lin| of AY and CN's
                                 four derivatives                           */
    double control_at_constant_ay_per_deg;
};

/* The four metrics (deg/g, 1/g, 1/deg) of struct mmd_metrics from the
 * derivatives s (ackermann in deg/g); the others are left alone. */
void mmd_metrics_from_slopes(const struct mmd_slopes *s,
                             double ackermann_deg_per_g,
                             struct mmd_metrics *m);

/* Linearise at the origin and cross-check.  Returns 0 or -1 (o->status). */
int mmd_origin_solve(struct mmd_lin *l, struct mmd_origin *o);

#endif
