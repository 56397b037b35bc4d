/*
 * test_tables.c -- the tables a run writes say only what is true: a failed
 * point's result cells in mmd.csv are empty (never 0), and the readers of
 * mmd.csv take such a file back.
 */
#include "cli.h"

#include <math.h>

#define TP BUILD_DIR "/tests/plugins/"

/* `mmd diagram` of test plugin NAME (a .so of tests/plugins) with ARGS. */
static int diagram_of(const char *name, const char *args, char *out,
                      size_t outlen)
{
    char cmd[2048];

    snprintf(cmd, sizeof cmd, "diagram --model %s/" TP "%s.so %s", cli_repo,
             name, args);
    return cli_run(cmd, out, outlen);
}

TestSuite(tables, .init = cli_setup, .fini = cli_teardown);

/* The columns of mmd.csv that are not a point's result: the grid point,
 * and what became of it. */
static int not_a_result(const char *column)
{
    static const char *const keep[] = {"delta_deg", "handwheel_deg", "beta_deg",
                                       "converged", "sim_time_s", "rhs_evals",
                                       "status"};
    for (size_t k = 0; k < sizeof keep / sizeof *keep; k++)
        if (strcmp(column, keep[k]) == 0)
            return 1;
    return 0;
}

/* Split line (in place) on commas into at most max fields. */
static size_t fields(char *line, char **f, size_t max)
{
    size_t n = 0;

    line[strcspn(line, "\r\n")] = '\0';
    for (char *p = line;; p++) {
        if (n < max)
            f[n++] = p;
        p = strchr(p, ',');
        if (!p)
            return n;
        *p = '\0';
    }
}

/* Check scratch/DIR/mmd.csv: in every row with converged = 0 each result
 * cell is empty, in every other row none is.  Returns the failed rows. */
static size_t check_failed_rows(const char *dir, const char *want_status)
{
    char path[512], *text, *line, *save = NULL;
    char *head[256], *row[256], head_buf[8192];
    size_t nh = 0, failed = 0, rows = 0;
    int conv = -1, status = -1;

    snprintf(path, sizeof path, "%s/%s/mmd.csv", cli_dir, dir);
    text = cli_slurp(path, NULL);
    cr_assert_not_null(text, "%s", path);
    line = strtok_r(text, "\n", &save);
    cr_assert_not_null(line);
    snprintf(head_buf, sizeof head_buf, "%s", line);
    nh = fields(head_buf, head, 256);
    for (size_t k = 0; k < nh; k++) {
        if (strcmp(head[k], "converged") == 0)
            conv = (int)k;
        if (strcmp(head[k], "status") == 0)
            status = (int)k;
    }
    cr_assert(conv >= 0 && status >= 0, "%s: no converged or status column", path);
    while ((line = strtok_r(NULL, "\n", &save))) {
        size_t n = fields(line, row, 256);
        int ok;
        cr_assert_eq(n, nh, "%s row %zu: %zu fields, header %zu", path, rows + 1,
                     n, nh);
        rows++;
        ok = strcmp(row[conv], "1") == 0;
        if (!ok) {
            failed++;
            cr_expect_str_eq(row[conv], "0");
            cr_expect_str_neq(row[status], "ok", "row %zu", rows);
            if (want_status)
                cr_expect_str_eq(row[status], want_status, "row %zu", rows);
        } else {
            cr_expect_str_eq(row[status], "ok", "row %zu", rows);
        }
        for (size_t k = 0; k < n; k++) {
            if (not_a_result(head[k])) {
                cr_expect_neq(row[k][0], '\0', "%s row %zu: %s empty", path,
                              rows, head[k]);
                continue;
            }
            if (ok)
                cr_expect_neq(row[k][0], '\0', "%s row %zu (converged): %s "
                              "empty", path, rows, head[k]);
            else
                cr_expect_eq(row[k][0], '\0', "%s row %zu (status %s): %s is "
                             "'%s', not empty", path, rows, row[status],
                             head[k], row[k]);
        }
    }
    free(text);
    return failed;
}

/* A model that fails in a band of sideslip: its rows have no results (not
 * zeros), and mmd plot reads the file back. */
Test(tables, a_failed_point_has_empty_result_cells)
{
    char out[1 << 16];
    int rc = diagram_of("fault_band", "--steer -2:2:2 "
                     "--beta -7.2:7.2:0.4 -o band --no-plot -q",
                     out, sizeof out);

    cr_assert_eq(rc, 0, "%s", out);
    cr_expect_eq(check_failed_rows("band", "model_error"), 6);
    rc = cli_run("plot band", out, sizeof out);
    cr_expect_eq(rc, 0, "mmd plot of a table with empty cells: %s", out);
    cr_expect(cli_exists("band/mmd.png"));
}

/* A model that crashes: its points are lost with the crash for status. */
Test(tables, a_crashed_point_has_empty_result_cells)
{
    char out[1 << 16];
    int rc = diagram_of("fault_null", "--steer -2:2:2 "
                     "--beta -7:7:1 -o crash --no-plot -q",
                     out, sizeof out);

    cr_assert_eq(rc, 4, "%s", out);
    cr_expect_gt(check_failed_rows("crash", "crashed:SIGSEGV"), 0);
    /* and it is compared with another as it is */
    rc = diagram_of("good", "--steer -2:2:2 --beta -7:7:1 "
                 "-o good --no-plot -q", out, sizeof out);
    cr_assert_eq(rc, 0, "%s", out);
    rc = cli_run("compare crash good -o both --no-plot", out, sizeof out);
    cr_expect_eq(rc, 0, "%s", out);
}
