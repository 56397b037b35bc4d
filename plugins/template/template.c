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

/* Parameter values sit in p[] at these indices; the table describes each.
 * The names are the shipped models' (plugins/common/vehicle.c) wherever the
 * meaning is the same, so their vehicle files (vehicles/bigcar.ini) drive
 * this model too.  The first block is what this model uses; the second is
 * the rest of those files' keys, accepted and flagged MMD_PARAM_UNUSED
 * (`mmd plugin info` says so): give one a meaning when your model has it
 * (and drop the flag), or delete the ones you never want to read. */
enum { P_MS, P_MUF, P_MUR, P_L, P_A, P_IZ, P_CF, P_CR, P_RATIO, P_RADIUS,
       P_TRACK_F, P_TRACK_R, P_WIDTH,
       P_FIRST_UNUSED, P_HCG = P_FIRST_UNUSED, P_IX, P_IY, P_ACKERMANN,
       P_HU, P_KSF, P_KSR, P_CSF, P_CSR, P_ARBF, P_ARBR, P_RCF, P_RCR,
       P_DRIVE_F, P_IW, P_DIFF, P_CDA, P_RHO,
       P_TF_MODEL, P_TF_FILE, P_TF_CX, P_TF_KZ, P_TF_CZ, P_TF_RR, P_TF_MU,
       P_TF_P, P_TF_SCALE,
       P_TR_MODEL = P_TF_SCALE + 9, P_TR_FILE, P_TR_CX, P_TR_KZ, P_TR_CZ,
       P_TR_RR, P_TR_MU, P_TR_P, P_TR_SCALE, N_PARAMS = P_TR_SCALE + 9 };

#define REAL(name_, unit_, def, lo, hi, doc_)                            \
    {.name = name_, .unit = unit_, .default_value = def, .min = lo,       \
     .max = hi, .choices = NULL, .kind = MMD_PARAM_REAL, .flags = 0u,    \
     .doc = doc_}
#define UNUSED(name_, unit_, def, lo, hi)                                \
    {.name = name_, .unit = unit_, .default_value = def, .min = lo,       \
     .max = hi, .choices = NULL, .kind = MMD_PARAM_REAL,                 \
     .flags = MMD_PARAM_UNUSED, .doc = "shared vehicle-file key, not used"}
#define UNUSED_TIRE_MODEL(name_)                                         \
    {.name = name_, .unit = "", .default_value = "linear",               \
     .choices = "linear|pacejka89|mf", .kind = MMD_PARAM_CHOICE,         \
     .flags = MMD_PARAM_UNUSED,                                          \
     .doc = "shared vehicle-file key: this model's tires are linear"}
/* The Magic Formula scaling factors the shipped models take. */
#define UNUSED_SCALE(name_) UNUSED(name_, "", "1", 0.01, 100)
#define UNUSED_SCALES(first, axle)                                       \
    [first] = UNUSED_SCALE("tire." axle ".scale.lky"),                  \
    [first + 1] = UNUSED_SCALE("tire." axle ".scale.lmuy"),             \
    [first + 2] = UNUSED_SCALE("tire." axle ".scale.lcy"),              \
    [first + 3] = UNUSED_SCALE("tire." axle ".scale.ley"),              \
    [first + 4] = UNUSED_SCALE("tire." axle ".scale.lhy"),              \
    [first + 5] = UNUSED_SCALE("tire." axle ".scale.lvy"),              \
    [first + 6] = UNUSED_SCALE("tire." axle ".scale.lkx"),              \
    [first + 7] = UNUSED_SCALE("tire." axle ".scale.lmux"),             \
    [first + 8] = UNUSED_SCALE("tire." axle ".scale.lcx")
#define UNUSED_FILE(name_)                                               \
    {.name = name_, .unit = "", .default_value = "",                     \
     .kind = MMD_PARAM_PATH, .flags = MMD_PARAM_UNUSED,                  \
     .doc = "shared vehicle-file key: this model reads no tire file"}
/* Names: "section.key", never in the host's sections (scenario, grid,
 * controller, maneuver, driver, course). */
static const struct mmd_param params[N_PARAMS] = {
    [P_MS] = REAL("vehicle.sprung_mass", "kg", "1527", 10, 1e5,
                  "sprung mass"),
    [P_MUF] = REAL("vehicle.unsprung_mass_front", "kg", "100", 1, 1e4,
                   "front unsprung mass, whole axle"),
    [P_MUR] = REAL("vehicle.unsprung_mass_rear", "kg", "80", 1, 1e4,
                   "rear unsprung mass, whole axle"),
    [P_L] = REAL("vehicle.wheelbase", "m", "2.69", 0.5, 20, "wheelbase"),
    [P_A] = REAL("vehicle.cg_to_front_axle", "m", "1.014", 0, 20,
                 "whole-vehicle CG behind the front axle"),
    [P_IZ] = REAL("vehicle.yaw_inertia", "kg.m2", "2901", 1, 1e7,
                  "whole vehicle about its CG"),
    [P_CF] = REAL("tire.front.cornering_stiffness", "N/rad", "79345", 1, 1e7,
                  "per tire, two on the axle"),
    [P_CR] = REAL("tire.rear.cornering_stiffness", "N/rad", "59545", 1, 1e7,
                  "per tire, two on the axle"),
    [P_RATIO] = REAL("vehicle.steering_ratio", "", "16", 1, 100,
                     "handwheel / road-wheel angle"),
    [P_RADIUS] = REAL("vehicle.wheel_radius", "m", "0.33", 0.05, 2,
                      "effective rolling radius"),
    [P_TRACK_F] = REAL("vehicle.track_front", "m", "1.54", 0.3, 5,
                       "front track"),
    [P_TRACK_R] = REAL("vehicle.track_rear", "m", "1.54", 0.3, 5,
                       "rear track"),
    [P_WIDTH] = REAL("vehicle.width", "m", "1.85", 0.3, 6,
                     "overall width (course cones)"),

    [P_HCG] = UNUSED("vehicle.cg_height", "m", "0.542", 0.05, 5),
    [P_IX] = UNUSED("vehicle.roll_inertia", "kg.m2", "411", 1, 1e7),
    [P_IY] = UNUSED("vehicle.pitch_inertia", "kg.m2", "2694", 1, 1e7),
    [P_ACKERMANN] = UNUSED("vehicle.ackermann", "", "0", -1, 2),
    [P_HU] = UNUSED("vehicle.unsprung_cg_height", "m", "0.33", 0.05, 2),
    [P_KSF] = UNUSED("suspension.spring_rate_front", "N/m", "31300", 100, 1e7),
    [P_KSR] = UNUSED("suspension.spring_rate_rear", "N/m", "22300", 100, 1e7),
    [P_CSF] = UNUSED("suspension.damping_front", "N.s/m", "2330", 0, 1e6),
    [P_CSR] = UNUSED("suspension.damping_rear", "N.s/m", "1505", 0, 1e6),
    [P_ARBF] = UNUSED("suspension.antiroll_front", "N.m/rad", "22002", 0, 1e7),
    [P_ARBR] = UNUSED("suspension.antiroll_rear", "N.m/rad", "19710", 0, 1e7),
    [P_RCF] = UNUSED("suspension.roll_center_front", "m", "0.07", -1, 3),
    [P_RCR] = UNUSED("suspension.roll_center_rear", "m", "0.07", -1, 3),
    [P_DRIVE_F] = UNUSED("driveline.drive_front_share", "", "0", 0, 1),
    [P_IW] = UNUSED("driveline.wheel_inertia", "kg.m2", "1.1", 0.01, 100),
    [P_DIFF] = UNUSED("driveline.diff_coupling", "N.m.s/rad", "30", 0, 1e5),
    [P_CDA] = UNUSED("aero.drag_area", "m2", "0", 0, 20),
    [P_RHO] = UNUSED("aero.air_density", "kg/m3", "1.225", 0, 5),
    [P_TF_MODEL] = UNUSED_TIRE_MODEL("tire.front.model"),
    [P_TF_FILE] = UNUSED_FILE("tire.front.file"),
    [P_TF_CX] = UNUSED("tire.front.longitudinal_stiffness", "N", "125640", 1,
                       1e7),
    [P_TF_KZ] = UNUSED("tire.front.vertical_stiffness", "N/m", "220000", 1e3,
                       1e8),
    [P_TF_CZ] = UNUSED("tire.front.vertical_damping", "N.s/m", "2000", 0, 1e6),
    [P_TF_RR] = UNUSED("tire.front.rolling_resistance", "", "0.01", 0, 0.1),
    [P_TF_MU] = UNUSED("tire.front.mu_scale", "", "1", 0.01, 5),
    [P_TF_P] = UNUSED("tire.front.pressure", "Pa", "0", 0, 1e7),
    UNUSED_SCALES(P_TF_SCALE, "front"),
    [P_TR_MODEL] = UNUSED_TIRE_MODEL("tire.rear.model"),
    [P_TR_FILE] = UNUSED_FILE("tire.rear.file"),
    [P_TR_CX] = UNUSED("tire.rear.longitudinal_stiffness", "N", "67220", 1,
                       1e7),
    [P_TR_KZ] = UNUSED("tire.rear.vertical_stiffness", "N/m", "220000", 1e3,
                       1e8),
    [P_TR_CZ] = UNUSED("tire.rear.vertical_damping", "N.s/m", "2000", 0, 1e6),
    [P_TR_RR] = UNUSED("tire.rear.rolling_resistance", "", "0.01", 0, 0.1),
    [P_TR_MU] = UNUSED("tire.rear.mu_scale", "", "1", 0.01, 5),
    [P_TR_P] = UNUSED("tire.rear.pressure", "Pa", "0", 0, 1e7),
    UNUSED_SCALES(P_TR_SCALE, "rear"),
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
    double p[N_PARAMS];       /* REAL values; a CHOICE's word index     */
    char text[N_PARAMS][1024]; /* PATH values, as given                  */
};

static int find(const char *name)
{
    for (int i = 0; i < N_PARAMS; i++)
        if (strcmp(params[i].name, name) == 0)
            return i;
    return -1;
}

/* The index of `word` among the '|'-separated choices, or -1. */
static int choice_index(const char *choices, const char *word)
{
    size_t n = strlen(word);
    int i = 0;

    for (const char *c = choices; *c; i++) {
        size_t len = strcspn(c, "|");
        if (len == n && strncmp(c, word, n) == 0)
            return i;
        c += len + (c[len] == '|');
    }
    return -1;
}

/* Refuse what is not a whole number inside the range (or not one of the
 * choices, or a path too long to keep); keep the old value. */
static int set_param(void *inst, const char *name, const char *value,
                     char *err, size_t errlen)
{
    struct instance *m = inst;
    char *end;
    double v;
    int i = find(name), k;

    if (i < 0) {
        snprintf(err, errlen, "unknown parameter '%s'", name);
        return -1;
    }
    switch (params[i].kind) {
    case MMD_PARAM_CHOICE:
        if ((k = choice_index(params[i].choices, value)) < 0) {
            snprintf(err, errlen, "%s: '%s' is not one of %s", name, value,
                     params[i].choices);
            return -1;
        }
        m->p[i] = k;
        return 0;
    case MMD_PARAM_PATH:
        if (strlen(value) >= sizeof m->text[i]) {
            snprintf(err, errlen, "%s: path too long", name);
            return -1;
        }
        strcpy(m->text[i], value);
        return 0;
    }
    v = strtod(value, &end);
    if (end == value || *end || !(v >= params[i].min && v <= params[i].max)) {
        snprintf(err, errlen, "%s: '%s' is not a number in [%g, %g]", name,
                 value, params[i].min, params[i].max);
        return -1;
    }
    m->p[i] = v;
    return 0;
}

/* %.17g: set_param() reads back the same double.  A value that does not
 * fit in buflen is an error (< 0), never truncated. */
static int get_param(void *inst, const char *name, char *buf, size_t buflen)
{
    const struct instance *m = inst;
    int i = find(name), n;

    if (i < 0)
        return -1;
    if (params[i].kind == MMD_PARAM_CHOICE) {
        const char *c = params[i].choices;
        for (int k = 0; k < (int)m->p[i]; k++)
            c += strcspn(c, "|") + 1;
        n = snprintf(buf, buflen, "%.*s", (int)strcspn(c, "|"), c);
    } else if (params[i].kind == MMD_PARAM_PATH) {
        n = snprintf(buf, buflen, "%s", m->text[i]);
    } else {
        n = snprintf(buf, buflen, "%.17g", m->p[i]);
    }
    return n >= 0 && n < (int)buflen ? 0 : -1;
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
        if (set_param(m, params[i].name, params[i].default_value, err,
                      errlen) != 0) {
            free(m);
            return NULL;
        }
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

/* The whole vehicle's mass: sprung and both axles' unsprung masses. */
static double mass(const double *p)
{
    return p[P_MS] + p[P_MUF] + p[P_MUR];
}

static int get_constants(void *inst, struct mmd_constants *c)
{
    const double *p = ((struct instance *)inst)->p;

    *c = (struct mmd_constants){
        .mass = mass(p), .wheelbase = p[P_L], .cg_to_front = p[P_A],
        .yaw_inertia = p[P_IZ], .steering_ratio = p[P_RATIO],
        .wheel_radius = p[P_RADIUS],
        .track = 0.5 * (p[P_TRACK_F] + p[P_TRACK_R]), .width = p[P_WIDTH]};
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
    f->ax = u[MMD_IN_DRIVE] / p[P_RADIUS] / mass(p);
    f->ay = (f->fyf + f->fyr) / mass(p);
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
    .id = "org.mmd.template", .name = "template", .version = "1.2.0",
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
