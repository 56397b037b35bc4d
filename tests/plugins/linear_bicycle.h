/*
 * linear_bicycle.h -- the axle model of the linear test plugins: the
 * textbook linear bicycle (Gillespie, Fundamentals of Vehicle Dynamics
 * ch. 6; docs/models.md §3.1), small angles throughout, so its steady states
 * match the closed forms exactly:
 *
 *   alpha_f = (vy + a r)/vx - delta,  alpha_r = (vy - b r)/vx,
 *   Fyf = -Cf alpha_f,  Fyr = -Cr alpha_r  (axle forces, ISO 8855),
 *   ax = drive/(Rw m),  ay = (Fyf + Fyr)/m,
 *   dvx/dt = ax + vy r,  dvy/dt = ay - vx r,
 *   dr/dt = (a Fyf - b Fyr + Mz_ext)/Iz.
 *
 * Defaults are the Big Car of SAE 2005-01-0417 with the axle cornering
 * stiffnesses of docs/models.md §4.  The rigid body and descriptor are
 * bicycle_base.h's.  A plugin defines BICYCLE_ID, BICYCLE_NAME and
 * BICYCLE_DESCRIPTION (and may define REAR_EXTRA_FORCE(t), the name of the
 * unused roll-stiffness parameter LB_ROLL_PARAM, and a lateral force on the
 * body CG_EXTRA_FORCE(u) that enters AY), then includes this file once.
 */
#ifndef MMD_TEST_LINEAR_BICYCLE_H
#define MMD_TEST_LINEAR_BICYCLE_H

#include <math.h>

#include "plugin-api.h"

/* An extra lateral force on the rear axle at time t, N (none unless the
 * plugin defines it). */
#ifndef REAR_EXTRA_FORCE
#define REAR_EXTRA_FORCE(t) ((void)(t), 0.0)
#endif
/* An extra lateral force on the body from the inputs u, N (none). */
#ifndef CG_EXTRA_FORCE
#define CG_EXTRA_FORCE(u) ((void)(u), 0.0)
#endif
#ifndef LB_ROLL_PARAM
#define LB_ROLL_PARAM "suspension.roll_stiffness"
#endif

enum { P_MASS, P_L, P_A, P_IZ, P_CF, P_CR, P_RATIO, P_RW, P_TRACK, P_WIDTH,
       P_ROLL, N_PARAMS };

static const struct mmd_param params[N_PARAMS] = {
    {"vehicle.mass", "kg", "1707", 1, 1e5, NULL, MMD_PARAM_REAL, 0,
     "total mass (Big Car: 1527 sprung + 180 unsprung)"},
    {"vehicle.wheelbase", "m", "2.69", 0.5, 10, NULL, MMD_PARAM_REAL, 0,
     "wheelbase (Big Car)"},
    {"vehicle.cg_to_front", "m", "1.014", 0, 10, NULL, MMD_PARAM_REAL, 0,
     "front axle to CG, < wheelbase (Big Car)"},
    {"vehicle.yaw_inertia", "kg.m2", "2901", 1, 1e6, NULL, MMD_PARAM_REAL, 0,
     "yaw inertia about the CG (docs/models.md §4: k^2/(ab) = 1)"},
    {"tire.front_cornering_stiffness", "N/rad", "158690", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "front axle, both tires (docs/models.md §4)"},
    {"tire.rear_cornering_stiffness", "N/rad", "119089", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "rear axle, both tires (docs/models.md §4)"},
    {"steering.ratio", "", "16", 1, 100, NULL, MMD_PARAM_REAL, 0,
     "steering-wheel angle per road-wheel angle (Big Car)"},
    {"wheel.radius", "m", "0.33", 0.05, 2, NULL, MMD_PARAM_REAL, 0,
     "effective rolling radius, turns drive torque into force"},
    {"vehicle.track", "m", "1.54", 0.1, 5, NULL, MMD_PARAM_REAL, 0,
     "mean track width (Big Car)"},
    {"vehicle.width", "m", "1.85", 0.1, 5, NULL, MMD_PARAM_REAL, 0,
     "overall width (assumed, docs/models.md §4)"},
    {LB_ROLL_PARAM, "N.m/rad", "105300", 0, 1e7, NULL,
     MMD_PARAM_REAL, MMD_PARAM_UNUSED,
     "total roll stiffness; a bicycle does not roll"},
};

struct axles {
    double cf, cr;
};

#include "bicycle_base.h"

static void axles_setup(struct bicycle *s)
{
    s->axles.cf = s->p[P_CF];
    s->axles.cr = s->p[P_CR];
}

static int axle_forces(const struct bicycle *s, double t, const double *x,
                       const double *u, struct bicycle_forces *f)
{
    if (!(x[0] > 0.1)) {
        if (s->host && s->host->log)
            s->host->log(s->host->host_data, MMD_LOG_ERROR,
                         "vx <= 0.1 m/s: the linear bicycle needs forward "
                         "speed");
        return -1;
    }
    f->af = (x[1] + s->a * x[2]) / x[0] - u[MMD_IN_STEER];
    f->ar = (x[1] - s->b * x[2]) / x[0];
    f->fyf = -s->axles.cf * f->af;
    f->fyr = -s->axles.cr * f->ar + REAR_EXTRA_FORCE(t);
    f->ax = u[MMD_IN_DRIVE] / (s->p[P_RW] * s->m);
    f->ay = (f->fyf + f->fyr + CG_EXTRA_FORCE(u)) / s->m;
    f->mz = s->a * f->fyf - s->b * f->fyr;
    return 0;
}

#endif
