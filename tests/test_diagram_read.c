/*
 * test_diagram_read.c -- reading DIR/mmd.csv + DIR/run.json back: a
 * round trip through the host's own CSV writer, and the file:line errors
 * for broken files.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/diagram.h"
#include "synth_bicycle.h"

static char dir[64];

static void make_dir(void)
{
    snprintf(dir, sizeof dir, "/tmp/mmd-test-read-XXXXXX");
    cr_assert(mkdtemp(dir));
}

static void remove_dir(void)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    cr_expect_eq(system(cmd), 0);
}

/* Not schema-checked: the reader's inputs are hand-made, most broken on purpose. */
TestSuite(read, .init = make_dir, .fini = remove_dir);

/* A small peaked diagram with two failed points, written to dir. */
static void write_sample(struct mmd_diagram *d)
{
    struct synth_car c = synth_bigcar(1);

    cr_assert_eq(synth_diagram(d, &c, -4, 4, 1, -3, 3, 0.5), 0);
    mmd_diagram_at(d, 2, 3)->converged = 0;
    mmd_diagram_at(d, 2, 3)->status = MMD_POINT_TIMEOUT;
    mmd_diagram_at(d, 7, 0)->converged = 0;
    mmd_diagram_at(d, 7, 0)->ay_g = NAN;
    mmd_diagram_at(d, 7, 0)->status = MMD_POINT_MODEL_ERROR;
    cr_assert_eq(synth_write_dir(d, dir), 0);
}

static void close_to(double got, double want, const char *what)
{
    cr_expect(fabs(got - want) <= 1e-9 * fmax(1.0, fabs(want)),
              "%s: %.12g read back as %.12g", what, want, got);
}

Test(read, round_trip_through_the_csv_writer)
{
    struct mmd_diagram d, r;
    char err[512] = "";

    write_sample(&d);
    cr_assert_eq(mmd_diagram_read(&r, dir, err, sizeof err), 0, "%s", err);
    cr_assert_eq(r.n_steer, d.n_steer);
    cr_assert_eq(r.n_beta, d.n_beta);
    cr_assert_eq(r.n_out, d.n_out);
    cr_expect_str_eq(r.model, d.model);
    cr_expect_str_eq(r.vehicle, d.vehicle);
    cr_expect_str_eq(r.method, d.method);
    close_to(r.speed, d.speed, "speed");
    close_to(r.k.wheelbase, d.k.wheelbase, "wheelbase");
    close_to(r.k.steering_ratio, d.k.steering_ratio, "steering ratio");
    close_to(r.k.width, d.k.width, "width");
    for (size_t k = 0; k < d.n_out; k++) {
        cr_expect_str_eq(r.out_name[k], d.out_name[k]);
        cr_expect_str_eq(r.out_unit[k], d.out_unit[k]);
    }
    for (size_t i = 0; i < d.n_steer; i++)
        close_to(r.steer[i], d.steer[i], "steer");
    for (size_t j = 0; j < d.n_beta; j++)
        close_to(r.beta[j], d.beta[j], "beta");
    for (size_t i = 0; i < d.n_steer; i++)
        for (size_t j = 0; j < d.n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(&d, i, j);
            const struct mmd_point *q = mmd_diagram_at(&r, i, j);
            cr_expect_eq(q->converged, p->converged);
            cr_expect_eq(q->status, p->status);
            cr_expect_eq(q->rhs_evals, p->rhs_evals);
            if (!p->converged) {
                /* a failed point's results are empty cells: NaN here */
                cr_expect(isnan(q->ay_g) && isnan(q->cn) && isnan(q->mz_ext) &&
                          isnan(q->drive), "failed point %zu,%zu", i, j);
                for (size_t k = 0; k < d.n_out; k++)
                    cr_expect(isnan(q->y[k]), "failed point %zu,%zu: %s", i,
                              j, d.out_name[k]);
                close_to(q->sim_time, p->sim_time, "sim_time");
                continue;
            }
            close_to(q->ay_g, p->ay_g, "ay_g");
            close_to(q->cn, p->cn, "cn");
            close_to(q->mz_ext, p->mz_ext, "mz_ext");
            /* r is written in deg/s and must come back in rad/s. */
            for (size_t k = 0; k < d.n_out; k++)
                close_to(q->y[k], p->y[k], d.out_name[k]);
        }
    mmd_diagram_free(&r);
    mmd_diagram_free(&d);
}

/* Replace the first occurrence of `from` in DIR/name by `to`. */
static void edit(const char *name, const char *from, const char *to)
{
    static char buf[1 << 20];
    char path[128];
    FILE *fp;
    size_t n;

    snprintf(path, sizeof path, "%s/%s", dir, name);
    fp = fopen(path, "r");
    cr_assert(fp);
    n = fread(buf, 1, sizeof buf - 1, fp);
    fclose(fp);
    buf[n] = '\0';
    char *at = strstr(buf, from);
    cr_assert(at, "'%s' not in %s", from, name);
    fp = fopen(path, "w");
    cr_assert(fp);
    fwrite(buf, 1, (size_t)(at - buf), fp);
    fputs(to, fp);
    fputs(at + strlen(from), fp);
    fclose(fp);
}

static void expect_error(const char *fragment)
{
    struct mmd_diagram r;
    char err[512] = "";

    cr_expect_eq(mmd_diagram_read(&r, dir, err, sizeof err), -1);
    cr_expect(strstr(err, fragment) != NULL, "error '%s' lacks '%s'", err, fragment);
    mmd_diagram_free(&r);
}

Test(read, json_syntax_error_names_the_line)
{
    struct mmd_diagram d;
    write_sample(&d);
    mmd_diagram_free(&d);
    /* cJSON_Print puts "name" on line 3. */
    edit("run.json", "\"name\":", "\"name\" ");
    expect_error("run.json:3: ");
}

Test(read, missing_key_is_named)
{
    struct mmd_diagram d;
    write_sample(&d);
    mmd_diagram_free(&d);
    edit("run.json", "\"speed_m_s\"", "\"speed\"");
    expect_error("\"speed_m_s\"");
}

Test(read, bad_number_names_the_line)
{
    struct mmd_diagram d;
    write_sample(&d);
    mmd_diagram_free(&d);
    /* Row 1 (line 2) is delta -4, beta -3: "-4,-64,-3,...". */
    edit("mmd.csv", "\n-4,-64,-3,", "\n-4,-64,x3,");
    expect_error("mmd.csv:2: beta_deg 'x3' is not a number");
}

/* The status column holds the words of point_status.h only; the sample's
 * point (2, 3) is the only "timeout". */
Test(read, unknown_status_names_the_line)
{
    struct mmd_diagram d;
    write_sample(&d);
    mmd_diagram_free(&d);
    edit("mmd.csv", ",timeout", ",timed_out");
    expect_error("unknown status 'timed_out'");
}

Test(read, missing_column_is_named)
{
    struct mmd_diagram d;
    write_sample(&d);
    mmd_diagram_free(&d);
    edit("mmd.csv", "ay_g,", "ay_G,");
    expect_error("mmd.csv:1: ");
}

Test(read, second_point_in_a_cell)
{
    struct mmd_diagram d;
    write_sample(&d);
    mmd_diagram_free(&d);
    /* Line 3 (delta -4, beta -2.5) becomes a second delta -4, beta -3;
     * beta -2.5 still occurs on other lines, so the axes are unchanged. */
    edit("mmd.csv", "\n-4,-64,-2.5,", "\n-4,-64,-3,");
    expect_error("mmd.csv:3: second point at delta -4 deg, beta -3 deg");
}

Test(read, missing_point)
{
    struct mmd_diagram d;
    write_sample(&d);
    mmd_diagram_free(&d);
    /* Drop line 3 whole: the line ends where line 4 (beta -2) starts. */
    static char buf[1 << 20];
    char path[128];
    FILE *fp;
    snprintf(path, sizeof path, "%s/mmd.csv", dir);
    fp = fopen(path, "r");
    cr_assert(fp);
    size_t n = fread(buf, 1, sizeof buf - 1, fp);
    fclose(fp);
    buf[n] = '\0';
    char *l3 = strstr(buf, "\n-4,-64,-2.5,"), *l4 = strstr(buf, "\n-4,-64,-2,");
    cr_assert(l3 && l4 && l4 > l3);
    fp = fopen(path, "w");
    cr_assert(fp);
    fwrite(buf, 1, (size_t)(l3 - buf), fp);
    fputs(l4, fp);
    fclose(fp);
    expect_error("116 points do not fill the grid of 9 delta x 13 beta values");
}

Test(read, no_directory)
{
    struct mmd_diagram r;
    char err[512] = "";
    cr_expect_eq(mmd_diagram_read(&r, "/nonexistent/mmd-dir", err, sizeof err), -1);
    cr_expect(strstr(err, "/nonexistent/mmd-dir/run.json") != NULL, "%s", err);
}
