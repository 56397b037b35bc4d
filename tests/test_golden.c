/*
 * test_golden.c -- the paper grid's results do not move: mmd.csv and
 * metrics.json of both shipped models (dynamic method, scenarios/
 * paper-70kph.ini) against tests/golden/MODEL/, which tools/golden-update
 * records on purpose (this test never writes them).
 *
 * Three checks per model, each saying what changed when it fails:
 *  - mmd.csv byte for byte (its SHA-256), on the platform the golden files
 *    were made on (tests/golden/platform: CPU, C library, SUNDIALS);
 *    elsewhere skipped, since another libm may round differently;
 *  - every column of mmd.csv: row and value counts and each status word's
 *    count exactly; sum, sum of |x|, min and max within COL_RTOL of the
 *    column's scale (its largest |min|, |max| or sum of |x| / rows): the
 *    table prints 10 significant digits, so a change of the results
 *    themselves is far above it and rounding noise of another platform far
 *    below;
 *  - every number of metrics.json within MET_RTOL (relative, with 1 as the
 *    smallest scale), every string and key exactly.
 */
#include <criterion/criterion.h>

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MMD BUILD_DIR "/mmd"
#define GOLDEN "tests/golden"

#define COL_RTOL 1e-8
#define MET_RTOL 1e-8

static char *slurp(const char *path)
{
    FILE *fp = fopen(path, "rb");
    char *buf;
    long n;

    if (!fp)
        return NULL;
    fseek(fp, 0, SEEK_END);
    n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, fp) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    if (buf)
        buf[n] = '\0';
    fclose(fp);
    return buf;
}

/* The first line a shell command prints, without its newline. */
static void first_line(const char *cmd, char *out, size_t len)
{
    FILE *p = popen(cmd, "r");

    out[0] = '\0';
    cr_assert(p, "%s", cmd);
    if (!fgets(out, (int)len, p))
        out[0] = '\0';
    out[strcspn(out, "\n")] = '\0';
    pclose(p);
}

/* One model's paper grid into a fresh folder; returns the folder. */
static const char *run_paper_grid(const char *model, char *dir, size_t len)
{
    char cmd[1024];

    snprintf(dir, len, "/tmp/mmd-golden-%s-XXXXXX", model);
    cr_assert_not_null(mkdtemp(dir));
    snprintf(cmd, sizeof cmd,
             MMD " diagram scenarios/paper-70kph.ini --model %s --no-plot -q "
                 "-j 2 -o %s",
             model, dir);
    cr_assert_eq(system(cmd), 0, "%s", cmd);
    return dir;
}

static void remove_dir(const char *dir)
{
    char cmd[1100];

    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    (void)system(cmd);
}

/* ---- mmd.csv by column ---------------------------------------------- */

#define MAX_COLS 128

struct column {
    char name[64];
    long rows, nums;
    double sum, sabs, lo, hi;
    int any;
    /* text values: words seen and their counts */
    char words[16][32];
    long counts[16];
    int n_words;
};

/* A whole number as the table writes it (not "nan", "none", "ok"). */
static int number(const char *s, double *v)
{
    char *end;

    if (!*s || !strchr("+-.0123456789", *s))
        return 0;
    *v = strtod(s, &end);
    return *end == '\0';
}

/* The same summary tools/golden-update computes with awk, in row order. */
static int summarize(const char *csv, struct column *c)
{
    char *text = slurp(csv), *save = NULL, *line;
    int nc = 0;

    cr_assert_not_null(text, "%s", csv);
    memset(c, 0, MAX_COLS * sizeof *c);
    line = strtok_r(text, "\n", &save);
    cr_assert_not_null(line);
    for (char *f = line, *comma; f; f = comma ? comma + 1 : NULL) {
        comma = strchr(f, ',');
        if (comma)
            *comma = '\0';
        cr_assert_lt(nc, MAX_COLS);
        snprintf(c[nc++].name, sizeof c[0].name, "%s", f);
    }
    while ((line = strtok_r(NULL, "\n", &save))) {
        int k = 0;
        for (char *f = line, *comma; f && k < nc; f = comma ? comma + 1 : NULL, k++) {
            double v;
            comma = strchr(f, ',');
            if (comma)
                *comma = '\0';
            c[k].rows++;
            if (number(f, &v)) {
                if (!c[k].any || v < c[k].lo)
                    c[k].lo = v;
                if (!c[k].any || v > c[k].hi)
                    c[k].hi = v;
                c[k].any = 1;
                c[k].nums++;
                c[k].sum += v;
                c[k].sabs += fabs(v);
            } else {
                int w = 0;
                while (w < c[k].n_words && strcmp(c[k].words[w], f) != 0)
                    w++;
                if (w == c[k].n_words && w < 16)
                    snprintf(c[k].words[c[k].n_words++], 32, "%s", f);
                if (w < 16)
                    c[k].counts[w]++;
            }
        }
    }
    free(text);
    return nc;
}

static int close_enough(double got, double want, double scale, double rtol)
{
    return fabs(got - want) <= rtol * scale;
}

static void compare_columns(const char *model, const char *csv)
{
    static struct column c[MAX_COLS];
    char path[512], *gold, *save = NULL;
    int nc = summarize(csv, c), bad = 0, seen = 0;

    snprintf(path, sizeof path, GOLDEN "/%s/columns.txt", model);
    gold = slurp(path);
    cr_assert_not_null(gold, "%s missing: run tools/golden-update", path);
    for (char *l = strtok_r(gold, "\n", &save); l; l = strtok_r(NULL, "\n", &save)) {
        char kind[8], name[64], word[64];
        long rows, nums, count;
        double sum, sabs, lo, hi;
        int k;

        if (sscanf(l, "%7s %63s", kind, name) != 2)
            continue;
        for (k = 0; k < nc && strcmp(c[k].name, name) != 0; k++)
            ;
        if (k == nc) {
            cr_log_error("%s: column %s is gone", model, name);
            bad++;
            continue;
        }
        seen++;
        if (strcmp(kind, "num") == 0 &&
            sscanf(l, "%*s %*s %ld %ld %lf %lf %lf %lf", &rows, &nums, &sum,
                   &sabs, &lo, &hi) == 6) {
            double scale = fmax(fmax(fabs(lo), fabs(hi)),
                                rows ? sabs / (double)rows : 0.0);
            scale = scale > 0 ? scale : 1.0;
            if (c[k].rows != rows || c[k].nums != nums ||
                !close_enough(c[k].sum, sum, scale * (double)rows, COL_RTOL) ||
                !close_enough(c[k].sabs, sabs, scale * (double)rows, COL_RTOL) ||
                !close_enough(c[k].lo, lo, scale, COL_RTOL) ||
                !close_enough(c[k].hi, hi, scale, COL_RTOL)) {
                cr_log_error("%s: mmd.csv column %s moved: rows %ld -> %ld, "
                             "numbers %ld -> %ld, sum %.10g -> %.10g, "
                             "sum|x| %.10g -> %.10g, min %.10g -> %.10g, "
                             "max %.10g -> %.10g",
                             model, name, rows, c[k].rows, nums, c[k].nums,
                             sum, c[k].sum, sabs, c[k].sabs, lo, c[k].lo, hi,
                             c[k].hi);
                bad++;
            }
        } else if (strcmp(kind, "word") == 0 &&
                   sscanf(l, "%*s %*s %63s %ld", word, &count) == 2) {
            long got = 0;
            for (int w = 0; w < c[k].n_words; w++)
                if (strcmp(c[k].words[w], word) == 0)
                    got = c[k].counts[w];
            if (got != count) {
                cr_log_error("%s: mmd.csv column %s: %ld x '%s', golden %ld",
                             model, name, got, word, count);
                bad++;
            }
        }
    }
    free(gold);
    cr_expect_gt(seen, 0, "%s: nothing compared", path);
    cr_expect_eq(bad, 0, "%s: %d column summaries differ from %s (see above; "
                 "tools/golden-update records new ones when a change is "
                 "meant to change results)", model, bad, path);
}

/* ---- metrics.json --------------------------------------------------- */

static int compare_json(const cJSON *got, const cJSON *want, const char *at)
{
    char sub[512];
    int bad = 0;

    if (cJSON_IsNumber(want)) {
        double g = cJSON_IsNumber(got) ? got->valuedouble : NAN;
        double w = want->valuedouble;
        if (!(fabs(g - w) <= MET_RTOL * fmax(1.0, fabs(w)))) {
            cr_log_error("metrics.json %s: %.12g, golden %.12g", at, g, w);
            return 1;
        }
        return 0;
    }
    if (cJSON_IsString(want) || cJSON_IsBool(want) || cJSON_IsNull(want)) {
        if (!cJSON_Compare(got, want, 1)) {
            char *g = got ? cJSON_PrintUnformatted(got) : NULL;
            cr_log_error("metrics.json %s: %s, golden %s", at,
                         g ? g : "(missing)",
                         cJSON_IsString(want) ? want->valuestring : "a literal");
            free(g);
            return 1;
        }
        return 0;
    }
    if (cJSON_IsArray(want)) {
        int n = cJSON_GetArraySize(want);
        if (!cJSON_IsArray(got) || cJSON_GetArraySize(got) != n) {
            cr_log_error("metrics.json %s: %d entries, golden %d", at,
                         cJSON_IsArray(got) ? cJSON_GetArraySize(got) : -1, n);
            return 1;
        }
        for (int i = 0; i < n && bad < 20; i++) {
            snprintf(sub, sizeof sub, "%s[%d]", at, i);
            bad += compare_json(cJSON_GetArrayItem(got, i),
                                cJSON_GetArrayItem(want, i), sub);
        }
        return bad;
    }
    for (const cJSON *e = want->child; e && bad < 20; e = e->next) {
        snprintf(sub, sizeof sub, "%s.%s", at, e->string);
        bad += compare_json(cJSON_GetObjectItemCaseSensitive(got, e->string),
                            e, sub);
    }
    for (const cJSON *e = got ? got->child : NULL; e; e = e->next)
        if (!cJSON_GetObjectItemCaseSensitive(want, e->string)) {
            cr_log_error("metrics.json %s.%s: not in the golden file", at,
                         e->string);
            bad++;
        }
    return bad;
}

static void compare_metrics(const char *model, const char *dir)
{
    char path[512], gpath[512];
    char *got_text, *want_text;
    cJSON *got, *want;

    snprintf(path, sizeof path, "%s/metrics.json", dir);
    snprintf(gpath, sizeof gpath, GOLDEN "/%s/metrics.json", model);
    got_text = slurp(path);
    want_text = slurp(gpath);
    cr_assert_not_null(got_text, "%s", path);
    cr_assert_not_null(want_text, "%s missing: run tools/golden-update", gpath);
    got = cJSON_Parse(got_text);
    want = cJSON_Parse(want_text);
    cr_assert(got && want);
    cr_expect_eq(compare_json(got, want, model), 0,
                 "%s: metrics.json differs from %s (see above)", model, gpath);
    cJSON_Delete(got);
    cJSON_Delete(want);
    free(got_text);
    free(want_text);
}

/* ---- the exact hash ------------------------------------------------- */

static void compare_hash(const char *model, const char *dir)
{
    char here[512], there[512], cmd[1024], got[256], want[256], path[512];
    char *p;

    first_line("tools/golden-update --platform", here, sizeof here);
    p = slurp(GOLDEN "/platform");
    cr_assert_not_null(p, GOLDEN "/platform missing: run tools/golden-update");
    snprintf(there, sizeof there, "%.*s", (int)strcspn(p, "\n"), p);
    free(p);
    if (strcmp(here, there) != 0) {
        cr_log_info("%s: mmd.csv's hash not compared: golden files from "
                    "'%s', this is '%s'", model, there, here);
        return;
    }
    snprintf(cmd, sizeof cmd, "cd %s && sha256sum mmd.csv", dir);
    first_line(cmd, got, sizeof got);
    snprintf(path, sizeof path, GOLDEN "/%s/mmd.csv.sha256", model);
    p = slurp(path);
    cr_assert_not_null(p, "%s missing: run tools/golden-update", path);
    snprintf(want, sizeof want, "%.*s", (int)strcspn(p, "\n"), p);
    free(p);
    cr_expect_str_eq(got, want, "%s: mmd.csv is not byte-identical to the "
                     "golden one (the column check says which columns "
                     "moved, if any moved beyond rounding)", model);
}

static void golden(const char *model)
{
    char dir[256], csv[300];

    run_paper_grid(model, dir, sizeof dir);
    snprintf(csv, sizeof csv, "%s/mmd.csv", dir);
    compare_columns(model, csv);
    compare_metrics(model, dir);
    compare_hash(model, dir);
    remove_dir(dir);
}

Test(golden, bicycle3dof_paper_grid, .timeout = 300)
{
    golden("bicycle3dof");
}

Test(golden, multibody14_paper_grid, .timeout = 300)
{
    golden("multibody14");
}
