/*
 * bicycle_base.h -- what the single-track (bicycle) test plugins share:
 * parameter handling, instance life cycle, the rigid-body equations and the
 * descriptor.  Each plugin supplies only its axle model.
 *
 * The body is a planar rigid body with states vx, vy, r (ISO 8855).  Given
 * the acceleration of the CG (ax, ay, body axes, centripetal part
 * included) and the tires' yaw moment mz from the axle model,
 *
 *   dvx/dt = ax + vy r,  dvy/dt = ay - vx r,  dr/dt = (mz + Mz_ext)/Iz.
 *
 * Before including this file a plugin defines
 *   - an enum of parameter indices holding at least P_MASS, P_L (wheelbase),
 *     P_A (CG to front axle), P_IZ, P_RATIO, P_RW (wheel radius), P_TRACK,
 *     P_WIDTH, and N_PARAMS;
 *   - static const struct mmd_param params[N_PARAMS], all MMD_PARAM_REAL;
 *   - struct axles: the axle model's constants, derived by axles_setup();
 *   - BICYCLE_ID, BICYCLE_NAME, BICYCLE_DESCRIPTION for the descriptor;
 * and after it the two functions declared below, axles_setup() and
 * axle_forces().
 *
 * Flaws for the known-bad plugins of `mmd plugin check` (each optional):
 *   BICYCLE_OUT_FRONT, BICYCLE_OUT_REAR   names of the two extra outputs
 *                                         ("alpha_front", "alpha_rear")
 *   BICYCLE_OUT_REAR_UNIT                 unit of the second ("rad")
 *   BICYCLE_GET_FORMAT                    get_param's format ("%.17g")
 *   BICYCLE_UNREADABLE                    a parameter get_param fails for
 *
 * Meant to be included once, by one .c file per plugin: it defines the
 * plugin's static functions, its descriptor and its entry point.
 */
#ifndef MMD_TEST_BICYCLE_BASE_H
#define MMD_TEST_BICYCLE_BASE_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"

static const struct mmd_var states[] = {
    {"vx", "m/s", "longitudinal velocity of the CG", 20},
    {"vy", "m/s", "lateral velocity of the CG", 1},
    {"r", "rad/s", "yaw rate", 0.5},
};

#ifndef BICYCLE_OUT_FRONT
#define BICYCLE_OUT_FRONT "alpha_front"
#endif
#ifndef BICYCLE_OUT_REAR
#define BICYCLE_OUT_REAR "alpha_rear"
#endif
#ifndef BICYCLE_OUT_REAR_UNIT
#define BICYCLE_OUT_REAR_UNIT "rad"
#endif
#ifndef BICYCLE_GET_FORMAT
#define BICYCLE_GET_FORMAT "%.17g"
#endif
#ifndef BICYCLE_UNREADABLE
#define BICYCLE_UNREADABLE ""
#endif

static const struct mmd_var extra_outputs[] = {
    {BICYCLE_OUT_FRONT, "rad", "front slip angle", 0.05},
    {BICYCLE_OUT_REAR, BICYCLE_OUT_REAR_UNIT, "rear slip angle", 0.05},
};

struct bicycle {
    const struct mmd_host *host;
    double p[N_PARAMS]; /* as set; copied into the fields below by setup */
    double m, l, a, b, iz;
    struct axles axles;
};

/* What the axle model gives at one state and input. */
struct bicycle_forces {
    double af, ar;   /* front and rear slip angles, rad                */
    double fyf, fyr; /* axle lateral forces, tire axes, N              */
    double ax, ay;   /* acceleration of the CG, body axes, m/s2        */
    double mz;       /* yaw moment of the tires about the CG, N.m      */
};

/* Optional hooks (tests/plugins/fault.h): code run at the end of
 * derivatives() and outputs(), whose value is returned (0 = success). */
#ifndef BICYCLE_AFTER_DERIVATIVES
#define BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot) ((void)(s), 0)
#endif
#ifndef BICYCLE_AFTER_OUTPUTS
#define BICYCLE_AFTER_OUTPUTS(s, t, x, y) ((void)(s), 0)
#endif
/* ... and at the start of setup(). */
#ifndef BICYCLE_AT_SETUP
#define BICYCLE_AT_SETUP(s) ((void)(s))
#endif

/* Derive s->axles from s->p once s->m, l, a, b, iz are set. */
static void axles_setup(struct bicycle *s);

/* The forces at time t, state x and input u; < 0 (after logging why) if x
 * is out of the model's range. */
static int axle_forces(const struct bicycle *s, double t, const double *x,
                       const double *u, struct bicycle_forces *f);

static void say(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;

    if (!err || errlen == 0)
        return;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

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
    struct bicycle *s = inst;
    int i = find(name);
    char *end;
    double v;

    if (i < 0) {
        say(err, errlen, "unknown parameter '%s'", name);
        return -1;
    }
    v = strtod(value, &end);
    if (end == value || *end != '\0' || !isfinite(v)) {
        say(err, errlen, "%s: '%s' is not a number", name, value);
        return -1;
    }
    if (v < params[i].min || v > params[i].max) {
        say(err, errlen, "%s = %g is outside [%g, %g]", name, v,
            params[i].min, params[i].max);
        return -1;
    }
    s->p[i] = v;
    return 0;
}

static int get_param(void *inst, const char *name, char *buf, size_t buflen)
{
    const struct bicycle *s = inst;
    int i = find(name);

    if (i < 0 || strcmp(name, BICYCLE_UNREADABLE) == 0)
        return -1;
    /* a value that does not fit is an error, never truncated */
    return snprintf(buf, buflen, BICYCLE_GET_FORMAT, s->p[i]) < (int)buflen
               ? 0
               : -1;
}

static int setup(void *inst, char *err, size_t errlen)
{
    struct bicycle *s = inst;

    BICYCLE_AT_SETUP(s);
    if (!(s->p[P_A] > 0 && s->p[P_A] < s->p[P_L])) {
        say(err, errlen, "vehicle.cg_to_front = %g m must lie inside the "
                         "wheelbase %g m", s->p[P_A], s->p[P_L]);
        return -1;
    }
    s->m = s->p[P_MASS];
    s->l = s->p[P_L];
    s->a = s->p[P_A];
    s->b = s->p[P_L] - s->p[P_A];
    s->iz = s->p[P_IZ];
    axles_setup(s);
    return 0;
}

static void destroy(void *inst)
{
    free(inst);
}

static void *create(const struct mmd_host *host, char *err, size_t errlen)
{
    struct bicycle *s = calloc(1, sizeof *s);

    if (!s) {
        say(err, errlen, "out of memory");
        return NULL;
    }
    s->host = host;
    for (int i = 0; i < N_PARAMS; i++)
        if (set_param(s, params[i].name, params[i].default_value, err,
                      errlen) < 0) {
            free(s);
            return NULL;
        }
    if (setup(s, err, errlen) < 0) {
        free(s);
        return NULL;
    }
    return s;
}

static int get_constants(void *inst, struct mmd_constants *c)
{
    const struct bicycle *s = inst;

    c->mass = s->m;
    c->wheelbase = s->l;
    c->cg_to_front = s->a;
    c->yaw_inertia = s->iz;
    c->steering_ratio = s->p[P_RATIO];
    c->wheel_radius = s->p[P_RW];
    c->track = s->p[P_TRACK];
    c->width = s->p[P_WIDTH];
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

static int derivatives(void *inst, double t, const double *x,
                       const double *u, double *xdot)
{
    const struct bicycle *s = inst;
    struct bicycle_forces f;

    if (axle_forces(s, t, x, u, &f) < 0)
        return -1;
    xdot[0] = f.ax + x[1] * x[2];
    xdot[1] = f.ay - x[0] * x[2];
    xdot[2] = (f.mz + u[MMD_IN_MZ_EXT]) / s->iz;
    return BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot);
}

static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    const struct bicycle *s = inst;
    struct bicycle_forces f;

    if (axle_forces(s, t, x, u, &f) < 0)
        return -1;
    y[MMD_OUT_VX] = x[0];
    y[MMD_OUT_VY] = x[1];
    y[MMD_OUT_R] = x[2];
    y[MMD_OUT_AX] = f.ax;
    y[MMD_OUT_AY] = f.ay;
    y[MMD_OUT_MZ_TIRE] = f.mz;
    y[MMD_OUT_FY_FRONT] = f.fyf;
    y[MMD_OUT_FY_REAR] = f.fyr;
    y[MMD_OUT_ROLL] = 0;
    y[MMD_NUM_STD_OUTPUTS] = f.af;
    y[MMD_NUM_STD_OUTPUTS + 1] = f.ar;
    return BICYCLE_AFTER_OUTPUTS(s, t, x, y);
}

static const struct mmd_model model = {
    MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR, sizeof(struct mmd_model),
    BICYCLE_ID, BICYCLE_NAME, "1.0", BICYCLE_DESCRIPTION,
    3, states, N_PARAMS, params, 2, extra_outputs,
    create, destroy, set_param, get_param, setup, get_constants,
    initial_state, derivatives, outputs,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &model : NULL;
}

#endif /* MMD_TEST_BICYCLE_BASE_H */
