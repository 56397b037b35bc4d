/*
 * peaked.c -- a test plugin: a single-track (bicycle) car whose axle
 * forces peak and fall off, so its MMD has both saturation boundaries
 * inside a modest grid (the manoeuvre and SSAB tests need them; the Big
 * Car's Sedan tires keep the rear axle's force growing past 20 deg of
 * sideslip).  The axle curve is the one of tests/synth_bicycle.h:
 *
 *   Fy = -D sin(E atan(B alpha)),  B = C / (E D),  D = mu W_axle,
 *
 * which peaks at |alpha| = tan(pi / (2E)) / B.  Slips are exact, not
 * small-angle: alpha_f = atan2(vy + a r, vx) - delta,
 * alpha_r = atan2(vy - b r, vx) (ISO 8855).  The drive torque pushes the
 * rear axle along the body: Fx = drive / R.
 *
 *   m (dvx/dt - vy r) = Fx - Fyf sin delta
 *   m (dvy/dt + vx r) = Fyf cos delta + Fyr
 *   Iz dr/dt          = a Fyf cos delta - b Fyr + Mz_ext
 *
 * Defaults: the Big Car of SAE 2005-01-0417 with the axle cornering
 * stiffnesses of docs/models.md §4, mu 0.9 and E 1.6 (peaks near 8 deg front
 * and 6.5 deg rear).  The rigid body, parameters and descriptor are
 * bicycle_base.h's; this file holds the axle model.
 */
#include <math.h>

#include "plugin-api.h"

enum { P_MASS, P_L, P_A, P_IZ, P_CF, P_CR, P_MUF, P_MUR, P_SHAPE, P_RATIO,
       P_RW, P_TRACK, P_WIDTH, N_PARAMS };

static const struct mmd_param params[N_PARAMS] = {
    {"vehicle.mass", "kg", "1707", 1, 1e5, NULL, MMD_PARAM_REAL, 0,
     "total mass (Big Car)"},
    {"vehicle.wheelbase", "m", "2.69", 0.5, 10, NULL, MMD_PARAM_REAL, 0,
     "wheelbase (Big Car)"},
    {"vehicle.cg_to_front", "m", "1.014", 0, 10, NULL, MMD_PARAM_REAL, 0,
     "front axle to CG (Big Car)"},
    {"vehicle.yaw_inertia", "kg.m2", "2901", 1, 1e6, NULL, MMD_PARAM_REAL, 0,
     "yaw inertia (docs/models.md §4)"},
    {"tire.front_cornering_stiffness", "N/rad", "158690", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "front axle (docs/models.md §4)"},
    {"tire.rear_cornering_stiffness", "N/rad", "119089", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "rear axle (docs/models.md §4)"},
    {"tire.front_mu", "", "0.9", 0.05, 3, NULL, MMD_PARAM_REAL, 0,
     "front peak force / static axle load"},
    {"tire.rear_mu", "", "0.9", 0.05, 3, NULL, MMD_PARAM_REAL, 0,
     "rear peak force / static axle load"},
    {"tire.shape", "", "1.6", 1.05, 1.95, NULL, MMD_PARAM_REAL, 0,
     "E: how far the force falls after its peak (1: not at all)"},
    {"steering.ratio", "", "16", 1, 100, NULL, MMD_PARAM_REAL, 0,
     "steering-wheel angle per road-wheel angle (Big Car)"},
    {"wheel.radius", "m", "0.33", 0.05, 2, NULL, MMD_PARAM_REAL, 0,
     "rolling radius"},
    {"vehicle.track", "m", "1.54", 0.1, 5, NULL, MMD_PARAM_REAL, 0,
     "track (Big Car)"},
    {"vehicle.width", "m", "1.85", 0.1, 5, NULL, MMD_PARAM_REAL, 0,
     "overall width (docs/models.md §4)"},
};

/* Peak force D and stiffness factor B of each axle. */
struct axles {
    double df, dr, bf, br;
};

#define BICYCLE_ID "org.mmd.test.peaked"
#define BICYCLE_NAME "peaked"
#define BICYCLE_DESCRIPTION                                                \
    "Single-track car with peaked axle force curves (test plugin): both "  \
    "axles saturate inside a +-12 deg sideslip grid."
#include "bicycle_base.h"

static void axles_setup(struct bicycle *s)
{
    double w = s->m * MMD_GRAVITY, e = s->p[P_SHAPE];

    s->axles.df = s->p[P_MUF] * w * s->b / s->l;
    s->axles.dr = s->p[P_MUR] * w * s->a / s->l;
    s->axles.bf = s->p[P_CF] / (e * s->axles.df);
    s->axles.br = s->p[P_CR] / (e * s->axles.dr);
}

static int axle_forces(const struct bicycle *s, double t, const double *x,
                       const double *u, struct bicycle_forces *f)
{
    (void)t;
    double sh = s->p[P_SHAPE], fx, sd, cd;

    if (!(x[0] > 0.5)) {
        if (s->host && s->host->log)
            s->host->log(s->host->host_data, MMD_LOG_ERROR,
                         "vx <= 0.5 m/s: the model needs forward speed");
        return -1;
    }
    f->af = atan2(x[1] + s->a * x[2], x[0]) - u[MMD_IN_STEER];
    f->ar = atan2(x[1] - s->b * x[2], x[0]);
    f->fyf = -s->axles.df * sin(sh * atan(s->axles.bf * f->af));
    f->fyr = -s->axles.dr * sin(sh * atan(s->axles.br * f->ar));
    fx = u[MMD_IN_DRIVE] / s->p[P_RW];
    sd = sin(u[MMD_IN_STEER]);
    cd = cos(u[MMD_IN_STEER]);
    f->ax = (fx - f->fyf * sd) / s->m;
    f->ay = (f->fyf * cd + f->fyr) / s->m;
    f->mz = s->a * f->fyf * cd - s->b * f->fyr;
    return 0;
}
