/*
 * test_metrics.c -- `mmd metrics`: the headline from the dedicated solves
 * alone, with no grid.
 *   - On both shipped models, every value of metrics.json that does not
 *     need the grid (the metrics at AY -> 0, the trim line's and the
 *     diagram's largest AY of each side, the limit balance) is mmd
 *     diagram's to 1e-9 relative (CN at max AY, read where the ascent
 *     stopped, to 1e-6); the grid's own values (points,
 *     saturation boundaries) are 0 points and empty arrays, said so in
 *     methods.
 *   - --only K,SI,control gives those and null for the limits; --only
 *     max_ay the limits and null for K; an unknown name is refused with
 *     the nearest known one; a grid option is refused (it would do
 *     nothing).
 *   - A model that crashes in the dedicated solves costs the values: exit
 *     4, the model, the call and the speed named, metrics.json with nulls.
 */
#include <criterion/criterion.h>

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

TestSuite(metrics, .init = cli_setup, .fini = cli_teardown);

static char out[16384];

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

static const cJSON *at(const cJSON *o, const char *side, const char *key)
{
    if (side)
        o = cJSON_GetObjectItemCaseSensitive(o, side);
    return cJSON_GetObjectItemCaseSensitive(o, key);
}

static const char *const keys[] = {
    "steer_gradient_deg_per_g", "understeer_gradient_deg_per_g",
    "stability_index_per_g", "control_per_deg", "max_ay_trim_g",
    "max_ay_g", "cn_at_max_ay"};
#define N_KEYS (sizeof keys / sizeof keys[0])
static const char *const sides[] = {NULL, "positive", "negative"};

Test(metrics, same_values_as_the_diagram_on_both_models, .timeout = 120)
{
    static const char *const models[] = {"bicycle3dof", "multibody14"};
    char cmd[1024];

    for (int m = 0; m < 2; m++) {
        snprintf(cmd, sizeof cmd, "diagram --model %s --speed 70 --steer "
                 "-10:10:1 --beta -6:6:0.5 --no-plot -q -o d%d", models[m], m);
        cr_assert_eq(cli_run(cmd, out, sizeof out), 0, "%s", out);
        snprintf(cmd, sizeof cmd, "metrics --model %s --speed 70 -q -o m%d",
                 models[m], m);
        cr_assert_eq(cli_run(cmd, out, sizeof out), 0, "%s", out);
        snprintf(cmd, sizeof cmd, "d%d/metrics.json", m);
        cJSON *d = json_at(cmd);
        snprintf(cmd, sizeof cmd, "m%d/metrics.json", m);
        cJSON *g = json_at(cmd);
        for (int s = 0; s < 3; s++) {
            for (size_t k = 0; k < N_KEYS; k++) {
                const cJSON *a = at(g, sides[s], keys[k]);
                const cJSON *b = at(d, sides[s], keys[k]);
                cr_assert(cJSON_IsNumber(a) && cJSON_IsNumber(b),
                          "%s %s.%s: not a number in both", models[m],
                          sides[s] ? sides[s] : "", keys[k]);
                double x = a->valuedouble, y = b->valuedouble;
                /* CN at max AY is read where the ascent stopped, located
                 * to MMD_MAXAY_XTOL_RAD (1e-7 rad) from its start (the
                 * grid's point or the origin): AY is stationary there,
                 * CN is not, so it agrees to ~|grad CN| 1e-7 */
                double tol = strcmp(keys[k], "cn_at_max_ay") == 0 ? 1e-6
                                                                  : 1e-9;
                cr_expect(fabs(x - y) <= tol * fabs(y),
                          "%s %s.%s: metrics %.15g, diagram %.15g (rel %.2e)",
                          models[m], sides[s] ? sides[s] : "", keys[k], x, y,
                          fabs(x - y) / fabs(y));
            }
            const cJSON *a = at(g, sides[s], "limit_balance");
            const cJSON *b = at(d, sides[s], "limit_balance");
            cr_assert(cJSON_IsString(a) && cJSON_IsString(b));
            cr_expect_str_eq(a->valuestring, b->valuestring);
        }
        /* what needs the grid: no points, no boundaries, and said so */
        cr_expect_eq(at(g, NULL, "points")->valueint, 0);
        cr_expect_eq(cJSON_GetArraySize(at(g, NULL, "front_saturation")), 0);
        cr_expect_eq(cJSON_GetArraySize(at(g, NULL, "rear_saturation")), 0);
        cr_expect_not_null(strstr(at(at(g, NULL, "methods"), NULL,
                                     "saturation")->valuestring, "no grid"));
        cr_expect_str_eq(at(g, NULL, "source")->valuestring, "model");
        cJSON_Delete(d);
        cJSON_Delete(g);
    }
}

Test(metrics, only_computes_what_is_asked)
{
    cr_assert_eq(cli_run("metrics --speed 70 -q --only K,SI,control -o a",
                         out, sizeof out), 0, "%s", out);
    cr_assert_eq(cli_run("metrics --speed 70 -q --only max_ay -o b", out,
                         sizeof out), 0, "%s", out);
    cr_assert_eq(cli_run("metrics --speed 70 -q -o c", out, sizeof out), 0,
                 "%s", out);
    cJSON *a = json_at("a/metrics.json"), *b = json_at("b/metrics.json"),
          *c = json_at("c/metrics.json");
    for (int s = 0; s < 3; s++) {
        for (size_t k = 0; k < 4; k++) {
            cr_expect_eq(at(a, sides[s], keys[k])->valuedouble,
                         at(c, sides[s], keys[k])->valuedouble, "%s",
                         keys[k]);
            cr_expect(cJSON_IsNull(at(b, sides[s], keys[k])), "%s", keys[k]);
        }
        for (size_t k = 4; k < N_KEYS; k++)
            cr_expect(cJSON_IsNull(at(a, sides[s], keys[k])), "%s", keys[k]);
        for (size_t k = 5; k < N_KEYS; k++)
            cr_expect_eq(at(b, sides[s], keys[k])->valuedouble,
                         at(c, sides[s], keys[k])->valuedouble, "%s",
                         keys[k]);
        cr_expect(cJSON_IsNull(at(a, sides[s], "limit_balance")));
    }
    /* only the origin's solves ran */
    cr_expect_lt(at(at(a, NULL, "dedicated_solves"), NULL, "solves")->valuedouble,
                 at(at(c, NULL, "dedicated_solves"), NULL, "solves")->valuedouble / 4);
    cJSON_Delete(a);
    cJSON_Delete(b);
    cJSON_Delete(c);
}

Test(metrics, refuses_unknown_names_and_grid_options)
{
    cr_expect_eq(cli_run("metrics --only K,SJ -o x", out, sizeof out), 1);
    cr_expect(strstr(out, "unknown value 'SJ'") &&
                  strstr(out, "did you mean 'SI'"), "%s", out);
    cr_expect_eq(cli_run("metrics --steer -5:5:1 -o x", out, sizeof out), 1);
    cr_expect(strstr(out, "no grid, so --steer would do nothing"), "%s", out);
    cr_expect(!cli_exists("x"), "a refused run wrote its folder");
}

Test(metrics, crash_in_the_dedicated_solves_is_named_and_costs_the_values)
{
    char cmd[2048];

    /* fault_slopes_null dereferences NULL in the outputs() calls of the
     * dedicated solves' slopes (slopes_fault.h), the first of which is
     * the origin's */
    snprintf(cmd, sizeof cmd, "metrics --model %s/" BUILD_DIR
             "/tests/plugins/fault_slopes_null.so --speed 70 -o f", cli_repo);
    cr_expect_eq(cli_run(cmd, out, sizeof out), 4, "%s", out);
    cr_expect(strstr(out, "model fault_slopes_null crashed:SIGSEGV in "
                          "outputs during the dedicated solves at 70 km/h"),
              "%s", out);
    cJSON *f = json_at("f/metrics.json");
    for (size_t k = 0; k < N_KEYS; k++)
        cr_expect(cJSON_IsNull(at(f, NULL, keys[k])), "%s", keys[k]);
    cJSON_Delete(f);
}
