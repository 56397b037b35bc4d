/*
 * bicycle.h -- the template's linear bicycle (plugins/template/template.c:
 * Gillespie ch. 6, Fy = -C alpha per axle, small-angle slips, rear drive)
 * as one function, shared by the test FMUs (tests/fmu/bicycle_fmu.c) and
 * their native twin (tests/plugins/fmu_twin.c), so an FMU's diagram can be
 * compared with a plugin's of the very same equations.
 */
#ifndef MMD_TEST_BICYCLE_H
#define MMD_TEST_BICYCLE_H

#include <math.h>

enum { BIKE_MASS, BIKE_L, BIKE_A, BIKE_IZ, BIKE_CF, BIKE_CR, BIKE_RATIO,
       BIKE_RADIUS, BIKE_TRACK, BIKE_WIDTH, BIKE_NP };

/* The template's defaults (Big Car values). */
static const double bike_defaults[BIKE_NP] = {1707,  2.69, 1.014, 2901, 79345,
                                              59545, 16,   0.33,  1.54, 1.85};

/* x = (vx, vy, r), u = (steer, mz_ext, drive), ISO 8855 and SI; y gets the
 * nine standard outputs, xdot the state derivatives.  Returns 0, 1 below
 * 0.1 m/s (slip angles need forward speed), -1 for non-finite input. */
static inline int bike_eval(const double *p, const double *x,
                            const double *u, double *y, double *xdot)
{
    double a = p[BIKE_A], b = p[BIKE_L] - p[BIKE_A], vx = x[0], fyf, fyr;

    if (!isfinite(vx + x[1] + x[2] + u[0] + u[1] + u[2]))
        return -1;
    if (vx < 0.1)
        return 1;
    fyf = -2.0 * p[BIKE_CF] * ((x[1] + a * x[2]) / vx - u[0]);
    fyr = -2.0 * p[BIKE_CR] * (x[1] - b * x[2]) / vx;
    y[0] = vx;
    y[1] = x[1];
    y[2] = x[2];
    y[3] = u[2] / p[BIKE_RADIUS] / p[BIKE_MASS];
    y[4] = (fyf + fyr) / p[BIKE_MASS];
    y[5] = a * fyf - b * fyr;
    y[6] = fyf;
    y[7] = fyr;
    y[8] = 0.0;
    xdot[0] = y[3] + x[2] * x[1];
    xdot[1] = y[4] - x[2] * vx;
    xdot[2] = (y[5] + u[1]) / p[BIKE_IZ];
    return 0;
}

#endif
