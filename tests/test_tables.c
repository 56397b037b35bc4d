#define _GNU_SOURCE
/*
 * test_tables.c -- the tables a run writes say only what is true: a failed
 * point's result cells in mmd.csv are empty (never 0), and the readers of
 * mmd.csv take such a file back.
 */
#include "cli.h"

#include <math.h>
#include <time.h>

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

TestSuite(tables, .init = cli_setup_checked, .fini = cli_teardown);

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

/* mmd --version: "mmd VERSION", VERSION being what `git describe` says of
 * this checkout (the build's) where git is installed, else the VERSION
 * file. */
Test(tables, version_is_the_checkouts)
{
    char out[4096], want[512] = "", cmd[1200];
    int rc = cli_run("--version", out, sizeof out);

    cr_assert_eq(rc, 0, "%s", out);
    /* the Makefile's rule: git's word where git is there to say it (a
     * fresh machine may have a checkout but no git), else the file's */
    snprintf(cmd, sizeof cmd, "cd %s && { { [ -e .git ] && git describe "
             "--always --dirty 2>/dev/null; } || cat VERSION; }", cli_repo);
    cr_assert_eq(cli_pipe(cmd, 0, want, sizeof want), 0);
    cr_assert_gt(strlen(want), 1);
    char line[600];
    snprintf(line, sizeof line, "mmd %s", want);
    cr_expect_str_eq(out, line);
    /* and it is in the usage */
    cli_run("--help", out, sizeof out);
    cr_expect(strstr(out, "mmd --version"), "%s", out);
}

/* The value of "key": in the JSON text, as written (up to , or newline). */
static void json_value(const char *text, const char *key, char *buf,
                       size_t len)
{
    char pat[128];
    const char *p;
    size_t n;

    snprintf(pat, sizeof pat, "\"%s\":", key);
    p = strstr(text, pat);
    cr_assert_not_null(p, "no %s in run.json", key);
    p += strlen(pat);
    p += strspn(p, " \t");
    n = strcspn(p, ",\n}");
    cr_assert_lt(n, len);
    memcpy(buf, p, n);
    buf[n] = '\0';
}

/* run.json: numbers as JSON numbers in their shortest form, the unit of
 * each output as in mmd.csv, the version, the model file's SHA-256 (as
 * sha256sum computes it), the start time in UTC and the host. */
Test(tables, run_json_says_what_ran_in_plain_numbers)
{
    char out[1 << 16], v[256], want[600], cmd[1200], host[256];
    char path[512], *text, *csv;
    time_t before = time(NULL), after;
    struct tm tm;
    int rc = cli_run("diagram --steer -2:2:2 --beta -2:2:1 -o r --no-plot -q "
                     "--set vehicle.cg_height=0.542", out, sizeof out);

    after = time(NULL);
    cr_assert_eq(rc, 0, "%s", out);
    snprintf(path, sizeof path, "%s/r/run.json", cli_dir);
    text = cli_slurp(path, NULL);
    cr_assert_not_null(text);
    /* a real parameter is a number, and the shortest that reads back */
    json_value(text, "vehicle.cg_height", v, sizeof v);
    cr_expect_str_eq(v, "0.542");
    json_value(text, "speed_kph", v, sizeof v);
    cr_expect_str_eq(v, "70");
    json_value(text, "vehicle.sprung_mass", v, sizeof v);
    cr_expect_str_eq(v, "1527");
    /* a choice stays a string */
    json_value(text, "tire.front.model", v, sizeof v);
    cr_expect_str_eq(v, "\"mf\"");
    /* no number anywhere is a string of digits */
    for (const char *p = strstr(text, "\"parameters\""); p && *p != '}'; p++)
        if (p[0] == ':' && p[1] == '\t' && p[2] == '"')
            cr_expect(!(p[3] >= '0' && p[3] <= '9') && p[3] != '-',
                      "a number as a string: %.40s", p);
    /* r as in the CSV: its column r_deg_s, in deg/s */
    cr_expect(strstr(text, "\"name\":\t\"r\",\n\t\t\t\"column\":\t\"r_deg_s\",\n"
                           "\t\t\t\"unit\":\t\"deg/s\""), "%s", text);
    snprintf(path, sizeof path, "%s/r/mmd.csv", cli_dir);
    csv = cli_slurp(path, NULL);
    cr_assert_not_null(csv);
    cr_expect(strstr(csv, ",r_deg_s,"));
    free(csv);
    /* the version, as mmd --version says it */
    cli_run("--version", out, sizeof out);
    out[strcspn(out, "\n")] = '\0';
    json_value(text, "mmd_version", v, sizeof v);
    snprintf(want, sizeof want, "\"%.200s\"", out + 4);
    cr_expect_str_eq(v, want);
    /* the model file's hash */
    json_value(text, "path", v, sizeof v);
    snprintf(cmd, sizeof cmd, "sha256sum %s | cut -c1-64", v);
    cr_assert_eq(cli_pipe(cmd, 0, want, sizeof want), 0);
    want[strcspn(want, "\n")] = '\0';
    cr_assert_eq(strlen(want), 64);
    json_value(text, "sha256", v, sizeof v);
    cr_expect(strlen(v) == 66 && strncmp(v + 1, want, 64) == 0, "%s vs %s", v,
              want);
    /* the start, ISO 8601 in UTC, within the run */
    json_value(text, "start_time_utc", v, sizeof v);
    memset(&tm, 0, sizeof tm);
    cr_assert_not_null(strptime(v, "\"%Y-%m-%dT%H:%M:%SZ\"", &tm), "%s", v);
    time_t t = timegm(&tm);
    cr_expect(t >= before - 1 && t <= after + 1, "%s", v);
    /* the host */
    cr_assert_eq(gethostname(host, sizeof host), 0);
    json_value(text, "host", v, sizeof v);
    snprintf(want, sizeof want, "\"%.255s\"", host);
    cr_expect_str_eq(v, want);
    free(text);
}

/* A run.json with numbers serves mmd plot, --resume and maneuver --mmd. */
Test(tables, the_readers_of_run_json_take_numbers)
{
    char out[1 << 16], cmd[2048];
    int rc = cli_run("diagram --steer -2:2:2 --beta -2:2:1 -o r --no-plot -q",
                     out, sizeof out);

    cr_assert_eq(rc, 0, "%s", out);
    rc = cli_run("plot r", out, sizeof out);
    cr_expect_eq(rc, 0, "%s", out);
    rc = cli_run("diagram --resume r -q", out, sizeof out);
    cr_expect_eq(rc, 0, "%s", out);
    /* a manoeuvre's own MMD (m1/mmd/), taken again by a second one */
    snprintf(cmd, sizeof cmd, "maneuver %s/scenarios/step-steer-70kph.ini "
             "--steer -2:2:2 --beta -2:2:1 -o m1 --no-plot -q", cli_repo);
    rc = cli_run(cmd, out, sizeof out);
    cr_assert_eq(rc, 0, "%s", out);
    snprintf(cmd, sizeof cmd, "maneuver %s/scenarios/step-steer-70kph.ini "
             "--mmd m1/mmd -o m2 --no-plot -q", cli_repo);
    rc = cli_run(cmd, out, sizeof out);
    cr_expect_eq(rc, 0, "--mmd of a matching run: %s", out);
}

/* The schemas can fail: a run.json, a metrics.json and a maneuver.json
 * with one thing wrong each are refused, the message naming the file and
 * the place in it. */
Test(tables, an_invalid_file_is_named_with_the_place_in_it)
{
    char out[1 << 16], cmd[2048];
    int rc = cli_run("diagram --steer -2:2:2 --beta -2:2:1 -o r --no-plot -q",
                     out, sizeof out);

    cr_assert_eq(rc, 0, "%s", out);
    snprintf(cmd, sizeof cmd, "%s/tools/validate-json %s/r", cli_repo, cli_dir);
    cr_expect_eq(cli_pipe(cmd, 1, out, sizeof out), 0, "%s", out);
    /* a number as a string, deep in the file */
    cr_assert_eq(cli_sh("mkdir bad && sed 's/cg_height\":\\t0.542/"
                        "cg_height\":\\t\"0.542\"/' r/run.json > "
                        "bad/run.json && ! cmp -s r/run.json bad/run.json"), 0);
    snprintf(cmd, sizeof cmd, "%s/tools/validate-json %s/bad/run.json",
             cli_repo, cli_dir);
    cr_expect_eq(cli_pipe(cmd, 1, out, sizeof out), 1, "%s", out);
    cr_expect(strstr(out, "bad/run.json: .parameters.vehicle.cg_height: "
                          "'0.542' is not valid"), "%s", out);
    /* a headline metric missing */
    cr_assert_eq(cli_sh("grep -v '^\t\"max_ay_g\"' r/metrics.json > "
                        "bad/metrics.json"), 0);
    snprintf(cmd, sizeof cmd, "%s/tools/validate-json %s/bad/metrics.json",
             cli_repo, cli_dir);
    cr_expect_eq(cli_pipe(cmd, 1, out, sizeof out), 1, "%s", out);
    cr_expect(strstr(out, "bad/metrics.json: (top): 'max_ay_g' is a required "
                          "property"), "%s", out);
    /* an output without its CSV unit */
    cr_assert_eq(cli_sh("sed '0,/\"unit\":\t\"m\\/s\",/{//d}' r/run.json > "
                        "bad2.json && mkdir bad2 && mv bad2.json bad2/run.json"),
                 0);
    snprintf(cmd, sizeof cmd, "%s/tools/validate-json %s/bad2", cli_repo,
             cli_dir);
    cr_expect_eq(cli_pipe(cmd, 1, out, sizeof out), 1, "%s", out);
    cr_expect(strstr(out, "bad2/run.json: .outputs[0]: 'unit' is a required "
                          "property"), "%s", out);
    cli_sh("rm -rf bad bad2"); /* not left for the teardown's check */
}

/* A small study: its study.json and every case's files follow their
 * schemas (checked by the teardown, as after every test here). */
Test(tables, a_study_writes_valid_json)
{
    char out[1 << 16], cmd[2048];
    int rc;

    cli_write_text("scen.ini", "[scenario]\nspeed_kph = 70\n[grid]\n"
                               "steer = -2:2:2\nbeta = -2:2:1\n");
    cli_write_text("study.ini", "[sweep]\nname = s\nscenario = scen.ini\n"
                                "vary = speed_kph\nspeed_kph = 60:80:20\n");
    rc = cli_run("sweep study.ini -o st -q", out, sizeof out);
    cr_assert_eq(rc, 0, "%s", out);
    cr_assert(cli_exists("st/study.json"), "%s", out);
    snprintf(cmd, sizeof cmd, "%s/tools/validate-json %s/st", cli_repo, cli_dir);
    cr_expect_eq(cli_pipe(cmd, 1, out, sizeof out), 0, "%s", out);
}

/* crosscheck.csv (--method both): a method's CN and AY are empty where it
 * did not converge, the differences where either did not; never 0. */
Test(tables, crosscheck_leaves_what_failed_empty)
{
    char out[1 << 16], path[512], *text, *line, *save = NULL, *f[16];
    size_t rows = 0, failed = 0;
    int rc = diagram_of("fault_band", "--steer -2:2:2 --beta -7.2:7.2:0.4 "
                        "--method both -o x --no-plot -q", out, sizeof out);

    cr_assert_eq(rc, 0, "%s", out);
    snprintf(path, sizeof path, "%s/x/crosscheck.csv", cli_dir);
    text = cli_slurp(path, NULL);
    cr_assert_not_null(text);
    line = strtok_r(text, "\n", &save);
    cr_assert_str_eq(line, "delta_deg,beta_deg,cn_dynamic,cn_steady,dcn,"
                           "ay_dynamic_g,ay_steady_g,day_g,converged_dynamic,"
                           "converged_steady");
    while ((line = strtok_r(NULL, "\n", &save))) {
        cr_assert_eq(fields(line, f, 16), 10);
        int a = strcmp(f[8], "1") == 0, b = strcmp(f[9], "1") == 0;
        const int have[8] = {1, 1, a, b, a && b, a, b, a && b};
        rows++;
        failed += !(a && b);
        for (int k = 0; k < 8; k++)
            cr_expect_eq(f[k][0] != '\0', have[k], "row %zu, column %d: '%s'",
                         rows, k + 1, f[k]);
    }
    cr_expect_eq(rows, 3 * 37);
    cr_expect_gt(failed, 0, "no failed point: the test shows nothing");
    free(text);
}
