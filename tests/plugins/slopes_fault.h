/*
 * slopes_fault.h -- the linear bicycle of fault.h with a fault made in
 * outputs() only where the slopes of the dedicated solves (linearise.c)
 * call it: at a state derivatives() was not last called at, right after
 * another outputs() call at such a state.  The steady solver calls
 * outputs() and derivatives() at the same state (a residual, then a
 * point's outputs at the state of its last residual), never two fresh
 * outputs() in a row; the slopes do (the outputs at z + h dz, then at
 * z - h dz), and never at once after a residual.
 *
 * A plugin defines FAULT_NAME and FAULT_SLOPES(), an expression that
 * runs the fault and gives what outputs() returns, then includes this
 * file once.  Each thread keeps its own history (one instance per
 * thread in the host).
 */
#ifndef MMD_TEST_SLOPES_FAULT_H
#define MMD_TEST_SLOPES_FAULT_H

#include <string.h>

static _Thread_local double slopes_last_x[3]; /* derivatives()' last state */
static _Thread_local int slopes_fresh;        /* the last call was a fresh
                                                 outputs()                */

static int slopes_derivatives(const double *x)
{
    memcpy(slopes_last_x, x, sizeof slopes_last_x);
    slopes_fresh = 0;
    return 0;
}

static int slopes_outputs(const double *x)
{
    int fresh = memcmp(x, slopes_last_x, sizeof slopes_last_x) != 0;
    int twice = fresh && slopes_fresh;

    slopes_fresh = fresh;
    return twice ? (FAULT_SLOPES()) : 0;
}

#define BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot)                           \
    ((void)(s), (void)(t), (void)(xdot), slopes_derivatives(x))
#define BICYCLE_AFTER_OUTPUTS(s, t, x, y)                                  \
    ((void)(s), (void)(t), (void)(y), slopes_outputs(x))

#include "fault.h"

#endif
