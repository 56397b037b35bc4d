/*
 * buzz.c -- a test plugin that never reaches a steady state: the linear
 * bicycle of linear_bicycle.h with a shaker on the rear axle, 20 kN at
 * 2e4 rad/s (3 kHz).  The lateral velocity it drives (6e-4 m/s) is far
 * above the tolerances, so the integrator must follow it in microsecond
 * steps; the host must give such a point up after bounded work (a step
 * limit), not integrate it to t_max.
 */
#define BICYCLE_ID "org.mmd.test.buzz"
#define BICYCLE_NAME "buzz"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (test plugin) whose rear axle is shaken at 3 kHz "    \
    "with 20 kN: it never settles."
#define REAR_EXTRA_FORCE(t) (2e4 * sin(2e4 * (t)))
#include "linear_bicycle.h"
