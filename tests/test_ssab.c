/*
 * test_ssab.c -- stability and control margins (ssab.h): on grid points
 * they are the distances to the analysis boundaries of that very line
 * (computed here from the boundary tables directly); between lines they
 * follow the interpolated boundary; flags for samples off the grid, past a
 * boundary or on lines without one; and, closed loop, a gentle ISO 3888-1
 * lane change of a car whose axles both saturate (tests/plugins/peaked.c)
 * keeps most of the straight-running margins while a faster one eats into
 * them.
 */
#include <criterion/criterion.h>

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/analysis.h"
#include "cli/commands.h"
#include "analysis/ssab.h"
#include "cli.h"
#include "synth_bicycle.h"

#define PEAKED BUILD_DIR "/tests/plugins/peaked.so"

static void analyse(const struct mmd_diagram *d, struct mmd_analysis *a)
{
    char err[256] = "";
    cr_assert_eq(mmd_analyze(d, a, err, sizeof err), 0, "%s", err);
}

/* The peaked Big Car on delta -12..12 by 1, beta -12..12 by 0.5 deg. */
static void peaked_grid(struct mmd_diagram *d, struct mmd_analysis *a)
{
    struct synth_car c = synth_bigcar(1);
    cr_assert_eq(synth_diagram(d, &c, -12, 12, 1, -12, 12, 0.5), 0);
    analyse(d, a);
}

Test(ssab, grid_point_reproduces_the_boundary_distance)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    int checked = 0;

    peaked_grid(&d, &a);
    /* Every grid point whose two lines have both boundaries on the side of
     * its AY: the margins are the distances along its own lines. */
    for (size_t i = 0; i < d.n_steer; i++)
        for (size_t j = 0; j < d.n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(&d, i, j);
            int s = p->ay_g >= 0 ? MMD_SIDE_POS : MMD_SIDE_NEG;
            double sigma = s == MMD_SIDE_POS ? 1 : -1;
            const struct mmd_bound *rb = &a.rear[i].side[s];
            const struct mmd_bound *fb = &a.front[j].side[s];
            struct mmd_margins m;
            if (!rb->reached || !fb->reached)
                continue;
            mmd_ssab_margins(&a, d.beta[j], d.steer[i], p->ay_g, &m);
            cr_assert_eq(m.side, s);
            cr_assert_float_eq(m.stability, sigma * (d.beta[j] - rb->at),
                               1e-12, "delta %g beta %g", d.steer[i] / MMD_RAD_PER_DEG,
                               d.beta[j] / MMD_RAD_PER_DEG);
            cr_assert_float_eq(m.control, sigma * (fb->at - d.steer[i]),
                               1e-12, "delta %g beta %g: %g", d.steer[i] / MMD_RAD_PER_DEG,
                               d.beta[j] / MMD_RAD_PER_DEG, m.control);
            cr_assert_eq(m.stability_status,
                         m.stability >= 0 ? MMD_MARGIN_OK : MMD_MARGIN_BEYOND);
            cr_assert_eq(m.control_status,
                         m.control >= 0 ? MMD_MARGIN_OK : MMD_MARGIN_BEYOND);
            checked++;
        }
    cr_assert_gt(checked, 100, "only %d grid points had both boundaries",
                 checked);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(ssab, left_turn_margins_point_the_right_way)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct mmd_margins m0, m1;

    peaked_grid(&d, &a);
    /* In a left turn (AY > 0) the POS rear boundary lies at negative beta
     * and the POS front boundary at positive delta: more tail-out sideslip
     * lowers the stability margin degree for degree, more steer lowers the
     * control margin likewise. */
    mmd_ssab_margins(&a, -1.0 * MMD_RAD_PER_DEG, 2.0 * MMD_RAD_PER_DEG, 0.4, &m0);
    mmd_ssab_margins(&a, -2.0 * MMD_RAD_PER_DEG, 2.0 * MMD_RAD_PER_DEG, 0.4, &m1);
    cr_assert_lt(m0.beta_rear, 0);
    cr_assert_gt(m0.delta_front, 0);
    cr_assert_float_eq(m0.stability - m1.stability, 1.0 * MMD_RAD_PER_DEG, 1e-12);
    mmd_ssab_margins(&a, -1.0 * MMD_RAD_PER_DEG, 3.0 * MMD_RAD_PER_DEG, 0.4, &m1);
    cr_assert_float_eq(m0.control - m1.control, 1.0 * MMD_RAD_PER_DEG, 1e-12);
    /* The mirror sample in a right turn has the same margins (the car is
     * symmetric). */
    mmd_ssab_margins(&a, 1.0 * MMD_RAD_PER_DEG, -2.0 * MMD_RAD_PER_DEG, -0.4, &m1);
    cr_assert_eq(m1.side, MMD_SIDE_NEG);
    cr_assert_float_eq(m1.stability, m0.stability, 1e-9);
    cr_assert_float_eq(m1.control, m0.control, 1e-9);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(ssab, between_lines_follows_the_interpolated_boundary)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct mmd_margins m;
    size_t i = 14, j = 20;   /* delta 2 deg, beta -2 deg */

    peaked_grid(&d, &a);
    cr_assert(a.rear[i].side[1].reached && a.rear[i + 1].side[1].reached);
    cr_assert(a.front[j].side[1].reached && a.front[j + 1].side[1].reached);
    double delta = 0.25 * d.steer[i] + 0.75 * d.steer[i + 1];
    double beta = 0.5 * (d.beta[j] + d.beta[j + 1]);
    mmd_ssab_margins(&a, beta, delta, 0.3, &m);
    cr_assert_float_eq(m.beta_rear, 0.25 * a.rear[i].side[1].at +
                                        0.75 * a.rear[i + 1].side[1].at,
                       1e-12);
    cr_assert_float_eq(m.delta_front, 0.5 * (a.front[j].side[1].at +
                                             a.front[j + 1].side[1].at),
                       1e-12);
    cr_assert_float_eq(m.stability, beta - m.beta_rear, 1e-12);
    cr_assert_float_eq(m.control, m.delta_front - delta, 1e-12);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(ssab, flags_instead_of_extrapolation)
{
    struct mmd_diagram d, lin;
    struct mmd_analysis a, al;
    struct synth_car c = synth_bigcar(0);
    struct mmd_margins m;

    peaked_grid(&d, &a);
    /* Off the grid in beta or in delta: no value. */
    mmd_ssab_margins(&a, -12.5 * MMD_RAD_PER_DEG, 2 * MMD_RAD_PER_DEG, 0.5, &m);
    cr_assert_eq(m.stability_status, MMD_MARGIN_OUTSIDE);
    cr_assert_eq(m.control_status, MMD_MARGIN_OUTSIDE);
    cr_assert(isnan(m.stability) && isnan(m.control));
    mmd_ssab_margins(&a, 0, 13 * MMD_RAD_PER_DEG, 0.5, &m);
    cr_assert_eq(m.stability_status, MMD_MARGIN_OUTSIDE);
    cr_assert_eq(m.control_status, MMD_MARGIN_OUTSIDE);
    /* Past the rear boundary of a left turn: a negative margin, flagged. */
    mmd_ssab_margins(&a, -11 * MMD_RAD_PER_DEG, 2 * MMD_RAD_PER_DEG, 0.8, &m);
    cr_assert_eq(m.stability_status, MMD_MARGIN_BEYOND);
    cr_assert_lt(m.stability, 0);
    cr_assert_float_eq(m.stability, -11 * MMD_RAD_PER_DEG - m.beta_rear, 1e-12);
    /* Past the front boundary: likewise. */
    mmd_ssab_margins(&a, 0, d.steer[d.n_steer - 1], 0.8, &m);
    cr_assert_eq(m.control_status, MMD_MARGIN_BEYOND);
    cr_assert_lt(m.control, 0);
    /* Linear axles never saturate: no boundary anywhere. */
    cr_assert_eq(synth_diagram(&lin, &c, -12, 12, 1, -12, 12, 0.5), 0);
    analyse(&lin, &al);
    mmd_ssab_margins(&al, -1 * MMD_RAD_PER_DEG, 2 * MMD_RAD_PER_DEG, 0.4, &m);
    cr_assert_eq(m.stability_status, MMD_MARGIN_NO_BOUND);
    cr_assert_eq(m.control_status, MMD_MARGIN_NO_BOUND);
    cr_assert(isnan(m.stability) && isnan(m.control));
    cr_assert_str_eq(mmd_margin_status_name(MMD_MARGIN_NO_BOUND), "no_bound");
    mmd_analysis_free(&al);
    mmd_diagram_free(&lin);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(ssab, summary_finds_the_least_value_and_counts_flags)
{
    struct mmd_margins m[5] = {
        {.stability = 0.05, .control = 0.1, .stability_status = 0},
        {.stability = NAN, .control = 0.02, .stability_status = 2},
        {.stability = -0.01, .control = NAN, .stability_status = 1,
         .control_status = 3},
        {.stability = 0.03, .control = 0.04},
        {.stability = NAN, .control = 0.2, .stability_status = 3},
    };
    struct mmd_ssab_summary s;

    mmd_ssab_summarize(m, 5, &s);
    cr_assert(s.stability.found && s.control.found);
    cr_assert_eq(s.stability.index, 2);
    cr_assert_float_eq(s.stability.value, -0.01, 1e-15);
    cr_assert_eq(s.control.index, 1);
    cr_assert_eq(s.stability.count[MMD_MARGIN_OK], 2);
    cr_assert_eq(s.stability.count[MMD_MARGIN_BEYOND], 1);
    cr_assert_eq(s.stability.count[MMD_MARGIN_OUTSIDE], 1);
    cr_assert_eq(s.stability.count[MMD_MARGIN_NO_BOUND], 1);
    cr_assert_eq(s.control.count[MMD_MARGIN_NO_BOUND], 1);
}

/* ---- closed loop -------------------------------------------------- */

/* Remove a test's output folder (mkdtemp names: no quoting needed). */
static void remove_dir(const char *dir)
{
    char cmd[512];

    json_check_dir(dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    cr_expect_eq(system(cmd), 0, "%s", cmd);
}

struct run_result {
    double min_stab, min_ctrl;    /* deg */
    double first_stab, first_ctrl; /* deg, straight running at t = 0 */
    int all_gates;
};

static double json_path_num(cJSON *root, const char *a, const char *b)
{
    cJSON *o = cJSON_GetObjectItem(cJSON_GetObjectItem(root, a), b);
    cr_assert(cJSON_IsNumber(o), "%s.%s is not a number", a, b);
    return o->valuedouble;
}

/* The lane change of the peaked car at kph, its MMD on a coarse grid. */
static void lane_change(const char *kph, struct run_result *r)
{
    char dir[] = "/tmp/mmd-ssab-XXXXXX", path[256], line[1024];
    char *argv[] = {"maneuver", "scenarios/iso3888-1-70kph.ini", "--model",
                    PEAKED, "--vehicle", "none", "--speed", (char *)kph,
                    "--beta", "-12:12:1", "--handwheel", "-320:320:32",
                    "-j", "1", "-q", "-o", dir};
    cJSON *root;
    char *text;
    FILE *f;

    cr_assert(mkdtemp(dir));
    cr_assert_eq(cmd_maneuver(sizeof argv / sizeof argv[0], argv), 0);
    snprintf(path, sizeof path, "%s/ssab.json", dir);
    text = cli_slurp(path, NULL);
    cr_assert(text, "cannot open %s", path);
    root = cJSON_Parse(text);
    r->min_stab = json_path_num(root, "stability_margin", "min_deg");
    r->min_ctrl = json_path_num(root, "control_margin", "min_deg");
    cJSON_Delete(root);
    free(text);
    snprintf(path, sizeof path, "%s/maneuver.json", dir);
    text = cli_slurp(path, NULL);
    cr_assert(text, "cannot open %s", path);
    root = cJSON_Parse(text);
    r->all_gates = cJSON_IsTrue(cJSON_GetObjectItem(root, "all_gates_passed"));
    cJSON_Delete(root);
    free(text);
    /* The first sample (straight running): columns 17 and 19 of the CSV. */
    snprintf(path, sizeof path, "%s/trajectory.csv", dir);
    f = fopen(path, "r");
    cr_assert(f && fgets(line, sizeof line, f) && fgets(line, sizeof line, f));
    fclose(f);
    {
        char *tok = strtok(line, ",");
        for (int k = 1; tok; k++, tok = strtok(NULL, ",")) {
            if (k == 17)
                r->first_stab = strtod(tok, NULL);
            if (k == 19)
                r->first_ctrl = strtod(tok, NULL);
        }
    }
    remove_dir(dir);
}

Test(ssab_closed_loop, gentle_keeps_margins_harsher_shrinks_them,
     .timeout = 60)
{
    struct run_result gentle, harsh;

    lane_change("60", &gentle);
    lane_change("85", &harsh);
    cr_assert(gentle.all_gates, "the gentle lane change hit a cone");
    /* Gentle: the car stays in the near-linear range, the margins stay
     * close to those of straight running (the origin's distance to the
     * boundaries of its own diagram). */
    cr_assert_gt(gentle.first_stab, 3.0);
    cr_assert_gt(gentle.first_ctrl, 6.0);
    cr_assert_gt(gentle.min_stab, 0.7 * gentle.first_stab, "%g of %g",
                 gentle.min_stab, gentle.first_stab);
    cr_assert_gt(gentle.min_ctrl, 0.6 * gentle.first_ctrl, "%g of %g",
                 gentle.min_ctrl, gentle.first_ctrl);
    /* Harsher: both margins shrink, to well under half their start. */
    cr_assert_lt(harsh.min_stab, 0.5 * harsh.first_stab, "%g of %g",
                 harsh.min_stab, harsh.first_stab);
    cr_assert_lt(harsh.min_ctrl, 0.5 * harsh.first_ctrl, "%g of %g",
                 harsh.min_ctrl, harsh.first_ctrl);
    cr_assert_lt(harsh.min_stab, gentle.min_stab);
    cr_assert_lt(harsh.min_ctrl, gentle.min_ctrl);
}
