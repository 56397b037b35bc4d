/*
 * test_fidelity.c -- the 14-DOF against the 3-DOF and the closed form, on
 * the same vehicle file, through the whole host (controller, integrator,
 * sweep, analysis):
 *   - linear tires: CN and AY at |beta|, |delta| <= 1 deg within 3% of the
 *     3-DOF, understeer gradient within 5% of the 3-DOF and of
 *     K = Wf/Cf - Wr/Cr;
 *   - default Big Car: CN(0,0) = AY(0,0) = 0 to 1e-6, odd symmetry;
 *   - the paper grid converges at >= 99% of points;
 *   - steady (KINSOL) and dynamic methods agree on a coarse grid.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "job.h"


static void run_job(struct job *j, const char *model, const char *steer,
                    const char *beta, int method, const char *const *sets)
{
    char path[256];

    snprintf(path, sizeof path, BUILD_DIR "/plugins/%s.so", model);
    run_job_with(j, path, "vehicles/bigcar.ini", steer, beta, "2", method,
                 sets);
}

static double param(const struct job *j, const char *name)
{
    char buf[64];

    cr_assert_eq(j->run.inst[0].m->get_param(j->run.inst[0].inst, name, buf,
                                             sizeof buf), 0);
    return strtod(buf, NULL);
}

/* The closed form has linear tires, no rolling resistance and an open
 * differential (a viscous coupling adds an understeering yaw moment). */
static const char *const linear[] = {
    "tire.front.model=linear", "tire.rear.model=linear",
    "tire.front.rolling_resistance=0", "tire.rear.rolling_resistance=0",
    "driveline.diff_coupling=0", NULL};

Test(fidelity, linear_range_agrees_with_3dof_and_closed_form)
{
    struct job a, b;
    struct mmd_analysis an_a, an_b;
    double scale_ay = 0, scale_cn = 0, k_closed, wf, wr, cf, cr, m, l, aa;
    char err[256];

    run_job(&a, "bicycle3dof", "-1:1:0.5", "-1:1:0.5", MMD_METHOD_DYNAMIC, linear);
    run_job(&b, "multibody14", "-1:1:0.5", "-1:1:0.5", MMD_METHOD_DYNAMIC, linear);
    cr_assert_eq(a.stats.failed, 0);
    cr_assert_eq(b.stats.failed, 0);
    for (size_t p = 0; p < a.d.n_steer * a.d.n_beta; p++) {
        scale_ay = fmax(scale_ay, fabs(a.d.pt[p].ay_g));
        scale_cn = fmax(scale_cn, fabs(a.d.pt[p].cn));
    }
    for (size_t p = 0; p < a.d.n_steer * a.d.n_beta; p++) {
        const struct mmd_point *p3 = &a.d.pt[p], *p14 = &b.d.pt[p];
        cr_expect(fabs(p14->ay_g - p3->ay_g) <= 0.03 * fmax(fabs(p3->ay_g), 0.1 * scale_ay),
                  "AY point %zu: 14-DOF %g vs 3-DOF %g", p, p14->ay_g, p3->ay_g);
        cr_expect(fabs(p14->cn - p3->cn) <= 0.03 * fmax(fabs(p3->cn), 0.1 * scale_cn),
                  "CN point %zu: 14-DOF %g vs 3-DOF %g", p, p14->cn, p3->cn);
    }
    /* K = Wf/Cf - Wr/Cr (rad/g), axle stiffness = 2 tires. */
    m = a.run.inst[0].k.mass;
    l = a.run.inst[0].k.wheelbase;
    aa = a.run.inst[0].k.cg_to_front;
    wf = m * MMD_GRAVITY * (l - aa) / l;
    wr = m * MMD_GRAVITY * aa / l;
    cf = 2 * param(&a, "tire.front.cornering_stiffness");
    cr = 2 * param(&a, "tire.rear.cornering_stiffness");
    k_closed = (wf / cf - wr / cr) / MMD_RAD_PER_DEG;
    cr_assert_eq(mmd_analyze(&a.d, &an_a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(mmd_analyze(&b.d, &an_b, err, sizeof err), 0, "%s", err);
    cr_expect(fabs(an_a.headline.understeer_gradient_deg_per_g - k_closed) <
                  0.05 * fabs(k_closed),
              "3-DOF K %g vs closed form %g deg/g",
              an_a.headline.understeer_gradient_deg_per_g, k_closed);
    cr_expect(fabs(an_b.headline.understeer_gradient_deg_per_g - k_closed) <
                  0.05 * fabs(k_closed),
              "14-DOF K %g vs closed form %g deg/g",
              an_b.headline.understeer_gradient_deg_per_g, k_closed);
    cr_expect(fabs(an_b.headline.understeer_gradient_deg_per_g -
                   an_a.headline.understeer_gradient_deg_per_g) <
                  0.05 * fabs(an_a.headline.understeer_gradient_deg_per_g));
    mmd_analysis_free(&an_a);
    mmd_analysis_free(&an_b);
    free_job(&a);
    free_job(&b);
}

Test(fidelity, multibody14_bigcar_is_odd_and_zero_at_origin)
{
    struct job j;

    run_job(&j, "multibody14", "-4:4:2", "-3:3:1.5", MMD_METHOD_DYNAMIC, NULL);
    cr_assert_eq(j.stats.failed, 0);
    for (size_t i = 0; i < j.d.n_steer; i++)
        for (size_t k = 0; k < j.d.n_beta; k++) {
            const struct mmd_point *p = mmd_diagram_at(&j.d, i, k);
            const struct mmd_point *q =
                mmd_diagram_at(&j.d, j.d.n_steer - 1 - i, j.d.n_beta - 1 - k);
            cr_expect(fabs(p->cn + q->cn) < 2e-6, "CN %g vs %g", p->cn, q->cn);
            cr_expect(fabs(p->ay_g + q->ay_g) < 2e-6, "AY %g vs %g", p->ay_g,
                      q->ay_g);
        }
    {
        const struct mmd_point *o =
            mmd_diagram_at(&j.d, j.d.n_steer / 2, j.d.n_beta / 2);
        cr_expect(fabs(o->cn) < 1e-6 && fabs(o->ay_g) < 1e-6,
                  "origin CN %g AY %g", o->cn, o->ay_g);
    }
    free_job(&j);
}

Test(fidelity, multibody14_paper_grid_converges, .timeout = 300)
{
    struct job j;
    size_t total;

    run_job(&j, "multibody14", "-20:20:1", "-9:9:0.1", MMD_METHOD_DYNAMIC, NULL);
    total = j.d.n_steer * j.d.n_beta;
    cr_expect_eq(total, 7421);
    cr_expect_geq(j.stats.converged, (size_t)ceil(0.99 * total),
                  "%zu of %zu converged", j.stats.converged, total);
    free_job(&j);
}

Test(fidelity, steady_and_dynamic_agree_on_both_models, .timeout = 120)
{
    const char *models[] = {"bicycle3dof", "multibody14"};

    for (size_t mdl = 0; mdl < 2; mdl++) {
        struct job dyn, st;
        size_t both = 0, n;

        run_job(&dyn, models[mdl], "-20:20:5", "-9:9:1.5", MMD_METHOD_DYNAMIC, NULL);
        run_job(&st, models[mdl], "-20:20:5", "-9:9:1.5", MMD_METHOD_STEADY, NULL);
        n = dyn.d.n_steer * dyn.d.n_beta;
        for (size_t p = 0; p < n; p++) {
            if (!dyn.d.pt[p].converged || !st.d.pt[p].converged)
                continue;
            both++;
            cr_expect(fabs(dyn.d.pt[p].cn - st.d.pt[p].cn) < 1e-5,
                      "%s point %zu: CN %g dynamic vs %g steady", models[mdl],
                      p, dyn.d.pt[p].cn, st.d.pt[p].cn);
            cr_expect(fabs(dyn.d.pt[p].ay_g - st.d.pt[p].ay_g) < 1e-5,
                      "%s point %zu: AY %g dynamic vs %g steady", models[mdl],
                      p, dyn.d.pt[p].ay_g, st.d.pt[p].ay_g);
        }
        cr_expect_geq(both, n - 2, "%s: both converged at %zu of %zu",
                      models[mdl], both, n);
        free_job(&dyn);
        free_job(&st);
    }
}
