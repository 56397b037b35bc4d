/*
 * test_dedicated.c -- the analysis values from dedicated steady solves
 * (dedicated.h: origin.c, trim.c, boundary.c), against closed forms and
 * independent computations:
 *   - the linear bicycle (tests/plugins/good.c) at 40, 70, 100, 130 km/h:
 *     the metrics at AY -> 0 equal the closed form to 1e-4, from a grid
 *     of the paper's steps;
 *   - the Big Car (bicycle3dof): the same values from the paper's steps,
 *     a 20x finer grid and a 2 deg grid, and the fine grid's own plane
 *     fit (the old grid method, exact in the limit) agrees;
 *   - a rear boundary against a dense scan of steady solves along its
 *     delta-line, inside the grid and past it; the linear bicycle's axle
 *     forces grow to the limit on every line: "not reached";
 *   - the largest trim AY against dense scans of CN = 0 across the
 *     delta-lines near the fold;
 *   - LKY = 1.3 on the front: K of both models moves as the steady
 *     bicycle's linearisation, written here, predicts.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/analysis.h"
#include "analysis/boundary.h"
#include "analysis/dedicated.h"
#include "job.h"
#include "analysis/metrics_json.h"
#include "synth_bicycle.h"
#include "json_check.h"

#define GOOD BUILD_DIR "/tests/plugins/good.so"
#define BIKE BUILD_DIR "/plugins/bicycle3dof.so"

/* A steady-method diagram of model at kph on road-wheel steer and beta
 * ranges (deg FROM:TO:STEP), analysed, with or without the dedicated
 * solves. */
static void run_at(struct job *j, struct mmd_analysis *a, const char *model,
                   const char *kph, const char *steer, const char *beta,
                   int dedicated)
{
    struct mmd_run_options o;
    char err[256] = "";

    mmd_run_options_init(&o);
    o.model = model;
    o.speed = kph;
    o.steer = steer;
    o.beta = beta;
    o.jobs = "1";
    o.quiet = 1;
    cr_assert_eq(mmd_run_prepare(&j->run, &o), MMD_EXIT_OK);
    cr_assert_eq(mmd_run_alloc_diagram(&j->run, &j->d), 0);
    cr_assert_eq(mmd_diagram_alloc_states(&j->d, j->run.inst[0].nx), 0);
    cr_assert_eq(mmd_run_sweep(&j->run, MMD_METHOD_STEADY, &j->d, &j->stats),
                 MMD_EXIT_OK);
    cr_assert_eq(mmd_analyze(&j->d, a, err, sizeof err), 0, "%s", err);
    if (dedicated)
        cr_assert_eq(mmd_dedicated_apply(&j->run.inst[0], &j->run.solver,
                                         &j->d, a, err, sizeof err), 0,
                     "%s", err);
}

static void done(struct job *j, struct mmd_analysis *a)
{
    mmd_analysis_free(a);
    free_job(j);
}

static void near(double got, double want, double rel, const char *what,
                 double kph)
{
    cr_expect(fabs(got - want) <= rel * fabs(want),
              "%s at %g km/h: %.9g, expected %.9g (rel %.2e)", what, kph, got,
              want, fabs(got - want) / fabs(want));
}

Test(origin, linear_bicycle_closed_form_at_four_speeds, .timeout = 60)
{
    static const char *const kph[] = {"40", "70", "100", "130"};

    for (int s = 0; s < 4; s++) {
        struct job j;
        struct mmd_analysis a;
        double v = atof(kph[s]) / 3.6;
        /* good.c's defaults */
        struct synth_car c = {.m = 1707, .a = 1.014, .b = 2.69 - 1.014,
                              .cf = 158690, .cr = 119089, .v = v};
        struct synth_closed k = synth_closed_form(&c);

        /* the paper's steps: 1 deg road wheel, 0.1 deg sideslip */
        run_at(&j, &a, GOOD, kph[s], "-2:2:1", "-0.3:0.3:0.1", 1);
        cr_assert(a.dedicated && a.dedicated->origin.ok, "%s",
                  a.dedicated ? a.dedicated->origin.status : "none");
        const struct mmd_slopes *l = &a.dedicated->origin.lin;
        near(l->ay_g[MMD_P_BETA], k.dayb, 1e-4, "dAY/dbeta", v * 3.6);
        near(l->ay_g[MMD_P_STEER], k.dayd, 1e-4, "dAY/ddelta", v * 3.6);
        near(l->cn[MMD_P_BETA], k.dcnb, 1e-4, "dCN/dbeta", v * 3.6);
        near(l->cn[MMD_P_STEER], k.dcnd, 1e-4, "dCN/ddelta", v * 3.6);
        for (int p = 0; p < 3; p++) {
            const struct mmd_metrics *m =
                p == 2 ? &a.headline : &a.side[p];
            near(m->stability_index_per_g, k.stability, 1e-4, "stability",
                 v * 3.6);
            near(m->control_per_deg, k.control_deg, 1e-4, "control", v * 3.6);
            near(m->steer_gradient_deg_per_g, k.steer_deg, 1e-4,
                 "steer gradient", v * 3.6);
            near(m->understeer_gradient_deg_per_g, k.k_deg, 1e-4,
                 "understeer gradient", v * 3.6);
        }
        /* the cross-check by central differences of solves */
        cr_expect_lt(a.dedicated->origin.crosscheck_rel, 1e-4);
        done(&j, &a);
    }
}

/* The four origin metrics of a's headline. */
static void metrics_of(const struct mmd_analysis *a, double m[4])
{
    m[0] = a->headline.steer_gradient_deg_per_g;
    m[1] = a->headline.understeer_gradient_deg_per_g;
    m[2] = a->headline.stability_index_per_g;
    m[3] = a->headline.control_per_deg;
}

Test(origin, big_car_metrics_do_not_depend_on_the_grid, .timeout = 60)
{
    static const char *const names[4] = {"steer gradient", "understeer gradient",
                                         "stability index", "control"};
    /* paper steps round the origin, 20x finer, and 2 deg */
    static const char *const grids[3][2] = {{"-2:2:1", "-0.3:0.3:0.1"},
                                            {"-0.1:0.1:0.05", "-0.015:0.015:0.005"},
                                            {"-4:4:2", "-4:4:2"}};
    double m[3][4], fit[4];

    for (int g = 0; g < 3; g++) {
        struct job j;
        struct mmd_analysis a;
        run_at(&j, &a, BIKE, "70", grids[g][0], grids[g][1], 0);
        if (g == 1)
            metrics_of(&a, fit);   /* the fine grid's own plane fit */
        char err[256] = "";
        cr_assert_eq(mmd_dedicated_apply(&j.run.inst[0], &j.run.solver, &j.d,
                                         &a, err, sizeof err), 0, "%s", err);
        metrics_of(&a, m[g]);
        /* the linearisation against its cross-check by solves at +-h */
        cr_expect_lt(a.dedicated->origin.crosscheck_rel, 1e-4);
        done(&j, &a);
    }
    for (int k = 0; k < 4; k++) {
        near(m[0][k], m[1][k], 1e-3, names[k], 70);
        near(m[2][k], m[1][k], 1e-3, names[k], 70);
        /* an independent computation: differences over 0.05 deg steps */
        near(fit[k], m[1][k], 1e-3, names[k], 70);
    }
}

/* The peak of fy_rear (side sign s) along one delta-line by a dense scan
 * of steady solves: the parabola through the largest sample and its
 * neighbours.  Returns the beta of the peak, rad. */
static double scan_rear_peak(const char *steer, const char *beta, double s)
{
    struct job j;
    struct mmd_analysis a;
    size_t best = 0;

    run_at(&j, &a, BIKE, "70", steer, beta, 0);
    int fr = mmd_diagram_output(&j.d, "fy_rear");
    for (size_t i = 0; i < j.d.n_beta; i++) {
        const struct mmd_point *p = mmd_diagram_at(&j.d, 0, i);
        cr_assert(p->converged, "scan point %zu did not converge", i);
        if (s * p->y[fr] > s * mmd_diagram_at(&j.d, 0, best)->y[fr])
            best = i;
    }
    cr_assert(best > 0 && best + 1 < j.d.n_beta, "the scan misses the peak");
    double x[3], f[3];
    for (int k = 0; k < 3; k++) {
        x[k] = j.d.beta[best - 1 + k];
        f[k] = mmd_diagram_at(&j.d, 0, best - 1 + k)->y[fr];
    }
    double num = (x[1] - x[0]) * (x[1] - x[0]) * (f[1] - f[2]) -
                 (x[1] - x[2]) * (x[1] - x[2]) * (f[1] - f[0]);
    double den = (x[1] - x[0]) * (f[1] - f[2]) - (x[1] - x[2]) * (f[1] - f[0]);
    done(&j, &a);
    return x[1] - 0.5 * num / den;
}

Test(boundary, rear_peak_matches_a_dense_scan_inside_and_past_the_grid,
     .timeout = 60)
{
    /* On the delta = -8 deg line the rear axle's leftward force peaks near
     * beta = -8.7 deg (the POS rear boundary). */
    double scan = scan_rear_peak("-8:-8:1", "-9.2:-8.2:0.01", 1.0);
    struct job j;
    struct mmd_analysis a;

    for (int g = 0; g < 2; g++) {
        /* a 1 deg grid that holds the peak, then one that ends short of
         * it (the boundary is followed past the grid) */
        run_at(&j, &a, BIKE, "70", "-10:-6:2", g == 0 ? "-10:10:1" : "-6:6:1", 1);
        size_t i = 1;   /* the -8 deg line */
        cr_assert_float_eq(j.d.steer[i], -8 * MMD_RAD_PER_DEG, 1e-12);
        const struct mmd_bound *b = &a.rear[i].side[MMD_SIDE_POS];
        cr_assert_eq(a.dedicated->how_rear[i][MMD_SIDE_POS], MMD_BOUND_SOLVED,
                     "%s", mmd_bound_how_name(a.dedicated->how_rear[i][MMD_SIDE_POS]));
        cr_expect(fabs(b->at - scan) < 2e-3 * MMD_RAD_PER_DEG,
                  "grid %d: boundary at %.5f deg, dense scan %.5f deg", g,
                  b->at / MMD_RAD_PER_DEG, scan / MMD_RAD_PER_DEG);
        if (g == 1)
            cr_expect_lt(b->at, j.d.beta[0], "not past the grid");
        done(&j, &a);
    }
}

Test(boundary, linear_axles_are_not_saturated_up_to_the_limit, .timeout = 60)
{
    struct job j;
    struct mmd_analysis a;
    char dir[] = "/tmp/mmd-dedicated-XXXXXX", path[256], err[256] = "";

    run_at(&j, &a, GOOD, "70", "-4:4:2", "-4:4:2", 1);
    /* metrics.json says how: every boundary "force_grows_to_limit" */
    cr_assert(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    cr_assert_eq(mmd_analysis_write_json(&j.d, &a, path, err, sizeof err), 0,
                 "%s", err);
    FILE *f = fopen(path, "r");
    cr_assert(f);
    static char text[1 << 20];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    cJSON *root = cJSON_Parse(text);
    cr_assert(root);
    cr_expect(cJSON_IsObject(cJSON_GetObjectItem(root, "methods")));
    cJSON *rear = cJSON_GetObjectItem(root, "rear_saturation"), *e;
    int n = 0;
    cJSON_ArrayForEach(e, rear)
    {
        cJSON *how = cJSON_GetObjectItem(cJSON_GetObjectItem(e, "positive"), "how");
        cr_expect(cJSON_IsString(how) &&
                  strcmp(how->valuestring, "force_grows_to_limit") == 0);
        n++;
    }
    cr_expect_eq(n, (int)a.n_rear);
    cJSON_Delete(root);
    json_check_dir(dir);
    remove(path);
    rmdir(dir);
    for (int s = 0; s < 2; s++) {
        for (size_t i = 0; i < a.n_rear; i++) {
            cr_expect(!a.rear[i].side[s].reached);
            cr_expect_eq(a.dedicated->how_rear[i][s], MMD_BOUND_AT_LIMIT,
                         "rear line %zu side %d: %s", i, s,
                         mmd_bound_how_name(a.dedicated->how_rear[i][s]));
        }
        for (size_t k = 0; k < a.n_front; k++) {
            cr_expect(!a.front[k].side[s].reached);
            cr_expect_eq(a.dedicated->how_front[k][s], MMD_BOUND_AT_LIMIT);
        }
    }
    done(&j, &a);
}

Test(trim, largest_trim_ay_is_the_fold_of_dense_scans, .timeout = 60)
{
    struct job j;
    struct mmd_analysis a;
    char steer[64], beta[64];

    run_at(&j, &a, BIKE, "70", "-4:4:2", "-2:2:1", 1);
    const struct mmd_trim_side *t = &a.dedicated->trim.side[MMD_SIDE_POS];
    cr_assert(t->max_found, "%s", t->status);
    double ay_max = t->max_ay_g, d0 = t->max_delta / MMD_RAD_PER_DEG, b0 = t->max_beta / MMD_RAD_PER_DEG;
    /* the mirror side */
    cr_expect(fabs(a.dedicated->trim.side[MMD_SIDE_NEG].max_ay_g + ay_max) < 1e-6);
    /* every level is a trim point: CN = 0 at AY = the level */
    for (size_t k = 0; k < t->n; k++)
        cr_expect(fabs(t->lv[k].ay_g - MMD_TRIM_LEVEL_G * (double)(k + 1)) < 1e-8);
    done(&j, &a);

    /* Independent: CN = 0 roots on delta-lines 0.05 deg apart round the
     * fold, beta sampled every 0.01 deg; the largest root's AY. */
    snprintf(steer, sizeof steer, "%.4f:%.4f:0.05", d0 - 0.5, d0 + 0.5);
    snprintf(beta, sizeof beta, "%.4f:%.4f:0.01", b0 - 0.3, b0 + 0.3);
    run_at(&j, &a, BIKE, "70", steer, beta, 0);
    double scan = -1;
    for (size_t i = 0; i < j.d.n_steer; i++)
        for (size_t k = 0; k + 1 < j.d.n_beta; k++) {
            const struct mmd_point *p = mmd_diagram_at(&j.d, i, k);
            const struct mmd_point *q = mmd_diagram_at(&j.d, i, k + 1);
            if (!p->converged || !q->converged || (p->cn >= 0) == (q->cn >= 0))
                continue;
            double u = p->cn / (p->cn - q->cn);
            scan = fmax(scan, p->ay_g + u * (q->ay_g - p->ay_g));
        }
    done(&j, &a);
    cr_expect(fabs(scan - ay_max) < 1e-4, "fold %.6f g, dense scans %.6f g",
              ay_max, scan);
    cr_expect(scan <= ay_max + 1e-6, "a scan went past the fold: %.6f > %.6f",
              scan, ay_max);
}

/* ---- LKY on the front moves K as the bicycle's linearisation says ---- */

#include "tire.h"
#include "vehicle.h"

/* The headline K (deg/g) of model on the Big Car, with sets, from the
 * dedicated origin solve on a small steady grid. */
static double k_of(const char *model, const char *const *sets)
{
    struct job j;
    struct mmd_analysis a;
    char err[256] = "";
    double k;

    run_job_with(&j, model, "vehicles/bigcar.ini", "-1:1:1", "-0.5:0.5:0.5",
                 "1", MMD_METHOD_STEADY, sets);
    cr_assert_eq(mmd_analyze(&j.d, &a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(mmd_diagram_alloc_states(&j.d, j.run.inst[0].nx), 0);
    cr_assert_eq(mmd_dedicated_apply(&j.run.inst[0], &j.run.solver, &j.d, &a,
                                     err, sizeof err), 0, "%s", err);
    cr_assert(a.dedicated && a.dedicated->origin.ok);
    k = a.headline.understeer_gradient_deg_per_g;
    done(&j, &a);
    return k;
}

/* One Sedan tire (the Big Car's default) with LKY times lky. */
static void sedan(struct tire_params *t, double lky)
{
    char err[1400];

    memset(t, 0, sizeof *t);
    t->model = TIRE_MF;
    t->vertical_stiffness = 220000;
    t->mu_scale = 1;
    t->pure_slip_only = 1;
    t->scale = (struct tire_scale){lky, 1, 1, 1, 1, 1, 1, 1, 1};
    snprintf(t->file, sizeof t->file, "vehicles/tires/Sedan_Pac02Tire.tir");
    cr_assert_eq(tire_setup(t, err, sizeof err, NULL, NULL), 0, "%s", err);
}

/* An axle of two Sedan tires (left and right, mirrored) at static load
 * fz each, linearised at alpha = 0, AY = 0: Fy_axle = -c alpha + g ay,
 * with c the summed slopes and g the first-order effect of the lateral
 * load transfer (lambda N per m/s2 onto the right tire in a left turn)
 * on the file's offsets, which no longer cancel between the sides.  By
 * central differences of the tire module (checked against MFeval in
 * test_tire). */
static void axle_lin(double fz, double lambda, double lky, double *c,
                     double *g)
{
    struct tire_params t;
    double h = 1e-6, hz = 1e-2;

    sedan(&t, lky);
    *c = 0;
    for (int side = -1; side <= 1; side += 2)
        *c += -(tire_fy_pure(&t, side, fz, h, 0) -
                tire_fy_pure(&t, side, fz, -h, 0)) / (2 * h);
    *g = lambda *
         ((tire_fy_pure(&t, TIRE_RIGHT, fz + hz, 0, 0) -
           tire_fy_pure(&t, TIRE_RIGHT, fz - hz, 0, 0)) -
          (tire_fy_pure(&t, TIRE_LEFT, fz + hz, 0, 0) -
           tire_fy_pure(&t, TIRE_LEFT, fz - hz, 0, 0))) / (2 * hz);
}

/* The steady bicycle's K, deg/g: delta = L ay/V^2 - alpha_f + alpha_r,
 * the axle forces m ay b/L and m ay a/L from the two balances. */
static double k_bicycle(double lky_front)
{
    struct vehicle_params p;
    struct vehicle_derived d;
    char err[256] = "";
    struct tire_params t;
    double cf, gf, cr, gr, m, L, n_d, k0, k, v = 70 / MMD_KPH_PER_MPS;

    cr_assert_eq(param_defaults(vehicle_param_table(VEHICLE_USER_3DOF), &p,
                                err, sizeof err), 0, "%s", err);
    cr_assert_eq(vehicle_derive(&p, &d, err, sizeof err), 0, "%s", err);
    m = d.mass;
    L = d.a + d.b;
    axle_lin(d.fz_static[0], d.load_transfer[0], lky_front, &cf, &gf);
    axle_lin(d.fz_static[1], d.load_transfer[1], 1.0, &cr, &gr);
    sedan(&t, lky_front);
    /* The front tires' offsets at alpha = 0 (equal and opposite) turn
     * with the steer: their body-x parts, at +-T/2, make a yaw moment
     * n_d delta, n_d = T Fy_left(0). */
    n_d = p.track_front * tire_fy_pure(&t, TIRE_LEFT, d.fz_static[0], 0, 0);
    k0 = (m * d.b / L - gf) / cf - (m * d.a / L - gr) / cr;
    /* a Fy_f - b Fy_r + n_d delta = 0 with Fy_f + Fy_r = m ay gives
     * delta (1 + n_d/L (1/cf + 1/cr)) = ay (L/V^2 + k0) */
    k = (L / (v * v) + k0) / (1 + n_d / L * (1 / cf + 1 / cr)) -
        L / (v * v);
    return k * MMD_GRAVITY * MMD_DEG_PER_RAD;
}

Test(origin, front_lky_moves_k_as_the_bicycle_linearisation_predicts,
     .timeout = 120)
{
    /* Without rolling resistance and with an open differential, the
     * models at AY -> 0 are the steady bicycle of k_bicycle(); the
     * vehicle's load transfer comes from vehicle_derive (test_vehicle
     * checks it against docs/models.md §4). */
    static const char *const base[] = {
        "tire.front.rolling_resistance=0", "tire.rear.rolling_resistance=0",
        "driveline.diff_coupling=0", NULL};
    static const char *const scaled[] = {
        "tire.front.rolling_resistance=0", "tire.rear.rolling_resistance=0",
        "driveline.diff_coupling=0", "tire.front.scale.lky=1.3", NULL};
    static const char *const models[] = {"bicycle3dof", "multibody14"};
    double k_pred = k_bicycle(1.0), k13_pred = k_bicycle(1.3);

    for (int i = 0; i < 2; i++) {
        char path[256];
        double k1, k13;

        snprintf(path, sizeof path, BUILD_DIR "/plugins/%s.so", models[i]);
        k1 = k_of(path, base);
        k13 = k_of(path, scaled);
        cr_expect(fabs((k13 - k1) - (k13_pred - k_pred)) < 1e-4,
                  "%s: K %.9g -> %.9g deg/g moved %.9g, predicted %.9g "
                  "(%.9g -> %.9g)", models[i], k1, k13, k13 - k1,
                  k13_pred - k_pred, k_pred, k13_pred);
        if (i == 0) /* the 3-DOF is that bicycle, not only its move */
            cr_expect(fabs(k1 - k_pred) < 1e-4 && fabs(k13 - k13_pred) < 1e-4,
                      "bicycle3dof: K %.9g, %.9g; predicted %.9g, %.9g", k1,
                      k13, k_pred, k13_pred);
        cr_log_info("%s: K %.9g -> %.9g deg/g moved %.9g, predicted %.9g "
                  "(%.9g -> %.9g)", models[i], k1, k13, k13 - k1,
                  k13_pred - k_pred, k_pred, k13_pred);
    }
}

#define MB14 BUILD_DIR "/plugins/multibody14.so"

/* The largest AY of each side from a coarse and a fine grid: the same
 * point of the model within 1e-4 g, located, and never below the largest
 * trim AY (the trim line is a curve of the reachable set). */
Test(maxay, same_from_a_coarse_and_a_fine_grid_and_not_below_trim,
     .timeout = 120)
{
    static const char *const models[2] = {BIKE, MB14};
    static const char *const grids[2][2] = {{"-5:5:1", "-5:5:0.5"},
                                            {"-10:10:0.5", "-12:12:0.25"}};

    for (int m = 0; m < 2; m++) {
        double ay[2][2];
        for (int g = 0; g < 2; g++) {
            struct job j;
            struct mmd_analysis a;
            run_at(&j, &a, models[m], "70", grids[g][0], grids[g][1], 1);
            for (int s = 0; s < 2; s++) {
                const struct mmd_maxay_side *o = &a.dedicated->maxay.side[s];
                const struct mmd_trim_side *t = &a.dedicated->trim.side[s];
                double sigma = s == MMD_SIDE_POS ? 1.0 : -1.0;
                cr_assert(o->found, "%s grid %d side %d: %s", models[m], g, s,
                          o->how);
                cr_assert(t->max_found, "%s", t->status);
                cr_expect_geq(sigma * o->ay_g, sigma * t->max_ay_g,
                              "%s grid %d side %d: max AY %.9f below trim %.9f",
                              models[m], g, s, o->ay_g, t->max_ay_g);
                /* what metrics.json's side and headline say */
                cr_expect_eq(a.side[s].max_ay_g, o->ay_g);
                ay[g][s] = o->ay_g;
            }
            cr_expect_eq(a.headline.max_ay_g,
                         (ay[g][MMD_SIDE_POS] - ay[g][MMD_SIDE_NEG]) / 2);
            done(&j, &a);
        }
        for (int s = 0; s < 2; s++)
            cr_expect(fabs(ay[0][s] - ay[1][s]) < 1e-4,
                      "%s side %d: coarse %.9f g, fine %.9f g", models[m], s,
                      ay[0][s], ay[1][s]);
    }
}

/* Independent: steady solves on a dense patch round the located maximum
 * (0.02 deg apart): none lies above it, and the best is within 1e-4 g. */
Test(maxay, no_point_of_a_dense_patch_lies_beyond_it, .timeout = 120)
{
    struct job j;
    struct mmd_analysis a;
    char steer[64], beta[64];

    run_at(&j, &a, BIKE, "70", "-4:4:2", "-4:4:1", 1);
    const struct mmd_maxay_side *o = &a.dedicated->maxay.side[MMD_SIDE_POS];
    cr_assert(o->found, "%s", o->how);
    double ay = o->ay_g, d0 = o->delta / MMD_RAD_PER_DEG,
           b0 = o->beta / MMD_RAD_PER_DEG;
    done(&j, &a);
    snprintf(steer, sizeof steer, "%.4f:%.4f:0.02", d0 - 0.2, d0 + 0.2);
    snprintf(beta, sizeof beta, "%.4f:%.4f:0.02", b0 - 0.2, b0 + 0.2);
    run_at(&j, &a, BIKE, "70", steer, beta, 0);
    double scan = -1;
    for (size_t k = 0; k < j.d.n_steer * j.d.n_beta; k++)
        if (j.d.pt[k].converged)
            scan = fmax(scan, j.d.pt[k].ay_g);
    done(&j, &a);
    cr_expect(scan <= ay + 1e-9, "a scan point beyond the maximum: %.9f > %.9f",
              scan, ay);
    cr_expect(ay - scan < 1e-4, "maximum %.9f g, dense patch %.9f g", ay, scan);
}

/* Linear tires: AY grows with steer and sideslip up to the limit, so
 * there is no maximum within it: at_limit, and the grid's value stays. */
Test(maxay, linear_tires_have_none_within_the_limits, .timeout = 60)
{
    struct job j;
    struct mmd_analysis a;
    char err[256] = "";

    run_at(&j, &a, GOOD, "70", "-4:4:2", "-4:4:2", 0);
    double grid[2] = {a.side[0].max_ay_g, a.side[1].max_ay_g};
    cr_assert_eq(mmd_dedicated_apply(&j.run.inst[0], &j.run.solver, &j.d, &a,
                                     err, sizeof err), 0, "%s", err);
    for (int s = 0; s < 2; s++) {
        const struct mmd_maxay_side *o = &a.dedicated->maxay.side[s];
        double lim = MMD_BOUND_LIMIT_DEG * MMD_RAD_PER_DEG;
        cr_expect(o->found && o->at_limit, "side %d: %s", s, o->how);
        cr_expect(fabs(fabs(o->delta) - lim) < 1e-12 ||
                      fabs(fabs(o->beta) - lim) < 1e-12,
                  "side %d: at %.4f, %.4f deg", s, o->delta / MMD_RAD_PER_DEG,
                  o->beta / MMD_RAD_PER_DEG);
        cr_expect(fabs(o->ay_g) > fabs(grid[s]));
        cr_expect_eq(a.side[s].max_ay_g, grid[s]);
    }
    done(&j, &a);
}
