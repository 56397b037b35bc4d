/*
 * test_report.c -- report.html beside every run's outputs (report/report.h):
 * written by diagram, compare, maneuver and sweep, skipped with
 * --no-report, rewritten the same by `mmd report DIR` from the folder
 * alone, self-contained, and, in headless Chromium
 * (tests/report_browser.py), drawn without a console error, with the
 * tooltip of a point showing mmd.csv's values, the time slider
 * trajectory.csv's, the cases sorting as study.csv's, and a screenshot
 * that is not blank.
 */
#include "cli.h"

#define GRID "--steer -10:10:5 --beta -6:6:2"

static char out[1 << 16];

static void run_ok(const char *args, int want)
{
    int rc = cli_run(args, out, sizeof out);
    cr_assert_eq(rc, want, "mmd %s: exit %d, not %d:\n%s", args, rc, want,
                 out);
}

static void write_study(void)
{
    char text[2048];

    snprintf(text, sizeof text,
             "[sweep]\nscenario = %s/scenarios/paper-70kph.ini\n"
             "vary = speed_kph\nspeed_kph = 50 70 90\n"
             "sensitivity = tire.rear.mu_scale\n"
             "[grid]\nsteer = -10:10:5\nbeta = -6:6:2\n",
             cli_repo);
    cli_write_text("s.ini", text);
}

static int has_report(const char *dir)
{
    char name[128];

    snprintf(name, sizeof name, "%.100s/report.html", dir);
    return cli_exists(name);
}

static char *report_of(const char *dir)
{
    char path[2048];
    char *text;

    snprintf(path, sizeof path, "%s/%s/report.html", cli_dir, dir);
    text = cli_slurp(path, NULL);
    cr_assert_not_null(text, "no %s", path);
    return text;
}

TestSuite(report, .init = cli_setup, .fini = cli_teardown, .timeout = 240);

/* Every kind of report in a real browser. */
Test(report, every_kind_in_a_browser)
{
    char cmd[4096];
    int rc;

    run_ok("diagram " GRID " -q -o d", 0);
    run_ok("diagram " GRID " --model multibody14 -q -o d2", 0);
    /* a grid with failed points (exit 4: too few converged) */
    snprintf(cmd, sizeof cmd, "diagram --model %s/" BUILD_DIR
             "/tests/plugins/fault_band.so --steer -10:10:5 "
             "--beta -6:6:0.25 -q -o f 2>/dev/null", cli_repo);
    run_ok(cmd, 4);
    run_ok("compare d d2 -o c", 0);
    snprintf(cmd, sizeof cmd, "maneuver %s/scenarios/iso3888-1-70kph.ini "
             "--model bicycle3dof --handwheel -320:320:80 --beta -9:9:3 -q "
             "-o m", cli_repo);
    run_ok(cmd, 0);
    write_study();
    run_ok("sweep s.ini -j 2 -q -o s", 0);
    cr_assert(has_report("d") && has_report("d2") && has_report("f") &&
              has_report("c") && has_report("m") && has_report("s"));
    snprintf(cmd, sizeof cmd, "cd %s && /usr/bin/python3 %s/tests/"
             "report_browser.py diagram=d diagram=f compare=c,d maneuver=m "
             "study=s",
             cli_dir, cli_repo);
    rc = cli_pipe(cmd, 1, out, sizeof out);
    cr_assert_eq(rc, 0, "report_browser.py exit %d:\n%s", rc, out);
}

/* A multi-model scenario: each model's folder and the comparison. */
Test(report, a_multi_model_run_has_one_per_folder)
{
    char cmd[4096];

    snprintf(cmd, sizeof cmd, "diagram %s/scenarios/fidelity-70kph.ini "
             GRID " -q -o fid", cli_repo);
    run_ok(cmd, 0);
    cr_assert(has_report("fid"));
    cr_assert(has_report("fid/bicycle3dof"));
    cr_assert(has_report("fid/multibody14"));
    {
        char *text = report_of("fid");
        cr_expect(strstr(text, "\"kind\":\"compare\""));
        cr_expect(strstr(text, "\"name\":\"multibody14\""));
        free(text);
    }
}

/* --no-report leaves it out, and nothing else; where it would do
 * nothing it is refused. */
Test(report, no_report_skips_it)
{
    char cmd[4096];

    run_ok("diagram " GRID " -q --no-report -o d", 0);
    cr_expect(cli_exists("d/mmd.csv") && cli_exists("d/mmd.png"));
    cr_expect(!has_report("d"));
    run_ok("diagram " GRID " --model multibody14 -q -o d2", 0);
    run_ok("compare d d2 --no-report -o c", 0);
    cr_expect(cli_exists("c/compare.csv") && !has_report("c"));
    snprintf(cmd, sizeof cmd, "maneuver %s/scenarios/iso3888-1-70kph.ini "
             "--model bicycle3dof --handwheel -320:320:160 --beta -9:9:9 -q "
             "--no-plot --no-report -o m", cli_repo);
    run_ok(cmd, 0);
    cr_expect(cli_exists("m/trajectory.csv") && !has_report("m"));
    write_study();
    run_ok("sweep s.ini -j 2 -q --no-plot --no-report -o s", 0);
    cr_expect(cli_exists("s/study.csv") && !has_report("s"));
    run_ok("sweep collect s -q --no-plot", 0);
    cr_expect(has_report("s"), "collect writes the report");
    run_ok("sweep s.ini -q --shard 0/2 --no-report -o s2 2>&1", 1);
    cr_expect(strstr(out, "--no-report with --shard would do nothing"),
              "%s", out);
}

/* `mmd report DIR` writes from the folder's files alone the same page the
 * run wrote: the report holds nothing the files do not. */
Test(report, rewritten_the_same_from_the_folder)
{
    static const char *const dirs[] = {"d", "c", "m", "s"};
    char cmd[4096];

    run_ok("diagram " GRID " -q -o d", 0);
    run_ok("diagram " GRID " --model multibody14 -q -o d2", 0);
    run_ok("compare d d2 -o c", 0);
    snprintf(cmd, sizeof cmd, "maneuver %s/scenarios/iso3888-1-70kph.ini "
             "--model bicycle3dof --handwheel -320:320:160 --beta -9:9:9 -q "
             "--no-plot -o m", cli_repo);
    run_ok(cmd, 0);
    write_study();
    run_ok("sweep s.ini -j 2 -q --no-plot -o s", 0);
    for (size_t k = 0; k < sizeof dirs / sizeof *dirs; k++) {
        char *before = report_of(dirs[k]), *after;

        snprintf(cmd, sizeof cmd, "report %s -q", dirs[k]);
        run_ok(cmd, 0);
        after = report_of(dirs[k]);
        cr_expect_str_eq(after, before, "mmd report %s wrote another page",
                         dirs[k]);
        free(before);
        free(after);
    }
    /* mmd plot DIR --refit changes metrics.json: the report follows */
    {
        char *text = report_of("d");
        cr_expect_null(strstr(text, "grid_fit"));
        free(text);
        run_ok("plot d --refit", 0);
        text = report_of("d");
        cr_expect(strstr(text, "grid_fit"), "the report shows the metrics.json "
                  "mmd plot --refit wrote");
        free(text);
    }
    /* nothing but report.html is left behind or changed */
    cr_expect_eq(cli_sh("ls -A d | tr '\\n' ' ' | grep -qx "
                        "'metrics.json mmd.csv mmd.png mmd.svg report.html "
                        "run.json '"),
                 0);
}

/* One file: nothing loaded from elsewhere, and text from the files cannot
 * end the data's <script> element. */
Test(report, self_contained)
{
    char *text, *data;

    run_ok("diagram " GRID " -q -o d", 0);
    text = report_of("d");
    cr_expect_null(strstr(text, "<link"));
    cr_expect_null(strstr(text, " src="));
    cr_expect_null(strstr(text, "@import"));
    /* url(#clip0) only: references inside the page */
    for (const char *p = text; (p = strstr(p, "url(")); p++)
        cr_expect(p[4] == '#', "%.40s", p);
    data = strstr(text, "<script type=\"application/json\" id=\"mmd-data\">");
    cr_assert_not_null(data);
    {
        const char *end = strstr(data, "</script>");
        int n = 0;
        cr_expect(end && strncmp(end, "</script>\n<script>\n", 19) == 0,
                  "the data ends at its own </script>");
        for (const char *p = text; (p = strstr(p, "</script>")); p++)
            n++;
        cr_expect_eq(n, 2, "%d </script> in the page, not 2", n);
    }
    free(text);
    /* a label with markup in run.json stays text */
    cr_assert_eq(cli_sh("sed -i 's|\"vehicle\":\\t\"model defaults\"|"
                        "\"vehicle\":\\t\"</script><b>x\"|' d/run.json && "
                        "grep -q '</script><b>x' d/run.json"),
                 0);
    run_ok("report d -q", 0);
    text = report_of("d");
    cr_expect_null(strstr(text, "</script><b>x"));
    cr_expect(strstr(text, "\\u003c/script>\\u003cb>x"));
    free(text);
}

Test(report, command_errors)
{
    run_ok("report", 1);
    cr_expect(strstr(out, "mmd report DIR"), "%s", out);
    cr_assert_eq(cli_sh("mkdir empty"), 0);
    run_ok("report empty", 5);
    cr_expect(strstr(out, "empty: no mmd output here"), "%s", out);
    run_ok("report a b", 1);
    run_ok("report --nope d", 1);
    cr_expect(strstr(out, "unknown option"), "%s", out);
}
