/*
 * fault.h -- what the fault-injection test plugins share: the linear
 * bicycle of linear_bicycle.h with one common mistake of a vendor's model,
 * made only where the sideslip of the state is beyond 5 deg, so a diagram
 * has points that converge and points the fault costs.
 *
 * A plugin defines FAULT_NAME (the model's name and id suffix) and one of
 *   FAULT_DERIVATIVES(s, x, xdot)  run at the end of derivatives() when
 *                                  |beta| > 5 deg, its value returned;
 *   FAULT_OUTPUTS(s, x, y)         the same at the end of outputs();
 *   FAULT_BAND                     (a test of its own, see fault_band.c)
 * then includes this file once.
 */
#ifndef MMD_TEST_FAULT_H
#define MMD_TEST_FAULT_H

#include <math.h>
#include <stdlib.h>

#define FAULT_STR2(x) #x
#define FAULT_STR(x) FAULT_STR2(x)
#define BICYCLE_ID "org.mmd.test." FAULT_STR(FAULT_NAME)
#define BICYCLE_NAME FAULT_STR(FAULT_NAME)
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (test plugin) that misbehaves where |sideslip| > 5 "   \
    "deg."

/* |sideslip| of the state, deg. */
static inline double fault_beta_deg(const double *x)
{
    return fabs(atan2(x[1], x[0])) * 180.0 / 3.14159265358979323846;
}

#ifdef FAULT_DERIVATIVES
#define BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot)                           \
    (fault_beta_deg(x) > 5.0 ? (FAULT_DERIVATIVES(s, x, xdot)) : 0)
#endif
#ifdef FAULT_OUTPUTS
#define BICYCLE_AFTER_OUTPUTS(s, t, x, y)                                  \
    (fault_beta_deg(x) > 5.0 ? (FAULT_OUTPUTS(s, x, y)) : 0)
#endif

#include "linear_bicycle.h"

#endif
