/*
 * test_agreement.c -- one truth for every number: the headline values of a
 * run (steer and understeer gradient, stability index, control, max AY of
 * each side, trim max AY) read the same wherever they are shown, on both
 * shipped models, on a small grid:
 *   - the console summary of `mmd diagram` and its metrics.json;
 *   - `mmd plot DIR` keeps metrics.json byte for byte and draws the run's
 *     own picture (the model's boundaries), and `--refit` adds grid_fit
 *     beside the model's values without changing one;
 *   - `mmd compare` (compare.csv, compare.md) shows metrics.json's values;
 *   - `mmd sweep` over the same scenario: study.csv and each case's
 *     metrics.json hold the diagram's values.
 * And a folder whose metrics.json is missing gets the grid's values,
 * marked "source": "grid" and "grid" in compare's tables.
 */
#include <criterion/criterion.h>

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *const models[2] = {"bicycle3dof", "multibody14"};

enum { SG, K, SI, CTL, TRIM, AY, AY_POS, AY_NEG, TRIM_POS, TRIM_NEG, NV };
/* compare.csv's row names of the values above */
static const char *const rows[NV] = {
    "steer_gradient_deg_per_g", "understeer_gradient_deg_per_g",
    "stability_index_per_g",    "control_per_deg",
    "max_ay_trim_g",            "max_ay_g",
    "positive.max_ay_g",        "negative.max_ay_g",
    "positive.max_ay_trim_g",   "negative.max_ay_trim_g"};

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

static double num(const cJSON *o, const char *a, const char *b)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, a);
    if (b)
        v = cJSON_GetObjectItemCaseSensitive(v, b);
    cr_assert(cJSON_IsNumber(v), "%s%s%s is not a number", a, b ? "." : "",
              b ? b : "");
    return v->valuedouble;
}

static void values_of(const cJSON *j, double v[NV])
{
    v[SG] = num(j, "steer_gradient_deg_per_g", NULL);
    v[K] = num(j, "understeer_gradient_deg_per_g", NULL);
    v[SI] = num(j, "stability_index_per_g", NULL);
    v[CTL] = num(j, "control_per_deg", NULL);
    v[TRIM] = num(j, "max_ay_trim_g", NULL);
    v[AY] = num(j, "max_ay_g", NULL);
    v[AY_POS] = num(j, "positive", "max_ay_g");
    v[AY_NEG] = num(j, "negative", "max_ay_g");
    v[TRIM_POS] = num(j, "positive", "max_ay_trim_g");
    v[TRIM_NEG] = num(j, "negative", "max_ay_trim_g");
}

/* The same number as printed with %.Ng (a table's precision). */
static void same_printed(double got, double want, int digits, const char *what)
{
    char a[64], b[64];
    snprintf(a, sizeof a, "%.*g", digits, got);
    snprintf(b, sizeof b, "%.*g", digits, want);
    cr_expect_str_eq(a, b, "%s: %s, metrics.json %s", what, a, b);
}

/* Row `name` of a CSV table, fields into f (no quoting in these files). */
static size_t csv_row(const char *text, const char *name, char f[8][64])
{
    size_t len = strlen(name), n = 0;
    for (const char *l = text; l && *l; l = strchr(l, '\n'), l = l ? l + 1 : l) {
        if (strncmp(l, name, len) != 0 || l[len] != ',')
            continue;
        const char *p = l;
        while (n < 8) {
            size_t w = strcspn(p, ",\n");
            snprintf(f[n++], 64, "%.*s", (int)(w < 63 ? w : 63), p);
            if (p[w] != ',')
                break;
            p += w + 1;
        }
        return n;
    }
    return 0;
}

Test(agreement, headline_values_across_diagram_plot_compare_sweep,
     .init = cli_setup, .fini = cli_teardown, .timeout = 300)
{
    static char out[1 << 16];
    double v[2][NV];
    char args[1024], line[512], path[1024];

    cli_write_text("small.ini", "[scenario]\nname = small\nspeed_kph = 70\n\n"
                                "[grid]\nsteer = -4:4:1\nbeta = -4:4:0.5\n");
    cli_write_text("study.ini", "[sweep]\nname = agree\nscenario = small.ini\n"
                                "vary = model\nmodel = bicycle3dof multibody14\n");
    for (int m = 0; m < 2; m++) {
        /* diagram: the console and metrics.json */
        snprintf(args, sizeof args, "diagram small.ini --model %s -o d/%s -j 2",
                 models[m], models[m]);
        cr_assert_eq(cli_run(args, out, sizeof out), 0, "%s", out);
        snprintf(path, sizeof path, "d/%s/metrics.json", models[m]);
        cJSON *j = json_at(path);
        const cJSON *src = cJSON_GetObjectItemCaseSensitive(j, "source");
        cr_assert(cJSON_IsString(src) && strcmp(src->valuestring, "model") == 0);
        values_of(j, v[m]);
        cJSON_Delete(j);
        snprintf(line, sizeof line, "max AY %.3f g (trim %.3f g), understeer "
                 "gradient %.3f deg/g, stability index %.4f /g", v[m][AY],
                 v[m][TRIM], v[m][K], v[m][SI]);
        cr_expect(strstr(out, line), "%s: console without \"%s\":\n%s",
                  models[m], line, out);
        /* the headline limits are the sides' odd part */
        cr_expect_float_eq(v[m][AY], (v[m][AY_POS] - v[m][AY_NEG]) / 2, 1e-15);
        cr_expect_float_eq(v[m][TRIM], (v[m][TRIM_POS] - v[m][TRIM_NEG]) / 2,
                           1e-15);
        /* and the model's max AY is not below its trim max on either side */
        cr_expect_geq(v[m][AY_POS], v[m][TRIM_POS]);
        cr_expect_leq(v[m][AY_NEG], v[m][TRIM_NEG]);

        /* plot: metrics.json untouched; --refit adds grid_fit only */
        cr_assert_eq(cli_sh("cp d/%s/metrics.json before.json", models[m]), 0);
        /* the picture as the run with the model drew it (cairo numbers
         * its surfaces per process) */
        cr_assert_eq(cli_sh("sed 's/surface[0-9]*/surface/g' d/%s/mmd.svg > "
                            "run.svg", models[m]), 0);
        snprintf(args, sizeof args, "plot d/%s", models[m]);
        cr_assert_eq(cli_run(args, out, sizeof out), 0, "%s", out);
        cr_expect_eq(cli_sh("cmp -s before.json d/%s/metrics.json", models[m]), 0,
                     "%s: mmd plot rewrote metrics.json", models[m]);
        /* and plot draws the same boundaries: the same picture */
        cr_expect_eq(cli_sh("sed 's/surface[0-9]*/surface/g' d/%s/mmd.svg | "
                            "cmp -s - run.svg", models[m]), 0,
                     "%s: mmd plot drew another picture than the run", models[m]);
        snprintf(args, sizeof args, "plot d/%s --refit -o re/%s", models[m],
                 models[m]);
        cr_assert_eq(cli_run(args, out, sizeof out), 0, "%s", out);
        snprintf(path, sizeof path, "re/%s-metrics.json", models[m]);
        j = json_at(path);
        double r[NV];
        values_of(j, r);
        for (int k = 0; k < NV; k++)
            cr_expect_eq(r[k], v[m][k], "%s: --refit changed %s", models[m],
                         rows[k]);
        cr_expect(cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(j, "grid_fit")));
        cJSON *b = json_at("before.json");
        cJSON_DeleteItemFromObjectCaseSensitive(j, "grid_fit");
        cr_expect(cJSON_Compare(b, j, 1), "%s: --refit changed more than "
                  "grid_fit", models[m]);
        cJSON_Delete(b);
        cJSON_Delete(j);
    }

    /* compare: compare.csv and compare.md */
    cr_assert_eq(cli_run("compare d/bicycle3dof d/multibody14 -o cmp --no-plot",
                         out, sizeof out), 0, "%s", out);
    snprintf(path, sizeof path, "%s/cmp/compare.csv", cli_dir);
    char *csv = cli_slurp(path, NULL);
    snprintf(path, sizeof path, "%s/cmp/compare.md", cli_dir);
    char *md = cli_slurp(path, NULL);
    cr_assert(csv && md);
    char f[8][64];
    cr_assert_eq(csv_row(csv, "source", f), 5);
    cr_expect_str_eq(f[2], "model");
    cr_expect_str_eq(f[3], "model");
    for (int k = 0; k < NV; k++) {
        cr_assert_eq(csv_row(csv, rows[k], f), 5, "compare.csv: no row %s", rows[k]);
        for (int m = 0; m < 2; m++) {
            same_printed(atof(f[2 + m]), v[m][k], 6, rows[k]);
            char cell[128];
            snprintf(cell, sizeof cell, " %.6g |", v[m][k]);
            snprintf(line, sizeof line, "| %s |", rows[k]);
            const char *row = strstr(md, line);
            cr_assert(row, "compare.md: no row %s", rows[k]);
            const char *end = strchr(row, '\n');
            const char *at = strstr(row, cell);
            cr_expect(at && at < end, "compare.md row %s lacks %s", rows[k], cell);
        }
    }
    free(csv);
    free(md);

    /* sweep: study.csv and the cases' metrics.json */
    cr_assert_eq(cli_run("sweep study.ini -o st -q", out, sizeof out), 0, "%s", out);
    snprintf(path, sizeof path, "%s/st/study.csv", cli_dir);
    csv = cli_slurp(path, NULL);
    cr_assert(csv);
    cr_assert(strstr(csv, ",cn_at_max_ay,positive.max_ay_g,negative.max_ay_g,"),
              "study.csv's header: %.300s", csv);
    int found = 0;
    for (const char *l = strchr(csv, '\n'); l && l[1]; l = strchr(l + 1, '\n')) {
        char id[64], model[64];
        double s[9];
        /* id, model, the 7 headline metrics, positive. and negative.max_ay_g */
        if (sscanf(l + 1, "%63[^,],%63[^,],%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf",
                   id, model, &s[0], &s[1], &s[2], &s[3], &s[4], &s[5], &s[6],
                   &s[7], &s[8]) != 11)
            continue;
        int m = strcmp(model, models[0]) == 0 ? 0 : 1;
        cr_assert_str_eq(model, models[m]);
        static const int at[9] = {SG, K, SI, CTL, TRIM, AY, -1, AY_POS, AY_NEG};
        for (int k = 0; k < 9; k++)
            if (at[k] >= 0)
                same_printed(s[k], v[m][at[k]], 10, rows[at[k]]);
        snprintf(path, sizeof path, "st/cases/%s/metrics.json", id);
        cJSON *j = json_at(path);
        double c[NV];
        values_of(j, c);
        for (int k = 0; k < NV; k++)
            cr_expect_eq(c[k], v[m][k], "%s: the case's %s is not the "
                         "diagram's", models[m], rows[k]);
        cJSON_Delete(j);
        found++;
    }
    cr_expect_eq(found, 2);
    free(csv);
}

/* A folder without metrics.json: plot writes the grid's, saying so, and
 * compare's tables say "grid" for it. */
Test(agreement, a_grid_only_folder_says_so, .init = cli_setup,
     .fini = cli_teardown, .timeout = 120)
{
    static char out[1 << 16];

    cr_assert_eq(cli_run("diagram --steer -4:4:1 --beta -4:4:0.5 -o a -q --no-plot",
                         out, sizeof out), 0, "%s", out);
    cr_assert_eq(cli_sh("cp -r a b && rm b/metrics.json"), 0);
    cr_assert_eq(cli_run("compare a b -o cmp --no-plot", out, sizeof out), 0,
                 "%s", out);
    char path[1024], f[8][64];
    snprintf(path, sizeof path, "%s/cmp/compare.csv", cli_dir);
    char *csv = cli_slurp(path, NULL);
    cr_assert(csv);
    cr_assert_eq(csv_row(csv, "source", f), 5);
    cr_expect_str_eq(f[2], "model");
    cr_expect_str_eq(f[3], "grid");
    free(csv);
    cr_assert_eq(cli_run("plot b", out, sizeof out), 0, "%s", out);
    cJSON *j = json_at("b/metrics.json");
    const cJSON *src = cJSON_GetObjectItemCaseSensitive(j, "source");
    cr_expect(cJSON_IsString(src) && strcmp(src->valuestring, "grid") == 0);
    const cJSON *how = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(j, "methods"), "max_ay_g_positive");
    cr_expect(cJSON_IsString(how) && strstr(how->valuestring, "grid"));
    cJSON_Delete(j);
}
