/*
 * test_analysis.c -- trim line, saturation boundaries and Table 1 metrics
 * against closed forms: the linear bicycle on the constant-speed MMD
 * manifold (docs/models.md §3.1, Big Car numbers of §4.3) and a bicycle whose axle
 * forces peak at a known slip (synth_bicycle.h).
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/analysis.h"
#include "analysis/metrics_json.h"
#include "synth_bicycle.h"
#include "json_check.h"


static void near(double got, double want, double rel, const char *what)
{
    cr_expect(fabs(got - want) <= rel * fabs(want), "%s: %.9g, expected %.9g",
              what, got, want);
}

static void analyse(const struct mmd_diagram *d, struct mmd_analysis *a)
{
    char err[256] = "";
    cr_assert_eq(mmd_analyze(d, a, err, sizeof err), 0, "%s", err);
}

/* The paper's grid density: 41 delta-lines, 181 beta-lines. */
static void linear_diagram(struct mmd_diagram *d, struct synth_car *c)
{
    *c = synth_bigcar(0);
    cr_assert_eq(synth_diagram(d, c, -10, 10, 0.5, -9, 9, 0.1), 0);
}

Test(linear, origin_metrics_match_closed_form)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    linear_diagram(&d, &c);
    struct synth_closed k = synth_closed_form(&c);
    analyse(&d, &a);

    near(a.headline.stability_index_per_g, k.stability, 1e-6, "stability");
    near(a.headline.control_per_deg, k.control_deg, 1e-6, "control");
    near(a.headline.steer_gradient_deg_per_g, k.steer_deg, 1e-6, "steer gradient");
    near(a.headline.understeer_gradient_deg_per_g, k.k_deg, 1e-6, "understeer");
    near(a.ackermann_deg_per_g, MMD_DEG_PER_RAD * 2.69 * MMD_GRAVITY / (c.v * c.v), 1e-12,
         "ackermann");
    /* docs/models.md §4 lists these (with g = 9.81): the same numbers, 1%. */
    near(a.headline.stability_index_per_g, -0.335, 0.01, "docs/models.md §4.3 dCN/dAY");
    near(a.headline.control_per_deg, 0.01191, 0.01, "docs/models.md §4.3 dCN/ddelta");
    near(a.headline.understeer_gradient_deg_per_g, 0.730, 0.01, "docs/models.md §4.3 K");
    /* The 3 x 3 patch round the origin. */
    cr_expect_eq(a.headline.fit_points, 9);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(linear, sides_agree_and_limits_mirror)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    linear_diagram(&d, &c);
    struct synth_closed k = synth_closed_form(&c);
    analyse(&d, &a);

    for (int s = 0; s < 2; s++) {
        const struct mmd_metrics *m = &a.side[s];
        near(m->stability_index_per_g, k.stability, 1e-6, "side stability");
        near(m->control_per_deg, k.control_deg, 1e-6, "side control");
        near(m->steer_gradient_deg_per_g, k.steer_deg, 1e-6, "side steer");
        cr_expect(m->fit_points >= 3 && m->fit_points < 9);
    }
    /* Rightmost point: delta = +10, beta = -9 deg. */
    double ay = (k.dayb * -9 + k.dayd * 10) / MMD_DEG_PER_RAD, cn = (k.dcnb * -9 + k.dcnd * 10) / MMD_DEG_PER_RAD;
    near(a.side[MMD_SIDE_POS].max_ay_g, ay, 1e-9, "max ay");
    near(a.side[MMD_SIDE_POS].cn_at_max_ay, cn, 1e-9, "cn at max ay");
    near(a.side[MMD_SIDE_NEG].max_ay_g, -ay, 1e-9, "min ay");
    near(a.headline.max_ay_g, ay, 1e-9, "headline max ay");
    cr_expect_eq(a.side[MMD_SIDE_POS].understeer, cn < 0);
    cr_expect_eq(a.side[MMD_SIDE_NEG].understeer, cn < 0);
    /* On the trim line AY = delta / steer gradient; the largest |delta| is 10. */
    near(a.side[MMD_SIDE_POS].max_ay_trim_g, 10 / k.steer_deg, 1e-9, "max trim ay");
    near(a.side[MMD_SIDE_NEG].max_ay_trim_g, -10 / k.steer_deg, 1e-9, "min trim ay");
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(linear, trim_line_is_the_closed_form_line)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    size_t principal = 0;
    linear_diagram(&d, &c);
    struct synth_closed k = synth_closed_form(&c);
    analyse(&d, &a);

    for (size_t n = 0; n < a.n_trim; n++) {
        const struct mmd_trim_point *t = &a.trim[n];
        cr_assert(t->principal, "a linear delta-line crosses CN = 0 once");
        principal++;
        double beta = -k.dcnd / k.dcnb * t->delta;
        cr_expect(fabs(t->beta - beta) < 1e-9, "beta %g vs %g", t->beta, beta);
        cr_expect(fabs(t->ay_g - t->delta * MMD_DEG_PER_RAD / k.steer_deg) < 1e-9);
        near(t->steer_gradient_deg_per_g, k.steer_deg, 1e-6, "trim steer");
        near(t->understeer_gradient_deg_per_g, k.k_deg, 1e-6, "trim understeer");
        near(t->stability_index_per_g, k.stability, 1e-6, "trim stability");
        near(t->control_per_deg, k.control_deg, 1e-6, "trim control");
    }
    /* Roots inside the beta range: |beta| = 0.17 |delta| < 9 deg. */
    cr_expect_eq(principal, d.n_steer);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(linear, never_saturates)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    struct mmd_bound b;
    linear_diagram(&d, &c);
    analyse(&d, &a);

    cr_assert_eq(a.n_front, d.n_beta);
    cr_assert_eq(a.n_rear, d.n_steer);
    for (size_t j = 0; j < a.n_front; j++)
        for (int s = 0; s < 2; s++)
            cr_expect(!a.front[j].side[s].reached && isnan(a.front[j].side[s].at));
    for (size_t i = 0; i < a.n_rear; i++)
        for (int s = 0; s < 2; s++)
            cr_expect(!a.rear[i].side[s].reached);
    cr_expect_eq(mmd_analysis_front_bound(&a, 0.01, MMD_SIDE_POS, &b), 1);
    cr_expect_eq(mmd_analysis_rear_bound(&a, -0.01, MMD_SIDE_NEG, &b), 1);
    cr_expect_eq(mmd_analysis_front_bound(&a, 0.5, MMD_SIDE_POS, &b), -1);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(linear, unconverged_points_are_ignored)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    linear_diagram(&d, &c);
    struct synth_closed k = synth_closed_form(&c);
    size_t i0 = d.n_steer / 2, j0 = d.n_beta / 2, lines = 0;

    /* Garbage in failed points: one in the origin patch and both points
     * around the root on the delta-line i0 + 4. */
    size_t bad[][2] = {{i0 + 1, j0 + 1}, {i0 + 4, j0 - 2}, {i0 + 4, j0 - 3}};
    for (size_t n = 0; n < 3; n++) {
        struct mmd_point *p = mmd_diagram_at(&d, bad[n][0], bad[n][1]);
        p->converged = 0;
        p->ay_g = 99;
        p->cn = -99;
    }
    analyse(&d, &a);
    cr_expect_eq(a.n_converged, a.n_points - 3);
    cr_expect_eq(a.headline.fit_points, 8);
    near(a.headline.stability_index_per_g, k.stability, 1e-6, "stability");
    near(a.headline.steer_gradient_deg_per_g, k.steer_deg, 1e-6, "steer gradient");
    for (size_t n = 0; n < a.n_trim; n++) {
        cr_expect_neq(a.trim[n].i_steer, i0 + 4, "no root across a failed point");
        lines += a.trim[n].principal;
    }
    cr_expect_eq(lines, d.n_steer - 1);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

/* ---- peaked axle forces -------------------------------------------- */

/* POS front boundary on beta-line `beta`: front force at +D_f, i.e.
 * alpha_f = -alpha*_f; this residual in ay is increasing. */
static double front_peak_residual(const struct synth_car *c, double beta,
                                  double ay)
{
    return c->m * ay - c->df - synth_force(c, 0, beta - c->b * ay / (c->v * c->v));
}

/* POS rear boundary on delta-line `delta`: alpha_r = -alpha*_r, so
 * beta = b ay/V^2 - alpha*_r and alpha_f = l ay/V^2 - alpha*_r - delta. */
static double rear_peak_residual(const struct synth_car *c, double delta,
                                 double ay)
{
    double l = c->a + c->b;
    return c->m * ay - c->dr -
           synth_force(c, 1, l * ay / (c->v * c->v) - synth_peak_slip(c, 0) - delta);
}

static double front_bound_delta(const struct synth_car *c, double beta, double *ay)
{
    *ay = synth_bisect(front_peak_residual, c, beta, -50, 50);
    return beta + c->a * *ay / (c->v * c->v) + synth_peak_slip(c, 1);
}

static double rear_bound_beta(const struct synth_car *c, double delta, double *ay)
{
    *ay = synth_bisect(rear_peak_residual, c, delta, -50, 50);
    return c->b * *ay / (c->v * c->v) - synth_peak_slip(c, 0);
}

static void peaked_diagram(struct mmd_diagram *d, struct synth_car *c)
{
    *c = synth_bigcar(1);
    cr_assert_eq(synth_diagram(d, c, -15, 15, 0.5, -12, 12, 0.25), 0);
}

/* The parabola through the three grid points round the peak misplaces the
 * vertex by O(h^2) (here a few hundredths of a degree on a 0.5 deg grid). */
#define BOUND_TOL (0.1 / MMD_DEG_PER_RAD)

Test(peaked, front_boundary_where_front_force_peaks)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    size_t reached = 0, beyond = 0;
    peaked_diagram(&d, &c);
    analyse(&d, &a);
    double dmax = d.steer[d.n_steer - 1], step = d.steer[1] - d.steer[0];
    double W = c.m * MMD_GRAVITY, l = c.a + c.b;

    for (size_t j = 0; j < a.n_front; j++) {
        double ay, beta = d.beta[j], db = front_bound_delta(&c, beta, &ay);
        const struct mmd_bound *b = &a.front[j].side[MMD_SIDE_POS];
        cr_expect_eq(a.front[j].line, beta);
        if (db < dmax - step) {
            cr_expect(b->reached, "beta %g: boundary at %g deg not found",
                      beta * MMD_DEG_PER_RAD, db * MMD_DEG_PER_RAD);
            cr_expect(fabs(b->at - db) < BOUND_TOL, "beta %g: delta %g, expected %g",
                      beta * MMD_DEG_PER_RAD, b->at * MMD_DEG_PER_RAD, db * MMD_DEG_PER_RAD);
            near(b->force, c.df, 1e-3, "peak front force");
            cr_expect(fabs(b->ay_g - ay / MMD_GRAVITY) < 0.005);
            double fr = synth_force(&c, 0, beta - c.b * ay / (c.v * c.v));
            cr_expect(fabs(b->cn - (c.a * c.df - c.b * fr) / (W * l)) < 0.002);
            reached++;
        } else if (db > dmax) {
            cr_expect(!b->reached, "beta %g: peak beyond the grid", beta * MMD_DEG_PER_RAD);
            beyond++;
        }
    }
    cr_expect(reached > 10 && beyond > 10, "reached %zu, beyond %zu", reached, beyond);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(peaked, rear_boundary_where_rear_force_peaks)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    peaked_diagram(&d, &c);
    analyse(&d, &a);

    for (size_t i = 0; i < a.n_rear; i++) {
        double ay, bb = rear_bound_beta(&c, d.steer[i], &ay);
        const struct mmd_bound *b = &a.rear[i].side[MMD_SIDE_POS];
        cr_assert(bb > d.beta[1] && bb < d.beta[d.n_beta - 2]);
        cr_expect(b->reached, "delta %g: not found", d.steer[i] * MMD_DEG_PER_RAD);
        cr_expect(fabs(b->at - bb) < BOUND_TOL, "delta %g: beta %g, expected %g",
                  d.steer[i] * MMD_DEG_PER_RAD, b->at * MMD_DEG_PER_RAD, bb * MMD_DEG_PER_RAD);
        near(b->force, c.dr, 1e-3, "peak rear force");
    }
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(peaked, lookup_interpolates_between_lines)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    struct mmd_bound b;
    double ay;
    peaked_diagram(&d, &c);
    analyse(&d, &a);

    /* Halfway between beta-lines 20 and 21 (beta about -7 deg). */
    double beta = 0.5 * (d.beta[20] + d.beta[21]);
    cr_assert_eq(mmd_analysis_front_bound(&a, beta, MMD_SIDE_POS, &b), 0);
    cr_expect(fabs(b.at - 0.5 * (a.front[20].side[1].at + a.front[21].side[1].at)) < 1e-12);
    cr_expect(fabs(b.at - front_bound_delta(&c, beta, &ay)) < BOUND_TOL);
    double delta = 0.25 * d.steer[30] + 0.75 * d.steer[31];
    cr_assert_eq(mmd_analysis_rear_bound(&a, delta, MMD_SIDE_POS, &b), 0);
    cr_expect(fabs(b.at - rear_bound_beta(&c, delta, &ay)) < BOUND_TOL);
    /* On a grid line the line's own value, even next to a line that does
     * not reach the boundary. */
    cr_assert_eq(mmd_analysis_rear_bound(&a, d.steer[7], MMD_SIDE_NEG, &b), 0);
    cr_expect_eq(b.at, a.rear[7].side[MMD_SIDE_NEG].at);
    /* (The NEG front boundary is missing on the lowest beta-lines.) */
    const int neg = MMD_SIDE_NEG;
    size_t k = 0;
    while (k + 1 < a.n_front &&
           !(!a.front[k].side[neg].reached && a.front[k + 1].side[neg].reached))
        k++;
    cr_assert(k + 1 < a.n_front, "no reached beta-line above an unreached one");
    cr_assert_eq(mmd_analysis_front_bound(&a, d.beta[k + 1], neg, &b), 0);
    cr_expect_eq(b.at, a.front[k + 1].side[neg].at);
    cr_expect_eq(mmd_analysis_front_bound(&a, d.beta[k], neg, &b), 1);
    /* Outside the grid's lines, and next to a line that never saturates. */
    cr_expect_eq(mmd_analysis_rear_bound(&a, 0.3, MMD_SIDE_POS, &b), -1);
    cr_expect_eq(mmd_analysis_front_bound(&a, NAN, MMD_SIDE_POS, &b), -1);
    size_t j = d.n_beta - 1;
    cr_assert(!a.front[j].side[MMD_SIDE_POS].reached);
    cr_expect_eq(mmd_analysis_front_bound(&a, 0.5 * (d.beta[j] + d.beta[j - 1]),
                                          MMD_SIDE_POS, &b), 1);
    cr_expect(!b.reached && isnan(b.at));
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(peaked, small_grid_never_reaches_saturation)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c = synth_bigcar(1);
    double ay;

    /* Front peaks need delta >= 3.7 deg here, rear peaks beta <= -4.2 deg. */
    cr_assert_eq(synth_diagram(&d, &c, -3, 3, 0.5, -3, 3, 0.25), 0);
    for (size_t j = 0; j < d.n_beta; j++)
        cr_assert(front_bound_delta(&c, d.beta[j], &ay) > d.steer[d.n_steer - 1]);
    for (size_t i = 0; i < d.n_steer; i++)
        cr_assert(rear_bound_beta(&c, d.steer[i], &ay) < d.beta[0]);
    analyse(&d, &a);
    for (size_t j = 0; j < a.n_front; j++)
        cr_expect(!a.front[j].side[0].reached && !a.front[j].side[1].reached);
    for (size_t i = 0; i < a.n_rear; i++)
        cr_expect(!a.rear[i].side[0].reached && !a.rear[i].side[1].reached);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(peaked, failed_neighbour_hides_the_peak)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    peaked_diagram(&d, &c);
    analyse(&d, &a);
    size_t i = 10, j = 0;
    /* The grid point of largest rear force on delta-line 10 ... */
    for (size_t m = 1; m < d.n_beta; m++)
        if (mmd_diagram_at(&d, i, m)->y[MMD_OUT_FY_REAR] >
            mmd_diagram_at(&d, i, j)->y[MMD_OUT_FY_REAR])
            j = m;
    cr_assert(a.rear[i].side[MMD_SIDE_POS].reached);
    mmd_analysis_free(&a);
    /* ... loses a neighbour: the peak can no longer be placed. */
    mmd_diagram_at(&d, i, j + 1)->converged = 0;
    analyse(&d, &a);
    cr_expect(!a.rear[i].side[MMD_SIDE_POS].reached);
    cr_expect(a.rear[i].side[MMD_SIDE_NEG].reached);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(peaked, odd_diagram_gives_mirrored_sides)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    peaked_diagram(&d, &c);
    analyse(&d, &a);
    const struct mmd_metrics *p = &a.side[MMD_SIDE_POS], *n = &a.side[MMD_SIDE_NEG];

    near(n->steer_gradient_deg_per_g, p->steer_gradient_deg_per_g, 1e-9, "steer");
    near(n->stability_index_per_g, p->stability_index_per_g, 1e-9, "stability");
    near(n->control_per_deg, p->control_per_deg, 1e-9, "control");
    near(n->max_ay_g, -p->max_ay_g, 1e-12, "max ay");
    near(n->cn_at_max_ay, -p->cn_at_max_ay, 1e-12, "cn at max ay");
    near(n->max_ay_trim_g, -p->max_ay_trim_g, 1e-12, "max trim ay");
    cr_expect_eq(n->understeer, p->understeer);
    near(a.headline.max_ay_g, p->max_ay_g, 1e-12, "headline max ay");
    for (size_t j = 0; j < a.n_front; j++) {
        const struct mmd_bound *bp = &a.front[j].side[MMD_SIDE_POS];
        const struct mmd_bound *bn = &a.front[a.n_front - 1 - j].side[MMD_SIDE_NEG];
        cr_expect_eq(bp->reached, bn->reached);
        if (bp->reached)
            cr_expect(fabs(bp->at + bn->at) < 1e-12 && fabs(bp->cn + bn->cn) < 1e-12);
    }
    /* The trim line is odd too: the same number of points per side. */
    size_t np = 0, nn = 0;
    for (size_t k = 0; k < a.n_trim; k++)
        if (a.trim[k].principal) {
            np += a.trim[k].ay_g > 1e-9;
            nn += a.trim[k].ay_g < -1e-9;
        }
    cr_expect_eq(np, nn);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

/* Axle grip mu_f, mu_r: both axles at their peaks give the largest AY,
 * (D_f + D_r)/W, with CN = (a D_f - b D_r)/(W l); on the trim line the
 * axle that saturates first caps AY. */
static void limit_case(double mu_f, double mu_r, int understeer)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c = synth_bigcar(1);
    double W = c.m * MMD_GRAVITY, l = c.a + c.b;

    c.df = mu_f * W * c.b / l;
    c.dr = mu_r * W * c.a / l;
    cr_assert_eq(synth_diagram(&d, &c, -15, 15, 0.25, -12, 12, 0.1), 0);
    analyse(&d, &a);
    const struct mmd_metrics *p = &a.side[MMD_SIDE_POS];
    near(p->max_ay_g, (c.df + c.dr) / W, 0.002, "max ay");
    cr_expect(fabs(p->cn_at_max_ay - (c.a * c.df - c.b * c.dr) / (W * l)) < 0.003,
              "cn at max ay %g", p->cn_at_max_ay);
    cr_expect_eq(p->understeer, understeer);
    cr_expect_eq(a.headline.understeer, understeer);
    /* N = 0: a Fy_f = b Fy_r; the first axle to saturate caps ay. */
    double trim = understeer ? c.df * l / c.b : c.dr * l / c.a;
    near(p->max_ay_trim_g, trim / W, 0.002, "max trim ay");
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(peaked, limit_understeer)
{
    limit_case(0.8, 0.9, 1);
}

Test(peaked, limit_oversteer)
{
    limit_case(1.0, 0.8, 0);
}

Test(analysis, refuses_a_diagram_without_converged_points)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c = synth_bigcar(0);
    char err[256] = "";

    cr_assert_eq(synth_diagram(&d, &c, -1, 1, 1, -1, 1, 1), 0);
    for (size_t k = 0; k < d.n_steer * d.n_beta; k++)
        d.pt[k].converged = 0;
    cr_expect_eq(mmd_analyze(&d, &a, err, sizeof err), -1);
    cr_expect(strstr(err, "no converged point") != NULL, "%s", err);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

/* ---- metrics.json -------------------------------------------------- */

static cJSON *read_json(const char *path)
{
    FILE *fp = fopen(path, "r");
    static char buf[1 << 21];
    size_t n;

    cr_assert(fp, "%s", path);
    n = fread(buf, 1, sizeof buf - 1, fp);
    fclose(fp);
    buf[n] = '\0';
    return cJSON_Parse(buf);
}

static double jnum(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    cr_assert(cJSON_IsNumber(v), "%s is not a number", key);
    return v->valuedouble;
}

Test(json, metrics_file_has_table1_keys)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c;
    char dir[] = "/tmp/mmd-test-json-XXXXXX", path[128], err[256] = "";
    linear_diagram(&d, &c);
    struct synth_closed k = synth_closed_form(&c);
    analyse(&d, &a);

    cr_assert(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    cr_assert_eq(mmd_analysis_write_json(&d, &a, path, err, sizeof err), 0, "%s", err);
    cJSON *root = read_json(path);
    cr_assert(root, "metrics.json does not parse");

    near(jnum(root, "steer_gradient_deg_per_g"), k.steer_deg, 1e-6, "json steer");
    near(jnum(root, "understeer_gradient_deg_per_g"), k.k_deg, 1e-6, "json K");
    near(jnum(root, "stability_index_per_g"), k.stability, 1e-6, "json stability");
    near(jnum(root, "control_per_deg"), k.control_deg, 1e-6, "json control");
    jnum(root, "max_ay_trim_g");
    jnum(root, "max_ay_g");
    jnum(root, "cn_at_max_ay");
    cr_expect(cJSON_IsString(cJSON_GetObjectItem(root, "limit_balance")));
    for (int s = 0; s < 2; s++) {
        const cJSON *side = cJSON_GetObjectItem(root, s ? "positive" : "negative");
        cr_assert(cJSON_IsObject(side));
        near(jnum(side, "stability_index_per_g"), k.stability, 1e-6, "side");
        const cJSON *t = cJSON_GetObjectItem(side, "trim_line");
        const cJSON *ay = cJSON_GetObjectItem(t, "ay_g");
        cr_assert(cJSON_IsArray(ay));
        /* 20 delta-lines on each side of 0; outward from AY = 0. */
        cr_expect_eq(cJSON_GetArraySize(ay), 20);
        double first = cJSON_GetArrayItem(ay, 0)->valuedouble;
        double last = cJSON_GetArrayItem(ay, 19)->valuedouble;
        cr_expect(fabs(first) < fabs(last) && (s ? first > 0 : first < 0));
        cr_expect_eq(cJSON_GetArraySize(cJSON_GetObjectItem(t, "control_per_deg")), 20);
    }
    const cJSON *fs = cJSON_GetObjectItem(root, "front_saturation");
    cr_assert_eq(cJSON_GetArraySize(fs), (int)d.n_beta);
    const cJSON *pos = cJSON_GetObjectItem(cJSON_GetArrayItem(fs, 0), "positive");
    cr_expect(cJSON_IsFalse(cJSON_GetObjectItem(pos, "reached")));
    cr_expect_eq(cJSON_GetArraySize(cJSON_GetObjectItem(root, "rear_saturation")),
                 (int)d.n_steer);
    cJSON_Delete(root);
    json_check_dir(dir);
    unlink(path);
    rmdir(dir);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(json, unknown_values_are_null)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct synth_car c = synth_bigcar(0);
    char dir[] = "/tmp/mmd-test-json-XXXXXX", path[128], err[256] = "";

    /* Only AY < 0 points: beta > 0 and delta <= 0, no trim line. */
    cr_assert_eq(synth_diagram(&d, &c, -2, 0, 1, 1, 3, 1), 0);
    analyse(&d, &a);
    cr_assert(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    cr_assert_eq(mmd_analysis_write_json(&d, &a, path, err, sizeof err), 0, "%s", err);
    cJSON *root = read_json(path);
    cr_assert(root);
    const cJSON *pos = cJSON_GetObjectItem(root, "positive");
    cr_expect(cJSON_IsNull(cJSON_GetObjectItem(pos, "max_ay_g")));
    cr_expect(cJSON_IsNull(cJSON_GetObjectItem(pos, "limit_balance")));
    cr_expect(cJSON_IsNull(cJSON_GetObjectItem(root, "max_ay_trim_g")));
    cr_expect(cJSON_IsNumber(cJSON_GetObjectItem(cJSON_GetObjectItem(root, "negative"),
                                                 "max_ay_g")));
    cJSON_Delete(root);
    json_check_dir(dir);
    unlink(path);
    rmdir(dir);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}
