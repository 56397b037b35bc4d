/*
 * test_bicycle3dof.c -- the 3-DOF plugin, loaded with dlopen as the host
 * loads it, against closed forms (static loads, the linear bicycle's
 * steady state, RCVD load transfer recomputed here from the raw parameters,
 * the figures of docs/models.md §4), invariants (mirror symmetry,
 * vertical and roll balance, ax/ay independent of the tether moment) and
 * its error handling.
 */
#include <criterion/criterion.h>
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"
#include "vehicle.h"

#define PLUGIN BUILD_DIR "/plugins/bicycle3dof.so"
#define G MMD_GRAVITY

enum { N_X = 3, N_Y_MAX = 64 };

static const struct mmd_model *model;
static void *inst;
static char logbuf[4096];

static void capture_log(void *host_data, int level, const char *message)
{
    size_t used = strlen(logbuf);

    (void)host_data;
    (void)level;
    snprintf(logbuf + used, sizeof logbuf - used, "%s\n", message);
}

static const struct mmd_host host = {MMD_ABI_VERSION_MAJOR,
                                     sizeof(struct mmd_host), NULL,
                                     capture_log};

static void open_model(void)
{
    void *dl = dlopen(PLUGIN, RTLD_NOW | RTLD_LOCAL);
    mmd_model_get_fn get;
    char err[256] = "";

    cr_assert(dl, "dlopen %s: %s", PLUGIN, dlerror());
    *(void **)(&get) = dlsym(dl, MMD_ENTRY_SYMBOL);
    cr_assert(get, "no %s in %s", MMD_ENTRY_SYMBOL, PLUGIN);
    model = get(0);
    cr_assert(model);
    cr_assert_null(get(1));
    inst = model->create(&host, err, sizeof err);
    cr_assert(inst, "create: %s", err);
}

static void set(const char *name, const char *value)
{
    char err[256] = "";

    cr_assert_eq(model->set_param(inst, name, value, err, sizeof err), 0,
                 "set %s = %s: %s", name, value, err);
}

static void setup(void)
{
    char err[512] = "";

    cr_assert_eq(model->setup(inst, err, sizeof err), 0, "setup: %s", err);
}

static double getd(const char *name)
{
    char buf[64];

    cr_assert_eq(model->get_param(inst, name, buf, sizeof buf), 0, "%s",
                 name);
    return strtod(buf, NULL);
}

static int out_index(const char *name)
{
    for (uint32_t i = 0; i < model->n_extra_outputs; i++)
        if (strcmp(model->extra_outputs[i].name, name) == 0)
            return MMD_NUM_STD_OUTPUTS + (int)i;
    cr_assert_fail("no output %s", name);
    return -1;
}

static void outputs(const double x[N_X], const double u[MMD_NUM_INPUTS],
                    double *y)
{
    cr_assert_eq(model->outputs(inst, 0.0, x, u, y), 0, "outputs: %s",
                 logbuf);
}

static void derivatives(const double x[N_X], const double u[MMD_NUM_INPUTS],
                        double xdot[N_X])
{
    cr_assert_eq(model->derivatives(inst, 0.0, x, u, xdot), 0,
                 "derivatives: %s", logbuf);
}

/* Linear tires and an open differential: linear bicycle theory has no
 * yaw moment from a viscous coupling. */
static void linear_tires(void)
{
    set("tire.front.model", "linear");
    set("tire.rear.model", "linear");
    set("driveline.diff_coupling", "0");
}

static void no_rolling_resistance(void)
{
    set("tire.front.rolling_resistance", "0");
    set("tire.rear.rolling_resistance", "0");
}

static double mass(void)
{
    return getd("vehicle.sprung_mass") + getd("vehicle.unsprung_mass_front") +
           getd("vehicle.unsprung_mass_rear");
}

/* Lateral load transfer per tire per m/s2, front and rear, and the roll
 * angle per m/s2, from the raw parameters (RCVD ch. 18; docs/models.md §2.3 per
 * unit ay). */
struct transfer {
    double lt[2];
    double roll;
};

static struct transfer expected_transfer(void)
{
    double ms = getd("vehicle.sprung_mass");
    double muf = getd("vehicle.unsprung_mass_front");
    double mur = getd("vehicle.unsprung_mass_rear");
    double L = getd("vehicle.wheelbase"), a = getd("vehicle.cg_to_front_axle");
    double h = getd("vehicle.cg_height");
    double hu = getd("vehicle.unsprung_cg_height");
    double T[2] = {getd("vehicle.track_front"), getd("vehicle.track_rear")};
    double k[2] = {getd("suspension.spring_rate_front"),
                   getd("suspension.spring_rate_rear")};
    double bar[2] = {getd("suspension.antiroll_front"),
                     getd("suspension.antiroll_rear")};
    double kt[2] = {getd("tire.front.vertical_stiffness"),
                    getd("tire.rear.vertical_stiffness")};
    double hrc[2] = {getd("suspension.roll_center_front"),
                     getd("suspension.roll_center_rear")};
    double mu[2] = {muf, mur};
    double m = ms + muf + mur;
    /* sprung CG: whole-vehicle moments less the unsprung masses on the
     * axles at wheel-centre height */
    double as = (m * a - mur * L) / ms;
    double hs = (m * h - (muf + mur) * hu) / ms;
    double hprime = hs - (hrc[0] + (hrc[1] - hrc[0]) * as / L);
    double msa[2] = {ms * (L - as) / L, ms * as / L};
    double kphi[2], ktot = 0.0, roll;
    struct transfer t;

    for (int i = 0; i < 2; i++) {
        double ksusp = k[i] * T[i] * T[i] / 2 + bar[i];
        double ktire = kt[i] * T[i] * T[i] / 2;
        kphi[i] = 1.0 / (1.0 / ksusp + 1.0 / ktire);
        ktot += kphi[i];
    }
    roll = ms * hprime / (ktot - ms * G * hprime);
    for (int i = 0; i < 2; i++)
        t.lt[i] = (kphi[i] * roll + msa[i] * hrc[i] + mu[i] * hu) / T[i];
    t.roll = roll;
    return t;
}

static int near(double got, double want, double rel)
{
    return fabs(got - want) <= rel * fabs(want);
}

Test(bicycle3dof, static_loads_and_straight_running)
{
    double y[N_Y_MAX], xdot[N_X], x[N_X] = {20.0, 0.0, 0.0};
    double u[MMD_NUM_INPUTS] = {0.0, 0.0, 0.0};
    double m, W, L, a, b, R, frr;
    const char *fz[4] = {"fz_fl", "fz_fr", "fz_rl", "fz_rr"};

    open_model();
    setup(); /* defaults: the Big Car on the Sedan MF tire */
    m = mass();
    W = m * G;
    L = getd("vehicle.wheelbase");
    a = getd("vehicle.cg_to_front_axle");
    b = L - a;
    R = getd("vehicle.wheel_radius");
    frr = getd("tire.front.rolling_resistance");
    cr_assert_eq(frr, getd("tire.rear.rolling_resistance"));
    /* the drive torque that holds speed against rolling resistance */
    u[MMD_IN_DRIVE] = frr * W * R;
    outputs(x, u, y);
    for (int i = 0; i < 4; i++) {
        double want = W * (i < 2 ? b : a) / (2.0 * L);
        double got = y[out_index(fz[i])];
        cr_expect(near(got, want, 1e-9), "%s = %.12g N, want %.12g", fz[i],
                  got, want);
    }
    cr_expect(fabs(y[MMD_OUT_AY]) <= 1e-12, "ay = %g", y[MMD_OUT_AY]);
    cr_expect(fabs(y[MMD_OUT_AX]) <= 1e-12, "ax = %g", y[MMD_OUT_AX]);
    cr_expect(fabs(y[MMD_OUT_MZ_TIRE]) <= 1e-12 * W * L, "mz = %g",
              y[MMD_OUT_MZ_TIRE]);
    cr_expect(fabs(y[MMD_OUT_ROLL]) <= 1e-15, "roll = %g", y[MMD_OUT_ROLL]);
    derivatives(x, u, xdot);
    for (int i = 0; i < N_X; i++)
        cr_expect(fabs(xdot[i]) <= 1e-12, "xdot[%d] = %g", i, xdot[i]);
}

Test(bicycle3dof, drive_torque_and_longitudinal_transfer)
{
    double y[N_Y_MAX], x[N_X] = {20.0, 0.0, 0.0};
    double u[MMD_NUM_INPUTS] = {0.0, 0.0, 800.0};
    double m, W, L, a, h, R, frr, ax;

    open_model();
    set("driveline.drive_front_share", "0.3");
    setup();
    m = mass();
    W = m * G;
    L = getd("vehicle.wheelbase");
    a = getd("vehicle.cg_to_front_axle");
    h = getd("vehicle.cg_height");
    R = getd("vehicle.wheel_radius");
    frr = getd("tire.front.rolling_resistance");
    ax = (u[MMD_IN_DRIVE] / R - frr * W) / m;
    outputs(x, u, y);
    cr_expect(near(y[MMD_OUT_AX], ax, 1e-12), "ax = %.15g, want %.15g",
              y[MMD_OUT_AX], ax);
    /* m ax h / L moves from the front axle to the rear, half per tire */
    cr_expect(near(y[out_index("fz_rl")],
                   W * a / (2 * L) + m * ax * h / (2 * L), 1e-12));
    cr_expect(near(y[out_index("fz_fr")],
                   W * (L - a) / (2 * L) - m * ax * h / (2 * L), 1e-12));
}

Test(bicycle3dof, aero_drag)
{
    double y[N_Y_MAX], x[N_X] = {30.0, 0.0, 0.0};
    double u[MMD_NUM_INPUTS] = {0.0, 0.0, 0.0};
    double m;

    open_model();
    no_rolling_resistance();
    set("aero.drag_area", "0.7");
    set("aero.air_density", "1.2");
    setup();
    m = mass();
    outputs(x, u, y);
    cr_expect(near(y[MMD_OUT_AX], -0.5 * 1.2 * 0.7 * 900.0 / m, 1e-12),
              "ax = %g", y[MMD_OUT_AX]);
}

/* Linear tires: the steady turn of linear bicycle theory (Gillespie ch. 6,
 * docs/models.md §3.1) is an equilibrium of the model, load transfer and all,
 * up to the small-angle terms (atan, cos delta) of order delta^2. */
Test(bicycle3dof, linear_steady_state_matches_closed_form)
{
    double y[N_Y_MAX], xdot[N_X], x[N_X], u[MMD_NUM_INPUTS] = {0};
    double m, L, a, b, Cf, Cr, Iz, K, den, V = 20.0, delta = 5e-4, r, beta;

    open_model();
    linear_tires();
    no_rolling_resistance();
    setup();
    m = mass();
    L = getd("vehicle.wheelbase");
    a = getd("vehicle.cg_to_front_axle");
    b = L - a;
    Iz = getd("vehicle.yaw_inertia");
    Cf = 2.0 * getd("tire.front.cornering_stiffness"); /* per axle */
    Cr = 2.0 * getd("tire.rear.cornering_stiffness");
    K = m * G * b / L / Cf - m * G * a / L / Cr; /* rad per g */
    den = 1.0 + K * V * V / (G * L);
    r = delta * (V / L) / den;
    beta = delta * (b / L - m * a * V * V / (Cr * L * L)) / den;
    x[0] = V * cos(beta);
    x[1] = V * sin(beta);
    x[2] = r;
    u[MMD_IN_STEER] = delta;
    derivatives(x, u, xdot);
    cr_expect(fabs(xdot[1]) <= 1e-6 * r * V, "dvy/dt = %g vs r V = %g",
              xdot[1], r * V);
    cr_expect(fabs(xdot[2]) <= 1e-6 * a * m * (b / L) * r * V / Iz,
              "dr/dt = %g", xdot[2]);
    /* and there is load transfer at this point: the loads differ */
    outputs(x, u, y);
    cr_expect(y[out_index("fz_fr")] > y[out_index("fz_fl")]);
}

/* The Sedan MF tire at ay ~ 0.6 g: the loads the converged loop gives
 * follow the RCVD formula, recomputed here, and docs/models.md §4's figures. */
Test(bicycle3dof, lateral_load_transfer_and_roll)
{
    double y[N_Y_MAX], x[N_X] = {19.99, -0.2, 0.3};
    double u[MMD_NUM_INPUTS] = {0.04, 0.0, 0.0};
    double ay, fz[4], m, W, L, a, h, lt_f, lt_r, roll_per_g;
    struct transfer t;

    open_model();
    setup();
    t = expected_transfer();
    outputs(x, u, y);
    ay = y[MMD_OUT_AY];
    cr_assert(ay > 4.0 && ay < 8.0, "ay = %g: pick another state", ay);
    fz[0] = y[out_index("fz_fl")];
    fz[1] = y[out_index("fz_fr")];
    fz[2] = y[out_index("fz_rl")];
    fz[3] = y[out_index("fz_rr")];
    lt_f = (fz[1] - fz[0]) / (2.0 * ay);
    lt_r = (fz[3] - fz[2]) / (2.0 * ay);
    cr_expect(near(lt_f, t.lt[0], 1e-9), "front %.10g, want %.10g", lt_f,
              t.lt[0]);
    cr_expect(near(lt_r, t.lt[1], 1e-9), "rear %.10g, want %.10g", lt_r,
              t.lt[1]);
    /* docs/models.md §4: 3552 / 2791 N/g per tire, 5.33 deg/g */
    cr_expect(near(lt_f * G, 3552.0, 0.01), "front %g N/g", lt_f * G);
    cr_expect(near(lt_r * G, 2791.0, 0.01), "rear %g N/g", lt_r * G);
    roll_per_g = y[MMD_OUT_ROLL] / ay * G / MMD_RAD_PER_DEG;
    cr_expect(near(roll_per_g, 5.33, 0.01), "roll %g deg/g", roll_per_g);
    cr_expect(near(roll_per_g, t.roll * G / MMD_RAD_PER_DEG, 1e-9));
    cr_expect(y[MMD_OUT_ROLL] > 0.0, "left turn rolls right side down");
    /* vertical balance and the longitudinal transfer of the x-forces */
    m = mass();
    W = m * G;
    L = getd("vehicle.wheelbase");
    a = getd("vehicle.cg_to_front_axle");
    h = getd("vehicle.cg_height");
    cr_expect(near(fz[0] + fz[1] + fz[2] + fz[3], W, 1e-12));
    cr_expect(near((fz[2] + fz[3]) - (fz[0] + fz[1]),
                   W * (2 * a - L) / L + 2 * m * y[MMD_OUT_AX] * h / L, 1e-9),
              "ax = %g", y[MMD_OUT_AX]);
    /* axle forces are the per-wheel forces summed */
    cr_expect_eq(y[MMD_OUT_FY_FRONT],
                 y[out_index("fy_fl")] + y[out_index("fy_fr")]);
}

/* Beyond lift-off of the rear inner wheel the front axle takes the rest of
 * the roll moment: loads stay >= 0 and both balances still hold.  (Twice
 * the friction, to get there at 1.25 g.) */
Test(bicycle3dof, lift_off_keeps_balance)
{
    double y[N_Y_MAX], x[N_X] = {20.0, -2.0, 0.6};
    double u[MMD_NUM_INPUTS] = {0.1, 0.0, 0.0};
    double ay, fz[4], T[2], moment;
    struct transfer t;

    open_model();
    set("tire.front.mu_scale", "2");
    set("tire.rear.mu_scale", "2");
    setup();
    t = expected_transfer();
    T[0] = getd("vehicle.track_front");
    T[1] = getd("vehicle.track_rear");
    outputs(x, u, y);
    ay = y[MMD_OUT_AY];
    fz[0] = y[out_index("fz_fl")];
    fz[1] = y[out_index("fz_fr")];
    fz[2] = y[out_index("fz_rl")];
    fz[3] = y[out_index("fz_rr")];
    cr_assert(fz[2] == 0.0 && fz[0] > 0.0,
              "want the rear inner wheel alone lifted: ay %g, fz %g %g %g %g",
              ay, fz[0], fz[1], fz[2], fz[3]);
    cr_expect(near(fz[0] + fz[1] + fz[2] + fz[3], mass() * G, 1e-12));
    moment = (fz[1] - fz[0]) * T[0] / 2 + (fz[3] - fz[2]) * T[1] / 2;
    cr_expect(near(moment, (t.lt[0] * T[0] + t.lt[1] * T[1]) * ay, 1e-9),
              "roll moment %g", moment);
}

/* Linear tires far beyond lift-off, both inner wheels up (the car tips):
 * the load loop still converges (its Jacobian knows which wheels are up),
 * the lifted wheels carry exactly no load and so no force (a linear tire
 * has its full force at any load > 0), the outer ones -C alpha, and loads
 * and forces balance. */
Test(bicycle3dof, linear_tires_lifted_wheels_carry_nothing)
{
    double y[N_Y_MAX], x[N_X] = {20.0, -3.0, 0.2};
    double u[MMD_NUM_INPUTS] = {0.1, 0.0, 0.0};
    double fz_sum, fy_body;

    open_model();
    linear_tires();
    no_rolling_resistance();
    setup();
    outputs(x, u, y);
    cr_expect(y[out_index("fz_fl")] == 0.0 && y[out_index("fz_rl")] == 0.0,
              "inner loads %g %g", y[out_index("fz_fl")],
              y[out_index("fz_rl")]);
    cr_expect(y[out_index("fy_fl")] == 0.0 && y[out_index("fy_rl")] == 0.0,
              "inner forces %g %g", y[out_index("fy_fl")],
              y[out_index("fy_rl")]);
    cr_expect(near(y[out_index("fy_fr")],
                   -getd("tire.front.cornering_stiffness") *
                       y[out_index("alpha_front")], 1e-12));
    cr_expect(near(y[out_index("fy_rr")],
                   -getd("tire.rear.cornering_stiffness") *
                       y[out_index("alpha_rear")], 1e-12));
    fz_sum = y[out_index("fz_fr")] + y[out_index("fz_rr")];
    cr_expect(near(fz_sum, mass() * G, 1e-12), "loads %g", fz_sum);
    fy_body = y[MMD_OUT_FY_FRONT] * cos(u[MMD_IN_STEER]) + y[MMD_OUT_FY_REAR];
    cr_expect(near(y[MMD_OUT_AY] * mass(), fy_body, 1e-12), "m ay %g, Fy %g",
              y[MMD_OUT_AY] * mass(), fy_body);
}

/* One tire file on both sides, mirrored: the car is exactly symmetric. */
Test(bicycle3dof, mirror_symmetry_is_exact)
{
    static const double states[][5] = {
        /* vx, vy, r, steer, mz_ext */
        {19.4, -1.2, 0.45, 0.05, 300.0},
        {19.9, 0.8, 0.1, -0.02, -1500.0},
        {15.0, -2.5, 0.6, 0.12, 0.0},
        {25.0, 0.3, -0.2, 0.01, 50.0},
    };

    open_model();
    set("driveline.drive_front_share", "0.5");
    setup();
    for (size_t k = 0; k < sizeof states / sizeof states[0]; k++) {
        const double *s = states[k];
        double x1[N_X] = {s[0], s[1], s[2]}, x2[N_X] = {s[0], -s[1], -s[2]};
        double u1[MMD_NUM_INPUTS] = {s[3], s[4], 200.0};
        double u2[MMD_NUM_INPUTS] = {-s[3], -s[4], 200.0};
        double d1[N_X], d2[N_X], y1[N_Y_MAX], y2[N_Y_MAX];

        derivatives(x1, u1, d1);
        derivatives(x2, u2, d2);
        cr_expect_eq(d1[0], d2[0], "state %zu: dvx %.17g vs %.17g", k, d1[0],
                     d2[0]);
        cr_expect_eq(d1[1], -d2[1], "state %zu: dvy %.17g vs %.17g", k,
                     d1[1], d2[1]);
        cr_expect_eq(d1[2], -d2[2], "state %zu: dr %.17g vs %.17g", k, d1[2],
                     d2[2]);
        outputs(x1, u1, y1);
        outputs(x2, u2, y2);
        cr_expect_eq(y1[out_index("fz_fl")], y2[out_index("fz_fr")]);
        cr_expect_eq(y1[out_index("fz_rr")], y2[out_index("fz_rl")]);
        cr_expect_eq(y1[MMD_OUT_ROLL], -y2[MMD_OUT_ROLL]);
    }
}

/* ABI rule: a pure moment does not accelerate the CG. */
Test(bicycle3dof, tether_moment_only_turns)
{
    double x[N_X] = {19.5, -0.7, 0.4};
    double u1[MMD_NUM_INPUTS] = {0.03, 0.0, 100.0};
    double u2[MMD_NUM_INPUTS] = {0.03, 2000.0, 100.0};
    double y1[N_Y_MAX], y2[N_Y_MAX], d1[N_X], d2[N_X];

    open_model();
    setup();
    outputs(x, u1, y1);
    outputs(x, u2, y2);
    cr_expect_eq(y1[MMD_OUT_AX], y2[MMD_OUT_AX]);
    cr_expect_eq(y1[MMD_OUT_AY], y2[MMD_OUT_AY]);
    cr_expect_eq(y1[MMD_OUT_MZ_TIRE], y2[MMD_OUT_MZ_TIRE]);
    derivatives(x, u1, d1);
    derivatives(x, u2, d2);
    cr_expect(near(d2[2] - d1[2], 2000.0 / getd("vehicle.yaw_inertia"),
                   1e-9));
    /* and the derivatives agree with the outputs they come from */
    cr_expect(near(d1[1], y1[MMD_OUT_AY] - x[2] * x[0], 1e-12));
    cr_expect(near(d1[2], y1[MMD_OUT_MZ_TIRE] / getd("vehicle.yaw_inertia"),
                   1e-12));
}

/* ABI 1.1: velocities() gives what outputs() does for vx, vy, r. */
Test(bicycle3dof, velocities_match_outputs)
{
    double x[N_X] = {19.5, -0.7, 0.4}, v[3], y[N_Y_MAX];
    double u[MMD_NUM_INPUTS] = {0.03, 500.0, 100.0};

    open_model();
    setup();
    cr_assert(model->struct_size >= sizeof(struct mmd_model) &&
              model->velocities);
    cr_assert_eq(model->velocities(inst, x, v), 0);
    outputs(x, u, y);
    cr_expect_eq(v[0], y[MMD_OUT_VX]);
    cr_expect_eq(v[1], y[MMD_OUT_VY]);
    cr_expect_eq(v[2], y[MMD_OUT_R]);
}

Test(bicycle3dof, constants_and_initial_state)
{
    struct mmd_constants c;
    struct mmd_op op = {20.0, -0.05, 0.02, 0.3};
    double x0[N_X];

    open_model();
    cr_expect_lt(model->get_constants(inst, &c), 0, "before setup()");
    setup();
    cr_assert_eq(model->get_constants(inst, &c), 0);
    cr_expect(near(c.mass, 1707.0, 1e-12));
    cr_expect_eq(c.wheelbase, 2.69);
    cr_expect_eq(c.cg_to_front, 1.014);
    cr_expect_eq(c.yaw_inertia, 2901.0);
    cr_expect_eq(c.steering_ratio, 16.0);
    cr_expect_eq(c.wheel_radius, 0.33);
    cr_expect(near(c.track, 1.54, 1e-15));
    cr_expect_eq(c.width, 1.85);
    cr_assert_eq(model->initial_state(inst, &op, x0), 0);
    cr_expect(near(x0[0], 20.0 * cos(-0.05), 1e-15));
    cr_expect(near(x0[1], 20.0 * sin(-0.05), 1e-15));
    cr_expect_eq(x0[2], 0.3);
}

Test(bicycle3dof, return_codes)
{
    double x[N_X] = {20.0, 0.0, 0.0}, xdot[N_X];
    double u[MMD_NUM_INPUTS] = {0.0, 0.0, 0.0};

    open_model();
    cr_expect_lt(model->derivatives(inst, 0.0, x, u, xdot), 0,
                 "before setup()");
    setup();
    x[0] = 0.05;
    cr_expect_gt(model->derivatives(inst, 0.0, x, u, xdot), 0,
                 "standstill is recoverable");
    x[0] = 20.0;
    x[1] = NAN;
    logbuf[0] = '\0';
    cr_expect_lt(model->derivatives(inst, 0.0, x, u, xdot), 0);
    cr_expect(strstr(logbuf, "non-finite"), "log: %s", logbuf);
    x[1] = 0.0;
    u[MMD_IN_STEER] = INFINITY;
    cr_expect_lt(model->derivatives(inst, 0.0, x, u, xdot), 0);
}

Test(bicycle3dof, parameter_errors_name_the_parameter)
{
    char err[512];

    open_model();
    err[0] = '\0';
    cr_expect_lt(model->set_param(inst, "vehicle.mass", "1500", err,
                                  sizeof err),
                 0);
    cr_expect(strstr(err, "vehicle.mass"), "%s", err);
    err[0] = '\0';
    cr_expect_lt(model->set_param(inst, "vehicle.wheelbase", "-2", err,
                                  sizeof err),
                 0);
    cr_expect(strstr(err, "vehicle.wheelbase"), "%s", err);
    err[0] = '\0';
    cr_expect_lt(model->set_param(inst, "vehicle.cg_height", "high", err,
                                  sizeof err),
                 0);
    cr_expect(strstr(err, "vehicle.cg_height"), "%s", err);
    err[0] = '\0';
    cr_expect_lt(model->set_param(inst, "tire.rear.model", "magic", err,
                                  sizeof err),
                 0);
    cr_expect(strstr(err, "tire.rear.model"), "%s", err);

    /* errors only the whole set shows, at setup() */
    set("vehicle.cg_to_front_axle", "2.8");
    err[0] = '\0';
    cr_expect_lt(model->setup(inst, err, sizeof err), 0);
    cr_expect(strstr(err, "vehicle.cg_to_front_axle"), "%s", err);
    set("vehicle.cg_to_front_axle", "1.014");
    set("tire.front.file", "/nonexistent/none.tir");
    err[0] = '\0';
    cr_expect_lt(model->setup(inst, err, sizeof err), 0);
    cr_expect(strstr(err, "tire.front") && strstr(err, "none.tir"), "%s",
              err);
}

/* The 3-DOF and 14-DOF tables: same names, same order; the flags say
 * what the 3-DOF ignores; values round-trip through get/set. */
Test(bicycle3dof, parameter_table)
{
    const struct param_table *t14 = vehicle_param_table(VEHICLE_USER_14DOF);
    static const char *const unused[] = {
        "vehicle.roll_inertia",       "vehicle.pitch_inertia",
        "vehicle.ackermann",          "suspension.damping_front",
        "suspension.damping_rear",    "driveline.wheel_inertia",
        "tire.front.longitudinal_stiffness",
        "tire.rear.vertical_damping",
    };

    open_model();
    cr_assert_eq(model->n_params, t14->n);
    for (uint32_t i = 0; i < model->n_params; i++) {
        const struct mmd_param *p = &model->params[i];
        char buf[1100], err[256];

        cr_expect_str_eq(p->name, t14->params[i].name);
        cr_expect(p->doc && p->doc[0], "%s has no doc", p->name);
        cr_expect_eq(model->get_param(inst, p->name, buf, sizeof buf), 0);
        if (p->kind == MMD_PARAM_REAL)
            cr_expect_eq(strtod(buf, NULL), strtod(p->default_value, NULL),
                         "%s", p->name);
        else
            cr_expect_str_eq(buf, p->default_value);
        cr_expect_eq(model->set_param(inst, p->name, buf, err, sizeof err),
                     0, "%s: %s", p->name, err);
    }
    for (size_t k = 0; k < sizeof unused / sizeof unused[0]; k++)
        for (uint32_t i = 0; i < model->n_params; i++)
            if (strcmp(model->params[i].name, unused[k]) == 0)
                cr_expect(model->params[i].flags & MMD_PARAM_UNUSED, "%s",
                          unused[k]);
    for (uint32_t i = 0; i < model->n_params; i++)
        if (strcmp(model->params[i].name, "vehicle.wheelbase") == 0 ||
            strcmp(model->params[i].name, "tire.front.file") == 0)
            cr_expect_eq(model->params[i].flags, 0u);
    setup();
}

/* Only the entry point is exported (-fvisibility=hidden + MMD_EXPORT). */
Test(bicycle3dof, exports_only_the_entry_point)
{
    FILE *p = popen("nm -D --defined-only " PLUGIN, "r");
    char line[512];
    int n = 0, entry = 0;

    cr_assert(p);
    while (fgets(line, sizeof line, p)) {
        char addr[64], type[8], name[256];
        if (sscanf(line, "%63s %7s %255s", addr, type, name) != 3)
            continue;
        n++;
        if (strcmp(name, MMD_ENTRY_SYMBOL) == 0)
            entry = 1;
        else
            cr_expect_fail("exported: %s", name);
    }
    cr_expect_eq(pclose(p), 0, "nm failed");
    cr_expect(entry && n == 1);
}
