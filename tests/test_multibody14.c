/*
 * test_multibody14.c -- the 14-DOF plugin (plugins/multibody14/), loaded
 * through its .so as the host loads it.
 *
 * References are closed forms computed here from the raw parameter values
 * (read back with get_param): static axle loads W b / (2L); the roll
 * gradient from the roll stiffnesses with the tires in series and the RCVD
 * ch. 18 load transfer (docs/models.md §2.3, §4); the linear
 * bicycle's yaw-rate gain (docs/models.md §3.1, Gillespie ch. 6); the mechanical
 * energy of the model's stated kinematics (mb14_model.c header); mirror
 * symmetry.  Steady states come from integrating the plugin with CVODE
 * under a constant steer and a PI speed hold.
 */
#include <criterion/criterion.h>
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "model/loader.h"
#include "plugin-api.h"
#include "json_check.h"

#define PLUGIN BUILD_DIR "/plugins/multibody14.so"
#define G MMD_GRAVITY

/* State layout (the descriptor's names are checked against it). */
enum {
    U, V, R, W, P, Q, HEAVE, ROLL, PITCH, ZU, VZU = ZU + 4, OMEGA = VZU + 4,
    NX = OMEGA + 4
};
/* Extra outputs used here. */
enum {
    Y_FZ = MMD_NUM_STD_OUTPUTS, Y_FY = Y_FZ + 4, Y_FX = Y_FY + 4,
    NY_MAX = 64
};

/* ---- loading ------------------------------------------------------- */

struct mb {
    void *so;
    const struct mmd_model *m;
    void *inst;
};

static void open_model(struct mb *b, const char *const *kv)
{
    mmd_model_get_fn get;
    char err[1600];

    b->so = dlopen(PLUGIN, RTLD_NOW | RTLD_LOCAL);
    cr_assert(b->so, "dlopen %s: %s", PLUGIN, dlerror());
    *(void **)(&get) = dlsym(b->so, MMD_ENTRY_SYMBOL);
    cr_assert(get, "no %s", MMD_ENTRY_SYMBOL);
    b->m = get(0);
    cr_assert(b->m);
    cr_assert_leq(MMD_NUM_STD_OUTPUTS + b->m->n_extra_outputs, NY_MAX);
    b->inst = b->m->create(NULL, err, sizeof err);
    cr_assert(b->inst, "create: %s", err);
    /* The tests' baseline is the open differential (closed forms, energy
     * balance); those that need the viscous coupling set it. */
    cr_assert_eq(b->m->set_param(b->inst, "driveline.diff_coupling", "0", err,
                                 sizeof err), 0, "%s", err);
    for (; kv && kv[0]; kv += 2)
        cr_assert_eq(b->m->set_param(b->inst, kv[0], kv[1], err, sizeof err),
                     0, "%s = %s: %s", kv[0], kv[1], err);
    cr_assert_eq(b->m->setup(b->inst, err, sizeof err), 0, "setup: %s", err);
}

static void close_model(struct mb *b)
{
    b->m->destroy(b->inst);
    dlclose(b->so);
}

static double param(const struct mb *b, const char *name)
{
    char buf[64];

    cr_assert_eq(b->m->get_param(b->inst, name, buf, sizeof buf), 0, "%s",
                 name);
    return strtod(buf, NULL);
}

static void initial(const struct mb *b, double speed, double beta,
                    double steer, double yaw_rate, double *x)
{
    struct mmd_op op = {speed, beta, steer, yaw_rate};

    cr_assert_eq(b->m->initial_state(b->inst, &op, x), 0);
}

static void derivs(const struct mb *b, const double *x, const double *u,
                   double *xd)
{
    cr_assert_eq(b->m->derivatives(b->inst, 0.0, x, u, xd), 0);
}

static void outputs(const struct mb *b, const double *x, const double *u,
                    double *y)
{
    cr_assert_eq(b->m->outputs(b->inst, 0.0, x, u, y), 0);
}

/* ---- the car, from raw parameters ----------------------------------- */

struct car {
    double ms, muf, mur, m, L, a, b, h, hw, re, tf, tr, hrf, hrr;
    double kf, kr, cf, cr, barf, barr, kt[2], ixs, iys, iz, iw;
    double a_s, b_s, h_s, d_roll, d_pitch, x_s;
    double x[4], y[4], xs[4], mu[4], k[4], preload[4], defl0[4];
    double bar[2], track[2];
};

static void car_from(const struct mb *b, struct car *c)
{
    c->ms = param(b, "vehicle.sprung_mass");
    c->muf = param(b, "vehicle.unsprung_mass_front");
    c->mur = param(b, "vehicle.unsprung_mass_rear");
    c->m = c->ms + c->muf + c->mur;
    c->L = param(b, "vehicle.wheelbase");
    c->a = param(b, "vehicle.cg_to_front_axle");
    c->b = c->L - c->a;
    c->h = param(b, "vehicle.cg_height");
    c->hw = param(b, "vehicle.unsprung_cg_height");
    c->re = param(b, "vehicle.wheel_radius");
    c->tf = param(b, "vehicle.track_front");
    c->tr = param(b, "vehicle.track_rear");
    c->hrf = param(b, "suspension.roll_center_front");
    c->hrr = param(b, "suspension.roll_center_rear");
    c->kf = param(b, "suspension.spring_rate_front");
    c->kr = param(b, "suspension.spring_rate_rear");
    c->barf = param(b, "suspension.antiroll_front");
    c->barr = param(b, "suspension.antiroll_rear");
    c->kt[0] = param(b, "tire.front.vertical_stiffness");
    c->kt[1] = param(b, "tire.rear.vertical_stiffness");
    c->cf = param(b, "tire.front.cornering_stiffness");
    c->cr = param(b, "tire.rear.cornering_stiffness");
    c->ixs = param(b, "vehicle.roll_inertia");
    c->iys = param(b, "vehicle.pitch_inertia");
    c->iz = param(b, "vehicle.yaw_inertia");
    c->iw = param(b, "driveline.wheel_inertia");
    /* unsprung masses on the axles at wheel-centre height */
    c->a_s = (c->m * c->a - c->mur * c->L) / c->ms;
    c->b_s = c->L - c->a_s;
    c->h_s = (c->m * c->h - (c->muf + c->mur) * c->hw) / c->ms;
    c->d_roll = c->h_s - (c->hrf + (c->hrr - c->hrf) * c->a_s / c->L);
    c->d_pitch = c->h_s - c->hw;
    c->x_s = c->a - c->a_s;
    c->track[0] = c->tf;
    c->track[1] = c->tr;
    c->bar[0] = c->barf;
    c->bar[1] = c->barr;
    for (int i = 0; i < 4; i++) {
        int ax = i / 2;
        c->x[i] = ax ? -c->b : c->a;
        c->y[i] = (i % 2 ? -0.5 : 0.5) * c->track[ax];
        c->xs[i] = ax ? -c->b_s : c->a_s;
        c->mu[i] = 0.5 * (ax ? c->mur : c->muf);
        c->k[i] = ax ? c->kr : c->kf;
        c->preload[i] = c->ms * G * (ax ? c->a_s : c->b_s) / (2 * c->L);
        c->defl0[i] = (c->preload[i] + c->mu[i] * G) / c->kt[ax];
    }
}

/* Axle roll stiffness, springs + bar in series with the tires, N.m/rad. */
static double roll_stiffness(const struct car *c, int ax)
{
    double k = ax ? c->kr : c->kf, t = c->track[ax];
    double susp = k * t * t / 2 + c->bar[ax], tire = c->kt[ax] * t * t / 2;

    return susp * tire / (susp + tire);
}

/* Mechanical energy of the model's kinematics (mb14_model.c header):
 * kinetic (sprung, unsprung, spin) + springs, bars, tires + gravity. */
static double energy(const struct car *c, const double *x)
{
    double phi = x[ROLL], th = x[PITCH], r = x[R];
    double vsx = x[U] + r * c->d_roll * phi + c->d_pitch * x[Q];
    double vsy = x[V] + r * (c->x_s + c->d_pitch * th) - c->d_roll * x[P];
    double izs = c->iz - c->ms * c->x_s * c->x_s, e, travel[4];

    for (int i = 0; i < 4; i++)
        izs -= c->mu[i] * (c->x[i] * c->x[i] + c->y[i] * c->y[i]);
    e = 0.5 * c->ms * (vsx * vsx + vsy * vsy + x[W] * x[W]) +
        0.5 * (c->ixs * x[P] * x[P] + c->iys * x[Q] * x[Q] + izs * r * r) +
        c->ms * G *
            (x[HEAVE] - 0.5 * c->d_roll * phi * phi -
             0.5 * c->d_pitch * th * th);
    for (int i = 0; i < 4; i++) {
        double vx = x[U] - r * c->y[i], vy = x[V] + r * c->x[i];
        double defl = c->defl0[i] - x[ZU + i];

        travel[i] = x[ZU + i] -
                    (x[HEAVE] - c->xs[i] * th + c->y[i] * phi);
        e += 0.5 * c->mu[i] * (vx * vx + vy * vy + x[VZU + i] * x[VZU + i]);
        e += 0.5 * c->iw * x[OMEGA + i] * x[OMEGA + i];
        e += c->preload[i] * travel[i] +
             0.5 * c->k[i] * travel[i] * travel[i];
        if (defl > 0)
            e += 0.5 * c->kt[i / 2] * defl * defl;
        e += c->mu[i] * G * x[ZU + i];
    }
    for (int ax = 0; ax < 2; ax++) {
        double tw = (travel[2 * ax] - travel[2 * ax + 1]) / c->track[ax];
        e += 0.5 * c->bar[ax] * tw * tw;
    }
    return e;
}

/* ---- simulation ---------------------------------------------------- */

struct sim {
    const struct mb *b;
    double u[MMD_NUM_INPUTS];
    double speed;        /* > 0: PI speed hold on drive torque */
    double k1, k2;       /* its gains, N.m/(m/s), N.m/m         */
    /* rate of the extra state x[NX] when not holding speed (else 0) */
    double (*extra_rate)(const struct sim *s, const double *x,
                         const double *y, const double *xd);
    const struct car *car;
    /* called at every output time */
    void (*sample)(void *ctx, const double *x);
    void *ctx;
};

/* The inputs at state x with outputs y: steer and tether as set, drive
 * from the hold (its error integral is x[NX]). */
static void sim_inputs(const struct sim *s, const double *x, const double *y,
                       double *u)
{
    memcpy(u, s->u, sizeof s->u);
    if (s->speed > 0)
        u[MMD_IN_DRIVE] =
            s->k1 * (s->speed - hypot(y[MMD_OUT_VX], y[MMD_OUT_VY])) +
            s->k2 * x[NX];
}

static int rhs(sunrealtype t, N_Vector xv, N_Vector xdv, void *data)
{
    const struct sim *s = data;
    const double *x = N_VGetArrayPointer(xv);
    double *xd = N_VGetArrayPointer(xdv), u[MMD_NUM_INPUTS], y[NY_MAX];

    (void)t;
    /* the outputs used here do not depend on drive or tether */
    outputs(s->b, x, s->u, y);
    sim_inputs(s, x, y, u);
    if (s->b->m->derivatives(s->b->inst, 0.0, x, u, xd) != 0)
        return -1;
    if (s->speed > 0)
        xd[NX] = s->speed - hypot(y[MMD_OUT_VX], y[MMD_OUT_VY]);
    else
        xd[NX] = s->extra_rate ? s->extra_rate(s, x, y, xd) : 0.0;
    return 0;
}

/* Integrate x (NX model states + the speed integrator) from 0 to t_end,
 * sampling every dt. */
static void simulate(struct sim *s, double *x, double t_end, double dt,
                     double rtol)
{
    SUNContext ctx;
    N_Vector xv, atol;
    SUNMatrix a;
    SUNLinearSolver ls;
    void *cv;
    struct mmd_constants k;
    double t = 0.0, bw = 3.0;

    /* speed hold: double pole at -bw for d(vx)/dt = drive / (m R_e) */
    cr_assert_eq(s->b->m->get_constants(s->b->inst, &k), 0);
    s->k1 = 2 * bw * k.mass * k.wheel_radius;
    s->k2 = bw * bw * k.mass * k.wheel_radius;
    cr_assert_eq(SUNContext_Create(NULL, &ctx), 0);
    xv = N_VNew_Serial(NX + 1, ctx);
    atol = N_VNew_Serial(NX + 1, ctx);
    memcpy(N_VGetArrayPointer(xv), x, (NX + 1) * sizeof *x);
    for (int i = 0; i < NX; i++)
        NV_Ith_S(atol, i) = rtol * s->b->m->states[i].nominal;
    NV_Ith_S(atol, NX) = rtol;
    cv = CVodeCreate(CV_BDF, ctx);
    a = SUNDenseMatrix(NX + 1, NX + 1, ctx);
    ls = SUNLinSol_Dense(xv, a, ctx);
    cr_assert_eq(CVodeInit(cv, rhs, 0.0, xv), 0);
    cr_assert_eq(CVodeSVtolerances(cv, rtol, atol), 0);
    cr_assert_eq(CVodeSetLinearSolver(cv, ls, a), 0);
    cr_assert_eq(CVodeSetUserData(cv, s), 0);
    cr_assert_eq(CVodeSetMaxNumSteps(cv, 100000), 0);
    while (t < t_end - 1e-12) {
        double tout = fmin(t + dt, t_end);
        cr_assert_geq(CVode(cv, tout, xv, &t, CV_NORMAL), 0, "CVode at %g",
                      t);
        if (s->sample)
            s->sample(s->ctx, N_VGetArrayPointer(xv));
    }
    memcpy(x, N_VGetArrayPointer(xv), (NX + 1) * sizeof *x);
    CVodeFree(&cv);
    SUNLinSolFree(ls);
    SUNMatDestroy(a);
    N_VDestroy(atol);
    N_VDestroy(xv);
    SUNContext_Free(&ctx);
}

/* Steady turn at constant steer and speed; returns the final state (with
 * inputs in u) and checks it is steady. */
static void steady_turn(const struct mb *b, double speed, double steer,
                        double *x, double *u)
{
    struct sim s = {.b = b, .speed = speed};
    double xd[NX], y[NY_MAX];

    s.u[MMD_IN_STEER] = steer;
    initial(b, speed, 0.0, steer, 0.0, x);
    x[NX] = 0.0;
    simulate(&s, x, 12.0, 1.0, 1e-8);
    outputs(b, x, s.u, y);
    sim_inputs(&s, x, y, u);
    derivs(b, x, u, xd);
    for (int i = 0; i < NX; i++)
        cr_assert_lt(fabs(xd[i]) / b->m->states[i].nominal, 1e-5,
                     "%s not steady: d/dt = %g", b->m->states[i].name, xd[i]);
}

/* ---- tests ---------------------------------------------------------- */

static const char *const linear_no_rr[] = {
    "tire.front.model", "linear", "tire.rear.model", "linear",
    "tire.front.rolling_resistance", "0", "tire.rear.rolling_resistance", "0",
    NULL};

Test(multibody14, descriptor_is_valid)
{
    static const char *const names[NX] = {
        "u", "v", "r", "w", "p", "q", "heave", "roll", "pitch",
        "zu_fl", "zu_fr", "zu_rl", "zu_rr", "vzu_fl", "vzu_fr", "vzu_rl",
        "vzu_rr", "omega_fl", "omega_fr", "omega_rl", "omega_rr"};
    struct mb b;
    struct mmd_constants k;
    char err[512];

    open_model(&b, NULL);
    cr_assert_eq(mmd_model_validate(b.m, err, sizeof err), 0, "%s", err);
    cr_assert_eq(b.m->n_states, NX);
    for (int i = 0; i < NX; i++)
        cr_assert_str_eq(b.m->states[i].name, names[i]);
    cr_assert_str_eq(b.m->extra_outputs[Y_FZ - MMD_NUM_STD_OUTPUTS].name,
                     "fz_fl");
    cr_assert_str_eq(b.m->extra_outputs[Y_FY - MMD_NUM_STD_OUTPUTS].name,
                     "fy_fl");
    cr_assert_str_eq(b.m->extra_outputs[Y_FX - MMD_NUM_STD_OUTPUTS].name,
                     "fx_fl");
    cr_assert_eq(b.m->get_constants(b.inst, &k), 0);
    cr_assert_float_eq(k.mass, 1707.0, 1e-9);
    cr_assert_float_eq(k.cg_to_front, 1.014, 1e-12);
    cr_assert_float_eq(k.yaw_inertia, 2901.0, 1e-9);
    cr_assert_float_eq(k.track, 1.54, 1e-12);
    close_model(&b);
}

/* Corner loads at the static equilibrium: W b / (2L) front, W a / (2L) rear. */
static void check_static_loads(const struct mb *b, const double *x)
{
    struct car c;
    double u[MMD_NUM_INPUTS] = {0}, y[NY_MAX];

    car_from(b, &c);
    outputs(b, x, u, y);
    for (int i = 0; i < 4; i++) {
        double want = c.m * G * (i < 2 ? c.b : c.a) / (2 * c.L);
        cr_assert_lt(fabs(y[Y_FZ + i] - want), 1e-3 * want,
                     "fz[%d] = %.3f N, analytic %.3f N", i, y[Y_FZ + i],
                     want);
    }
}

Test(multibody14, static_equilibrium_is_the_initial_state)
{
    struct mb b;
    double x[NX], xd[NX], u[MMD_NUM_INPUTS] = {0};

    /* Tires that give no force at zero slip: every derivative vanishes,
     * at speed and at rest. */
    open_model(&b, linear_no_rr);
    initial(&b, 20.0, 0.0, 0.0, 0.0, x);
    check_static_loads(&b, x);
    for (int pass = 0; pass < 2; pass++) {
        derivs(&b, x, u, xd);
        for (int i = 0; i < NX; i++)
            cr_assert_lt(fabs(xd[i]), 1e-9, "%s: d/dt = %g (%s)",
                         b.m->states[i].name, xd[i],
                         pass ? "at rest" : "at 20 m/s");
        x[U] = 0.0;
        for (int i = 0; i < 4; i++)
            x[OMEGA + i] = 0.0;
    }
    check_static_loads(&b, x);
    close_model(&b);
}

Test(multibody14, static_loads_and_free_rolling_with_the_default_tire)
{
    struct mb b;
    double x[NX], xd[NX], y[NY_MAX], u[MMD_NUM_INPUTS] = {0}, f_rr;

    open_model(&b, NULL);
    f_rr = param(&b, "tire.front.rolling_resistance");
    cr_assert_float_eq(param(&b, "tire.rear.rolling_resistance"), f_rr, 0);
    initial(&b, 20.0, 0.0, 0.0, 0.0, x);
    check_static_loads(&b, x);
    derivs(&b, x, u, xd);
    outputs(&b, x, u, y);
    /* vertical balance: heave, roll and wheel hop */
    cr_assert_lt(fabs(xd[W]), 1e-9);
    cr_assert_lt(fabs(xd[P]), 1e-9);
    for (int i = 0; i < 4; i++) {
        cr_assert_lt(fabs(xd[VZU + i]), 1e-7, "wheel %d hop %g", i,
                     xd[VZU + i]);
        /* free rolling: tire Fx balances rolling resistance on the spin */
        cr_assert_lt(fabs(xd[OMEGA + i]), 1e-6, "wheel %d spin %g", i,
                     xd[OMEGA + i]);
    }
    /* so the car decelerates by f_rr g exactly, straight ahead */
    cr_assert_lt(fabs(y[MMD_OUT_AX] + f_rr * G), 1e-6 * f_rr * G, "ax %g",
                 y[MMD_OUT_AX]);
    cr_assert_lt(fabs(y[MMD_OUT_AY]), 1e-9);
    cr_assert_lt(fabs(xd[R]), 1e-9);
    close_model(&b);
}

Test(multibody14, roll_gradient_and_load_transfer_at_0_4g)
{
    struct mb b;
    struct car c;
    double x[NX + 1], u[MMD_NUM_INPUTS], y[NY_MAX];
    double ay, grad, k_roll[2], tip, classic, extended, lt_geo[2];

    open_model(&b, NULL);
    car_from(&b, &c);
    steady_turn(&b, 19.444, 2.1 * MMD_RAD_PER_DEG, x, u);
    outputs(&b, x, u, y);
    ay = y[MMD_OUT_AY];
    cr_assert(ay > 0.35 * G && ay < 0.45 * G, "ay = %g g", ay / G);
    /* steady turn: the CG acceleration is centripetal */
    cr_assert_lt(fabs(ay - y[MMD_OUT_VX] * y[MMD_OUT_R]), 1e-6 * ay);

    /* RCVD ch. 18 (docs/models.md §2.3), per tire per m/s2 */
    tip = c.ms * G * c.d_roll;
    for (int ax = 0; ax < 2; ax++)
        k_roll[ax] = roll_stiffness(&c, ax);
    for (int ax = 0; ax < 2; ax++) {
        double m_s_axle = c.ms * (ax ? c.a_s : c.b_s) / c.L;
        double h_rc = ax ? c.hrr : c.hrf;
        double elastic = k_roll[ax] * c.ms * c.d_roll /
                         (k_roll[0] + k_roll[1] - tip);
        double lt, got;

        lt_geo[ax] = (m_s_axle * h_rc + (ax ? c.mur : c.muf) * c.hw) /
                     c.track[ax];
        lt = elastic / c.track[ax] + lt_geo[ax];
        got = 0.5 * (y[Y_FZ + 2 * ax + 1] - y[Y_FZ + 2 * ax]) / ay;
        cr_assert_lt(fabs(got - lt), 0.05 * lt,
                     "axle %d: load transfer %.2f N/g, RCVD %.2f N/g", ax,
                     got * G, lt * G);
    }

    /* Roll gradient, deg/g.  Classic: m_s g h' / (K_phi - m_s g h') with
     * tires in series (5.33 deg/g for the Big Car, docs/models.md §4).  The
     * model's tires also deflect under the geometric and unsprung load
     * transfer, rolling each axle by 2 LT_geo ay / (k_t T); the closed form
     * with that term: phi (K - tip) = m_s h' ay + sum K_ax phi_geo,ax. */
    grad = x[ROLL] / (ay / G) / MMD_RAD_PER_DEG;
    classic = tip / (k_roll[0] + k_roll[1] - tip) / MMD_RAD_PER_DEG;
    extended = (tip + k_roll[0] * 2 * lt_geo[0] * G / (c.kt[0] * c.tf) +
                k_roll[1] * 2 * lt_geo[1] * G / (c.kt[1] * c.tr)) /
               (k_roll[0] + k_roll[1] - tip) / MMD_RAD_PER_DEG;
    cr_assert_lt(fabs(grad - extended), 0.01 * extended,
                 "roll gradient %.4f deg/g, closed form %.4f", grad,
                 extended);
    cr_assert_lt(fabs(grad - classic), 0.05 * classic,
                 "roll gradient %.4f deg/g, classic %.4f", grad, classic);
    close_model(&b);
}

Test(multibody14, understeer_gradient_matches_the_linear_bicycle)
{
    struct mb b;
    struct car c;
    double x[NX + 1], u[MMD_NUM_INPUTS], y[NY_MAX], steer = 0.5 * MMD_RAD_PER_DEG;
    double wf, wr, k_us, vx, want, beta, beta_want, gain;

    open_model(&b, linear_no_rr);
    car_from(&b, &c);
    steady_turn(&b, 19.444, steer, x, u);
    outputs(&b, x, u, y);
    vx = y[MMD_OUT_VX];
    wf = c.m * G * c.b / c.L;
    wr = c.m * G * c.a / c.L;
    k_us = wf / (2 * c.cf) - wr / (2 * c.cr); /* rad/g */
    gain = 1 + k_us * vx * vx / (G * c.L);
    want = (vx / c.L) / gain;
    cr_assert_lt(fabs(y[MMD_OUT_R] / steer - want), 0.01 * want,
                 "r/delta = %.4f 1/s, closed form %.4f", y[MMD_OUT_R] / steer,
                 want);
    /* and the sideslip gain, same section of docs/models.md */
    beta = atan2(y[MMD_OUT_VY], y[MMD_OUT_VX]) / steer;
    beta_want = (c.b / c.L - c.m * c.a * vx * vx / (2 * c.cr * c.L * c.L)) /
                gain;
    cr_assert_lt(fabs(beta - beta_want), 0.02 * fabs(beta_want),
                 "beta/delta = %.4f, closed form %.4f", beta, beta_want);
    close_model(&b);
}

struct energy_log {
    const struct car *c;
    double last, first, max_rise, v_last;
    int n, speed_rose;
};

static void log_energy(void *ctx, const double *x)
{
    struct energy_log *e = ctx;
    double en = energy(e->c, x);

    if (e->n > 0) {
        e->max_rise = fmax(e->max_rise, en - e->last);
        if (x[U] > e->v_last)
            e->speed_rose = 1;
    } else {
        e->first = en;
    }
    e->last = en;
    e->v_last = x[U];
    e->n++;
}

Test(multibody14, free_rolling_loses_energy_only)
{
    struct mb b;
    struct car c;
    struct sim s = {0};
    struct energy_log e = {0};
    double x[NX + 1] = {0}, f_rr, decel, want;

    open_model(&b, NULL);
    car_from(&b, &c);
    f_rr = param(&b, "tire.front.rolling_resistance");
    initial(&b, 20.0, 0.0, 0.0, 0.0, x);
    e.c = &c;
    e.v_last = x[U];
    s.b = &b;
    s.sample = log_energy;
    s.ctx = &e;
    simulate(&s, x, 3.0, 0.01, 1e-9);
    /* about 33 J go per sample; the integration's own noise is ~1e-11 of
     * the energy, so any rise above 1e-9 would be the model making energy */
    cr_assert_lt(e.max_rise, 1e-9 * e.first, "energy rose by %g J",
                 e.max_rise);
    cr_assert_eq(e.speed_rose, 0);
    /* speed lost to rolling resistance (slip losses are second order):
     * (m + 4 I_w / R_e^2) dv/dt = -f_rr W */
    decel = (20.0 - x[U]) / 3.0;
    want = f_rr * c.m * G / (c.m + 4 * c.iw / (c.re * c.re));
    cr_assert_lt(fabs(decel - want), 0.01 * want, "decel %g, want %g", decel,
                 want);
    close_model(&b);
}

/* Power into the car from outside its conservative part, W: tire forces
 * at the contact points and on the spins, and the roll-centre corner forces
 * on the wheels (mb14_model.c: the one term the tied wheels leave
 * unbalanced), recomputed here from the state, the outputs and the
 * accelerations.  Steer 0, so wheel axes are yaw axes. */
static double external_power(const struct sim *s, const double *x,
                             const double *y, const double *xd)
{
    const struct car *c = s->car;
    double pw = 0.0;

    for (int i = 0; i < 4; i++) {
        double vx = x[U] - x[R] * c->y[i], vy = x[V] + x[R] * c->x[i];
        pw += y[Y_FX + i] * (vx - c->re * x[OMEGA + i]) + y[Y_FY + i] * vy;
    }
    for (int ax = 0; ax < 2; ax++) {
        double h_rc = ax ? c->hrr : c->hrf;
        double ay_u = xd[V] + x[R] * x[U] + xd[R] * c->x[2 * ax];
        double geo = (h_rc * (y[Y_FY + 2 * ax] + y[Y_FY + 2 * ax + 1]) +
                      (c->hw - h_rc) * (ax ? c->mur : c->muf) * ay_u) /
                     c->track[ax];
        /* -geo on the left wheel, +geo on the right, both downward */
        pw -= -geo * x[VZU + 2 * ax] + geo * x[VZU + 2 * ax + 1];
    }
    return pw;
}

struct balance_log {
    const struct car *c;
    double e0, worst;
};

static void log_balance(void *ctx, const double *x)
{
    struct balance_log *bl = ctx;

    /* x[NX] integrates the external power */
    bl->worst = fmax(bl->worst, fabs(energy(bl->c, x) - bl->e0 - x[NX]));
}

Test(multibody14, energy_balance_is_exact)
{
    /* Without dampers and rolling resistance, whatever the car does, its
     * energy changes only by the work of the tires and the roll-centre
     * corner forces: a check of every inertial coupling term. */
    static const char *const kv[] = {
        "tire.front.rolling_resistance", "0", "tire.rear.rolling_resistance",
        "0", "tire.front.vertical_damping", "0", "tire.rear.vertical_damping",
        "0", "suspension.damping_front", "0", "suspension.damping_rear", "0",
        NULL};
    struct mb b;
    struct car c;
    struct sim s = {0};
    struct balance_log bl = {0};
    double x[NX + 1] = {0};

    open_model(&b, kv);
    car_from(&b, &c);
    initial(&b, 20.0, 0.0, 0.0, 0.0, x);
    x[V] = 1.0;
    x[R] = 0.3;
    x[W] = 0.05;
    x[P] = 0.3;
    x[Q] = -0.2;
    x[VZU + 0] = 0.1;
    x[VZU + 3] = -0.05;
    x[OMEGA + 1] += 3.0;
    x[NX] = 0.0;
    bl.c = &c;
    bl.e0 = energy(&c, x);
    s.b = &b;
    s.extra_rate = external_power;
    s.car = &c;
    s.sample = log_balance;
    s.ctx = &bl;
    simulate(&s, x, 2.0, 0.01, 1e-10);
    /* the integration's own error is ~1e-11 of the energy */
    cr_assert_lt(bl.worst, 1e-9 * bl.e0, "energy balance off by %g J of %g J",
                 bl.worst, bl.e0);
    close_model(&b);
}

/* x, u -> their mirror image about the car's x-z plane. */
static void mirror(const double *x, const double *u, double *xm, double *um)
{
    static const int odd[] = {V, R, P, ROLL};

    memcpy(xm, x, NX * sizeof *x);
    for (size_t i = 0; i < sizeof odd / sizeof odd[0]; i++)
        xm[odd[i]] = -x[odd[i]];
    for (int blk = ZU; blk < NX; blk += 4)
        for (int i = 0; i < 4; i++)
            xm[blk + i] = x[blk + (i ^ 1)];
    um[MMD_IN_STEER] = -u[MMD_IN_STEER];
    um[MMD_IN_MZ_EXT] = -u[MMD_IN_MZ_EXT];
    um[MMD_IN_DRIVE] = u[MMD_IN_DRIVE];
}

static void check_mirror(const char *const *kv)
{
    struct mb b;
    double x[NX], xm[NX], xd[NX], xdm[NX], xdmm[NX], um[MMD_NUM_INPUTS];
    double u[MMD_NUM_INPUTS] = {0.04, 800.0, 300.0}, dummy[MMD_NUM_INPUTS];

    open_model(&b, kv);
    initial(&b, 20.0, 0.05, 0.04, 0.3, x);
    /* move off equilibrium in every state */
    for (int i = 0; i < NX; i++)
        x[i] += 0.01 * b.m->states[i].nominal * sin(1.0 + 3.7 * i);
    mirror(x, u, xm, um);
    derivs(&b, x, u, xd);
    derivs(&b, xm, um, xdm);
    mirror(xdm, um, xdmm, dummy);
    for (int i = 0; i < NX; i++)
        cr_assert_lt(fabs(xdmm[i] - xd[i]),
                     1e-10 * (fabs(xd[i]) + b.m->states[i].nominal),
                     "%s: %g vs mirrored %g", b.m->states[i].name, xd[i],
                     xdmm[i]);
    close_model(&b);
}

Test(multibody14, mirror_symmetric)
{
    static const char *const ackermann[] = {"vehicle.ackermann", "1", NULL};

    check_mirror(NULL);
    check_mirror(ackermann);
}

Test(multibody14, tether_moment_does_not_accelerate_the_cg)
{
    struct mb b;
    double x[NX], y0[NY_MAX], y1[NY_MAX], v[3];
    double u0[MMD_NUM_INPUTS] = {0.03, 0.0, 100.0};
    double u1[MMD_NUM_INPUTS] = {0.03, 5000.0, 100.0};
    double u2[MMD_NUM_INPUTS] = {0.0, 0.0, 0.0};

    open_model(&b, NULL);
    initial(&b, 20.0, 0.04, 0.03, 0.2, x);
    outputs(&b, x, u0, y0);
    outputs(&b, x, u1, y1);
    for (int i = 0; i < MMD_NUM_STD_OUTPUTS; i++)
        cr_assert_eq(y0[i], y1[i], "output %d moved with mz_ext", i);
    /* vx, vy, r are functions of the state alone, also as velocities() */
    outputs(&b, x, u2, y1);
    cr_assert(b.m->velocities);
    cr_assert_eq(b.m->velocities(b.inst, x, v), 0);
    for (int i = MMD_OUT_VX; i <= MMD_OUT_R; i++) {
        cr_assert_eq(y0[i], y1[i], "output %d depends on u", i);
        cr_assert_eq(v[i - MMD_OUT_VX], y0[i], "velocities()[%d]", i);
    }
    close_model(&b);
}

/* Spin accelerations of x under drive torque `drive`, times I_w. */
static void spin_torques(const struct mb *b, const double *x, double drive,
                         double *t)
{
    double xd[NX], u[MMD_NUM_INPUTS] = {0.02, 0.0, drive};

    derivs(b, x, u, xd);
    for (int i = 0; i < 4; i++)
        t[i] = xd[OMEGA + i] * param(b, "driveline.wheel_inertia");
}

Test(multibody14, driveline_splits_torque_through_open_or_coupled_diffs)
{
    static const char *const awd[] = {"driveline.drive_front_share", "0.25",
                                      NULL};
    static const char *const awd_lsd[] = {
        "driveline.drive_front_share", "0.25", "driveline.diff_coupling",
        "50", NULL};
    static const char *const rwd_lsd[] = {"driveline.diff_coupling", "50",
                                          NULL};
    struct mb open, lsd;
    double x[NX], xd0[NX], xd1[NX], t0[4], t1[4], u[MMD_NUM_INPUTS] = {0};
    const double share[4] = {0.125, 0.125, 0.375, 0.375};

    /* open differentials: equal torques whatever the wheels do */
    open_model(&open, awd);
    initial(&open, 20.0, 0.02, 0.02, 0.1, x);
    x[OMEGA + 1] += 4.0;
    x[OMEGA + 2] -= 3.0;
    spin_torques(&open, x, 0.0, t0);
    spin_torques(&open, x, 800.0, t1);
    for (int i = 0; i < 4; i++)
        cr_assert_float_eq(t1[i] - t0[i], share[i] * 800.0, 1e-9,
                           "wheel %d gets %g N.m", i, t1[i] - t0[i]);

    /* the coupling moves c (omega_R - omega_L) to the slower wheel and
     * changes nothing else */
    open_model(&lsd, awd_lsd);
    spin_torques(&lsd, x, 800.0, t0);
    for (int ax = 0; ax < 2; ax++) {
        double shift = 50.0 * (x[OMEGA + 2 * ax + 1] - x[OMEGA + 2 * ax]);
        cr_assert_float_eq(t0[2 * ax] - t1[2 * ax], shift, 1e-9);
        cr_assert_float_eq(t0[2 * ax + 1] - t1[2 * ax + 1], -shift, 1e-9);
    }
    derivs(&open, x, u, xd0);
    derivs(&lsd, x, u, xd1);
    for (int i = 0; i < OMEGA; i++)
        cr_assert_eq(xd0[i], xd1[i], "%s", open.m->states[i].name);
    close_model(&lsd);

    /* an undriven axle has no differential to couple */
    open_model(&lsd, rwd_lsd);
    spin_torques(&lsd, x, 0.0, t0);
    close_model(&lsd);
    close_model(&open);
    open_model(&open, NULL);
    spin_torques(&open, x, 0.0, t1);
    cr_assert_float_eq(t0[0], t1[0], 1e-9);
    cr_assert_float_eq(t0[1], t1[1], 1e-9);
    cr_assert(fabs(t0[3] - t1[3]) > 1.0);
    close_model(&open);
}

/* A standing start: from rest, a constant drive torque accelerates the car
 * through the low-speed slip treatment without dividing by zero, at about
 * the rate the torque gives (T / (R m)) less rolling resistance. */
Test(multibody14, standing_start_accelerates_smoothly)
{
    struct mb b;
    struct sim s = {.b = &b, .speed = 0.0};
    struct mmd_constants k;
    double x[NX + 1], y[NY_MAX], a_drive, torque = 800.0;

    open_model(&b, NULL);
    cr_assert_eq(b.m->get_constants(b.inst, &k), 0);
    initial(&b, 20.0, 0.0, 0.0, 0.0, x);
    x[U] = 0.0;
    for (int i = 0; i < 4; i++)
        x[OMEGA + i] = 0.0;
    x[NX] = 0.0;
    s.u[MMD_IN_DRIVE] = torque;
    simulate(&s, x, 3.0, 0.1, 1e-6);
    outputs(&b, x, s.u, y);
    for (int i = 0; i < NX; i++)
        cr_assert(isfinite(x[i]), "%s not finite", b.m->states[i].name);
    a_drive = torque / (k.wheel_radius * k.mass);
    cr_expect(y[MMD_OUT_VX] > 0.8 * a_drive * 3.0 - 0.01 * MMD_GRAVITY * 3.0 &&
                  y[MMD_OUT_VX] < a_drive * 3.0,
              "vx after 3 s = %g m/s, torque alone gives %g", y[MMD_OUT_VX],
              a_drive * 3.0);
    cr_expect(fabs(y[MMD_OUT_VY]) < 1e-6 && fabs(y[MMD_OUT_R]) < 1e-6,
              "a straight start stays straight: vy %g r %g", y[MMD_OUT_VY],
              y[MMD_OUT_R]);
    close_model(&b);
}

/* The friction-ellipse fallback: nothing said for the shipped default
 * tire (built in, or the same bytes as vehicles/tires/), said once per run
 * about the user's own .tir file, naming both axles when they share it. */
static const char *repo_dir(void)
{
    static char dir[1024];

    cr_assert_not_null(getcwd(dir, sizeof dir));
    return dir;
}

static int mmd_stderr(const char *args, char *out, size_t len)
{
    char cmd[2048];
    FILE *p;
    size_t n;

    snprintf(cmd, sizeof cmd, "cd /tmp && %s/" BUILD_DIR "/mmd diagram "
             "--model multibody14 --steer -1:1:1 --beta -1:1:1 --no-plot "
             "-j 2 %s 2>&1 >/dev/null", repo_dir(), args);
    p = popen(cmd, "r");
    cr_assert_not_null(p);
    n = fread(out, 1, len - 1, p);
    out[n] = '\0';
    return pclose(p);
}

static int count(const char *s, const char *word)
{
    int n = 0;

    for (const char *p = s; (p = strstr(p, word)); p += strlen(word))
        n++;
    return n;
}

Test(multibody14, tire_fallback_warning_is_about_the_users_file_once)
{
    char out[8192], dir[] = "/tmp/mmd-tirewarn-XXXXXX", args[1024], cmd[1200];
    const char *cwd = repo_dir();

    cr_assert_not_null(mkdtemp(dir));
    cr_assert_not_null(cwd);
    /* the model's default (builtin:) and the shipped file by path */
    snprintf(args, sizeof args, "-o %s/a", dir);
    cr_assert_eq(mmd_stderr(args, out, sizeof out), 0, "%s", out);
    cr_expect_eq(count(out, "friction"), 0, "%s", out);
    snprintf(args, sizeof args, "--vehicle %s/vehicles/bigcar.ini -o %s/b",
             cwd, dir);
    cr_assert_eq(mmd_stderr(args, out, sizeof out), 0, "%s", out);
    cr_expect_eq(count(out, "friction"), 0, "%s", out);
    /* the user's copy with one byte more: once, about that file */
    snprintf(cmd, sizeof cmd, "cp %s/vehicles/tires/Sedan_Pac02Tire.tir "
             "%s/my.tir && echo >> %s/my.tir", cwd, dir, dir);
    cr_assert_eq(system(cmd), 0);
    snprintf(args, sizeof args, "--set tire.front.file=%s/my.tir --set "
             "tire.rear.file=%s/my.tir -o %s/c", dir, dir, dir);
    cr_assert_eq(mmd_stderr(args, out, sizeof out), 0, "%s", out);
    cr_expect_eq(count(out, "friction ellipse"), 1, "%s", out);
    cr_expect(strstr(out, "tire.front and tire.rear: your tire file ") &&
                  strstr(out, "my.tir has no combined-slip coefficients"),
              "%s", out);
    cr_expect(!strstr(out, "tire.h"), "a source file named: %s", out);
    json_check_dir(dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    cr_expect_eq(system(cmd), 0);
}
