/*
 * bicycle_fmu3.c -- the bicycle of bicycle.h as an FMI 3.0 Model Exchange
 * FMU with mmd's names (bicycle3.xml; the value references of bicycle.xml),
 * written like bicycle_fmu.c: every Float64 in one array, values computed
 * on the first get after a set.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bicycle.h"
#include "model/fmu/fmi3.h"

#define EXPORT __attribute__((visibility("default")))

enum { P0 = 0, X0 = 10, DX0 = 13, IN0 = 16, OUT_AX = 19, N_VARS = 25,
       N_STATES = 3 };

struct comp {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    int dirty, rc;
    double t;
    double r[N_VARS];
};

static void defaults(struct comp *c)
{
    memset(c->r, 0, sizeof c->r);
    memcpy(&c->r[P0], bike_defaults, sizeof bike_defaults);
    c->r[X0] = 20.0;
    c->dirty = 1;
}

static fmi3Status result(struct comp *c)
{
    double y[9], xd[3];
    char msg[128];

    if (c->dirty) {
        c->rc = bike_eval(&c->r[P0], &c->r[X0], &c->r[IN0], y, xd);
        if (c->rc == 0) {
            memcpy(&c->r[DX0], xd, sizeof xd);
            memcpy(&c->r[OUT_AX], &y[3], 6 * sizeof *y);
        }
        c->dirty = 0;
    }
    if (c->rc == 0)
        return fmi3OK;
    snprintf(msg, sizeof msg, "%s at t = %g",
             c->rc < 0 ? "non-finite state or input"
                       : "forward speed too low",
             c->t);
    if (c->log)
        c->log(c->env, c->rc < 0 ? fmi3Error : fmi3Discard, "logStatusError",
               msg);
    return c->rc < 0 ? fmi3Error : fmi3Discard;
}

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

EXPORT fmi3Instance fmi3InstantiateModelExchange(
    fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean vis,
    fmi3Boolean logging, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback log)
{
    struct comp *c;

    (void)name;
    (void)resources;
    (void)vis;
    (void)logging;
    if (!token || strcmp(token, TOKEN) != 0)
        return NULL;
    c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->env = env;
    c->log = log;
    defaults(c);
    return c;
}

EXPORT void fmi3FreeInstance(fmi3Instance c) { free(c); }

EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean td,
                                              fmi3Float64 tol, fmi3Float64 t0,
                                              fmi3Boolean sd, fmi3Float64 ts)
{
    (void)td;
    (void)tol;
    (void)sd;
    (void)ts;
    ((struct comp *)c)->t = t0;
    return fmi3OK;
}

EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c)
{
    (void)c;
    return fmi3OK;
}

EXPORT fmi3Status fmi3Reset(fmi3Instance c)
{
    defaults(c);
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[],
                                 size_t n, fmi3Float64 v[], size_t nv)
{
    struct comp *k = c;
    fmi3Status s;

    if (nv != n)
        return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS)
            return fmi3Error;
        if (vr[i] >= DX0 && k->dirty && (s = result(k)) != fmi3OK)
            return s;
        v[i] = k->r[vr[i]];
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[],
                                 size_t n, const fmi3Float64 v[], size_t nv)
{
    struct comp *k = c;

    if (nv != n)
        return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS)
            return fmi3Error;
        k->r[vr[i]] = v[i];
    }
    k->dirty = 1;
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[],
                               size_t n, const fmi3Int32 v[], size_t nv)
{
    (void)c;
    (void)vr;
    (void)v;
    (void)nv;
    return n ? fmi3Error : fmi3OK;
}

EXPORT fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[],
                                 size_t n, const fmi3Boolean v[], size_t nv)
{
    (void)c;
    (void)vr;
    (void)v;
    (void)nv;
    return n ? fmi3Error : fmi3OK;
}

EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *need,
                                           fmi3Boolean *term,
                                           fmi3Boolean *nom, fmi3Boolean *val,
                                           fmi3Boolean *tdef,
                                           fmi3Float64 *tnext)
{
    (void)c;
    *need = *term = *nom = *val = *tdef = false;
    *tnext = 0.0;
    return fmi3OK;
}

EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c)
{
    (void)c;
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t)
{
    ((struct comp *)c)->t = t;
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[],
                                          size_t nx)
{
    struct comp *k = c;

    if (nx != N_STATES)
        return fmi3Error;
    memcpy(&k->r[X0], x, nx * sizeof *x);
    k->dirty = 1;
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[],
                                          size_t nx)
{
    if (nx != N_STATES)
        return fmi3Error;
    memcpy(x, &((struct comp *)c)->r[X0], nx * sizeof *x);
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c,
                                                    fmi3Float64 dx[],
                                                    size_t nx)
{
    struct comp *k = c;
    fmi3Status s;

    if (nx != N_STATES)
        return fmi3Error;
    if ((s = result(k)) != fmi3OK)
        return s;
    memcpy(dx, &k->r[DX0], nx * sizeof *dx);
    return fmi3OK;
}

#ifdef COSIM
/* -DCOSIM: Co-Simulation too, the bicycle integrated by its own classical
 * Runge-Kutta at a fixed internal step of 1 ms (a communication step that
 * is not a multiple of it is cut into equal substeps below 1 ms), and the
 * FMU state as a copy of the instance. */
#define H_INTERNAL 1e-3

EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean vis,
    fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early,
    const fmi3ValueReference req[], size_t nreq, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update)
{
    (void)req;
    (void)update;
    if (event_mode || early || nreq)
        return NULL;
    return fmi3InstantiateModelExchange(name, token, resources, vis, logging,
                                        env, log);
}

static int rhs(struct comp *k, const double *x, double *xd)
{
    double y[9];

    return bike_eval(&k->r[P0], x, &k->r[IN0], y, xd);
}

EXPORT fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h,
                             fmi3Boolean no_set_state, fmi3Boolean *event,
                             fmi3Boolean *stop, fmi3Boolean *early,
                             fmi3Float64 *last)
{
    struct comp *k = c;
    double n = ceil(h / H_INTERNAL - 1e-9), dt;

    (void)no_set_state;
    *event = *stop = *early = false;
    *last = t;
    if (!(h > 0.0))
        return fmi3Error;
    dt = h / n;
    for (long i = 0; i < (long)n; i++) {
        double *x = &k->r[X0], k1[3], k2[3], k3[3], k4[3], xs[3];
        int rc = rhs(k, x, k1);
        for (int j = 0; j < 3 && rc == 0; j++)
            xs[j] = x[j] + 0.5 * dt * k1[j];
        if (rc == 0)
            rc = rhs(k, xs, k2);
        for (int j = 0; j < 3 && rc == 0; j++)
            xs[j] = x[j] + 0.5 * dt * k2[j];
        if (rc == 0)
            rc = rhs(k, xs, k3);
        for (int j = 0; j < 3 && rc == 0; j++)
            xs[j] = x[j] + dt * k3[j];
        if (rc == 0)
            rc = rhs(k, xs, k4);
        if (rc != 0) {
            k->dirty = 1;
            return rc < 0 ? fmi3Error : fmi3Discard;
        }
        for (int j = 0; j < 3; j++)
            x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    k->t = t + h;
    *last = k->t;
    k->dirty = 1;
    return result(k);
}

EXPORT fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state)
{
    if (!*state && !(*state = malloc(sizeof(struct comp))))
        return fmi3Error;
    memcpy(*state, c, sizeof(struct comp));
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state)
{
    if (!state)
        return fmi3Error;
    memcpy(c, state, sizeof(struct comp));
    return fmi3OK;
}

EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state)
{
    (void)c;
    if (state) {
        free(*state);
        *state = NULL;
    }
    return fmi3OK;
}
#endif
