/*
 * trim.h -- the trim line (CN = 0) from dedicated steady solves, and its
 * largest lateral acceleration.
 *
 * From the origin, each side (AY > 0, then AY < 0) is solved at AY levels
 * every MMD_TRIM_LEVEL_G: Newton in (delta, beta) on CN = 0, AY = level,
 * with the Jacobian from the linearised steady state (linearise.h), each
 * level started from the last along the trim line's tangent.  Levels stop
 * where the line folds: the largest trim AY is where AY stops growing
 * along the line.  Past the last level the line is followed by
 * pseudo-arclength continuation in (delta, beta) (CN = 0 and a step along
 * the tangent), and the fold, where d(AY)/ds = 0, is bracketed and located
 * by the Illinois method to MMD_TRIM_FOLD_TOL_RAD of arclength, which puts
 * AY within ~1e-8 g of its maximum (AY is quadratic in s there).  The line
 * is followed up to MMD_BOUND_LIMIT_DEG of steer or sideslip.
 */
#ifndef MMD_TRIM_H
#define MMD_TRIM_H

#include <stddef.h>

#include "analysis/analysis.h"
#include "solve/linearise.h"

#define MMD_TRIM_LEVEL_G 0.05
#define MMD_TRIM_FOLD_TOL_RAD 1e-6
/* Levels per side at most: 20 g at MMD_TRIM_LEVEL_G, far past any tire. */
#define MMD_TRIM_MAX_LEVELS 400

struct mmd_trim_level {
    double ay_g, delta, beta;   /* g, rad, rad                           */
    struct mmd_metrics m;       /* the four local metrics (steer and
                                   understeer gradient along the line,
                                   stability, control); others unset    */
};

struct mmd_trim_side {
    size_t n;                   /* levels solved (AY of the side's sign) */
    struct mmd_trim_level *lv;
    int max_found;              /* 1: the fold located                   */
    char status[96];            /* how the line ended                    */
    double max_ay_g, max_delta, max_beta;
    double max_slope_g_per_rad; /* d(AY)/ds left at the located maximum  */
};

struct mmd_trim {
    struct mmd_trim_side side[2];   /* [enum mmd_side] */
};

/* Both sides.  Returns 0; a side that could not start says so in its
 * status (max_found 0). */
int mmd_trim_solve(struct mmd_lin *l, double ackermann_deg_per_g,
                   struct mmd_trim *t);
void mmd_trim_free(struct mmd_trim *t);

#endif
