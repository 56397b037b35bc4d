/*
 * bicycle_fmu.c -- the FMI 2.0 Model Exchange side of the test FMUs: the
 * linear bicycle of bicycle.h behind the FMI functions, the way generated
 * FMUs are written (every Real in one array indexed by value reference,
 * values computed on the first get after a set).
 *
 * Built twice by the Makefile:
 *   (default)  mmd's names: inputs steer, mz_ext, drive; outputs and
 *              parameters as mmd names them (bicycle.xml);
 *   -DVENDOR   a vendor's names and conventions (vendor.xml): steering-wheel
 *              angle in degrees, SAE signs (y right, z down), drive torque
 *              per rear wheel, lateral force per wheel, and global X, Y
 *              and heading among the states; with -DCOSIM, as
 *              Co-Simulation too (vendorcarcs.so: RK4 over all six states).
 *   -DONCE     mmd's names, and canBeInstantiatedOnlyOncePerProcess kept by
 *              the FMU itself (a second live instance in a process is
 *              refused, as global state of generated code would need); each
 *              process that computes derivatives creates a file named by
 *              its pid in $MMD_TEST_FMU_PIDS, if set, so a test sees how
 *              many processes ran the model.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef ONCE
#include <fcntl.h>
#endif
#include <stdint.h>
#include <unistd.h>

#include "bicycle.h"
#include "model/fmu/fmi2.h"

#define EXPORT __attribute__((visibility("default")))

#ifndef VENDOR
/* value references, in bicycle.xml order */
enum { P0 = 0, X0 = 10, DX0 = 13, IN_STEER = 16, IN_MZ = 17, IN_DRIVE = 18,
       OUT_AX = 19, N_VARS = 25, N_STATES = 3 };
#else
enum { P0 = 0, X0 = 10, DX0 = 16, IN_SWA = 22, IN_MZ = 23, IN_TRL = 24,
       IN_TRR = 25, OUT_AX = 26, N_VARS = 34, N_STATES = 6 };
#endif

struct comp {
    fmi2CallbackFunctions cb;
    int cosim;
    fmi2String name;
    int logging;
    int dirty;
    int rc;               /* of the last evaluation */
    double t;
    double r[N_VARS];
};

static void say(struct comp *c, fmi2Status s, const char *fmt, ...)
{
    char msg[256];
    va_list ap;

    if (!c->cb.logger || (s == fmi2OK && !c->logging))
        return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    c->cb.logger(c->cb.componentEnvironment, c->name, s,
                 s == fmi2OK ? "logAll" : "logStatusError", "%s", msg);
}

/* Everything from parameters, states and inputs. */
static void evaluate(struct comp *c)
{
    double *r = c->r, y[9], xd[3];
#ifndef VENDOR
    double *p = &r[P0];
    c->rc = bike_eval(p, &r[X0], &r[IN_STEER], y, xd);
    if (c->rc == 0) {
        memcpy(&r[DX0], xd, sizeof xd);
        memcpy(&r[OUT_AX], &y[3], 6 * sizeof *y);
    }
#else
    /* m lf lr Izz Cf Cr i_steer r_dyn track_w width_veh */
    double p[BIKE_NP] = {r[0], r[1] + r[2], r[1], r[3], r[4],
                         r[5], r[6],        r[7], r[8], r[9]};
    double x[3] = {r[X0], -r[X0 + 1], -r[X0 + 2]};
    double u[3] = {-r[IN_SWA] * (M_PI / 180.0) / r[6], -r[IN_MZ],
                   r[IN_TRL] + r[IN_TRR]};
    double psi = r[X0 + 5], vs = r[X0 + 1];
    c->rc = bike_eval(p, x, u, y, xd);
    if (c->rc == 0) {
        r[DX0] = xd[0];
        r[DX0 + 1] = -xd[1];
        r[DX0 + 2] = -xd[2];
        r[DX0 + 3] = r[X0] * cos(psi) - vs * sin(psi);
        r[DX0 + 4] = r[X0] * sin(psi) + vs * cos(psi);
        r[DX0 + 5] = r[X0 + 2];
        r[OUT_AX] = y[3];
        r[OUT_AX + 1] = -y[4];           /* ay, SAE */
        r[OUT_AX + 2] = -y[5];           /* Mz of the tires, SAE */
        r[OUT_AX + 3] = -0.5 * y[6];     /* Fy_FL */
        r[OUT_AX + 4] = -0.5 * y[6];     /* Fy_FR */
        r[OUT_AX + 5] = -0.5 * y[7];     /* Fy_RL */
        r[OUT_AX + 6] = -0.5 * y[7];     /* Fy_RR */
        r[OUT_AX + 7] = 3.6 * r[X0];     /* speed_kph */
    }
#endif
    c->dirty = 0;
}

static fmi2Status result(struct comp *c)
{
    if (c->dirty)
        evaluate(c);
    if (c->rc < 0) {
        say(c, fmi2Error, "non-finite state or input at t = %g", c->t);
        return fmi2Error;
    }
    if (c->rc > 0) {
        say(c, fmi2Discard, "forward speed too low at t = %g", c->t);
        return fmi2Discard;
    }
    return fmi2OK;
}

static void defaults(struct comp *c)
{
    memset(c->r, 0, sizeof c->r);
#ifndef VENDOR
    memcpy(&c->r[P0], bike_defaults, sizeof bike_defaults);
    c->r[X0] = 20.0;
#else
    const double *d = bike_defaults;
    double v[10] = {d[BIKE_MASS], d[BIKE_A],     d[BIKE_L] - d[BIKE_A],
                    d[BIKE_IZ],   d[BIKE_CF],    d[BIKE_CR],
                    d[BIKE_RATIO], d[BIKE_RADIUS], d[BIKE_TRACK],
                    d[BIKE_WIDTH]};
    memcpy(&c->r[P0], v, sizeof v);
    c->r[X0] = 20.0;
#endif
    c->dirty = 1;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on,
                                      size_t n, const fmi2String cat[])
{
    (void)n;
    (void)cat;
    ((struct comp *)c)->logging = on;
    return fmi2OK;
}

#ifdef ONCE
static int live_instances;  /* in this process */
static pid_t told_pid;      /* the process that created its pid file */

static void tell_pid(void)
{
    const char *dir = getenv("MMD_TEST_FMU_PIDS");
    char path[4096];
    int fd;

    if (!dir || told_pid == getpid())
        return;
    told_pid = getpid();
    snprintf(path, sizeof path, "%s/%ld", dir, (long)told_pid);
    if ((fd = open(path, O_WRONLY | O_CREAT, 0644)) >= 0)
        close(fd);
}
#endif

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type,
                                     fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb,
                                     fmi2Boolean visible,
                                     fmi2Boolean logging)
{
    struct comp *c;

    (void)visible;
#ifdef COSIM
    if ((type != fmi2ModelExchange && type != fmi2CoSimulation) || !cb ||
        !cb->allocateMemory)
        return NULL;
#else
    if (type != fmi2ModelExchange || !cb || !cb->allocateMemory)
        return NULL;
#endif
    if (!guid || strcmp(guid, GUID) != 0) {
        if (cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Error,
                       "logStatusError", "wrong GUID %s", guid ? guid : "");
        return NULL;
    }
#ifdef ONCE
    if (live_instances > 0) {
        if (cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Error,
                       "logStatusError", "an instance is alive in this "
                       "process already");
        return NULL;
    }
#endif
    c = cb->allocateMemory(1, sizeof *c);
    if (!c)
        return NULL;
#ifdef ONCE
    live_instances++;
#endif
    memcpy((void *)&c->cb, cb, sizeof *cb);
    c->name = name;
    c->logging = logging;
    c->cosim = type == fmi2CoSimulation;
    defaults(c);
    say(c, fmi2OK, "instantiated, resources at %s", resources);
    return c;
}

EXPORT void fmi2FreeInstance(fmi2Component c)
{
    if (c) {
        ((struct comp *)c)->cb.freeMemory(c);
#ifdef ONCE
        live_instances--;
#endif
    }
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_on,
                                      fmi2Real tol, fmi2Real t0,
                                      fmi2Boolean stop_on, fmi2Real stop)
{
    (void)tol_on;
    (void)tol;
    (void)stop_on;
    (void)stop;
    ((struct comp *)c)->t = t0;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Reset(fmi2Component c)
{
    defaults(c);
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[],
                              size_t n, fmi2Real v[])
{
    struct comp *k = c;
    fmi2Status s = fmi2OK;

    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS)
            return fmi2Error;
        if (vr[i] >= DX0 && k->dirty && (s = result(k)) != fmi2OK)
            return s;
        v[i] = k->r[vr[i]];
    }
    return s;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[],
                              size_t n, const fmi2Real v[])
{
    struct comp *k = c;

    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS)
            return fmi2Error;
        k->r[vr[i]] = v[i];
    }
    k->dirty = 1;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c,
                                 const fmi2ValueReference vr[], size_t n,
                                 const fmi2Integer v[])
{
    (void)c;
    (void)vr;
    (void)v;
    return n ? fmi2Error : fmi2OK;
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c,
                                 const fmi2ValueReference vr[], size_t n,
                                 const fmi2Boolean v[])
{
    (void)c;
    (void)vr;
    (void)v;
    return n ? fmi2Error : fmi2OK;
}

EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *ev)
{
    (void)c;
    memset(ev, 0, sizeof *ev);
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t)
{
    ((struct comp *)c)->t = t;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[],
                                          size_t nx)
{
    struct comp *k = c;

    if (nx != N_STATES)
        return fmi2Error;
    memcpy(&k->r[X0], x, nx * sizeof *x);
    k->dirty = 1;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[],
                                          size_t nx)
{
    struct comp *k = c;

    if (nx != N_STATES)
        return fmi2Error;
    memcpy(x, &k->r[X0], nx * sizeof *x);
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[],
                                     size_t nx)
{
    struct comp *k = c;
    fmi2Status s;

    if (nx != N_STATES)
        return fmi2Error;
#ifdef ONCE
    tell_pid();
#endif
    if ((s = result(k)) != fmi2OK)
        return s;
    memcpy(dx, &k->r[DX0], nx * sizeof *dx);
    return fmi2OK;
}

#ifdef COSIM
/* The internal step, s. */
#define H_INTERNAL 1e-3

#if defined(CRASHBAND)
/* A store through NULL, which the compiler cannot see.  Not instrumented
 * (make san): the crash must reach the host as the SIGSEGV it is, not as
 * the sanitizer's report and abort. */
__attribute__((no_sanitize("undefined"))) static void crash_here(double t)
{
    volatile int *nowhere = (volatile int *)(uintptr_t)(t * 0.0);

    *nowhere = 1;
}
#endif

#ifndef VENDOR
static int rhs(struct comp *k, const double *x, double *xd)
{
    double y[9];

    return bike_eval(&k->r[P0], x, &k->r[IN_STEER], y, xd);
}
#else
/* The vendor's six states (u, vy and r SAE, X, Y, psi), as evaluate(). */
static int rhs(struct comp *k, const double *x, double *xd)
{
    const double *r = k->r;
    double p[BIKE_NP] = {r[0], r[1] + r[2], r[1], r[3], r[4],
                         r[5], r[6],        r[7], r[8], r[9]};
    double xm[3] = {x[0], -x[1], -x[2]};
    double u[3] = {-r[IN_SWA] * (M_PI / 180.0) / r[6], -r[IN_MZ],
                   r[IN_TRL] + r[IN_TRR]};
    double y[9], d[3];
    int rc = bike_eval(p, xm, u, y, d);

    if (rc != 0)
        return rc;
    xd[0] = d[0];
    xd[1] = -d[1];
    xd[2] = -d[2];
    xd[3] = x[0] * cos(x[5]) - x[1] * sin(x[5]);
    xd[4] = x[0] * sin(x[5]) + x[1] * cos(x[5]);
    xd[5] = x[2];
    return 0;
}
#endif

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h,
                             fmi2Boolean no_set_state)
{
    struct comp *k = c;
    double n = ceil(h / H_INTERNAL - 1e-9), dt;
    fmi2Status s;

    (void)no_set_state;
    if (!k->cosim || !(h > 0.0))
        return fmi2Error;
#ifdef FIXED
    if (fabs(h - H_INTERNAL) > 1e-12) {
        say(k, fmi2Error, "fixed communication step %g s only, not %g s",
            H_INTERNAL, h);
        return fmi2Error;
    }
#endif
#if defined(BAND) || defined(CRASHBAND) || defined(HANGBAND)
    {
        double b = atan2(k->r[X0 + 1], k->r[X0]) * (180.0 / M_PI);
        if (b >= 2.0 && b <= 3.0) {
#if defined(CRASHBAND)
            crash_here(k->t);
#elif defined(HANGBAND)
            for (;;)
                sleep(1);
#endif
            say(k, fmi2Discard, "sideslip %g deg inside the band", b);
            return fmi2Discard;
        }
    }
#endif
    dt = h / n;
    for (long i = 0; i < (long)n; i++) {
        double *x = &k->r[X0], k1[N_STATES], k2[N_STATES], k3[N_STATES], k4[N_STATES], xs[N_STATES];
        int rc = rhs(k, x, k1);
        for (int j = 0; j < N_STATES && rc == 0; j++)
            xs[j] = x[j] + 0.5 * dt * k1[j];
        if (rc == 0)
            rc = rhs(k, xs, k2);
        for (int j = 0; j < N_STATES && rc == 0; j++)
            xs[j] = x[j] + 0.5 * dt * k2[j];
        if (rc == 0)
            rc = rhs(k, xs, k3);
        for (int j = 0; j < N_STATES && rc == 0; j++)
            xs[j] = x[j] + dt * k3[j];
        if (rc == 0)
            rc = rhs(k, xs, k4);
        if (rc != 0) {
            k->dirty = 1;
            return rc < 0 ? fmi2Error : fmi2Discard;
        }
        for (int j = 0; j < N_STATES; j++)
            x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    k->t = t + h;
    k->dirty = 1;
    s = result(k);
    return s;
}

EXPORT fmi2Status fmi2CancelStep(fmi2Component c)
{
    (void)c;
    return fmi2Error;
}

#ifndef NOSTATE
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    struct comp *k = c;

    if (!*state && !(*state = k->cb.allocateMemory(1, sizeof *k)))
        return fmi2Error;
    memcpy(*state, k, sizeof *k);
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    struct comp *k = c;
    int logging = k->logging;

    if (!state)
        return fmi2Error;
    memcpy(k, state, sizeof *k);
    k->logging = logging;
    return fmi2OK;
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    struct comp *k = c;

    if (state && *state) {
        k->cb.freeMemory(*state);
        *state = NULL;
    }
    return fmi2OK;
}
#endif
#endif
