/*
 * boundary.h -- the axle saturation boundaries from dedicated steady
 * solves: along each delta-line, the sideslip where the rear axle's
 * lateral force peaks (one peak per side: the largest leftward force for
 * MMD_SIDE_POS, the largest rightward for NEG), and along each beta-line
 * the steer where the front axle's force peaks.
 *
 * Each line starts from the grid's largest force on it.  When the grid's
 * neighbours there are lower, they bracket the peak, and Newton on
 * dF/dx = 0 locates it.  Its slope and curvature are differences of
 * dedicated solves a small step apart (linearise.h's mmd_lin_solve):
 * three solves an iteration, or two with the curvature of a recent line
 * when the start was predicted from the previous lines.  Newton starts at
 * the previous lines' peak (its position and state extrapolated from the
 * last two lines) when that lies in the bracket, else at the vertex of
 * the parabola through the three grid values.  When the grid's largest
 * force lies at its edge, or a neighbour did not converge, the line is
 * walked on outwards (steps of MMD_BOUND_STEP_DEG doubling to 4 deg)
 * until the force falls, up to MMD_BOUND_LIMIT_DEG of sideslip (rear) or
 * road-wheel steer (front), then Newton in that bracket.  Where Newton
 * fails, parabolic steps (peak_in) take over.  "Not reached" means the
 * force still grows at the limit, or no steady state exists on the way
 * there (how says which).  Peaks are located to MMD_BOUND_XTOL_RAD.  A
 * peak between two steps of the walk is missed only if the force rises
 * past it again within the step.
 */
#ifndef MMD_BOUNDARY_H
#define MMD_BOUNDARY_H

#include "analysis/analysis.h"
#include "solve/linearise.h"

/* The physical limit a boundary is followed to: 25 deg of sideslip or of
 * road-wheel steer, past any passenger-car tire's peak slip (5-15 deg)
 * and the steering's lock (about 35 deg road wheel at the inner wheel,
 * ~25 at the axle's mean). */
#define MMD_BOUND_LIMIT_DEG 25.0
/* First step of the walk past the grid: 0.5 deg, doubling to 4 deg while
 * the force grows; a tire's force peak is wider than that, so it is not
 * stepped over (a dip and rise within one step would be). */
#define MMD_BOUND_STEP_DEG 0.5
/* Location tolerance of a peak: 2e-5 rad (1.1e-3 deg).  A peak is flat:
 * 2e-5 rad from it the force differs by ~1e-8 of itself, so locating it
 * by values alone stops near 1e-5 rad; Newton on the slope does better,
 * and this bounds what its last step leaves. */
#define MMD_BOUND_XTOL_RAD 2e-5

enum mmd_bound_how {
    MMD_BOUND_GRID = 0,        /* kept from the grid (no dedicated solve)  */
    MMD_BOUND_SOLVED = 1,      /* located by dedicated solves              */
    MMD_BOUND_AT_LIMIT = 2,    /* not reached: the force grows to the limit */
    MMD_BOUND_NO_STEADY = 3,   /* not reached: no steady state on the way  */
    MMD_BOUND_NO_FORCE = 4,    /* not reached: no force of that side's sign */
    MMD_BOUND_NOT_LOCATED = 5  /* a peak bracketed but not located         */
};

const char *mmd_bound_how_name(int how);

/* Replace a->front[] and a->rear[] by dedicated solves; how_front[j][s]
 * and how_rear[i][s] say how each was found. */
void mmd_boundary_solve(struct mmd_lin *l, const struct mmd_diagram *d,
                        struct mmd_analysis *a, unsigned char (*how_front)[2],
                        unsigned char (*how_rear)[2]);

#endif
