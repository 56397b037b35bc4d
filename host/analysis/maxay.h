/*
 * maxay.h -- the largest lateral acceleration of an MMD, each side, from
 * dedicated steady solves of the model: the largest sigma AY (sigma = +1
 * for a left turn, -1 for a right one) over every (delta, beta) with
 * |delta|, |beta| <= MMD_BOUND_LIMIT_DEG at the diagram's speed, the
 * outermost point of the set of steady states the diagram can reach.
 * It does not depend on the grid, and it is >= the trim line's largest AY
 * (the trim line is a curve in that set).
 *
 * Where the maximum lies inside the limits, the gradient of AY in
 * (delta, beta) vanishes there: it is located by Newton on that gradient
 * (gradient from the linearised steady state, linearise.h; Hessian by
 * differences of gradients 1e-4 rad apart) inside a trust region, which
 * falls back to steepest ascent where the Hessian is not negative
 * definite; every accepted step raises AY.  A coordinate that reaches the
 * limit with AY still growing outwards is held there (at_limit).  The
 * ascent starts
 * from two places, the trim line's fold (trim.h, grid-independent) and the
 * grid's outermost converged point, and the larger result is kept.
 */
#ifndef MMD_MAXAY_H
#define MMD_MAXAY_H

#include "analysis/analysis.h"
#include "analysis/trim.h"
#include "solve/linearise.h"

/* Stop when the Newton step is below this (rad in (delta, beta)): AY is
 * then within ~1e-12 g of its maximum (quadratic there). */
#define MMD_MAXAY_XTOL_RAD 1e-7

struct mmd_maxay_side {
    int found;          /* 1: located (how "solved" or "at_limit")        */
    int at_limit;       /* 1: found at the limit, AY still growing there:
                           the side has no maximum within the limits, and
                           the analysis keeps the grid's value (as trim.h
                           does for a trim line that does not fold)      */
    char how[80];       /* "solved", "at_limit" (AY still grows at the
                           limit; the largest there), or why not found   */
    char start[16];     /* the start that gave it: "trim_fold" or "grid" */
    double ay_g, cn;    /* AY (signed, g) and CN there                    */
    double delta, beta; /* rad                                            */
    double grad_g_per_rad; /* |d(AY)/d(delta, beta)| left at the point
                              (over the free coordinates)               */
    int iterations;     /* of the ascent that gave it                     */
};

struct mmd_maxay {
    struct mmd_maxay_side side[2];   /* [enum mmd_side] */
};

/* Both sides, starting from t's folds (when found) and d's outermost
 * points.  A side with no start or no converged ascent says why in how. */
void mmd_maxay_solve(struct mmd_lin *l, const struct mmd_diagram *d,
                     const struct mmd_trim *t, struct mmd_maxay *m);

#endif
