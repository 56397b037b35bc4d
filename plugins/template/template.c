/*
 * template.c -- a complete, minimal mmd vehicle model: copy it to start yours
 * (`mmd plugin new NAME` does, with a Makefile), then run
 * `mmd plugin check ./NAME.so` after every change.
 *
 * A linear bicycle (Gillespie ch. 6): states vx, vy, r; Fy = -C alpha per
 * axle, small-angle slips alpha_f = (vy + a r)/vx - delta, alpha_r =
 * (vy - b r)/vx (ISO 8855: positive alpha, rightward force); rear drive
 * Fx = T/R.  Its forces never peak, so its diagram has no saturation
 * boundaries: a tire law with a maximum gives them (plugin-api.h).
 * Needs only plugin-api.h and libm:
 * cc -std=c11 -O2 -fPIC -fvisibility=hidden -shared -I. template.c -o t.so -lm
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"

/* Parameter values sit in p[] at these indices; the table describes each. */
enum { P_MASS, P_L, P_A, P_IZ, P_CF, P_CR, P_RATIO, P_RADIUS, P_TRACK,
       P_WIDTH, N_PARAMS };

#define REAL(name_, unit_, def, lo, hi, doc_)                            \
    {.name = name_, .unit = unit_, .default_value = def, .min = lo,       \
     .max = hi, .choices = NULL, .kind = MMD_PARAM_REAL, .flags = 0u,    \
     .doc = doc_}
/* Names: "section.key", never in the host's sections (scenario, grid,
 * controller, maneuver, driver, course). */
static const struct mmd_param params[N_PARAMS] = {
    [P_MASS] = REAL("vehicle.mass", "kg", "1707", 1, 1e5, "total mass"),
    [P_L] = REAL("vehicle.wheelbase", "m", "2.69", 0.5, 20, "wheelbase"),
    [P_A] = REAL("vehicle.cg_to_front_axle", "m", "1.014", 0, 20, "CG"),
    [P_IZ] = REAL("vehicle.yaw_inertia", "kg.m2", "2901", 1, 1e7, "at CG"),
    [P_CF] = REAL("tire.front.cornering_stiffness", "N/rad", "79345", 1, 1e7,
                  "per tire, two on the axle"),
    [P_CR] = REAL("tire.rear.cornering_stiffness", "N/rad", "59545", 1, 1e7,
                  "per tire, two on the axle"),
    [P_RATIO] = REAL("vehicle.steering_ratio", "", "16", 1, 100, "steering"),
    [P_RADIUS] = REAL("vehicle.wheel_radius", "m", "0.33", 0.05, 2, "rolling"),
    [P_TRACK] = REAL("vehicle.track", "m", "1.54", 0.3, 5, "mean track"),
    [P_WIDTH] = REAL("vehicle.width", "m", "1.85", 0.3, 6, "overall width"),
};

/* nominal: a typical magnitude, > 0 (the host's tolerances scale by it) */
enum { X_VX, X_VY, X_R, N_STATES };
static const struct mmd_var states[N_STATES] = {
    [X_VX] = {.name = "vx", .unit = "m/s", .nominal = 20.0,
              .description = "longitudinal velocity of the CG"},
    [X_VY] = {.name = "vy", .unit = "m/s", .nominal = 1.0,
              .description = "lateral velocity of the CG"},
    [X_R] = {.name = "r", .unit = "rad/s", .nominal = 0.5,
             .description = "yaw rate"},
};

/* Outputs: the standard ones, then yours.  Add an extra output here (its
 * index before N_OUTPUTS, its entry in extra_outputs[], its value in
 * outputs()): every array below is sized from N_OUTPUTS.  Names must not
 * be the host's own columns (beta, delta, cn, status, ...: plugin-api.h). */
enum { Y_ALPHA_F = MMD_NUM_STD_OUTPUTS, Y_ALPHA_R, N_OUTPUTS };
static const struct mmd_var extra_outputs[N_OUTPUTS - MMD_NUM_STD_OUTPUTS] = {
    [Y_ALPHA_F - MMD_NUM_STD_OUTPUTS] = {.name = "alpha_front", .unit = "rad",
        .nominal = 0.05, .description = "front axle slip angle"},
    [Y_ALPHA_R - MMD_NUM_STD_OUTPUTS] = {.name = "alpha_rear", .unit = "rad",
        .nominal = 0.05, .description = "rear axle slip angle"},
};

/* All mutable state lives in the instance: no globals, no statics. */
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

/* Refuse what is not a whole number inside the range; keep the old value. */
static int set_param(void *inst, const char *name, const char *value,
                     char *err, size_t errlen)
{
    char *end;
    double v = strtod(value, &end);
    int i = find(name);

    if (i < 0) {
        snprintf(err, errlen, "unknown parameter '%s'", name);
        return -1;
    }
    if (end == value || *end || !(v >= params[i].min && v <= params[i].max)) {
        snprintf(err, errlen, "%s: '%s' is not a number in [%g, %g]", name,
                 value, params[i].min, params[i].max);
        return -1;
    }
    ((struct instance *)inst)->p[i] = v;
    return 0;
}

/* %.17g: set_param() reads back the same double.  A value that does not
 * fit in buflen is an error (< 0), never truncated. */
static int get_param(void *inst, const char *name, char *buf, size_t buflen)
{
    int i = find(name);

    if (i < 0)
        return -1;
    return snprintf(buf, buflen, "%.17g", ((struct instance *)inst)->p[i]) <
                   (int)buflen
               ? 0
               : -1;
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

/* Check the parameters together (set_param() checked each alone). */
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

    *c = (struct mmd_constants){
        .mass = p[P_MASS], .wheelbase = p[P_L], .cg_to_front = p[P_A],
        .yaw_inertia = p[P_IZ], .steering_ratio = p[P_RATIO],
        .wheel_radius = p[P_RADIUS], .track = p[P_TRACK],
        .width = p[P_WIDTH]};
    return 0;
}

/* The velocities asked for; the yaw rate of the neutral-steer turn at
 * this steer (the host converges the rest). */
static int initial_state(void *inst, const struct mmd_op *op, double *x0)
{
    const double *p = ((struct instance *)inst)->p;

    x0[X_VX] = op->speed * cos(op->beta);
    x0[X_VY] = op->speed * sin(op->beta);
    x0[X_R] = op->yaw_rate != 0.0 ? op->yaw_rate
                                  : op->speed * op->steer / p[P_L];
    return 0;
}

/* What both derivatives() and outputs() need, from (x, u). */
struct forces {
    double alpha_f, alpha_r; /* slip angles, rad                    */
    double fyf, fyr;         /* axle lateral forces, N              */
    double ax, ay;           /* CG acceleration, body axes, m/s2    */
    double mz;               /* tire yaw moment about the CG, N.m   */
};

/* Returns 0; +1 where the model does not hold (the integrator retries
 * with a smaller step); -1 for bad input (the host gives up on the point
 * and reports the logged message). */
static int forces(const struct instance *m, const double *x, const double *u,
                  struct forces *f)
{
    const double *p = m->p;
    double a = p[P_A], b = p[P_L] - p[P_A], vx = x[X_VX];

    if (!isfinite(vx + x[X_VY] + x[X_R] + u[0] + u[1] + u[2])) {
        if (m->host && m->host->log)
            m->host->log(m->host->host_data, MMD_LOG_ERROR, "non-finite x/u");
        return -1;
    }
    if (vx < 0.1) /* slip angles need forward speed */
        return 1;
    f->alpha_f = (x[X_VY] + a * x[X_R]) / vx - u[MMD_IN_STEER];
    f->alpha_r = (x[X_VY] - b * x[X_R]) / vx;
    f->fyf = -2.0 * p[P_CF] * f->alpha_f;
    f->fyr = -2.0 * p[P_CR] * f->alpha_r;
    /* CG accelerations: never from u[MMD_IN_MZ_EXT] (a pure moment) */
    f->ax = u[MMD_IN_DRIVE] / p[P_RADIUS] / p[P_MASS];
    f->ay = (f->fyf + f->fyr) / p[P_MASS];
    f->mz = a * f->fyf - b * f->fyr;
    return 0;
}

/* All N_OUTPUTS entries of y[] from (x, u); VX, VY, R from x alone. */
static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    struct forces f;
    int rc = forces(inst, x, u, &f);

    (void)t;
    if (rc != 0)
        return rc;
    y[MMD_OUT_VX] = x[X_VX];
    y[MMD_OUT_VY] = x[X_VY];
    y[MMD_OUT_R] = x[X_R];
    y[MMD_OUT_AX] = f.ax;
    y[MMD_OUT_AY] = f.ay;
    y[MMD_OUT_MZ_TIRE] = f.mz;
    y[MMD_OUT_FY_FRONT] = f.fyf;
    y[MMD_OUT_FY_REAR] = f.fyr;
    y[MMD_OUT_ROLL] = 0.0; /* rigid body */
    y[Y_ALPHA_F] = f.alpha_f;
    y[Y_ALPHA_R] = f.alpha_r;
    return 0;
}

/* m (dvx/dt - r vy) = Fx, m (dvy/dt + r vx) = Fy, Iz dr/dt = Mz + Mz_ext */
static int derivatives(void *inst, double t, const double *x,
                       const double *u, double *xdot)
{
    struct forces f;
    int rc = forces(inst, x, u, &f);

    (void)t;
    if (rc == 0) {
        xdot[X_VX] = f.ax + x[X_R] * x[X_VY];
        xdot[X_VY] = f.ay - x[X_R] * x[X_VX];
        xdot[X_R] = (f.mz + u[MMD_IN_MZ_EXT]) /
                    ((const struct instance *)inst)->p[P_IZ];
    }
    return rc;
}

/* The cheap state-only outputs the host needs in every right-hand side. */
static int velocities(void *inst, const double *x, double *v)
{
    (void)inst;
    v[0] = x[X_VX];
    v[1] = x[X_VY];
    v[2] = x[X_R];
    return 0;
}

static const struct mmd_model descriptor = {
    .abi_major = MMD_ABI_VERSION_MAJOR,
    .abi_minor = MMD_ABI_VERSION_MINOR,
    .struct_size = sizeof(struct mmd_model),
    .id = "org.mmd.template", .name = "template", .version = "1.1.0",
    .description = "Linear bicycle, the example to copy: Fy = -C alpha, "
                   "small-angle slips, rear drive, no load transfer.",
    .n_states = N_STATES, .states = states,
    .n_params = N_PARAMS, .params = params,
    .n_extra_outputs = N_OUTPUTS - MMD_NUM_STD_OUTPUTS,
    .extra_outputs = extra_outputs,
    .create = create, .destroy = destroy, .set_param = set_param,
    .get_param = get_param, .setup = setup, .get_constants = get_constants,
    .initial_state = initial_state, .derivatives = derivatives,
    .outputs = outputs, .velocities = velocities,
};

/* The one exported symbol: model number `index`, NULL past the last. */
MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &descriptor : NULL;
}
