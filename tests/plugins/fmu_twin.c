/*
 * fmu_twin.c -- the native plugin of the test FMUs' equations
 * (tests/fmu/bicycle.h), with the same defaults and state nominals, so a
 * diagram through the FMU bridge can be compared with this one.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../fmu/bicycle.h"
#include "plugin-api.h"

#define REAL(name, unit, def) \
    {name, unit, def, 0, 1e9, NULL, MMD_PARAM_REAL, 0u, "test"}
static const struct mmd_param params[BIKE_NP] = {
    REAL("vehicle.mass", "kg", "1707"),
    REAL("vehicle.wheelbase", "m", "2.69"),
    REAL("vehicle.cg_to_front_axle", "m", "1.014"),
    REAL("vehicle.yaw_inertia", "kg.m2", "2901"),
    REAL("tire.front.cornering_stiffness", "N/rad", "79345"),
    REAL("tire.rear.cornering_stiffness", "N/rad", "59545"),
    REAL("vehicle.steering_ratio", "", "16"),
    REAL("vehicle.wheel_radius", "m", "0.33"),
    REAL("vehicle.track", "m", "1.54"),
    REAL("vehicle.width", "m", "1.85"),
};

static const struct mmd_var states[3] = {
    {"vx", "m/s", "longitudinal velocity", 20.0},
    {"vy", "m/s", "lateral velocity", 1.0},
    {"r", "rad/s", "yaw rate", 0.5},
};

struct twin {
    double p[BIKE_NP];
};

static int find(const char *name)
{
    for (int i = 0; i < BIKE_NP; i++)
        if (strcmp(params[i].name, name) == 0)
            return i;
    return -1;
}

static int set_param(void *inst, const char *name, const char *value,
                     char *err, size_t errlen)
{
    int i = find(name);
    char *end;
    double v = strtod(value, &end);

    if (i < 0 || end == value || *end || !isfinite(v) ||
        v < params[i].min || v > params[i].max) {
        snprintf(err, errlen, "bad parameter %s = %s", name, value);
        return -1;
    }
    ((struct twin *)inst)->p[i] = v;
    return 0;
}

static int get_param(void *inst, const char *name, char *buf, size_t buflen)
{
    int i = find(name);

    if (i < 0)
        return -1;
    i = snprintf(buf, buflen, "%.17g", ((struct twin *)inst)->p[i]);
    return i >= 0 && (size_t)i < buflen ? 0 : -1;
}

static void *create(const struct mmd_host *host, char *err, size_t errlen)
{
    struct twin *t = calloc(1, sizeof *t);

    (void)host;
    if (!t)
        snprintf(err, errlen, "out of memory");
    else
        memcpy(t->p, bike_defaults, sizeof t->p);
    return t;
}

static void destroy(void *inst) { free(inst); }

static int setup(void *inst, char *err, size_t errlen)
{
    (void)inst;
    (void)err;
    (void)errlen;
    return 0;
}

static int get_constants(void *inst, struct mmd_constants *c)
{
    const double *p = ((struct twin *)inst)->p;

    *c = (struct mmd_constants){p[BIKE_MASS],  p[BIKE_L],      p[BIKE_A],
                                p[BIKE_IZ],    p[BIKE_RATIO],  p[BIKE_RADIUS],
                                p[BIKE_TRACK], p[BIKE_WIDTH]};
    return 0;
}

static int initial_state(void *inst, const struct mmd_op *op, double *x0)
{
    (void)inst;
    x0[0] = op->speed * cos(op->beta);
    x0[1] = op->speed * sin(op->beta);
    x0[2] = op->yaw_rate;
    return 0;
}

static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    double xdot[3];

    (void)t;
    return bike_eval(((struct twin *)inst)->p, x, u, y, xdot);
}

static int derivatives(void *inst, double t, const double *x,
                       const double *u, double *xdot)
{
    double y[MMD_NUM_STD_OUTPUTS];

    (void)t;
    return bike_eval(((struct twin *)inst)->p, x, u, y, xdot);
}

static const struct mmd_model descriptor = {
    MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR, sizeof(struct mmd_model),
    .id = "org.mmd.test.fmu_twin", .name = "fmu_twin", .version = "1",
    .description = "The test FMUs' bicycle as a native plugin.",
    .n_states = 3, .states = states, .n_params = BIKE_NP, .params = params,
    .create = create, .destroy = destroy, .set_param = set_param,
    .get_param = get_param, .setup = setup, .get_constants = get_constants,
    .initial_state = initial_state, .derivatives = derivatives,
    .outputs = outputs,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &descriptor : NULL;
}
