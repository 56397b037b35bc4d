/*
 * tether_ay.c -- a known-bad test plugin: the linear bicycle whose vendor
 * applied the tether moment as a lateral force at the front axle,
 * Mz_ext / a, and so let it into AY (plugin-api.h forbids it: a pure moment
 * does not accelerate the CG).  `mmd plugin check` must fail accel_mz_ext.
 */
#define BICYCLE_ID "org.mmd.test.tether-ay"
#define BICYCLE_NAME "tether_ay"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (known-bad test plugin): AY depends on the tether."
#define CG_EXTRA_FORCE(u) ((u)[MMD_IN_MZ_EXT] / 1.014)
#include "linear_bicycle.h"
