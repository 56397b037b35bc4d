/*
 * mb14_plugin.c -- the multibody14 plugin: descriptor, parameters and the
 * plugin-api.h entry points around the 14-DOF model (mb14_model.c,
 * mb14_init.c).  Parameters are the shared vehicle table (vehicle.h), the
 * same keys as bicycle3dof, so one vehicles/NAME.ini drives both.
 */
#include <math.h>

#include "mb14.h"

static void *mb_create(const struct mmd_host *host, char *err, size_t errlen)
{
    return vehicle_model_create(sizeof(struct mb14), host, "multibody14",
                                VEHICLE_USER_14DOF, 0, err, errlen);
}

static int mb_setup(void *instance, char *err, size_t errlen)
{
    struct mb14 *m = instance;
    struct vehicle_params p;
    struct vehicle_derived d;
    struct mb14_const k;

    if (vehicle_model_prepare(&m->v, &p, &d, err, errlen) < 0 ||
        mb14_configure(&p, &d, &k, err, errlen) < 0)
        return -1;
    vehicle_model_accept(&m->v, &p, &d);
    m->k = k;
    m->memo_valid = 0;
    return 0;
}

static int mb_initial_state(void *instance, const struct mmd_op *op,
                            double *x0)
{
    struct mb14 *m = instance;

    if (!m->v.ready)
        return -1;
    if (!(op->speed > 0.0) || !isfinite(op->speed) || !isfinite(op->beta) ||
        !isfinite(op->steer) || !isfinite(op->yaw_rate)) {
        vehicle_model_log(&m->v, MMD_LOG_ERROR,
               "multibody14: no initial state at speed %g m/s, beta %g, "
               "steer %g, yaw rate %g",
               op->speed, op->beta, op->steer, op->yaw_rate);
        return -1;
    }
    return mb14_initial_state(m, op, x0);
}

static int mb_derivatives(void *instance, double t, const double *x,
                          const double *u, double *xdot)
{
    struct mb14 *m = instance;

    (void)t;
    if (!m->v.ready)
        return -1;
    return mb14_derivatives(m, x, u, xdot);
}

static int mb_outputs(void *instance, double t, const double *x,
                      const double *u, double *y)
{
    struct mb14 *m = instance;

    (void)t;
    if (!m->v.ready)
        return -1;
    return mb14_outputs(m, x, u, y);
}

static int mb_velocities(void *instance, const double *x, double *v)
{
    struct mb14 *m = instance;

    if (!m->v.ready)
        return -1;
    mb14_cg_velocity(&m->k, x, v);
    return 0;
}

static const struct mmd_var states[MB_N_STATES] = {
    {"u", "m/s", "longitudinal velocity of the reference point (static "
     "whole-vehicle CG), yaw axes", 20.0},
    {"v", "m/s", "lateral velocity of the reference point, yaw axes", 1.0},
    {"r", "rad/s", "yaw rate", 0.2},
    {"w", "m/s", "sprung-mass heave rate", 0.1},
    {"p", "rad/s", "sprung-mass roll rate", 0.2},
    {"q", "rad/s", "sprung-mass pitch rate", 0.2},
    {"heave", "m", "sprung-CG height above static", 0.01},
    {"roll", "rad", "sprung-mass roll angle, right side down +", 0.02},
    {"pitch", "rad", "sprung-mass pitch angle, nose down +", 0.02},
    {"zu_fl", "m", "wheel-centre height above static, front left", 0.01},
    {"zu_fr", "m", "wheel-centre height above static, front right", 0.01},
    {"zu_rl", "m", "wheel-centre height above static, rear left", 0.01},
    {"zu_rr", "m", "wheel-centre height above static, rear right", 0.01},
    /* A wheel-hop velocity scale is the hop frequency (~70 rad/s) times the
     * wheel's travel scale; 0.1 m/s asked CVODE to follow 1e-7 m/s wheel
     * transients after every warm start, a third more steps for nothing
     * the tire forces can feel. */
    {"vzu_fl", "m/s", "wheel vertical velocity, front left", 1.0},
    {"vzu_fr", "m/s", "wheel vertical velocity, front right", 1.0},
    {"vzu_rl", "m/s", "wheel vertical velocity, rear left", 1.0},
    {"vzu_rr", "m/s", "wheel vertical velocity, rear right", 1.0},
    {"omega_fl", "rad/s", "wheel spin, front left", 60.0},
    {"omega_fr", "rad/s", "wheel spin, front right", 60.0},
    {"omega_rl", "rad/s", "wheel spin, rear left", 60.0},
    {"omega_rr", "rad/s", "wheel spin, rear right", 60.0},
};

#define CORNERS(name, unit, what, nominal)                                    \
    {name "_fl", unit, what ", front left", nominal},                         \
    {name "_fr", unit, what ", front right", nominal},                        \
    {name "_rl", unit, what ", rear left", nominal},                          \
    {name "_rr", unit, what ", rear right", nominal}

static const struct mmd_var extra_outputs[MB_N_OUTPUTS -
                                          MMD_NUM_STD_OUTPUTS] = {
    CORNERS("fz", "N", "tire normal load", 5000.0),
    CORNERS("fy", "N", "tire lateral force, tire axes", 3000.0),
    CORNERS("fx", "N", "tire longitudinal force, tire axes", 500.0),
    CORNERS("kappa", "", "longitudinal slip", 0.05),
    CORNERS("alpha", "rad", "slip angle", 0.05),
    CORNERS("travel", "m", "suspension compression (bump +)", 0.02),
    {"pitch", "rad", "sprung-mass pitch angle, nose down +", 0.02},
    {"heave", "m", "sprung-CG height above static", 0.01},
};

static const struct mmd_model multibody14 = {
    .abi_major = MMD_ABI_VERSION_MAJOR,
    .abi_minor = MMD_ABI_VERSION_MINOR,
    .struct_size = sizeof(struct mmd_model),
    .id = "org.mmd.multibody14",
    .name = "multibody14",
    .version = "1.0.0",
    .description =
        "14-DOF multibody car after Shim & Ghike (VSD 2007): sprung mass in "
        "six DOF (heave, roll about the roll axis, pitch), four wheel-hop and "
        "four wheel-spin DOF; linear springs, dampers and anti-roll bars, "
        "roll-centre load transfer, tire vertical compliance with lift-off, "
        "combined-slip tire forces (linear, Pacejka 89 or MF from a .tir "
        "file) from each wheel's own slip and load, open or viscous "
        "limited-slip differentials, rolling resistance and optional drag.  "
        "Same vehicle keys as bicycle3dof.",
    .n_states = MB_N_STATES,
    .states = states,
    .n_params = VEHICLE_N_PARAMS,
    .params = vehicle_params_14dof,
    .n_extra_outputs = MB_N_OUTPUTS - MMD_NUM_STD_OUTPUTS,
    .extra_outputs = extra_outputs,
    .create = mb_create,
    .destroy = vehicle_model_destroy,
    .set_param = vehicle_model_set_param,
    .get_param = vehicle_model_get_param,
    .setup = mb_setup,
    .get_constants = vehicle_model_get_constants,
    .initial_state = mb_initial_state,
    .derivatives = mb_derivatives,
    .outputs = mb_outputs,
    .velocities = mb_velocities,
    .param_inert = vehicle_model_param_inert,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &multibody14 : NULL;
}
