/*
 * test_diagram.c -- the controlled-simulation MMD end to end on the shipped
 * 3-DOF plugin, against closed forms and invariants (never against numbers
 * the code printed):
 *   - linear tires: AY and CN at |beta|, |delta| <= 1 deg equal the linear
 *     bicycle on the constant-speed manifold (r = ay/V) within 0.5%;
 *   - default Big Car (real tire file): odd symmetry, CN(0,0) = AY(0,0) = 0;
 *   - every converged point is a steady state of the plugin's own
 *     derivatives, and the tether moment is minus the tires' yaw moment;
 *   - the diagram is identical for 1 and 2 threads;
 *   - steady (KINSOL) and dynamic methods agree.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "job.h"
#include "core/scales.h"

#define PLUGIN BUILD_DIR "/plugins/bicycle3dof.so"

/* Run a diagram in-process on the 3-DOF with its defaults. */
static void run_job(struct job *j, const char *steer, const char *beta,
                    const char *jobs, int method, const char *const *sets)
{
    run_job_with(j, PLUGIN, NULL, steer, beta, jobs, method, sets);
}

/* Linear tires, no rolling resistance (with lateral load transfer it adds
 * a yaw moment: outer wheels roll harder) and an open differential (a
 * viscous coupling adds another): the closed form has neither. */
static const char *const linear_tires[] = {
    "tire.front.model=linear", "tire.rear.model=linear",
    "tire.front.rolling_resistance=0", "tire.rear.rolling_resistance=0",
    "driveline.diff_coupling=0", NULL};

Test(diagram, linear_tires_match_closed_form_bicycle)
{
    struct job j;
    double m, a, b, l, cf, cr, v, w, scale_ay = 0, scale_cn = 0;
    const struct mmd_constants *k;
    char buf[64];

    run_job(&j, "-1:1:0.5", "-1:1:0.5", "1", MMD_METHOD_DYNAMIC, linear_tires);
    cr_assert_eq(j.stats.failed, 0, "%zu points failed", j.stats.failed);
    k = &j.run.inst[0].k;
    m = k->mass;
    l = k->wheelbase;
    a = k->cg_to_front;
    b = l - a;
    v = j.run.speed;
    w = m * MMD_GRAVITY;
    /* Axle cornering stiffnesses: two tires each, read back from the model. */
    cr_assert_eq(j.run.inst[0].m->get_param(j.run.inst[0].inst,
                 "tire.front.cornering_stiffness", buf, sizeof buf), 0);
    cf = 2 * strtod(buf, NULL);
    cr_assert_eq(j.run.inst[0].m->get_param(j.run.inst[0].inst,
                 "tire.rear.cornering_stiffness", buf, sizeof buf), 0);
    cr = 2 * strtod(buf, NULL);

    /* First pass: scales, for the points near zero. */
    for (size_t p = 0; p < j.d.n_steer * j.d.n_beta; p++) {
        scale_ay = fmax(scale_ay, fabs(j.d.pt[p].ay_g));
        scale_cn = fmax(scale_cn, fabs(j.d.pt[p].cn));
    }
    for (size_t i = 0; i < j.d.n_steer; i++)
        for (size_t jb = 0; jb < j.d.n_beta; jb++) {
            const struct mmd_point *pt = mmd_diagram_at(&j.d, i, jb);
            double delta = j.d.steer[i], beta = j.d.beta[jb];
            /* alpha_f = delta - beta - a r/V, alpha_r = -beta + b r/V,
             * r = ay/V, m ay = Cf alpha_f + Cr alpha_r. */
            double ay = (cf * (delta - beta) - cr * beta) /
                        (m + (a * cf - b * cr) / (v * v));
            double r = ay / v;
            double fyf = cf * (delta - beta - a * r / v);
            double fyr = cr * (-beta + b * r / v);
            double ay_g = ay / MMD_GRAVITY, cn = (a * fyf - b * fyr) / (w * l);

            cr_assert(pt->converged);
            cr_expect(fabs(pt->ay_g - ay_g) <= 0.005 * fmax(fabs(ay_g), 0.1 * scale_ay),
                      "AY at delta %g beta %g: %g vs closed form %g",
                      delta / MMD_RAD_PER_DEG, beta / MMD_RAD_PER_DEG, pt->ay_g, ay_g);
            cr_expect(fabs(pt->cn - cn) <= 0.005 * fmax(fabs(cn), 0.1 * scale_cn),
                      "CN at delta %g beta %g: %g vs closed form %g",
                      delta / MMD_RAD_PER_DEG, beta / MMD_RAD_PER_DEG, pt->cn, cn);
        }
    free_job(&j);
}

Test(diagram, bigcar_is_odd_and_zero_at_origin)
{
    struct job j;

    run_job(&j, "-6:6:3", "-4:4:2", "2", MMD_METHOD_DYNAMIC, NULL);
    cr_assert_eq(j.stats.failed, 0);
    for (size_t i = 0; i < j.d.n_steer; i++)
        for (size_t jb = 0; jb < j.d.n_beta; jb++) {
            const struct mmd_point *p = mmd_diagram_at(&j.d, i, jb);
            const struct mmd_point *q = mmd_diagram_at(
                &j.d, j.d.n_steer - 1 - i, j.d.n_beta - 1 - jb);
            cr_expect(fabs(p->cn + q->cn) < 1e-6, "CN not odd: %g vs %g",
                      p->cn, q->cn);
            cr_expect(fabs(p->ay_g + q->ay_g) < 1e-6, "AY not odd: %g vs %g",
                      p->ay_g, q->ay_g);
        }
    {
        const struct mmd_point *o = mmd_diagram_at(&j.d, j.d.n_steer / 2,
                                                   j.d.n_beta / 2);
        cr_expect(fabs(o->cn) < 1e-7 && fabs(o->ay_g) < 1e-7,
                  "origin: CN %g AY %g", o->cn, o->ay_g);
    }
    free_job(&j);
}

/* Each converged point must be an equilibrium of the plugin itself: its
 * derivatives vanish with the recorded inputs, and the recorded tether
 * moment cancels the tires' yaw moment. */
static void check_equilibria(struct job *j, double tol_rate)
{
    const struct mmd_instance *mi = &j->run.inst[0];
    size_t nx = mi->nx;
    double *x = calloc(nx, sizeof *x), *xdot = calloc(nx, sizeof *xdot);
    double *y = calloc(mi->ny, sizeof *y);
    struct mmd_op op;
    size_t checked = 0;

    for (size_t i = 0; i < j->d.n_steer; i++)
        for (size_t jb = 0; jb < j->d.n_beta; jb++) {
            const struct mmd_point *p = mmd_diagram_at(&j->d, i, jb);
            double u[MMD_NUM_INPUTS];
            if (!p->converged)
                continue;
            /* Rebuild the state from the recorded outputs: the 3-DOF's
             * states are vx, vy, r (checked against its descriptor). */
            cr_assert_eq(nx, 3);
            cr_assert_str_eq(mi->m->states[0].name, "vx");
            cr_assert_str_eq(mi->m->states[1].name, "vy");
            cr_assert_str_eq(mi->m->states[2].name, "r");
            x[0] = p->y[MMD_OUT_VX];
            x[1] = p->y[MMD_OUT_VY];
            x[2] = p->y[MMD_OUT_R];
            u[MMD_IN_STEER] = j->d.steer[i];
            u[MMD_IN_MZ_EXT] = p->mz_ext;
            u[MMD_IN_DRIVE] = p->drive;
            cr_assert_eq(mi->m->derivatives(mi->inst, 0, x, u, xdot), 0);
            for (size_t s = 0; s < nx; s++)
                cr_expect(fabs(xdot[s]) / mi->m->states[s].nominal < tol_rate,
                          "point (%zu,%zu) state %s rate %g", i, jb,
                          mi->m->states[s].name, xdot[s]);
            cr_assert_eq(mi->m->outputs(mi->inst, 0, x, u, y), 0);
            /* Balance to 1e-5 in CN units: the budget the steady-state
             * cross-check allows the dynamic method. */
            cr_expect(fabs(p->mz_ext + y[MMD_OUT_MZ_TIRE]) <
                          1e-5 * mmd_moment_scale(&mi->k),
                      "tether %g vs tire moment %g", p->mz_ext,
                      y[MMD_OUT_MZ_TIRE]);
            cr_expect(fabs(atan2(x[1], x[0]) - j->d.beta[jb]) < 1e-6);
            cr_expect(fabs(hypot(x[0], x[1]) - j->run.speed) < 1e-4);
            checked++;
        }
    cr_assert_gt(checked, 0);
    (void)op;
    free(x);
    free(xdot);
    free(y);
}

Test(diagram, converged_points_are_plugin_equilibria)
{
    struct job j;

    run_job(&j, "-20:20:5", "-9:9:3", "2", MMD_METHOD_DYNAMIC, NULL);
    cr_expect_geq(j.stats.converged, j.d.n_steer * j.d.n_beta - 1);
    check_equilibria(&j, 1e-4);
    free_job(&j);
}

/* A model that never settles (tests/plugins/buzz.c) costs bounded work per
 * point: without the step limit each point would integrate 30 s in steps
 * of microseconds (minutes for this grid). */
Test(diagram, a_model_that_never_settles_is_given_up, .timeout = 30)
{
    struct job j;

    run_job_with(&j, BUILD_DIR "/tests/plugins/buzz.so", NULL, "-1:1:1",
                 "-1:1:1", "1", MMD_METHOD_DYNAMIC, NULL);
    cr_expect_eq(j.stats.converged, 0);
    for (size_t p = 0; p < j.d.n_steer * j.d.n_beta; p++)
        cr_expect_eq(j.d.pt[p].status, MMD_POINT_TOO_MUCH_WORK, "point %zu", p);
    free_job(&j);
}

/* Bit for bit, both methods, in worker processes and in threads: no walk
 * may depend on what its worker solved before (a solver that kept state
 * across lines failed this), nor on where it ran. */
Test(diagram, same_result_for_any_thread_count)
{
    static const int methods[2] = {MMD_METHOD_DYNAMIC, MMD_METHOD_STEADY};

    for (int m = 0; m < 4; m++) {
        struct job a, b;

        job_isolate = MMD_ISOLATE_PROCESS;
        run_job(&a, "-20:20:4", "-9:9:0.5", "1", methods[m % 2], NULL);
        job_isolate = m < 2 ? MMD_ISOLATE_PROCESS : MMD_ISOLATE_OFF;
        run_job(&b, "-20:20:4", "-9:9:0.5", "3", methods[m % 2], NULL);
        job_isolate = MMD_ISOLATE_PROCESS;
        for (size_t p = 0; p < a.d.n_steer * a.d.n_beta; p++) {
            cr_assert_eq(a.d.pt[p].converged, b.d.pt[p].converged);
            cr_assert_eq(a.d.pt[p].cn, b.d.pt[p].cn, "method %d point %zu",
                         m, p);
            cr_assert_eq(a.d.pt[p].ay_g, b.d.pt[p].ay_g,
                         "method %d point %zu", m, p);
            cr_assert_eq(a.d.pt[p].rhs_evals, b.d.pt[p].rhs_evals,
                         "method %d point %zu", m, p);
        }
        free_job(&a);
        free_job(&b);
    }
}

Test(diagram, steady_and_dynamic_methods_agree)
{
    struct job dyn, st;
    size_t both = 0;

    run_job(&dyn, "-20:20:5", "-9:9:1.5", "2", MMD_METHOD_DYNAMIC, NULL);
    run_job(&st, "-20:20:5", "-9:9:1.5", "2", MMD_METHOD_STEADY, NULL);
    check_equilibria(&st, 1e-6);
    for (size_t p = 0; p < dyn.d.n_steer * dyn.d.n_beta; p++) {
        if (!dyn.d.pt[p].converged || !st.d.pt[p].converged)
            continue;
        both++;
        cr_expect(fabs(dyn.d.pt[p].cn - st.d.pt[p].cn) < 1e-5,
                  "point %zu: CN %g dynamic vs %g steady", p, dyn.d.pt[p].cn,
                  st.d.pt[p].cn);
        cr_expect(fabs(dyn.d.pt[p].ay_g - st.d.pt[p].ay_g) < 1e-5,
                  "point %zu: AY %g dynamic vs %g steady", p,
                  dyn.d.pt[p].ay_g, st.d.pt[p].ay_g);
    }
    cr_expect_geq(both, dyn.d.n_steer * dyn.d.n_beta - 2);
    free_job(&dyn);
    free_job(&st);
}

/* The default gains are normalised by the model's constants: a car of half
 * or double the mass and yaw inertia needs no tuning. */
Test(diagram, default_gains_serve_half_and_double_mass_and_inertia)
{
    static const char *const half[] = {
        "vehicle.sprung_mass=763.5", "vehicle.unsprung_mass_front=50",
        "vehicle.unsprung_mass_rear=40", "vehicle.yaw_inertia=1450.5", NULL};
    static const char *const twice[] = {
        "vehicle.sprung_mass=3054", "vehicle.unsprung_mass_front=200",
        "vehicle.unsprung_mass_rear=160", "vehicle.yaw_inertia=5802",
        "suspension.spring_rate_front=62600", "suspension.spring_rate_rear=44600",
        "suspension.antiroll_front=44004", "suspension.antiroll_rear=39420",
        NULL};
    const char *const *cases[] = {half, twice};

    for (size_t c = 0; c < 2; c++) {
        struct job j;
        run_job(&j, "-20:20:5", "-9:9:1.5", "2", MMD_METHOD_DYNAMIC, cases[c]);
        cr_expect_eq(j.stats.failed, 0, "case %zu: %zu of %zu failed", c,
                     j.stats.failed, j.d.n_steer * j.d.n_beta);
        free_job(&j);
    }
}
