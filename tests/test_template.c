/*
 * test_template.c -- the vendor template plugin, loaded with dlopen: its
 * small-angle linear bicycle has the closed-form steady turn of Gillespie
 * ch. 6 (docs/models.md §3.1) as an exact equilibrium, and it
 * follows the ABI's parameter and export rules.
 */
#include <criterion/criterion.h>
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"

#define PLUGIN BUILD_DIR "/plugins/template.so"

static const struct mmd_model *model;
static void *inst;

static void open_model(void)
{
    void *dl = dlopen(PLUGIN, RTLD_NOW | RTLD_LOCAL);
    mmd_model_get_fn get;
    char err[256] = "";

    cr_assert(dl, "dlopen %s: %s", PLUGIN, dlerror());
    *(void **)(&get) = dlsym(dl, MMD_ENTRY_SYMBOL);
    cr_assert(get);
    model = get(0);
    cr_assert(model && !get(1));
    inst = model->create(NULL, err, sizeof err);
    cr_assert(inst, "%s", err);
    cr_assert_eq(model->setup(inst, err, sizeof err), 0, "%s", err);
}

static double getd(const char *name)
{
    char buf[64];

    cr_assert_eq(model->get_param(inst, name, buf, sizeof buf), 0, "%s",
                 name);
    return strtod(buf, NULL);
}

Test(template, steady_turn_is_the_closed_form)
{
    double m, L, a, b, Cf, Cr, K, den, V = 25.0, delta = 0.01, r, beta;
    double x[3], u[MMD_NUM_INPUTS] = {0}, xdot[3], y[64];
    const double g = MMD_GRAVITY;

    open_model();
    cr_assert_leq(MMD_NUM_STD_OUTPUTS + model->n_extra_outputs, 64);
    m = getd("vehicle.mass");
    L = getd("vehicle.wheelbase");
    a = getd("vehicle.cg_to_front_axle");
    b = L - a;
    Cf = 2.0 * getd("tire.front.cornering_stiffness");
    Cr = 2.0 * getd("tire.rear.cornering_stiffness");
    K = m * g * b / L / Cf - m * g * a / L / Cr;
    den = 1.0 + K * V * V / (g * L);
    r = delta * (V / L) / den;
    beta = delta * (b / L - m * a * V * V / (Cr * L * L)) / den;
    /* the small-angle model reads beta as vy / vx */
    x[0] = V;
    x[1] = beta * V;
    x[2] = r;
    u[MMD_IN_STEER] = delta;
    /* the drive that holds speed: the turn's -r vy in body axes */
    u[MMD_IN_DRIVE] = -m * r * x[1] * getd("vehicle.wheel_radius");
    cr_assert_eq(model->derivatives(inst, 0.0, x, u, xdot), 0);
    cr_expect(fabs(xdot[0]) <= 1e-12, "dvx/dt = %g", xdot[0]);
    cr_expect(fabs(xdot[1]) <= 1e-12 * r * V, "dvy/dt = %g", xdot[1]);
    cr_expect(fabs(xdot[2]) <= 1e-12 * r, "dr/dt = %g", xdot[2]);
    cr_assert_eq(model->outputs(inst, 0.0, x, u, y), 0);
    cr_expect(fabs(y[MMD_OUT_AY] - r * V) <= 1e-12 * r * V);
    cr_expect(fabs(y[MMD_OUT_FY_FRONT] - m * (b / L) * r * V) <=
              1e-9 * m * r * V);
}

Test(template, parameters)
{
    char err[256] = "", buf[64];
    struct mmd_constants c;

    open_model();
    cr_expect_lt(model->set_param(inst, "vehicle.nope", "1", err, sizeof err),
                 0);
    cr_expect(strstr(err, "vehicle.nope"), "%s", err);
    cr_expect_lt(model->set_param(inst, "vehicle.mass", "-1", err,
                                  sizeof err),
                 0);
    cr_expect(strstr(err, "vehicle.mass"), "%s", err);
    cr_expect_eq(model->set_param(inst, "vehicle.mass", "1500.25", err,
                                  sizeof err),
                 0);
    cr_expect_eq(model->get_param(inst, "vehicle.mass", buf, sizeof buf), 0);
    cr_expect_eq(strtod(buf, NULL), 1500.25);
    cr_expect_eq(model->set_param(inst, "vehicle.cg_to_front_axle", "3", err,
                                  sizeof err),
                 0);
    cr_expect_lt(model->setup(inst, err, sizeof err), 0);
    cr_expect(strstr(err, "vehicle.cg_to_front_axle"), "%s", err);
    cr_expect_eq(model->get_constants(inst, &c), 0);
    cr_expect_eq(c.mass, 1500.25);
}

Test(template, exports_only_the_entry_point)
{
    FILE *p = popen("nm -D --defined-only " PLUGIN, "r");
    char line[512], addr[64], type[8], name[256];
    int n = 0;

    cr_assert(p);
    while (fgets(line, sizeof line, p))
        if (sscanf(line, "%63s %7s %255s", addr, type, name) == 3) {
            n++;
            cr_expect_str_eq(name, MMD_ENTRY_SYMBOL);
        }
    cr_expect_eq(pclose(p), 0);
    cr_expect_eq(n, 1);
}
