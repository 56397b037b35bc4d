/*
 * small_struct.c -- a test plugin, broken on purpose:
 * its struct_size (16 bytes) is smaller than an ABI 1.0
 * descriptor.
 * tests/test_loader.c checks that the loader refuses it with its own
 * message.  The rest is the smallest descriptor the loader would otherwise
 * accept: a rolling mass (dvx/dt = drive/(Rw m)) that cannot turn.
 */
#include <stdio.h>
#include <stdlib.h>

#include "plugin-api.h"

static const double mass = 1000, wheel_radius = 0.3;

static const struct mmd_var states[] = {
    {"vx", "m/s", "longitudinal velocity", 20},
};

static const struct mmd_model model;

static void *create(const struct mmd_host *host, char *err, size_t errlen)
{
    void *s = calloc(1, 1);

    (void)host;
    if (!s)
        snprintf(err, errlen, "out of memory");
    return s;
}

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

static int initial_state(void *inst, const struct mmd_op *op, double *x0)
{
    (void)inst;
    for (uint32_t k = 0; k < model.n_states; k++)
        x0[k] = op->speed;
    return 0;
}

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
    MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR, 16,
    "org.mmd.test.small-struct", "small_struct", "1.0",
    "Rolling mass (test plugin, broken on purpose).",
    1, states, 0, NULL, 0, NULL,
    create, destroy, set_param, get_param, setup, get_constants,
    initial_state, derivatives, outputs,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &model : NULL;
}
