/*
 * test_template.c -- the vendor template plugin, loaded with dlopen: its
 * small-angle linear bicycle has the closed-form steady turn of Gillespie
 * ch. 6 (docs/models.md §3.1) as an exact equilibrium, and it
 * follows the ABI's parameter and export rules.  Its parameter names are
 * the shipped models', so vehicles/bigcar.ini drives it: every key of that
 * file is one of its parameters, and the diagram it draws from the file
 * is the closed form with the file's values.
 */
#include <criterion/criterion.h>
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"
#include "cli.h"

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
    m = getd("vehicle.sprung_mass") + getd("vehicle.unsprung_mass_front") +
        getd("vehicle.unsprung_mass_rear");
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
    cr_expect_lt(model->set_param(inst, "vehicle.sprung_mass", "-1", err,
                                  sizeof err),
                 0);
    cr_expect(strstr(err, "vehicle.sprung_mass"), "%s", err);
    cr_expect_eq(model->set_param(inst, "vehicle.sprung_mass", "1320.25", err,
                                  sizeof err),
                 0);
    cr_expect_eq(model->get_param(inst, "vehicle.sprung_mass", buf,
                                  sizeof buf), 0);
    cr_expect_eq(strtod(buf, NULL), 1320.25);
    cr_expect_eq(model->set_param(inst, "vehicle.cg_to_front_axle", "3", err,
                                  sizeof err),
                 0);
    cr_expect_lt(model->setup(inst, err, sizeof err), 0);
    cr_expect(strstr(err, "vehicle.cg_to_front_axle"), "%s", err);
    cr_expect_eq(model->get_constants(inst, &c), 0);
    cr_expect_eq(c.mass, 1320.25 + 100 + 80); /* and the unsprung masses */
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

/* Every key of vehicles/bigcar.ini is a parameter of the template (those
 * it has no use for flagged MMD_PARAM_UNUSED), so the shipped vehicle
 * file drives a new plugin; the ones it uses are the file's. */
Test(template, every_key_of_the_shipped_vehicle_file_is_a_parameter)
{
    char *ini = cli_slurp("vehicles/bigcar.ini", NULL), section[64] = "";
    char err[256], *save = NULL;
    const char *used[] = {"vehicle.sprung_mass", "vehicle.wheelbase",
                          "tire.front.cornering_stiffness",
                          "vehicle.track_rear"};
    int keys = 0;

    cr_assert_not_null(ini);
    open_model();
    for (char *line = strtok_r(ini, "\n", &save); line;
         line = strtok_r(NULL, "\n", &save)) {
        char key[128], value[1200], name[200];
        const struct mmd_param *p = NULL;

        if (line[0] == ';' || line[0] == '\0')
            continue;
        if (sscanf(line, "[%63[^]]]", section) == 1)
            continue;
        cr_assert_eq(sscanf(line, "%127s = %1199s", key, value), 2, "%s", line);
        snprintf(name, sizeof name, "%s.%s", section, key);
        for (uint32_t i = 0; i < model->n_params; i++)
            if (strcmp(model->params[i].name, name) == 0)
                p = &model->params[i];
        cr_expect_not_null(p, "bigcar.ini's %s is no parameter of the "
                           "template", name);
        cr_expect_eq(model->set_param(inst, name, value, err, sizeof err), 0,
                     "%s = %s: %s", name, value, err);
        keys++;
        for (size_t k = 0; p && k < sizeof used / sizeof *used; k++)
            if (strcmp(name, used[k]) == 0)
                cr_expect_eq(p->flags & MMD_PARAM_UNUSED, 0u, "%s", name);
    }
    cr_expect_geq(keys, 40);
    free(ini);
}

/* mmd diagram --model template --vehicle vehicles/bigcar.ini: every
 * converged point is the linear bicycle with the file's mass (sprung +
 * unsprung), CG, wheelbase and cornering stiffnesses. */
Test(template, the_shipped_vehicle_file_drives_it)
{
    char out[16384], args[2400], *csv, *row, *save = NULL;
    /* vehicles/bigcar.ini, read by hand here */
    const double m = 1527.0 + 100.0 + 80.0, L = 2.69, a = 1.014, b = L - a;
    const double Cf = 2.0 * 79345.0, Cr = 2.0 * 59545.0, g = MMD_GRAVITY;
    const double V = 70.0 / 3.6;
    int checked = 0;

    cli_setup();
    snprintf(args, sizeof args, "diagram --model %s/" BUILD_DIR
             "/plugins/template.so --vehicle %s/vehicles/bigcar.ini --steer "
             "1:1:1 --beta -1:1:1 --no-plot -q -o o", cli_repo, cli_repo);
    cr_assert_eq(cli_run(args, out, sizeof out), 0, "%s", out);
    csv = cli_slurp(strcat(strcpy((char[600]){0}, cli_dir), "/o/mmd.csv"),
                    NULL);
    cr_assert_not_null(csv);
    /* every point's AY and CN are the linear axle forces of its own
     * (delta, vx, vy, r), with the file's mass, CG and stiffnesses */
    strtok_r(csv, "\n", &save);
    while ((row = strtok_r(NULL, "\n", &save))) {
        double delta, hw, beta, ay, cn, conv, vx, vy, r;
        if (sscanf(row, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &delta, &hw,
                   &beta, &ay, &cn, &conv, &vx, &vy, &r) != 9)
            continue;
        cr_assert_eq(conv, 1.0, "%s", row);
        {
            double d = delta * MMD_RAD_PER_DEG, rr = r * MMD_RAD_PER_DEG;
            double af = (vy + a * rr) / vx - d, ar = (vy - b * rr) / vx;
            double fyf = -Cf * af, fyr = -Cr * ar;
            double ay_cf = (fyf + fyr) / m / g;
            double cn_cf = (a * fyf - b * fyr) / (m * g * L);
            cr_expect(fabs(ay - ay_cf) < 1e-6, "AY %.9g, closed form %.9g",
                      ay, ay_cf);
            cr_expect(fabs(cn - cn_cf) < 1e-6, "CN %.9g, closed form %.9g",
                      cn, cn_cf);
            cr_expect(fabs(vx * vx + vy * vy - V * V) < 1e-6 * V * V);
        }
        checked++;
    }
    cr_expect_eq(checked, 3);
    free(csv);
    cli_teardown();
}
