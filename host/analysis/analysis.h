/*
 * analysis.h -- reading an MMD: the trim line, the axle saturation
 * boundaries and the Table 1 metrics of Kang et al. (SAE 2005-01-0417),
 * computed from the converged points of a struct mmd_diagram (unconverged
 * points are ignored); metrics_json.h writes them to DIR/metrics.json.
 *
 * Angles are rad in memory; AY is in g and CN dimensionless as in the
 * diagram.  The metrics carry their units in their names (deg/g, 1/g,
 * 1/deg) because those are the units Table 1 defines them in.  A metric
 * that cannot be computed (no trim line on that side, no points near the
 * origin) is NaN here and null in metrics.json; nothing is invented.
 *
 * Sides.  Index 1 (MMD_SIDE_POS) is AY > 0, a left turn; index 0 is AY < 0.
 * For a saturation boundary the side is the sign of the axle force at its
 * extremum: the POS front boundary is where the front axle's leftward force
 * peaks (quadrant 1, large +delta), the POS rear boundary where the rear
 * axle's leftward force peaks (quadrant 4, which lies at beta < 0).
 */
#ifndef MMD_ANALYSIS_H
#define MMD_ANALYSIS_H

#include <stddef.h>

#include "core/diagram.h"

enum mmd_side { MMD_SIDE_NEG = 0, MMD_SIDE_POS = 1 };

/* Points with |AY| below this (g) count as AY = 0, on both sides: far below
 * any AY a grid resolves, so only an exactly straight-running point is
 * on no side. */
#define MMD_AY_ZERO_G 1e-12

/* A root of CN(beta) = 0 on one delta-line, linearly interpolated between
 * two neighbouring converged points. */
struct mmd_trim_point {
    size_t i_steer;   /* the delta-line                                   */
    size_t j_beta;    /* the root lies between beta-lines j and j + 1     */
    double delta;     /* rad                                              */
    double beta;      /* rad                                              */
    double ay_g;      /* g                                                */
    int principal;    /* 1 if on the trim line proper (mmd_analysis.curve) */
    int after_gap;    /* on the curve, reached across failed points (the
                         link to the previous curve point is assumed, not
                         traced: a picture leaves a gap there)            */
    /* Local metrics (stability for every root, the others on the curve
     * only; NaN where they cannot be formed):                            */
    double steer_gradient_deg_per_g;      /* d(delta)/dAY along the curve */
    double understeer_gradient_deg_per_g; /* that minus l g / V^2         */
    double stability_index_per_g;         /* dCN/dAY along the delta-line */
    double control_per_deg;               /* dCN/d(delta) at this beta    */
};

/* The extremum of one axle's force along one grid line, on one side. */
struct mmd_bound {
    int reached;   /* 0: the force still grows at the last converged point
                      (or the extremum's neighbours did not converge):
                      "not reached", and the fields below are NaN         */
    double at;     /* rad: delta of a front point (found along a beta-line),
                      beta of a rear point (along a delta-line), at the
                      vertex of the parabola through the 3 points around
                      the extreme force                                   */
    double ay_g;   /* AY there (same parabola in the line's variable)    */
    double cn;     /* CN there                                            */
    double force;  /* the axle force there, N                             */
};

struct mmd_bound_line {
    double line;                 /* rad: beta of the beta-line (front) or
                                    delta of the delta-line (rear)        */
    struct mmd_bound side[2];    /* [enum mmd_side]                       */
};

/* Table 1 metrics for one side, or the symmetric headline values. */
struct mmd_metrics {
    /* Slopes at AY -> 0 from a least-squares plane AY(beta, delta),
     * CN(beta, delta) over the converged points of the fit window (see
     * mmd_analysis.fit_*); per side only the window's points with AY of
     * that sign (AY = 0 in both). */
    double steer_gradient_deg_per_g;      /* d(delta)/dAY on CN = 0       */
    double understeer_gradient_deg_per_g; /* minus Ackermann l g / V^2    */
    double stability_index_per_g;         /* dCN/dAY at constant delta;
                                             negative is stable           */
    double control_per_deg;               /* dCN/d(delta) at constant beta */
    size_t fit_points;                    /* points in the fit            */
    /* Limit values.  Per side they are signed (AY < 0 on the NEG side);
     * the headline is the diagram's odd part: (POS - NEG) / 2.           */
    double max_ay_trim_g;   /* largest |AY| on the trim line             */
    double max_ay_g;        /* the diagram's outermost converged point   */
    double cn_at_max_ay;    /* its CN                                    */
    int understeer;         /* 1 when the limit is understeer (CN at the
                               outermost point turns the car out of the
                               turn: CN < 0 on POS, > 0 on NEG), 0 if
                               oversteer, -1 if unknown                  */
};

struct mmd_analysis {
    size_t n_points, n_converged;

    /* Every root, by delta-line (increasing delta), then increasing beta. */
    size_t n_trim;
    struct mmd_trim_point *trim;

    /* The trim line proper: indices into trim, in order along the curve.
     * It is traced as the CN = 0 contour through the grid cells, both ways
     * from the root of smallest |beta| on the delta-line nearest 0
     * (trim[curve[curve_start]]), so it follows folds (an oversteering car
     * past its limit crosses one delta-line twice) and is not hijacked by
     * other branches; where failed points block the trace it resumes at
     * the nearest root on the next delta-line (after_gap).  The direction
     * of increasing delta at the start comes after curve_start. */
    size_t n_curve, curve_start;
    size_t *curve;

    /* Front boundary: one entry per beta-line, in d->beta order.
     * Rear boundary: one entry per delta-line, in d->steer order. */
    size_t n_front, n_rear;
    struct mmd_bound_line *front, *rear;

    /* The slope-fit window: converged points with |beta| <= fit_beta and
     * |delta| <= fit_delta, where each is the distance from 0 to the
     * second-nearest grid line: the lines through and next to the origin
     * (a 3 x 3 patch on a grid through 0), so the plane fit is the central
     * difference there, made robust to a missing point. */
    double fit_beta, fit_delta;   /* rad */
    double ackermann_deg_per_g;   /* l g / V^2 in deg/g                  */

    struct mmd_metrics headline;
    struct mmd_metrics side[2];   /* [enum mmd_side]                     */

    /* NULL: no dedicated solve ran here.  Else the values dedicated
     * solves of the model replaced, and how (dedicated.h). */
    struct mmd_dedicated *dedicated;
    /* 1: the metrics and boundaries above are the model's: from the
     * dedicated solves (dedicated set), or read from a metrics.json that
     * the run with the model wrote (mmd_analysis_read, metrics_json.h);
     * 0: the grid's alone. */
    int from_model;
};


/* Analyse a diagram.  Returns 0, or -1 with a message (no converged point,
 * no fy_front/fy_rear output, out of memory); *a is then empty and safe to
 * free.  a does not point into d. */
int mmd_analyze(const struct mmd_diagram *d, struct mmd_analysis *a,
                char *err, size_t errlen);
void mmd_analysis_free(struct mmd_analysis *a);

/* The analysis of a diagram without points (mmd metrics: the dedicated
 * solves alone): no trim contour, no boundary lines, every metric NaN
 * (limit balance unknown), the Ackermann gradient from d's speed and
 * wheelbase. */
void mmd_analysis_init_empty(const struct mmd_diagram *d,
                             struct mmd_analysis *a);

/* The front boundary's delta on an arbitrary beta, and the rear
 * boundary's beta on an arbitrary delta, linearly interpolated between the
 * two grid lines around it (fields of *out likewise).  Returns 0 when
 * found; 1 when the boundary is not reached on one of those lines; -1 when
 * the value lies outside the grid's lines or side is no enum mmd_side. */
int mmd_analysis_front_bound(const struct mmd_analysis *a, double beta,
                             int side, struct mmd_bound *out);
int mmd_analysis_rear_bound(const struct mmd_analysis *a, double delta,
                            int side, struct mmd_bound *out);

#endif
