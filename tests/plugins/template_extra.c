/*
 * template_extra.c -- a known-bad test plugin: the vendor template as it
 * was before ABI 1.1's kit (plugins/template/template.c then), with one
 * extra output added where it said to.  Its derivatives() still passes a
 * `double y[MMD_NUM_STD_OUTPUTS]` to outputs(), which now writes one entry
 * more: a stack overflow.  Built with -fstack-protector-all (Makefile), so
 * the overflow aborts; `mmd plugin check` must report the crash as a FAIL
 * (of "buffers", the first check that calls derivatives()) instead of
 * dying with it.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"

enum { P_MASS, P_L, P_A, P_IZ, P_CF, P_CR, P_RATIO, P_RADIUS, P_TRACK,
       P_WIDTH, N_PARAMS };

#define REAL(name, unit, def, lo, hi, doc) \
    {name, unit, def, lo, hi, NULL, MMD_PARAM_REAL, 0u, doc}
static const struct mmd_param params[N_PARAMS] = {
    [P_MASS] = REAL("vehicle.mass", "kg", "1707", 1, 1e5, "total mass"),
    [P_L] = REAL("vehicle.wheelbase", "m", "2.69", 0.5, 20, "wheelbase"),
    [P_A] = REAL("vehicle.cg_to_front_axle", "m", "1.014", 0, 20, "CG"),
    [P_IZ] = REAL("vehicle.yaw_inertia", "kg.m2", "2901", 1, 1e7, "at CG"),
    [P_CF] = REAL("tire.front.cornering_stiffness", "N/rad", "79345", 1, 1e7,
                  "per tire"),
    [P_CR] = REAL("tire.rear.cornering_stiffness", "N/rad", "59545", 1, 1e7,
                  "per tire"),
    [P_RATIO] = REAL("vehicle.steering_ratio", "", "16", 1, 100, "steering"),
    [P_RADIUS] = REAL("vehicle.wheel_radius", "m", "0.33", 0.05, 2, "rolling"),
    [P_TRACK] = REAL("vehicle.track", "m", "1.54", 0.3, 5, "mean track"),
    [P_WIDTH] = REAL("vehicle.width", "m", "1.85", 0.3, 6, "overall width"),
};

enum { X_VX, X_VY, X_R, N_STATES };
static const struct mmd_var states[N_STATES] = {
    {"vx", "m/s", "longitudinal velocity of the CG", 20.0},
    {"vy", "m/s", "lateral velocity of the CG", 1.0},
    {"r", "rad/s", "yaw rate", 0.5},
};

/* The vendor's addition. */
static const struct mmd_var extra_outputs[] = {
    {"alpha_front", "rad", "front axle slip angle", 0.05},
};

struct instance {
    const struct mmd_host *host;
    double p[N_PARAMS];
};

static int find(const char *name)
{
    for (int i = 0; i < N_PARAMS; i++)
        if (strcmp(params[i].name, name) == 0)
            return i;
    return -1;
}

static int set_param(void *inst, const char *name, const char *value,
                     char *err, size_t errlen)
{
    char *end;
    double v = strtod(value, &end);
    int i = find(name);

    if (i < 0 || end == value || *end ||
        !(v >= params[i].min && v <= params[i].max)) {
        snprintf(err, errlen, "%s: bad value '%s'", name, value);
        return -1;
    }
    ((struct instance *)inst)->p[i] = v;
    return 0;
}

static int get_param(void *inst, const char *name, char *buf, size_t buflen)
{
    int i = find(name);

    if (i < 0)
        return -1;
    return snprintf(buf, buflen, "%.17g", ((struct instance *)inst)->p[i]) <
                   (int)buflen ? 0 : -1;
}

static void *create(const struct mmd_host *host, char *err, size_t errlen)
{
    struct instance *m = calloc(1, sizeof *m);

    if (!m) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    m->host = host;
    for (int i = 0; i < N_PARAMS; i++)
        m->p[i] = strtod(params[i].default_value, NULL);
    return m;
}

static void destroy(void *inst) { free(inst); }

static int setup(void *inst, char *err, size_t errlen)
{
    const double *p = ((struct instance *)inst)->p;

    if (p[P_A] > 0 && p[P_A] < p[P_L])
        return 0;
    snprintf(err, errlen, "vehicle.cg_to_front_axle: not inside wheelbase");
    return -1;
}

static int get_constants(void *inst, struct mmd_constants *c)
{
    const double *p = ((struct instance *)inst)->p;

    *c = (struct mmd_constants){p[P_MASS], p[P_L], p[P_A], p[P_IZ], p[P_RATIO],
                                p[P_RADIUS], p[P_TRACK], p[P_WIDTH]};
    return 0;
}

static int initial_state(void *inst, const struct mmd_op *op, double *x0)
{
    (void)inst;
    x0[X_VX] = op->speed * cos(op->beta);
    x0[X_VY] = op->speed * sin(op->beta);
    x0[X_R] = op->yaw_rate;
    return 0;
}

static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    const double *p = ((struct instance *)inst)->p;
    double a = p[P_A], b = p[P_L] - p[P_A], vx = x[X_VX], fyf, fyr, af;

    (void)t;
    if (vx < 0.1)
        return 1;
    af = (x[X_VY] + a * x[X_R]) / vx - u[MMD_IN_STEER];
    fyf = -2.0 * p[P_CF] * af;
    fyr = -2.0 * p[P_CR] * (x[X_VY] - b * x[X_R]) / vx;
    y[MMD_OUT_VX] = vx;
    y[MMD_OUT_VY] = x[X_VY];
    y[MMD_OUT_R] = x[X_R];
    y[MMD_OUT_AX] = u[MMD_IN_DRIVE] / p[P_RADIUS] / p[P_MASS];
    y[MMD_OUT_AY] = (fyf + fyr) / p[P_MASS];
    y[MMD_OUT_MZ_TIRE] = a * fyf - b * fyr;
    y[MMD_OUT_FY_FRONT] = fyf;
    y[MMD_OUT_FY_REAR] = fyr;
    y[MMD_OUT_ROLL] = 0.0;
    y[MMD_NUM_STD_OUTPUTS] = af; /* the vendor's extra output */
    return 0;
}

/* THE FLAW: y holds the standard outputs only. */
static int derivatives(void *inst, double t, const double *x,
                       const double *u, double *xdot)
{
    double y[MMD_NUM_STD_OUTPUTS];
    int rc = outputs(inst, t, x, u, y);

    if (rc == 0) {
        xdot[X_VX] = y[MMD_OUT_AX] + x[X_R] * x[X_VY];
        xdot[X_VY] = y[MMD_OUT_AY] - x[X_R] * x[X_VX];
        xdot[X_R] = (y[MMD_OUT_MZ_TIRE] + u[MMD_IN_MZ_EXT]) /
                    ((struct instance *)inst)->p[P_IZ];
    }
    return rc;
}

static const struct mmd_model descriptor = {
    MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR, sizeof(struct mmd_model),
    .id = "org.mmd.test.template-extra", .name = "template_extra",
    .version = "1.0.0",
    .description = "The old template with one extra output (known-bad).",
    .n_states = N_STATES, .states = states,
    .n_params = N_PARAMS, .params = params,
    .n_extra_outputs = 1, .extra_outputs = extra_outputs,
    .create = create, .destroy = destroy, .set_param = set_param,
    .get_param = get_param, .setup = setup, .get_constants = get_constants,
    .initial_state = initial_state, .derivatives = derivatives,
    .outputs = outputs,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &descriptor : NULL;
}
