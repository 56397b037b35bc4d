/*
 * two_models.c -- a valid test plugin holding two models, for "NAME:K".
 *
 * Both are a first-order yaw-rate lag behind the neutral-steer kinematic
 * yaw rate vx delta / L, with time constant tau (0.1 s for model 0,
 * "lag_fast"; 0.5 s for model 1, "lag_slow"), driven by the drive torque
 * along x and turned by the external moment:
 *
 *   dvx/dt = drive/(Rw m),  dr/dt = (vx delta/L - r)/tau + Mz_ext/Iz.
 *
 * The tire moment is then Iz (vx delta/L - r)/tau, ay = vx r, and the axle
 * forces follow from the force and moment balance about the CG.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"

/* Big Car constants (SAE 2005-01-0417); the lag models take no tuning. */
static const double mass = 1707, wheelbase = 2.69, cg_to_front = 1.014,
                    yaw_inertia = 2901, wheel_radius = 0.33;

static const struct mmd_var states[] = {
    {"vx", "m/s", "longitudinal velocity of the CG", 20},
    {"r", "rad/s", "yaw rate", 0.5},
};

/* Accepted so a shared vehicle file loads, but a lag model has no tires. */
static const struct mmd_param params[] = {
    {"tire.model", "", "linear", 0, 0, "linear|pacejka89|mf",
     MMD_PARAM_CHOICE, MMD_PARAM_UNUSED, "tire model (no tires here)"},
};

struct lag {
    double tau;
    char tire[16]; /* the tire.model word, kept only for get_param */
};

static void *create_with(double tau, char *err, size_t errlen)
{
    struct lag *s = calloc(1, sizeof *s);

    if (!s) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    s->tau = tau;
    strcpy(s->tire, params[0].default_value);
    return s;
}

static void *create_fast(const struct mmd_host *host, char *err,
                         size_t errlen)
{
    (void)host;
    return create_with(0.1, err, errlen);
}

static void *create_slow(const struct mmd_host *host, char *err,
                         size_t errlen)
{
    (void)host;
    return create_with(0.5, err, errlen);
}

static void destroy(void *inst)
{
    free(inst);
}

/* Whether word is one of tire.model's '|'-separated choices. */
static int is_tire_choice(const char *word)
{
    size_t wl = strlen(word);

    for (const char *p = params[0].choices;;) {
        const char *bar = strchr(p, '|');
        size_t len = bar ? (size_t)(bar - p) : strlen(p);
        if (len == wl && strncmp(p, word, len) == 0)
            return 1;
        if (!bar)
            return 0;
        p = bar + 1;
    }
}

static int set_param(void *inst, const char *name, const char *value,
                     char *err, size_t errlen)
{
    struct lag *s = inst;

    if (strcmp(name, params[0].name) != 0) {
        snprintf(err, errlen, "unknown parameter '%s'", name);
        return -1;
    }
    if (!is_tire_choice(value)) {
        snprintf(err, errlen, "%s: '%s' is not one of %s", name, value,
                 params[0].choices);
        return -1;
    }
    strcpy(s->tire, value);
    return 0;
}

static int get_param(void *inst, const char *name, char *buf, size_t buflen)
{
    const struct lag *s = inst;

    if (strcmp(name, params[0].name) != 0 || buflen == 0)
        return -1;
    snprintf(buf, buflen, "%s", s->tire);
    return 0;
}

static int setup(void *inst, char *err, size_t errlen)
{
    (void)inst;
    (void)err;
    (void)errlen;
    return 0;
}

static int get_constants(void *inst, struct mmd_constants *c)
{
    (void)inst;
    *c = (struct mmd_constants){mass, wheelbase, cg_to_front, yaw_inertia,
                                16, wheel_radius, 1.54, 1.85};
    return 0;
}

static int initial_state(void *inst, const struct mmd_op *op, double *x0)
{
    (void)inst;
    x0[0] = op->speed;
    x0[1] = op->yaw_rate;
    return 0;
}

/* Yaw moment of the (implied) tires: what drives r toward its target. */
static double tire_moment(const struct lag *s, const double *x,
                          const double *u)
{
    return yaw_inertia * (x[0] * u[MMD_IN_STEER] / wheelbase - x[1]) /
           s->tau;
}

static int derivatives(void *inst, double t, const double *x,
                       const double *u, double *xdot)
{
    const struct lag *s = inst;

    (void)t;
    xdot[0] = u[MMD_IN_DRIVE] / (wheel_radius * mass);
    xdot[1] = (tire_moment(s, x, u) + u[MMD_IN_MZ_EXT]) / yaw_inertia;
    return 0;
}

static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    const struct lag *s = inst;
    double ay = x[0] * x[1], mz = tire_moment(s, x, u);
    double b = wheelbase - cg_to_front;

    (void)t;
    y[MMD_OUT_VX] = x[0];
    y[MMD_OUT_VY] = 0;
    y[MMD_OUT_R] = x[1];
    y[MMD_OUT_AX] = u[MMD_IN_DRIVE] / (wheel_radius * mass);
    y[MMD_OUT_AY] = ay;
    y[MMD_OUT_MZ_TIRE] = mz;
    /* Fyf + Fyr = m ay and a Fyf - b Fyr = mz. */
    y[MMD_OUT_FY_FRONT] = (mass * ay * b + mz) / wheelbase;
    y[MMD_OUT_FY_REAR] = (mass * ay * cg_to_front - mz) / wheelbase;
    y[MMD_OUT_ROLL] = 0;
    return 0;
}

static const struct mmd_model models[] = {
    {MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR, sizeof(struct mmd_model),
     "org.mmd.test.lag-fast", "lag_fast", "1.0",
     "Yaw-rate lag, tau = 0.1 s (test plugin, model 0).",
     2, states, 1, params, 0, NULL,
     create_fast, destroy, set_param, get_param, setup, get_constants,
     initial_state, derivatives, outputs},
    {MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR, sizeof(struct mmd_model),
     "org.mmd.test.lag-slow", "lag_slow", "1.0",
     "Yaw-rate lag, tau = 0.5 s (test plugin, model 1).",
     2, states, 1, params, 0, NULL,
     create_slow, destroy, set_param, get_param, setup, get_constants,
     initial_state, derivatives, outputs},
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index < sizeof models / sizeof models[0] ? &models[index] : NULL;
}
