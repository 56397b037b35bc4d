/*
 * test_vehicle.c -- the shared vehicle table and vehicle_derive(): the
 * defaults give docs/models.md §4's derived Big Car figures, vehicles/bigcar.ini
 * states every key once with the default value, and inconsistent sets are
 * refused with a message naming what to change.
 */
#include <criterion/criterion.h>
#include <ini.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "vehicle.h"

#define BIGCAR "vehicles/bigcar.ini"

static void defaults(struct vehicle_params *p, enum vehicle_user user)
{
    char err[256] = "";

    cr_assert_eq(param_defaults(vehicle_param_table(user), p, err, sizeof err),
                 0, "%s", err);
}

static void set(struct vehicle_params *p, const char *name, const char *v)
{
    char err[256] = "";

    cr_assert_eq(param_set(vehicle_param_table(VEHICLE_USER_3DOF), p, name, v,
                           err, sizeof err),
                 0, "%s", err);
}

static int near(double got, double want, double rel)
{
    return fabs(got - want) <= rel * fabs(want);
}

Test(vehicle, defaults_give_the_big_car_figures)
{
    struct vehicle_params p;
    struct vehicle_derived d;
    char err[256] = "";
    double g = MMD_GRAVITY;

    defaults(&p, VEHICLE_USER_3DOF);
    cr_assert_eq(vehicle_derive(&p, &d, err, sizeof err), 0, "%s", err);
    /* docs/models.md §4 */
    cr_expect(near(d.mass, 1707.0, 1e-12));
    cr_expect(near(d.a_s, 0.9926, 1e-4), "a_s = %g", d.a_s);
    cr_expect(near(d.h_s, 0.567, 1e-3), "h_s = %g", d.h_s);
    cr_expect(near(d.roll_stiffness[0], 48.2e3, 2e-3), "%g",
              d.roll_stiffness[0]);
    cr_expect(near(d.roll_stiffness[1], 39.2e3, 2e-3), "%g",
              d.roll_stiffness[1]);
    cr_expect(near(d.load_transfer[0] * g, 3552.0, 1e-2));
    cr_expect(near(d.load_transfer[1] * g, 2791.0, 1e-2));
    cr_expect(near(d.load_transfer[0] /
                       (d.load_transfer[0] + d.load_transfer[1]),
                   0.560, 2e-3));
    /* static loads: weight split by the lever rule, two tires per axle */
    cr_expect(near(2 * (d.fz_static[0] + d.fz_static[1]), d.weight, 1e-15));
    cr_expect(near(d.fz_static[0] / d.fz_static[1], d.b / d.a, 1e-15));
    cr_expect(near(d.roll_stiffness_total,
                   d.roll_stiffness[0] + d.roll_stiffness[1], 1e-15));
    cr_expect(near(d.roll_arm, d.h_s - 0.07, 1e-12));
}

/* The two users' tables: same names, defaults, ranges; flags may differ. */
Test(vehicle, one_table_for_both_models)
{
    const struct param_table *a = vehicle_param_table(VEHICLE_USER_3DOF);
    const struct param_table *b = vehicle_param_table(VEHICLE_USER_14DOF);
    struct vehicle_params p3, p14;

    cr_assert_eq(a->n, b->n);
    cr_assert_eq(a->n, VEHICLE_N_PARAMS);
    for (size_t i = 0; i < a->n; i++) {
        cr_expect_str_eq(a->params[i].name, b->params[i].name);
        cr_expect_str_eq(a->params[i].default_value,
                         b->params[i].default_value);
        cr_expect_eq(a->params[i].min, b->params[i].min);
        cr_expect_eq(a->params[i].max, b->params[i].max);
        cr_expect_eq(a->params[i].kind, b->params[i].kind);
        cr_expect_eq(a->offsets[i], b->offsets[i]);
        cr_expect(a->params[i].doc[0], "%s: no doc", a->params[i].name);
        for (size_t j = 0; j < i; j++)
            cr_expect(a->offsets[i] != a->offsets[j],
                      "%s and %s share storage", a->params[i].name,
                      a->params[j].name);
    }
    defaults(&p3, VEHICLE_USER_3DOF);
    defaults(&p14, VEHICLE_USER_14DOF);
    cr_expect_eq(p3.tire[1].model, TIRE_MF);
    cr_expect_str_eq(p3.tire[1].file, "builtin:Sedan_Pac02Tire.tir");
    cr_expect_eq(p14.tire[1].cornering_stiffness, 59545.0);
}

/* vehicles/bigcar.ini: every key of the table once, nothing else, with the
 * defaults' values (the tire file as a path next to the ini). */
struct ini_seen {
    int count[VEHICLE_N_PARAMS];
    int unknown;
    char first_unknown[160];
};

static int on_key(void *user, const char *section, const char *name,
                  const char *value)
{
    const struct param_table *t = vehicle_param_table(VEHICLE_USER_3DOF);
    struct ini_seen *s = user;
    char key[160];
    int i;

    snprintf(key, sizeof key, "%s.%s", section, name);
    i = param_find(t, key);
    if (i < 0) {
        if (!s->unknown++)
            snprintf(s->first_unknown, sizeof s->first_unknown, "%s", key);
        return 1;
    }
    s->count[i]++;
    if (t->params[i].kind == MMD_PARAM_REAL)
        cr_expect_eq(strtod(value, NULL),
                     strtod(t->params[i].default_value, NULL),
                     "%s = %s, default %s", key, value,
                     t->params[i].default_value);
    else if (t->params[i].kind == MMD_PARAM_CHOICE)
        cr_expect_str_eq(value, t->params[i].default_value, "%s", key);
    else {
        const char *base = strrchr(value, '/');
        char path[512];
        cr_expect_str_eq(base ? base + 1 : value,
                         strchr(t->params[i].default_value, ':') + 1, "%s",
                         key);
        snprintf(path, sizeof path, "vehicles/%s", value);
        cr_expect_eq(access(path, R_OK), 0, "%s: no %s", key, path);
    }
    return 1;
}

Test(vehicle, bigcar_ini_states_every_default)
{
    const struct param_table *t = vehicle_param_table(VEHICLE_USER_3DOF);
    struct ini_seen s;

    memset(&s, 0, sizeof s);
    cr_assert_eq(ini_parse(BIGCAR, on_key, &s), 0, "cannot parse " BIGCAR);
    cr_expect_eq(s.unknown, 0, "%d keys not in the table, first %s",
                 s.unknown, s.first_unknown);
    for (size_t i = 0; i < t->n; i++)
        cr_expect_eq(s.count[i], 1, "%s appears %d times", t->params[i].name,
                     s.count[i]);
}

static void expect_refused(struct vehicle_params *p, const char *what)
{
    struct vehicle_derived d;
    char err[512] = "";

    cr_expect_lt(vehicle_derive(p, &d, err, sizeof err), 0, "accepted");
    cr_expect(strstr(err, what), "message '%s' lacks '%s'", err, what);
}

Test(vehicle, inconsistent_sets_are_refused)
{
    struct vehicle_params p;

    defaults(&p, VEHICLE_USER_3DOF);
    set(&p, "vehicle.cg_to_front_axle", "2.69");
    expect_refused(&p, "vehicle.cg_to_front_axle");

    defaults(&p, VEHICLE_USER_3DOF);
    set(&p, "vehicle.width", "1.5");
    expect_refused(&p, "vehicle.width");

    /* heavy unsprung masses above a low CG leave no room for the body */
    defaults(&p, VEHICLE_USER_3DOF);
    set(&p, "vehicle.unsprung_mass_front", "1000");
    set(&p, "vehicle.unsprung_mass_rear", "1000");
    set(&p, "vehicle.cg_height", "0.15");
    expect_refused(&p, "vehicle.cg_height");

    /* the sprung CG pushed behind the rear axle */
    defaults(&p, VEHICLE_USER_3DOF);
    set(&p, "vehicle.cg_to_front_axle", "2.5");
    set(&p, "vehicle.unsprung_mass_front", "5000");
    expect_refused(&p, "outside the wheelbase");

    /* springs too soft to hold the body up in roll */
    defaults(&p, VEHICLE_USER_3DOF);
    set(&p, "suspension.spring_rate_front", "100");
    set(&p, "suspension.spring_rate_rear", "100");
    set(&p, "suspension.antiroll_front", "0");
    set(&p, "suspension.antiroll_rear", "0");
    expect_refused(&p, "roll stiffness");
}
