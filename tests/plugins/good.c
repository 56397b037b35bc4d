/*
 * good.c -- a valid test plugin: the textbook linear bicycle (Gillespie,
 * Fundamentals of Vehicle Dynamics ch. 6; models.md §3.1), small angles
 * throughout, so its steady states match the closed forms exactly:
 *
 *   alpha_f = (vy + a r)/vx - delta,  alpha_r = (vy - b r)/vx,
 *   Fyf = -Cf alpha_f,  Fyr = -Cr alpha_r  (axle forces, ISO 8855),
 *   ax = drive/(Rw m),  ay = (Fyf + Fyr)/m,
 *   dvx/dt = ax + vy r,  dvy/dt = ay - vx r,
 *   dr/dt = (a Fyf - b Fyr + Mz_ext)/Iz.
 *
 * Defaults are the Big Car of SAE 2005-01-0417 with the axle cornering
 * stiffnesses of models.md §4.  Other tests load it as a known-good model.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"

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
     "yaw inertia about the CG (models.md §4: k^2/(ab) = 1)"},
    {"tire.front_cornering_stiffness", "N/rad", "158690", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "front axle, both tires (models.md §4)"},
    {"tire.rear_cornering_stiffness", "N/rad", "119089", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "rear axle, both tires (models.md §4)"},
    {"steering.ratio", "", "16", 1, 100, NULL, MMD_PARAM_REAL, 0,
     "steering-wheel angle per road-wheel angle (Big Car)"},
    {"wheel.radius", "m", "0.33", 0.05, 2, NULL, MMD_PARAM_REAL, 0,
     "effective rolling radius, turns drive torque into force"},
    {"vehicle.track", "m", "1.54", 0.1, 5, NULL, MMD_PARAM_REAL, 0,
     "mean track width (Big Car)"},
    {"vehicle.width", "m", "1.85", 0.1, 5, NULL, MMD_PARAM_REAL, 0,
     "overall width (assumed, models.md §4)"},
    {"suspension.roll_stiffness", "N.m/rad", "105300", 0, 1e7, NULL,
     MMD_PARAM_REAL, MMD_PARAM_UNUSED,
     "total roll stiffness; a bicycle does not roll"},
};

static const struct mmd_var states[] = {
    {"vx", "m/s", "longitudinal velocity of the CG", 20},
    {"vy", "m/s", "lateral velocity of the CG", 1},
    {"r", "rad/s", "yaw rate", 0.5},
};

static const struct mmd_var extra_outputs[] = {
    {"alpha_front", "rad", "front slip angle", 0.05},
    {"alpha_rear", "rad", "rear slip angle", 0.05},
};

struct bicycle {
    const struct mmd_host *host;
    double p[N_PARAMS]; /* as set; copied into the fields below by setup */
    double m, a, b, iz, cf, cr;
};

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

    if (i < 0 || buflen == 0)
        return -1;
    snprintf(buf, buflen, "%.17g", s->p[i]);
    return 0;
}

static int setup(void *inst, char *err, size_t errlen)
{
    struct bicycle *s = inst;

    if (!(s->p[P_A] > 0 && s->p[P_A] < s->p[P_L])) {
        say(err, errlen, "vehicle.cg_to_front = %g m must lie inside the "
                         "wheelbase %g m", s->p[P_A], s->p[P_L]);
        return -1;
    }
    s->m = s->p[P_MASS];
    s->a = s->p[P_A];
    s->b = s->p[P_L] - s->p[P_A];
    s->iz = s->p[P_IZ];
    s->cf = s->p[P_CF];
    s->cr = s->p[P_CR];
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
    c->wheelbase = s->a + s->b;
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

/* Axle forces and slips at state x; < 0 if vx leaves the model's range. */
static int forces(const struct bicycle *s, const double *x, const double *u,
                  double *fyf, double *fyr, double *af, double *ar)
{
    if (!(x[0] > 0.1)) {
        if (s->host && s->host->log)
            s->host->log(s->host->host_data, MMD_LOG_ERROR,
                         "vx <= 0.1 m/s: the linear bicycle needs forward "
                         "speed");
        return -1;
    }
    *af = (x[1] + s->a * x[2]) / x[0] - u[MMD_IN_STEER];
    *ar = (x[1] - s->b * x[2]) / x[0];
    *fyf = -s->cf * *af;
    *fyr = -s->cr * *ar;
    return 0;
}

static int derivatives(void *inst, double t, const double *x,
                       const double *u, double *xdot)
{
    const struct bicycle *s = inst;
    double fyf, fyr, af, ar;

    (void)t;
    if (forces(s, x, u, &fyf, &fyr, &af, &ar) < 0)
        return -1;
    xdot[0] = u[MMD_IN_DRIVE] / (s->p[P_RW] * s->m) + x[1] * x[2];
    xdot[1] = (fyf + fyr) / s->m - x[0] * x[2];
    xdot[2] = (s->a * fyf - s->b * fyr + u[MMD_IN_MZ_EXT]) / s->iz;
    return 0;
}

static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    const struct bicycle *s = inst;
    double fyf, fyr, af, ar;

    (void)t;
    if (forces(s, x, u, &fyf, &fyr, &af, &ar) < 0)
        return -1;
    y[MMD_OUT_VX] = x[0];
    y[MMD_OUT_VY] = x[1];
    y[MMD_OUT_R] = x[2];
    y[MMD_OUT_AX] = u[MMD_IN_DRIVE] / (s->p[P_RW] * s->m);
    y[MMD_OUT_AY] = (fyf + fyr) / s->m;
    y[MMD_OUT_MZ_TIRE] = s->a * fyf - s->b * fyr;
    y[MMD_OUT_FY_FRONT] = fyf;
    y[MMD_OUT_FY_REAR] = fyr;
    y[MMD_OUT_ROLL] = 0;
    y[MMD_NUM_STD_OUTPUTS] = af;
    y[MMD_NUM_STD_OUTPUTS + 1] = ar;
    return 0;
}

static const struct mmd_model model = {
    MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR, sizeof(struct mmd_model),
    "org.mmd.test.good", "good", "1.0",
    "Linear bicycle (test plugin): two axles with constant cornering "
    "stiffness, small angles, no roll or load transfer.",
    3, states, N_PARAMS, params, 2, extra_outputs,
    create, destroy, set_param, get_param, setup, get_constants,
    initial_state, derivatives, outputs,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &model : NULL;
}
