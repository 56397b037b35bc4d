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
 * stiffnesses of models.md §4, mu 0.9 and E 1.6 (peaks near 8 deg front
 * and 6.5 deg rear).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
     "yaw inertia (models.md §4)"},
    {"tire.front_cornering_stiffness", "N/rad", "158690", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "front axle (models.md §4)"},
    {"tire.rear_cornering_stiffness", "N/rad", "119089", 1, 1e7, NULL,
     MMD_PARAM_REAL, 0, "rear axle (models.md §4)"},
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
     "overall width (models.md §4)"},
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

struct car {
    const struct mmd_host *host;
    double p[N_PARAMS];
    double a, b, df, dr, bf, br;
};

static void say(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;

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
    struct car *s = inst;
    int i = find(name);
    char *end;
    double v;

    if (i < 0) {
        say(err, errlen, "unknown parameter '%s'", name);
        return -1;
    }
    v = strtod(value, &end);
    if (end == value || *end != '\0' || !isfinite(v) || v < params[i].min ||
        v > params[i].max) {
        say(err, errlen, "%s = '%s' is not a number in [%g, %g]", name,
            value, params[i].min, params[i].max);
        return -1;
    }
    s->p[i] = v;
    return 0;
}

static int get_param(void *inst, const char *name, char *buf, size_t buflen)
{
    const struct car *s = inst;
    int i = find(name);

    if (i < 0 || buflen == 0)
        return -1;
    snprintf(buf, buflen, "%.17g", s->p[i]);
    return 0;
}

static int setup(void *inst, char *err, size_t errlen)
{
    struct car *s = inst;
    double l = s->p[P_L], w = s->p[P_MASS] * MMD_GRAVITY, e = s->p[P_SHAPE];

    if (!(s->p[P_A] > 0 && s->p[P_A] < l)) {
        say(err, errlen, "vehicle.cg_to_front must lie inside the wheelbase");
        return -1;
    }
    s->a = s->p[P_A];
    s->b = l - s->a;
    s->df = s->p[P_MUF] * w * s->b / l;
    s->dr = s->p[P_MUR] * w * s->a / l;
    s->bf = s->p[P_CF] / (e * s->df);
    s->br = s->p[P_CR] / (e * s->dr);
    return 0;
}

static void destroy(void *inst)
{
    free(inst);
}

static void *create(const struct mmd_host *host, char *err, size_t errlen)
{
    struct car *s = calloc(1, sizeof *s);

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
    const struct car *s = inst;

    c->mass = s->p[P_MASS];
    c->wheelbase = s->p[P_L];
    c->cg_to_front = s->a;
    c->yaw_inertia = s->p[P_IZ];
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

struct eval {
    double af, ar, fyf, fyr, fx, sd, cd;
};

static int eval(const struct car *s, const double *x, const double *u,
                struct eval *e)
{
    double sh = s->p[P_SHAPE];

    if (!(x[0] > 0.5)) {
        if (s->host && s->host->log)
            s->host->log(s->host->host_data, MMD_LOG_ERROR,
                         "vx <= 0.5 m/s: the model needs forward speed");
        return -1;
    }
    e->af = atan2(x[1] + s->a * x[2], x[0]) - u[MMD_IN_STEER];
    e->ar = atan2(x[1] - s->b * x[2], x[0]);
    e->fyf = -s->df * sin(sh * atan(s->bf * e->af));
    e->fyr = -s->dr * sin(sh * atan(s->br * e->ar));
    e->fx = u[MMD_IN_DRIVE] / s->p[P_RW];
    e->sd = sin(u[MMD_IN_STEER]);
    e->cd = cos(u[MMD_IN_STEER]);
    return 0;
}

static int derivatives(void *inst, double t, const double *x,
                       const double *u, double *xdot)
{
    const struct car *s = inst;
    double m = s->p[P_MASS];
    struct eval e;

    (void)t;
    if (eval(s, x, u, &e) < 0)
        return -1;
    xdot[0] = (e.fx - e.fyf * e.sd) / m + x[1] * x[2];
    xdot[1] = (e.fyf * e.cd + e.fyr) / m - x[0] * x[2];
    xdot[2] = (s->a * e.fyf * e.cd - s->b * e.fyr + u[MMD_IN_MZ_EXT]) /
              s->p[P_IZ];
    return 0;
}

static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    const struct car *s = inst;
    double m = s->p[P_MASS];
    struct eval e;

    (void)t;
    if (eval(s, x, u, &e) < 0)
        return -1;
    y[MMD_OUT_VX] = x[0];
    y[MMD_OUT_VY] = x[1];
    y[MMD_OUT_R] = x[2];
    y[MMD_OUT_AX] = (e.fx - e.fyf * e.sd) / m;
    y[MMD_OUT_AY] = (e.fyf * e.cd + e.fyr) / m;
    y[MMD_OUT_MZ_TIRE] = s->a * e.fyf * e.cd - s->b * e.fyr;
    y[MMD_OUT_FY_FRONT] = e.fyf;
    y[MMD_OUT_FY_REAR] = e.fyr;
    y[MMD_OUT_ROLL] = 0;
    y[MMD_NUM_STD_OUTPUTS] = e.af;
    y[MMD_NUM_STD_OUTPUTS + 1] = e.ar;
    return 0;
}

static const struct mmd_model model = {
    MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR, sizeof(struct mmd_model),
    "org.mmd.test.peaked", "peaked", "1.0",
    "Single-track car with peaked axle force curves (test plugin): both "
    "axles saturate inside a +-12 deg sideslip grid.",
    3, states, N_PARAMS, params, 2, extra_outputs,
    create, destroy, set_param, get_param, setup, get_constants,
    initial_state, derivatives, outputs,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &model : NULL;
}
