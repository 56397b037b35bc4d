/*
 * global_scratch.c -- a known-bad test plugin: the linear bicycle of
 * linear_bicycle.h, but its axle model works in a global scratch struct
 * (a "work area" shared by every instance), so two instances on two
 * threads overwrite each other's slip angles.  Serial runs are right;
 * `mmd plugin check` must fail thread_safe.  The scratch is volatile so
 * the compiler keeps the loads and stores where the source has them, and
 * a tire "relaxation" loop between store and load keeps the window open
 * for most of each call, as a real tire model's work would.
 */
#include <math.h>

#include "plugin-api.h"

enum { P_MASS, P_L, P_A, P_IZ, P_CF, P_CR, P_RATIO, P_RW, P_TRACK, P_WIDTH,
       N_PARAMS };

static const struct mmd_param params[N_PARAMS] = {
    {"vehicle.mass", "kg", "1707", 1, 1e5, NULL, MMD_PARAM_REAL, 0, "mass"},
    {"vehicle.wheelbase", "m", "2.69", 0.5, 10, NULL, MMD_PARAM_REAL, 0,
     "wheelbase"},
    {"vehicle.cg_to_front", "m", "1.014", 0, 10, NULL, MMD_PARAM_REAL, 0,
     "front axle to CG"},
    {"vehicle.yaw_inertia", "kg.m2", "2901", 1, 1e6, NULL, MMD_PARAM_REAL, 0,
     "yaw inertia"},
    {"tire.front_cornering_stiffness", "N/rad", "158690", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "front axle"},
    {"tire.rear_cornering_stiffness", "N/rad", "119089", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "rear axle"},
    {"steering.ratio", "", "16", 1, 100, NULL, MMD_PARAM_REAL, 0, "ratio"},
    {"wheel.radius", "m", "0.33", 0.05, 2, NULL, MMD_PARAM_REAL, 0,
     "rolling radius"},
    {"vehicle.track", "m", "1.54", 0.1, 5, NULL, MMD_PARAM_REAL, 0, "track"},
    {"vehicle.width", "m", "1.85", 0.1, 5, NULL, MMD_PARAM_REAL, 0, "width"},
};

struct axles {
    double cf, cr;
};

#define BICYCLE_ID "org.mmd.test.global-scratch"
#define BICYCLE_NAME "global_scratch"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (known-bad test plugin): global scratch state."
#include "bicycle_base.h"

/* THE FLAW: one work area for every instance. */
static volatile struct {
    double af, ar, settle;
} scratch;

static void axles_setup(struct bicycle *s)
{
    s->axles.cf = s->p[P_CF];
    s->axles.cr = s->p[P_CR];
}

static int axle_forces(const struct bicycle *s, double t, const double *x,
                       const double *u, struct bicycle_forces *f)
{
    (void)t;
    if (!(x[0] > 0.1))
        return -1;
    scratch.af = (x[1] + s->a * x[2]) / x[0] - u[MMD_IN_STEER];
    scratch.ar = (x[1] - s->b * x[2]) / x[0];
    /* a relaxation that converges to 1 exactly: work, not a result */
    scratch.settle = 0.0;
    for (int k = 0; k < 200; k++)
        scratch.settle = scratch.settle + 0.5 * (1.0 - scratch.settle);
    f->af = scratch.af * (scratch.settle >= 1.0 ? 1.0 : 1.0);
    f->ar = scratch.ar;
    f->fyf = -s->axles.cf * f->af;
    f->fyr = -s->axles.cr * f->ar;
    f->ax = u[MMD_IN_DRIVE] / (s->p[P_RW] * s->m);
    f->ay = (f->fyf + f->fyr) / s->m;
    f->mz = s->a * f->fyf - s->b * f->fyr;
    return 0;
}
