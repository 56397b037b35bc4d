/*
 * test_csv.c -- DIR/mmd.csv cell by cell: the header of diagram.h, and
 * every number as the C library's "%.10g" ("%.6g" for sim_time_s) prints
 * the in-memory value, angles converted to degrees, also for values of
 * every scale, -0, inf and nan; a point that did not converge has its
 * result cells empty; the file is replaced atomically.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/diagram.h"

#define N_EXTRA 3

static const char *const units[MMD_NUM_STD_OUTPUTS + N_EXTRA] = {
    "m/s", "m/s", "rad/s", "m/s2", "m/s2", "N.m", "N", "N", "rad",
    "rad", "", "N"};

static uint64_t rng = 42;

/* A value of any scale from 1e-30 to 1e30, sometimes special. */
static double value(void)
{
    static const double special[] = {0.0, -0.0, INFINITY, -INFINITY, NAN,
                                     1.0, -1.0, 0.1, 5e-324};
    rng = rng * 6364136223846793005u + 1442695040888963407u;
    uint64_t r = rng >> 11;
    if (r % 16 == 0)
        return special[(r >> 4) % (sizeof special / sizeof special[0])];
    double m = (double)(r >> 10) / (double)(UINT64_C(1) << 43);
    return (r & 1 ? -1 : 1) * m * pow(10, (double)((r >> 4) % 61) - 30);
}

static void fill(struct mmd_diagram *d)
{
    size_t n_out = MMD_NUM_STD_OUTPUTS + N_EXTRA;

    cr_assert_eq(mmd_diagram_alloc(d, 7, 5, n_out), 0);
    d->k.steering_ratio = 16.3;
    for (size_t i = 0; i < d->n_steer; i++)
        d->steer[i] = -0.3 + 0.1 * (double)i;
    for (size_t j = 0; j < d->n_beta; j++)
        d->beta[j] = value();
    for (size_t k = 0; k < n_out; k++) {
        snprintf(d->out_name[k], sizeof d->out_name[k], "out%zu", k);
        snprintf(d->out_unit[k], sizeof d->out_unit[k], "%s", units[k]);
    }
    for (size_t p = 0; p < d->n_steer * d->n_beta; p++) {
        struct mmd_point *pt = &d->pt[p];
        pt->converged = (int)(p % 3 != 0);
        pt->status = p % 3 ? MMD_POINT_OK
                           : p % 2 ? MMD_POINT_TIMEOUT : MMD_POINT_NONE;
        pt->ay_g = value();
        pt->cn = value();
        pt->mz_ext = value();
        pt->drive = value();
        pt->sim_time = fabs(value());
        pt->rhs_evals = (long)(p * 7919 % 100000) - (p == 4 ? 100000 : 0);
        for (size_t k = 0; k < n_out; k++)
            pt->y[k] = value();
    }
}

/* What the row of point (i, j) must read, built with snprintf. */
static void expected_row(const struct mmd_diagram *d, size_t i, size_t j,
                         char *buf, size_t len)
{
    const struct mmd_point *p = mmd_diagram_at(d, i, j);
    const double deg = MMD_DEG_PER_RAD;
    size_t n = 0;

#define ADD(...) n += (size_t)snprintf(buf + n, len - n, __VA_ARGS__)
    char ay[64] = "", cn[64] = "", mz[64] = "", dr[64] = "";

    /* a point that did not converge has empty result cells */
    if (p->converged) {
        snprintf(ay, sizeof ay, "%.10g", p->ay_g);
        snprintf(cn, sizeof cn, "%.10g", p->cn);
        snprintf(mz, sizeof mz, "%.10g", p->mz_ext);
        snprintf(dr, sizeof dr, "%.10g", p->drive);
    }
    ADD("%.10g,%.10g,%.10g,%s,%s,%d", d->steer[i] * deg,
        d->steer[i] * deg * d->k.steering_ratio, d->beta[j] * deg, ay, cn,
        p->converged);
    for (size_t k = 0; k < d->n_out; k++) {
        int angle = strncmp(d->out_unit[k], "rad", 3) == 0;
        if (p->converged)
            ADD(",%.10g", angle ? p->y[k] * deg : p->y[k]);
        else
            ADD(",");
        if (k + 1 == MMD_NUM_STD_OUTPUTS)
            ADD(",%s,%s,%.6g,%ld,%s", mz, dr, p->sim_time,
                p->rhs_evals,
                /* the CSV's words, spelled out here */
                p->status == MMD_POINT_OK ? "ok"
                : p->status == MMD_POINT_TIMEOUT ? "timeout" : "none");
    }
#undef ADD
}

Test(csv, every_cell_as_printf_writes_it)
{
    struct mmd_diagram d;
    char path[] = "/tmp/mmd-test-csv-XXXXXX", line[4096], want[4096];
    char err[512] = "";
    int fd = mkstemp(path);
    FILE *fp;

    cr_assert(fd >= 0);
    close(fd);
    fill(&d);
    cr_assert_eq(mmd_diagram_write_csv(&d, path, err, sizeof err), 0, "%s", err);
    fp = fopen(path, "r");
    cr_assert(fp);
    cr_assert(fgets(line, sizeof line, fp));
    cr_expect_str_eq(line,
                     "delta_deg,handwheel_deg,beta_deg,ay_g,cn,converged,"
                     "out0_m_s,out1_m_s,out2_deg_s,out3_m_s2,out4_m_s2,"
                     "out5_N_m,out6_N,out7_N,out8_deg,mz_ext_N_m,"
                     "drive_torque_N_m,sim_time_s,rhs_evals,status,"
                     "out9_deg,out10,out11_N\n");
    for (size_t i = 0; i < d.n_steer; i++)
        for (size_t j = 0; j < d.n_beta; j++) {
            cr_assert(fgets(line, sizeof line, fp), "row %zu,%zu missing", i, j);
            line[strcspn(line, "\n")] = '\0';
            expected_row(&d, i, j, want, sizeof want);
            cr_expect_str_eq(line, want, "row %zu,%zu", i, j);
        }
    cr_expect_null(fgets(line, sizeof line, fp), "rows beyond the grid");
    fclose(fp);
    unlink(path);
    mmd_diagram_free(&d);
}

Test(csv, unwritable_directory_is_an_error_and_leaves_no_file)
{
    struct mmd_diagram d;
    char err[512] = "";
    struct stat st;

    fill(&d);
    cr_expect_eq(mmd_diagram_write_csv(&d, "/nonexistent-mmd-dir/mmd.csv", err,
                                       sizeof err), -1);
    cr_expect(strstr(err, "/nonexistent-mmd-dir/mmd.csv") != NULL, "%s", err);
    cr_expect_neq(stat("/nonexistent-mmd-dir", &st), 0);
    mmd_diagram_free(&d);
}
