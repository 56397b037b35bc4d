/*
 * rolling_mass.h -- the body shared by the broken-on-purpose test plugins:
 * the smallest model the loader would accept, a rolling mass
 * (dvx/dt = drive/(Rw m)) that cannot turn, and its descriptor.
 *
 * Each plugin carries one defect, set by defining some of these macros
 * BEFORE including this file (the defaults make a valid model):
 *
 *   RM_ID, RM_NAME     descriptor id and name (required)
 *   RM_ABI_MAJOR       ABI major version (MMD_ABI_VERSION_MAJOR)
 *   RM_STRUCT_SIZE     struct_size (sizeof(struct mmd_model))
 *   RM_STATE_NAME      name of state 0 ("vx")
 *   RM_STATE_NOMINAL   nominal magnitude of state 0 (20 m/s)
 *   RM_EXTRA_STATES    initializers of further states, each followed by
 *                      a comma (none)
 *   RM_N_STATES        n_states (the number of states above)
 *   RM_PARAMS          initializers of the parameter list (none; the
 *                      model accepts no parameter even then, as the
 *                      loader must refuse it before any set_param())
 *   RM_DERIVATIVES     the derivatives function pointer (the model's own)
 *   RM_ABI_MINOR       ABI minor version (MMD_ABI_VERSION_MINOR)
 *   RM_CREATE          the create function pointer (the model's own)
 *   RM_CREATE2         the create2 function pointer (NULL)
 *
 * Meant to be included once, by one .c file per plugin: it defines the
 * plugin's static functions, its descriptor and its entry point.
 */
#ifndef MMD_TEST_ROLLING_MASS_H
#define MMD_TEST_ROLLING_MASS_H

#include <stdio.h>
#include <stdlib.h>

#include "plugin-api.h"

#if !defined(RM_ID) || !defined(RM_NAME)
#error "define RM_ID and RM_NAME before including rolling_mass.h"
#endif
#ifndef RM_ABI_MAJOR
#define RM_ABI_MAJOR MMD_ABI_VERSION_MAJOR
#endif
#ifndef RM_STRUCT_SIZE
#define RM_STRUCT_SIZE sizeof(struct mmd_model)
#endif
#ifndef RM_ABI_MINOR
#define RM_ABI_MINOR MMD_ABI_VERSION_MINOR
#endif
#ifndef RM_CREATE2
#define RM_CREATE2 NULL
#endif
#ifndef RM_STATE_NAME
#define RM_STATE_NAME "vx"
#endif
#ifndef RM_STATE_NOMINAL
#define RM_STATE_NOMINAL 20
#endif
#ifndef RM_EXTRA_STATES
#define RM_EXTRA_STATES
#endif
#ifndef RM_N_STATES
#define RM_N_STATES (sizeof states / sizeof states[0])
#endif

static const double mass = 1000, wheel_radius = 0.3;

static const struct mmd_var states[] = {
    {RM_STATE_NAME, "m/s", "longitudinal velocity", RM_STATE_NOMINAL},
    RM_EXTRA_STATES
};

/* C has no empty arrays: without RM_PARAMS the list is (0, NULL). */
#ifdef RM_PARAMS
static const struct mmd_param params[] = {RM_PARAMS};
#define RM_PARAM_LIST (sizeof params / sizeof params[0]), params
#else
#define RM_PARAM_LIST 0, NULL
#endif

static const struct mmd_model model;

#ifndef RM_CREATE
static void *create(const struct mmd_host *host, char *err, size_t errlen)
{
    void *s = calloc(1, 1);

    (void)host;
    if (!s)
        snprintf(err, errlen, "out of memory");
    return s;
}
#define RM_CREATE create
#endif

static void destroy(void *inst)
{
    free(inst);
}

static int set_param(void *inst, const char *name, const char *value,
                     char *err, size_t errlen)
{
    (void)inst;
    (void)value;
    snprintf(err, errlen, "unknown parameter '%s'", name);
    return -1;
}

static int get_param(void *inst, const char *name, char *buf, size_t buflen)
{
    (void)inst;
    (void)name;
    (void)buf;
    (void)buflen;
    return -1;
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
    *c = (struct mmd_constants){mass, 2.5, 1.25, 1500, 16, wheel_radius,
                                1.5, 1.8};
    return 0;
}

/* Every state, however many the defect declares, is a velocity along x. */
static int initial_state(void *inst, const struct mmd_op *op, double *x0)
{
    (void)inst;
    for (uint32_t k = 0; k < model.n_states; k++)
        x0[k] = op->speed;
    return 0;
}

#ifndef RM_DERIVATIVES
static int derivatives(void *inst, double t, const double *x,
                       const double *u, double *xdot)
{
    (void)inst;
    (void)t;
    (void)x;
    for (uint32_t k = 0; k < model.n_states; k++)
        xdot[k] = u[MMD_IN_DRIVE] / (wheel_radius * mass);
    return 0;
}
#define RM_DERIVATIVES derivatives
#endif

static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    (void)inst;
    (void)t;
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
        y[k] = 0;
    y[MMD_OUT_VX] = x[0];
    y[MMD_OUT_AX] = u[MMD_IN_DRIVE] / (wheel_radius * mass);
    return 0;
}

static const struct mmd_model model = {
    RM_ABI_MAJOR, RM_ABI_MINOR, RM_STRUCT_SIZE,
    RM_ID, RM_NAME, "1.0",
    "Rolling mass (test plugin, broken on purpose).",
    RM_N_STATES, states, RM_PARAM_LIST, 0, NULL,
    RM_CREATE, destroy, set_param, get_param, setup, get_constants,
    initial_state, RM_DERIVATIVES, outputs, NULL, RM_CREATE2,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &model : NULL;
}

#endif /* MMD_TEST_ROLLING_MASS_H */
