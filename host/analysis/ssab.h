/*
 * ssab.h -- stability and controllability margins of a manoeuvre read off
 * an MMD of the same model at the same speed: the SSAB-style metric of
 * Hoffman et al. as used by Kang et al. (SAE 2005-01-0417, Figs. 3, 4, 11,
 * 12).
 *
 * At every sample (beta, delta, AY) of a manoeuvre:
 *
 *   side s     the boundaries of the turn the car is in: POS (left turn,
 *              MMD_SIDE_POS of analysis.h) when AY >= 0, else NEG.  AY's
 *              sign is the direction the tires are pushing the car, so it
 *              names the boundaries the car is heading for; at AY = 0 both
 *              sides are equally far by symmetry, and POS is taken.
 *   stability  degrees of sideslip from the current beta to the rear-
 *   margin     saturation boundary along the current delta-line:
 *                sigma (beta - beta_rear(delta, s)),  sigma = +1 (POS), -1 (NEG)
 *              The POS rear boundary lies at beta < 0 (the tail swings out
 *              of a left turn towards negative sideslip), so the margin is
 *              positive while the rear axle can still add lateral force.
 *   control    degrees of road-wheel steer from the current delta to the
 *   margin     front-saturation boundary along the current beta-line:
 *                sigma (delta_front(beta, s) - delta)
 *              positive while more steer still adds front lateral force.
 *
 * beta_rear and delta_front come from mmd_analysis_rear_bound and
 * mmd_analysis_front_bound (linear between the two grid lines around the
 * sample).  Flags, per margin (enum mmd_margin_status):
 *   ok        inside the diagram, short of the boundary (margin >= 0);
 *   beyond    inside the diagram, past the boundary (margin < 0, kept:
 *             the boundary itself is interpolated inside the grid);
 *   outside   beta or delta outside the grid's lines: no value (NaN), the
 *             diagram is not extrapolated;
 *   no_bound  the boundary is not reached on a grid line around the
 *             sample (the axle force still grows at the grid's edge, or
 *             points there did not converge): no value (NaN).
 */
#ifndef MMD_SSAB_H
#define MMD_SSAB_H

#include <stddef.h>

#include "analysis/analysis.h"

enum mmd_margin_status {
    MMD_MARGIN_OK = 0,
    MMD_MARGIN_BEYOND = 1,
    MMD_MARGIN_OUTSIDE = 2,
    MMD_MARGIN_NO_BOUND = 3,
    MMD_MARGIN_NUM_STATUS = 4
};

struct mmd_margins {
    int side;              /* enum mmd_side                              */
    double stability;      /* rad; NaN when outside / no_bound           */
    double control;        /* rad; likewise                              */
    int stability_status;  /* enum mmd_margin_status                     */
    int control_status;
    double beta_rear;      /* rad: the rear boundary on this delta-line  */
    double delta_front;    /* rad: the front boundary on this beta-line  */
};

/* The margins of one sample (beta, delta in rad; AY in g). */
void mmd_ssab_margins(const struct mmd_analysis *a, double beta,
                      double delta, double ay_g, struct mmd_margins *m);

/* "ok", "beyond", "outside", "no_bound". */
const char *mmd_margin_status_name(int status);

/* The smallest value of one margin over a manoeuvre. */
struct mmd_margin_min {
    int found;          /* some sample had a value                       */
    size_t index;       /* its sample                                    */
    double value;       /* rad                                           */
    size_t count[MMD_MARGIN_NUM_STATUS];   /* samples by status          */
};

struct mmd_ssab_summary {
    struct mmd_margin_min stability, control;
};

void mmd_ssab_summarize(const struct mmd_margins *m, size_t n,
                        struct mmd_ssab_summary *s);

#endif
