/*
 * test_plot.c -- the pictures (valid SVG and PNG, the line series one
 * expects), `mmd plot` and `mmd compare` (files, compare.csv columns and
 * values, the speed check).
 *
 * Series are counted by stroke colour in the SVG, as cairo writes it
 * ("stroke:rgb(R%,G%,B%)", one path per polyline); the colours are
 * picture/style.c's: delta-lines (0, 114, 178), beta-lines (213, 94, 0), and in
 * comparisons the light beta-line shade of the first Okabe-Ito colour,
 * (0, 114, 178) taken 55 % towards white.
 */
#include <criterion/criterion.h>
#include <criterion/redirect.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analysis/analysis.h"
#include "cli/commands.h"
#include "picture/plot.h"
#include "core/status.h"
#include "cli.h"
#include "synth_bicycle.h"

static char dir[64];

static void make_dir(void)
{
    /* The commands report on stderr and print usage; keep the log clean. */
    cr_redirect_stderr();
    cr_redirect_stdout();
    snprintf(dir, sizeof dir, "/tmp/mmd-test-plot-XXXXXX");
    cr_assert(mkdtemp(dir));
}

static void remove_dir(void)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    cr_expect_eq(system(cmd), 0);
}

/* Not schema-checked: its result folders hold synth_write_dir's hand-made
 * minimal run.json (tests/synth_bicycle.h), not one mmd wrote. */
TestSuite(plot, .init = make_dir, .fini = remove_dir);

/* An SVG document; returns how many paths are stroked in colour rgb. */
static size_t svg_strokes(const char *path, const int rgb[3])
{
    char *s = cli_slurp(path, NULL);
    size_t n = 0;

    cr_assert(s, "%s missing", path);
    cr_assert(strncmp(s, "<?xml", 5) == 0, "%s: no XML declaration", path);
    cr_assert(strstr(s, "<svg") && strstr(s, "</svg>"), "%s: not an SVG", path);
    for (const char *p = s; (p = strstr(p, "stroke:rgb(")) != NULL; p++) {
        double c[3];
        if (sscanf(p, "stroke:rgb(%lf%%,%lf%%,%lf%%)", &c[0], &c[1], &c[2]) != 3)
            continue;
        int hit = 1;
        for (int k = 0; k < 3; k++)
            hit &= lround(c[k] * 2.55) == rgb[k];
        n += hit;
    }
    free(s);
    return n;
}

/* A PNG of the expected size: signature, then IHDR width and height. */
static void expect_png(const char *path, unsigned w, unsigned h)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    size_t len;
    unsigned char *b = (unsigned char *)cli_slurp(path, &len);

    cr_assert(b, "%s missing", path);
    cr_assert(len > 33 && memcmp(b, sig, 8) == 0, "%s: not a PNG", path);
    cr_expect(memcmp(b + 12, "IHDR", 4) == 0);
    unsigned pw = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
    unsigned ph = (unsigned)b[20] << 24 | (unsigned)b[21] << 16 | (unsigned)b[22] << 8 | b[23];
    cr_expect(pw == w && ph == h, "%s: %ux%u", path, pw, ph);
    free(b);
}

/* Runs of >= 2 consecutive usable points along every stride-th
 * delta-line (or beta-line): the polylines a plot of those lines draws. */
static size_t runs(const struct mmd_diagram *d, int delta_lines, size_t stride)
{
    size_t lines = delta_lines ? d->n_steer : d->n_beta;
    size_t len = delta_lines ? d->n_beta : d->n_steer, n = 0;

    for (size_t l = 0; l < lines; l += stride) {
        size_t m = 0;
        for (size_t k = 0; k <= len; k++) {
            const struct mmd_point *p =
                k == len ? NULL : delta_lines ? mmd_diagram_at(d, l, k) : mmd_diagram_at(d, k, l);
            if (p && p->converged) {
                m++;
                continue;
            }
            n += m > 1;
            m = 0;
        }
    }
    return n;
}

/* 41 x 41 lines: few enough that the plot draws every one. */
static void sample(struct mmd_diagram *d, double front_grip)
{
    struct synth_car c = synth_bigcar(1);
    c.df *= front_grip;
    cr_assert_eq(synth_diagram(d, &c, -10, 10, 0.5, -10, 10, 0.5), 0);
    for (size_t k = 0; k < 25; k++)
        d->pt[(k * 277) % (d->n_steer * d->n_beta)].converged = 0;
}

static const int delta_rgb[3] = {0, 114, 178}, beta_rgb[3] = {213, 94, 0};

Test(plot, diagram_svg_and_png)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    char err[512] = "", stem[128], path[160];

    sample(&d, 1.0);
    cr_assert_eq(mmd_analyze(&d, &a, err, sizeof err), 0, "%s", err);
    snprintf(stem, sizeof stem, "%s/mmd", dir);
    cr_assert_eq(mmd_plot_diagram(&d, &a, stem, err, sizeof err), 0, "%s", err);

    snprintf(path, sizeof path, "%s.svg", stem);
    /* Every polyline, plus the legend's sample of each. */
    cr_expect_eq(svg_strokes(path, delta_rgb), runs(&d, 1, 1) + 1);
    cr_expect_eq(svg_strokes(path, beta_rgb), runs(&d, 0, 1) + 1);
    snprintf(path, sizeof path, "%s.png", stem);
    expect_png(path, 1200, 900);
    /* Nothing left behind but the two pictures. */
    snprintf(path, sizeof path, "ls %s | grep -v '^mmd\\.\\(svg\\|png\\)$' | grep -q .", dir);
    cr_expect_neq(system(path), 0, "temporary files left in %s", dir);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

Test(plot, unwritable_stem_is_an_error)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    char err[512] = "";

    sample(&d, 1.0);
    cr_assert_eq(mmd_analyze(&d, &a, err, sizeof err), 0, "%s", err);
    cr_expect_eq(mmd_plot_diagram(&d, &a, "/nonexistent/dir/mmd", err, sizeof err), -1);
    cr_expect(strstr(err, "/nonexistent/dir/mmd.svg") != NULL, "%s", err);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
}

/* Write a sample diagram as a result folder dir/name. */
static void result_dir(const char *name, double front_grip, double speed_kph,
                       char *out, size_t len)
{
    struct mmd_diagram d;

    snprintf(out, len, "%s/%s", dir, name);
    cr_assert_eq(mkdir(out, 0755), 0);
    sample(&d, front_grip);
    d.speed = speed_kph / MMD_KPH_PER_MPS;
    cr_assert_eq(synth_write_dir(&d, out), 0);
    mmd_diagram_free(&d);
}

static int run(int (*cmd)(int, char **), const char *const *args)
{
    char *argv[16];
    int argc = 0;
    while (args[argc]) {
        argv[argc] = (char *)args[argc];
        argc++;
    }
    argv[argc] = NULL;
    return cmd(argc, argv);
}

static int exists(const char *dirname, const char *file)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dirname, file);
    return access(path, F_OK) == 0;
}

Test(plot, cmd_plot_redraws_a_result)
{
    char res[128], stem[160], path[200];

    result_dir("run", 1.0, 70, res, sizeof res);
    cr_assert_eq(run(cmd_plot, (const char *[]){"plot", res, NULL}), MMD_EXIT_OK);
    cr_expect(exists(res, "mmd.svg") && exists(res, "mmd.png") && exists(res, "metrics.json"));
    snprintf(path, sizeof path, "%s/mmd.png", res);
    expect_png(path, 1200, 900);

    snprintf(stem, sizeof stem, "%s/other/fig", dir);
    cr_assert_eq(run(cmd_plot, (const char *[]){"plot", res, "-o", stem, NULL}), MMD_EXIT_OK);
    snprintf(path, sizeof path, "%s/other", dir);
    cr_expect(exists(path, "fig.svg") && exists(path, "fig.png") &&
              exists(path, "fig-metrics.json"));

    cr_expect_eq(run(cmd_plot, (const char *[]){"plot", "/nonexistent", NULL}), MMD_EXIT_CONFIG);
    cr_expect_eq(run(cmd_plot, (const char *[]){"plot", NULL}), MMD_EXIT_USAGE);
}

/* Split a CSV line (no quoting in these files) into fields. */
static size_t fields(char *line, char **f, size_t max)
{
    size_t n = 0;
    line[strcspn(line, "\r\n")] = '\0';
    for (char *tok = strtok(line, ","); tok && n < max; tok = strtok(NULL, ","))
        f[n++] = tok;
    return n;
}

Test(plot, compare_two_diagrams)
{
    char a_dir[128], b_dir[128], out[128], path[200], line[1024], *f[16];
    struct mmd_diagram d[2];
    struct mmd_analysis an[2];
    char err[256];

    result_dir("base", 1.0, 70, a_dir, sizeof a_dir);
    result_dir("soft-front", 0.85, 70, b_dir, sizeof b_dir);
    snprintf(out, sizeof out, "%s/cmp", dir);
    cr_assert_eq(run(cmd_compare, (const char *[]){"compare", a_dir, b_dir, "-o", out, NULL}),
                 MMD_EXIT_OK);

    const int light[3] = {140, 191, 220};
    struct mmd_diagram first;
    sample(&first, 1.0);
    /* The first diagram's beta-lines every 1 deg (every 2nd of the 41);
     * the zoom holds some of them (cairo leaves out what is clipped). */
    snprintf(path, sizeof path, "%s/compare.svg", out);
    cr_expect_eq(svg_strokes(path, light), runs(&first, 0, 2));
    snprintf(path, sizeof path, "%s/compare-zoom.svg", out);
    size_t nz = svg_strokes(path, light);
    cr_expect(nz > 0 && nz < runs(&first, 0, 2), "%zu in the zoom", nz);
    mmd_diagram_free(&first);
    snprintf(path, sizeof path, "%s/compare.png", out);
    expect_png(path, 1200, 900);
    snprintf(path, sizeof path, "%s/compare-zoom.png", out);
    expect_png(path, 1200, 900);
    cr_expect(exists(out, "compare.md"));

    /* The same metrics, computed here from the same diagrams. */
    for (int k = 0; k < 2; k++) {
        cr_assert_eq(mmd_diagram_read(&d[k], k ? b_dir : a_dir, err, sizeof err), 0, "%s", err);
        cr_assert_eq(mmd_analyze(&d[k], &an[k], err, sizeof err), 0, "%s", err);
    }
    snprintf(path, sizeof path, "%s/compare.csv", out);
    FILE *fp = fopen(path, "r");
    cr_assert(fp);
    cr_assert(fgets(line, sizeof line, fp));
    cr_assert_eq(fields(line, f, 16), 5);
    cr_expect_str_eq(f[0], "metric");
    cr_expect_str_eq(f[1], "unit");
    cr_expect_str_eq(f[2], "base");
    cr_expect_str_eq(f[3], "soft-front");
    cr_expect_str_eq(f[4], "soft-front-base");
    size_t rows = 0, checked = 0;
    while (fgets(line, sizeof line, fp)) {
        size_t n = fields(line, f, 16);
        rows++;
        if (strcmp(f[0], "max_ay_g") == 0 || strcmp(f[0], "positive.stability_index_per_g") == 0) {
            cr_assert_eq(n, 5);
            int pos = f[0][0] == 'p';
            double va = pos ? an[0].side[MMD_SIDE_POS].stability_index_per_g : an[0].headline.max_ay_g;
            double vb = pos ? an[1].side[MMD_SIDE_POS].stability_index_per_g : an[1].headline.max_ay_g;
            cr_expect(fabs(atof(f[2]) - va) < 1e-5 * fabs(va));
            cr_expect(fabs(atof(f[3]) - vb) < 1e-5 * fabs(vb));
            cr_expect(fabs(atof(f[4]) - (vb - va)) < 1e-5 * fabs(va));
            checked++;
        }
        if (strcmp(f[0], "limit_balance") == 0)
            cr_expect(strcmp(f[2], "understeer") == 0 || strcmp(f[2], "oversteer") == 0);
    }
    fclose(fp);
    /* speed, source, then 8 metrics for the headline and each side. */
    cr_expect_eq(rows, 2 + 3 * 8);
    cr_expect_eq(checked, 2);
    /* Less front grip: less lateral acceleration. */
    cr_expect(an[1].headline.max_ay_g < an[0].headline.max_ay_g);
    for (int k = 0; k < 2; k++) {
        mmd_analysis_free(&an[k]);
        mmd_diagram_free(&d[k]);
    }
}

Test(plot, compare_refuses_different_speeds)
{
    char a_dir[128], b_dir[128], out[128];

    result_dir("at70", 1.0, 70, a_dir, sizeof a_dir);
    result_dir("at80", 1.0, 80, b_dir, sizeof b_dir);
    snprintf(out, sizeof out, "%s/cmp", dir);
    cr_expect_eq(run(cmd_compare, (const char *[]){"compare", a_dir, b_dir, "-o", out, NULL}),
                 MMD_EXIT_MISMATCH);
    cr_expect(!exists(out, "compare.csv"));
    cr_expect_eq(run(cmd_compare, (const char *[]){"compare", a_dir, b_dir, "-o", out,
                                                    "--allow-speed-mismatch", NULL}),
                 MMD_EXIT_OK);
    cr_expect(exists(out, "compare.csv"));
    cr_expect_eq(run(cmd_compare, (const char *[]){"compare", a_dir, "-o", out, NULL}),
                 MMD_EXIT_USAGE);
}
