/*
 * test_optimize.c -- `mmd optimize` against answers written here:
 *   - the linear-tire car (bicycle3dof, linear tires, no rolling
 *     resistance, open differential: at AY -> 0 the linear bicycle): the
 *     CG position for a target understeer gradient is the closed form
 *     a = (m/Cf - K) / ((m/L)(1/Cf + 1/Cr)) of K = (m/L)(b/Cf - a/Cr),
 *     recovered within 1e-4 m from three starts (BOBYQA), and by SLSQP;
 *   - a constraint that binds (stability index <= a bound the target's
 *     CG does not meet): at the optimum it is satisfied within its
 *     tolerance and on its bound, and the CG is where the linear
 *     bicycle's stability index equals the bound (COBYLA and SLSQP);
 *   - a model that crashes in every evaluation: each row of history.csv
 *     says so (status, message), its objective is empty, never a number,
 *     and the run exits 4;
 *   - --resume: an optimisation cut short and resumed ends where an
 *     uninterrupted one does, reusing the evaluations it had;
 *   - the shipped example converges (NLopt's tolerance reached) within
 *     200 evaluations onto its targets, its constraint satisfied;
 *   - the file's errors: file:line with a suggestion.
 */
#include <criterion/criterion.h>

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

TestSuite(optimize, .init = cli_setup, .fini = cli_teardown);

static char out[16384];

/* The inputs of the linear car, set here (not the model's defaults). */
#define M_S 1527.0
#define M_UF 100.0
#define M_UR 80.0
#define L 2.69
#define CF1 79345.0 /* N/rad per tire */
#define CR1 59545.0
#define G 9.80665
#define KPH 100.0

static const char lin_scenario[] =
    "[scenario]\nname = lin\nmodel = bicycle3dof\nspeed_kph = 100\n"
    "[vehicle]\nsprung_mass = 1527\nunsprung_mass_front = 100\n"
    "unsprung_mass_rear = 80\nwheelbase = 2.69\n"
    "[tire.front]\nmodel = linear\nrolling_resistance = 0\n"
    "cornering_stiffness = 79345\n"
    "[tire.rear]\nmodel = linear\nrolling_resistance = 0\n"
    "cornering_stiffness = 59545\n"
    "[driveline]\ndiff_coupling = 0\n";

/* The linear bicycle: K (deg/g) of CG position a, and its inverse. */
static double k_of_a(double a)
{
    double m = M_S + M_UF + M_UR, cf = 2 * CF1, cr = 2 * CR1, b = L - a;
    return (m / L) * (b / cf - a / cr) * G * 180.0 / M_PI;
}

static double a_of_k(double k_deg_per_g)
{
    double m = M_S + M_UF + M_UR, cf = 2 * CF1, cr = 2 * CR1;
    double k = k_deg_per_g * M_PI / 180.0 / G; /* rad per m/s^2 */
    return (m / cf - k) / ((m / L) * (1 / cf + 1 / cr));
}

/* Stability index of the linear bicycle, dCN/dAY at constant delta
 * (1/g), from its steady equations at delta = 0 with beta held by the
 * tether (CN = N/(W L), N the tires' yaw moment about the CG). */
static double si_of_a(double a)
{
    double m = M_S + M_UF + M_UR, cf = 2 * CF1, cr = 2 * CR1, b = L - a;
    double v = KPH / 3.6, w = m * G;
    /* steady, delta = 0, beta held: r = ay / V; alpha_f = -beta - a r/V,
     * alpha_r = -beta + b r/V; m ay = Cf alpha_f + Cr alpha_r */
    double ay_per_beta = -(cf + cr) / (m + (a * cf - b * cr) / (v * v));
    double r_per_beta = ay_per_beta / v;
    double fyf = cf * (-1 - a * r_per_beta / v);
    double fyr = cr * (-1 + b * r_per_beta / v);
    double cn_per_beta = (a * fyf - b * fyr) / (w * L);
    return cn_per_beta / (ay_per_beta / G);
}

static cJSON *json_at(const char *rel)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", cli_dir, rel);
    char *text = cli_slurp(path, NULL);
    cr_assert_not_null(text, "%s", path);
    cJSON *j = cJSON_Parse(text);
    free(text);
    cr_assert_not_null(j, "%s: not JSON", path);
    return j;
}

static double opt_var(const cJSON *j, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(j, "optimum"), "variables"),
        key);
    cr_assert(cJSON_IsNumber(v), "optimum.variables.%s", key);
    return v->valuedouble;
}

static double opt_metric(const cJSON *j, const char *key)
{
    const cJSON *p = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(j, "optimum"), "operating_points"), 0);
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(p, "metrics"), key);
    cr_assert(cJSON_IsNumber(v), "optimum metric %s", key);
    return v->valuedouble;
}

static void write_opt(const char *name, const char *method,
                      const char *start, const char *extra)
{
    char text[2048];
    snprintf(text, sizeof text,
             "[optimize]\nscenario = lin.ini\nspeed_kph = 100\n%s"
             "max_evaluations = 150\nxtol_rel = 1e-8\n"
             "[variables]\nvehicle.cg_to_front_axle = 0.8:1.8\n"
             "[start]\nvehicle.cg_to_front_axle = %s\n"
             "[target]\nK = 0.5\n%s",
             method, start, extra);
    cli_write_text(name, text);
}

Test(optimize, cg_for_a_target_k_is_the_closed_form_from_three_starts,
     .timeout = 120)
{
    static const char *const starts[] = {"0.85", "1.3", "1.75"};
    double want = a_of_k(0.5);

    /* the closed form is this model's K at AY -> 0 (its inverse too) */
    cr_assert(fabs(k_of_a(want) - 0.5) < 1e-12);
    cli_write_text("lin.ini", lin_scenario);
    for (int s = 0; s < 3; s++) {
        char cmd[256], dir[32];
        write_opt("o.ini", "", starts[s], "");
        snprintf(dir, sizeof dir, "b%d", s);
        snprintf(cmd, sizeof cmd, "optimize o.ini -o %s -q -j 2 "
                 "--no-diagrams --no-plot", dir);
        cr_assert_eq(cli_run(cmd, out, sizeof out), 0, "%s", out);
        snprintf(cmd, sizeof cmd, "%s/optimum.json", dir);
        cJSON *j = json_at(cmd);
        double a = opt_var(j, "vehicle.cg_to_front_axle");
        cr_expect(fabs(a - want) <= 1e-4, "start %s: a = %.9f m, closed form "
                  "%.9f m (%.2e)", starts[s], a, want, a - want);
        cr_expect_str_eq(cJSON_GetObjectItemCaseSensitive(j, "method")
                             ->valuestring, "bobyqa");
        cJSON_Delete(j);
    }
    /* the gradient method, with its forward differences */
    write_opt("g.ini", "method = slsqp\n", "1.3", "");
    cr_assert_eq(cli_run("optimize g.ini -o g -q -j 2 --no-diagrams "
                         "--no-plot", out, sizeof out), 0, "%s", out);
    cJSON *j = json_at("g/optimum.json");
    double a = opt_var(j, "vehicle.cg_to_front_axle");
    cr_expect(fabs(a - want) <= 1e-4, "slsqp: a = %.9f m, closed form %.9f m",
              a, want);
    cJSON_Delete(j);
    snprintf(out, sizeof out, "%s/g/history.csv", cli_dir);
    char *h = cli_slurp(out, NULL);
    cr_assert_not_null(h);
    cr_expect(strstr(h, ",gradient,"), "slsqp's history has no gradient "
              "point");
    free(h);
}

Test(optimize, an_active_constraint_holds_within_its_tolerance,
     .timeout = 120)
{
    static const char *const methods[] = {"cobyla", "slsqp"};
    double a_free = a_of_k(0.5), bound = -0.18, tol = 1e-6;

    /* the target's CG misses the bound: the constraint binds */
    cr_assert_gt(si_of_a(a_free), bound);
    /* where it binds: si_of_a(a) = bound, by bisection on the closed form
     * (SI falls as the CG moves forward, a smaller) */
    double lo = 0.8, hi = a_free;
    cr_assert_lt(si_of_a(lo), bound);
    for (int k = 0; k < 200; k++) {
        double mid = 0.5 * (lo + hi);
        if (si_of_a(mid) < bound)
            lo = mid;
        else
            hi = mid;
    }
    double a_bind = 0.5 * (lo + hi);
    cli_write_text("lin.ini", lin_scenario);
    for (int m = 0; m < 2; m++) {
        char meth[64], cmd[256], dir[16];
        snprintf(meth, sizeof meth, "method = %s\n", methods[m]);
        write_opt("c.ini", meth, "1.3",
                  "[constraint]\nSI = <= -0.18\n[tolerance]\nSI = 1e-6\n");
        snprintf(dir, sizeof dir, "c%d", m);
        snprintf(cmd, sizeof cmd, "optimize c.ini -o %s -q -j 2 "
                 "--no-diagrams --no-plot", dir);
        cr_assert_eq(cli_run(cmd, out, sizeof out), 0, "%s", out);
        snprintf(cmd, sizeof cmd, "%s/optimum.json", dir);
        cJSON *j = json_at(cmd);
        double si = opt_metric(j, "stability_index_per_g");
        double a = opt_var(j, "vehicle.cg_to_front_axle");
        cr_expect(si <= bound + tol, "%s: SI %.9f above the bound %.9f + %g",
                  methods[m], si, bound, tol);
        cr_expect(fabs(si - bound) <= 1e3 * tol, "%s: SI %.9f is not on its "
                  "bound %g: not active", methods[m], si, bound);
        cr_expect(fabs(a - a_bind) <= 1e-4, "%s: a = %.9f, the closed form "
                  "binds at %.9f", methods[m], a, a_bind);
        const cJSON *c = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(j, "optimum"), "constraints"), 0);
        cr_expect(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(c, "satisfied")));
        cr_expect(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(c, "active")));
        cJSON_Delete(j);
    }
}

Test(optimize, a_crashing_model_is_said_in_the_history_never_a_number)
{
    char text[2048], cmd[1024];

    snprintf(text, sizeof text,
             "[optimize]\nscenario = s.ini\nspeed_kph = 70\n"
             "max_evaluations = 4\n[variables]\nvehicle.mass = 1000:2000\n"
             "[target]\nK = 1\n");
    cli_write_text("f.ini", text);
    snprintf(text, sizeof text, "[scenario]\nmodel = %s/" BUILD_DIR
             "/tests/plugins/fault_slopes_null.so\n", cli_repo);
    cli_write_text("s.ini", text);
    cr_assert_eq(cli_run("optimize f.ini -o f -q --no-plot", out, sizeof out),
                 4, "%s", out);
    cr_expect(strstr(out, "no feasible evaluation succeeded"), "%s", out);
    snprintf(cmd, sizeof cmd, "%s/f/history.csv", cli_dir);
    char *h = cli_slurp(cmd, NULL);
    cr_assert_not_null(h);
    char *line = strchr(h, '\n');
    int rows = 0;
    while (line && line[1]) {
        line++;
        rows++;
        cr_expect(strstr(line, ",crashed:SIGSEGV,"), "row %d: %.200s", rows,
                  line);
        cr_expect(strstr(line, "in outputs during the evaluation"),
                  "row %d: %.300s", rows, line);
        /* id,start,kind,mass, 9 metrics, objective: all empty */
        cr_expect(strstr(line, ",,,,,,,,,,0,crashed"), "row %d: a number "
                  "where the evaluation failed: %.300s", rows, line);
        line = strchr(line, '\n');
    }
    cr_expect_geq(rows, 1);
    free(h);
}

Test(optimize, resume_ends_where_an_uninterrupted_run_does, .timeout = 120)
{
    cli_write_text("lin.ini", lin_scenario);
    write_opt("o.ini", "", "1.3", "");
    cr_assert_eq(cli_run("optimize o.ini -o full -q --no-diagrams --no-plot",
                         out, sizeof out), 0, "%s", out);
    /* the same run cut short after 4 evaluations, then resumed */
    cr_assert_eq(cli_sh("sed 's/max_evaluations = 150/max_evaluations = 4/' "
                        "o.ini > short.ini && cp o.ini long.ini"), 0);
    cr_assert_eq(cli_run("optimize short.ini -o r -q --no-diagrams --no-plot",
                         out, sizeof out), 0, "%s", out);
    cr_assert_eq(cli_run("optimize long.ini -o r -q --resume --no-diagrams "
                         "--no-plot", out, sizeof out), 0, "%s", out);
    cJSON *f = json_at("full/optimum.json"), *r = json_at("r/optimum.json");
    cr_expect_eq(opt_var(r, "vehicle.cg_to_front_axle"),
                 opt_var(f, "vehicle.cg_to_front_axle"));
    double n_full = cJSON_GetObjectItemCaseSensitive(f, "evaluations")->valuedouble;
    double n_r = cJSON_GetObjectItemCaseSensitive(r, "evaluations")->valuedouble;
    double n_new = cJSON_GetObjectItemCaseSensitive(r, "evaluations_this_run")
                       ->valuedouble;
    cr_expect_eq(n_r, n_full);
    cr_expect_eq(n_new, n_full - 4, "resumed run evaluated %g of %g", n_new,
                 n_full);
    cJSON_Delete(f);
    cJSON_Delete(r);
    /* another problem's history is refused */
    cr_assert_eq(cli_sh("sed 's/speed_kph = 100/speed_kph = 90/' o.ini > "
                        "other.ini"), 0);
    cr_expect_eq(cli_run("optimize other.ini -o r -q --resume --no-plot",
                         out, sizeof out), 2, "%s", out);
    cr_expect(strstr(out, "columns are not this optimisation's"), "%s", out);
}

Test(optimize, file_errors_name_the_line_and_a_fix)
{
    cli_write_text("lin.ini", lin_scenario);
    cli_write_text("a.ini", "[optimize]\nscenario = lin.ini\nspeed_kph = 100\n"
                            "method = bobyqa\n[variables]\n"
                            "vehicle.cg_to_front_axle = 0.8:1.8\n[target]\n"
                            "K = 1\n[constraint]\nSI = <= -0.2\n");
    cr_expect_eq(cli_run("optimize a.ini -q", out, sizeof out), 2, "%s", out);
    cr_expect(strstr(out, "a.ini:4: bobyqa takes bounds only") &&
                  strstr(out, "use cobyla"), "%s", out);
    cli_write_text("b.ini", "[optimize]\nscenario = lin.ini\nspeed_kph = 100\n"
                            "[variables]\nvehicle.cg_to_front_axle = 0.8:1.8\n"
                            "[target]\nunderstear_gradient_deg_per_g = 1\n");
    cr_expect_eq(cli_run("optimize b.ini -q", out, sizeof out), 2, "%s", out);
    cr_expect(strstr(out, "b.ini:7: 'understear_gradient_deg_per_g' is no "
                          "metric") &&
                  strstr(out, "did you mean 'understeer_gradient_deg_per_g'"),
              "%s", out);
    cli_write_text("c.ini", "[optimize]\nscenario = lin.ini\nspeed_kph = 100\n"
                            "seed = 3\n[variables]\n"
                            "vehicle.cg_to_front_axle = 0.8:1.8\n[target]\n"
                            "K = 1\n");
    cr_expect_eq(cli_run("optimize c.ini -q", out, sizeof out), 2, "%s", out);
    cr_expect(strstr(out, "c.ini:4: seed is for isres and multistart"), "%s",
              out);
    cli_write_text("d.ini", "[optimize]\nscenario = lin.ini\nspeed_kph = 100\n"
                            "[variables]\nvehicle.cg_to_frnt_axle = 0.8:1.8\n"
                            "[target]\nK = 1\n");
    cr_expect_eq(cli_run("optimize d.ini -q", out, sizeof out), 2, "%s", out);
    cr_expect(strstr(out, "d.ini:5: 'vehicle.cg_to_frnt_axle' is not a "
                          "parameter") &&
                  strstr(out, "did you mean 'vehicle.cg_to_front_axle'"),
              "%s", out);
}

Test(optimize, the_shipped_example_converges_within_200_evaluations,
     .timeout = 120)
{
    char cmd[2048];

    snprintf(cmd, sizeof cmd, "optimize %s/scenarios/optimize-bigcar-balance.ini "
             "-o ex -q -j 2 --no-diagrams --no-plot", cli_repo);
    cr_assert_eq(cli_run(cmd, out, sizeof out), 0, "%s", out);
    cJSON *j = json_at("ex/optimum.json");
    const char *res = cJSON_GetObjectItemCaseSensitive(j, "result")->valuestring;
    double n = cJSON_GetObjectItemCaseSensitive(j, "evaluations")->valuedouble;
    cr_expect(strcmp(res, "XTOL_REACHED") == 0 ||
                  strcmp(res, "FTOL_REACHED") == 0, "result %s", res);
    cr_expect_leq(n, 200);
    /* the file's targets and bound */
    cr_expect(fabs(opt_metric(j, "understeer_gradient_deg_per_g") - 1.0) < 1e-3);
    cr_expect(fabs(opt_metric(j, "stability_index_per_g") + 0.25) < 1e-4);
    cr_expect_geq(opt_metric(j, "max_ay_g"), 0.92 - 1e-6);
    cJSON_Delete(j);
}
