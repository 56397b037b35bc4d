/*
 * test_cli.c -- the command line as the tools engineers use: one grammar
 * for options and their values in every command, refusals with the
 * message and exit code each case documents, the nearest option, command,
 * section or key suggested, and every error said as "mmd: error: ...".
 * Runs the mmd binary as a user would, in a scratch folder.
 */
#include <criterion/criterion.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/settings.h"
#include "core/status.h"
#include "plugin-api.h"
#include "cli.h"

TestSuite(cli, .init = cli_setup, .fini = cli_teardown);

/* A grid of one point, fast enough to run many times. */
#define ONE "--steer 0 --beta 0 -q --no-plot"

/* out holds "mmd: error: " followed by want, and every line that says
 * "error" says it so. */
static void expect_error(const char *out, const char *want)
{
    char pat[1024];

    snprintf(pat, sizeof pat, "mmd: error: %s", want);
    cr_expect(strstr(out, pat), "want '%s' in:\n%s", pat, out);
    for (const char *l = out; *l;) {
        size_t len = strcspn(l, "\n");
        char line[4096];

        snprintf(line, sizeof line, "%.*s", (int)len, l);
        if (strstr(line, "error"))
            cr_expect(strncmp(line, "mmd: error: ", 12) == 0,
                      "an error line not in the house style: %s", line);
        l += len + (l[len] == '\n');
    }
}

/* Every form of a value-taking option runs, the same in each command. */
Test(cli, option_values_spaced_joined_or_with_equals)
{
    static const char *const forms[] = {
        "-j1", "-j 1", "--jobs 1", "--jobs=1", "--beta=0 -j1", "-ooo"};
    char out[8192], cmd[256];

    for (size_t i = 0; i < sizeof forms / sizeof forms[0]; i++) {
        snprintf(cmd, sizeof cmd, "diagram " ONE " -o o %s", forms[i]);
        cr_expect_eq(cli_run(cmd, out, sizeof out), MMD_EXIT_OK, "%s: %s",
                     forms[i], out);
    }
    cr_expect(cli_exists("oo/mmd.csv"), "-ooo did not write to oo");
    /* -j=1 would read "=1" in getopt's grammar: refused with the forms */
    cr_expect_eq(cli_run("diagram " ONE " -o o -j=1", out, sizeof out),
                 MMD_EXIT_USAGE, "%s", out);
    expect_error(out, "-j=1: a short option takes its value as -j 1 or -j1");
    cr_expect_eq(cli_run("sweep -j=2 s.ini", out, sizeof out), MMD_EXIT_USAGE,
                 "%s", out);
    expect_error(out, "-j=2: a short option");
    /* sweep reads -j the same way (the count is checked before the file) */
    cr_expect_eq(cli_run("sweep -j0 s.ini", out, sizeof out), MMD_EXIT_USAGE,
                 "%s", out);
    expect_error(out, "-j expects 1..");
    cr_expect_eq(cli_run("sweep --jobs=0 s.ini", out, sizeof out),
                 MMD_EXIT_USAGE, "%s", out);
    expect_error(out, "-j expects 1..");
}

/* --steer and --handwheel are one grid given twice: refused as in a
 * file, where the same pair always was. */
Test(cli, steer_and_handwheel_together_are_refused)
{
    char out[8192];

    cr_expect_eq(cli_run("diagram --steer -1:1:1 --handwheel -16:16:16 "
                         "--beta 0 -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "--handwheel: give grid.steer (--steer, road-wheel deg) "
                      "or grid.handwheel (--handwheel, steering-wheel deg), "
                      "not both");
    cli_write_text("s.ini", "[scenario]\nspeed_kph = 70\n[grid]\nsteer = 0\n"
                            "handwheel = 0\nbeta = 0\n");
    cr_expect_eq(cli_run("diagram s.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "s.ini:5: give grid.steer");
    /* one of them replaces the other given in a file */
    cli_write_text("h.ini", "[scenario]\nspeed_kph = 70\n[grid]\n"
                            "handwheel = -16:16:16\nbeta = 0\n");
    cr_expect_eq(cli_run("diagram h.ini --steer 0 -q --no-plot -o o", out,
                         sizeof out), MMD_EXIT_OK, "%s", out);
    cr_expect(!cli_exists("o/tmp"));
}

/* A step that misses the end is refused with the two steps that fit,
 * computed here from the span: 18 / 26 and 18 / 25. */
Test(cli, range_whose_step_misses_the_end_is_refused)
{
    char out[8192], want[256];

    snprintf(want, sizeof want, "--beta: grid.beta: '-9:9:0.7': 0.7 does not "
             "divide 18; steps that fit: %.9g (26 steps) or %.9g (25 steps)",
             18.0 / 26, 18.0 / 25);
    cr_expect_eq(cli_run("diagram --steer 0 --beta -9:9:0.7 -q -o o", out,
                         sizeof out), MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, want);
    cr_expect(!cli_exists("o"));
    cli_write_text("s.ini", "[scenario]\nspeed_kph = 70\n[grid]\n"
                            "beta = -9:9:0.7\nsteer = 0\n");
    cr_expect_eq(cli_run("diagram s.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "s.ini:4: grid.beta: '-9:9:0.7': 0.7 does not divide 18");
    /* a step longer than the span: one step fits */
    cr_expect_eq(cli_run("diagram --steer 0:0.5:1 --beta 0 -q -o o", out,
                         sizeof out), MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "--steer: grid.steer: '0:0.5:1': 1 does not divide 0.5; "
                      "the step that fits: 0.5 (1 step)");
    /* the suggested step, as printed, runs and ends at the end */
    cr_expect_eq(cli_run("diagram --steer 0 --beta -9:9:0.692307692 -q "
                         "--no-plot -o o", out, sizeof out), MMD_EXIT_OK,
                 "%s", out);
    cr_expect_eq(cli_csv_rows("o"), 27);
}

Test(cli, ranges_that_fit_parse_and_end_at_the_end)
{
    struct mmd_range r;
    char err[256];

    cr_assert_eq(mmd_range_parse("0.814:1.214:0.1", &r, err, sizeof err), 0,
                 "%s", err);
    cr_expect_eq(mmd_range_count(&r), 5);
    cr_assert_eq(mmd_range_parse("-9:9:0.72", &r, err, sizeof err), 0, "%s",
                 err);
    cr_expect_eq(mmd_range_count(&r), 26);
    cr_expect_float_eq(mmd_range_value(&r, 25), 9.0, 1e-12);
    cr_expect_neq(mmd_range_parse("-9:9:0.7", &r, err, sizeof err), 0);
    cr_expect_neq(mmd_range_parse("40:160:7", &r, err, sizeof err), 0);
    /* 120 / 18 and 120 / 17 */
    cr_expect(strstr(err, "steps that fit: 6.66666667 (18 steps) or "
                          "7.05882353 (17 steps)"), "%s", err);
}

/* Every FROM:TO:STEP the shipped scenarios give still parses (the shipped
 * optimisation's LO:HI bounds are its own: test_optimize runs it). */
Test(cli, shipped_scenario_ranges_fit)
{
    DIR *d = opendir("scenarios");
    struct dirent *e;
    int ranges = 0;

    cr_assert_not_null(d);
    while ((e = readdir(d))) {
        struct mmd_settings s = {0};
        char path[512], err[2048];
        size_t n = strlen(e->d_name);

        if (n < 4 || strcmp(e->d_name + n - 4, ".ini") != 0)
            continue;
        snprintf(path, sizeof path, "scenarios/%s", e->d_name);
        cr_assert_eq(mmd_settings_read_ini(&s, path, err, sizeof err), 0,
                     "%s", err);
        for (size_t i = 0; i < s.n; i++) {
            struct mmd_range r;
            const char *v = s.v[i].value;

            if (!strchr(v, ':') || strspn(v, "0123456789.-+:eE ") != strlen(v))
                continue;
            /* an optimisation's [variables] are LO:HI bounds, which
             * optimize_file.c reads (test_optimize), not ranges */
            if (strncmp(s.v[i].key, "variables.", 10) == 0)
                continue;
            ranges++;
            cr_expect_eq(mmd_range_parse(v, &r, err, sizeof err), 0,
                         "%s:%d: %s", path, s.v[i].line, err);
        }
        mmd_settings_free(&s);
    }
    closedir(d);
    cr_expect_gt(ranges, 3);
}

/* The slowest run: a 1 g turn of radius one wheelbase, V = sqrt(l g).
 * With l = 4 m that is 22.547 km/h: 22.5 is refused, 22.6 runs. */
Test(cli, speed_below_the_slowest_is_refused)
{
    char out[8192];
    double v_min = sqrt(4.0 * 9.80665) * 3.6;

    cr_assert(v_min > 22.5 && v_min < 22.6, "%g", v_min);
    cr_expect_eq(cli_run("diagram --set vehicle.wheelbase=4 --speed 22.5 "
                         ONE " -o o", out, sizeof out), MMD_EXIT_CONFIG, "%s",
                 out);
    expect_error(out, "--speed: scenario.speed_kph: 22.5 km/h is below the "
                      "slowest speed for this car, 22.6 km/h");
    cr_expect(!cli_exists("o"));
    cr_expect_eq(cli_run("diagram --set vehicle.wheelbase=4 --speed 22.6 "
                         ONE " -o o", out, sizeof out), MMD_EXIT_OK, "%s",
                 out);
    cr_expect_eq(cli_run("diagram --model multibody14 --set "
                         "vehicle.wheelbase=4 --speed 22.5 " ONE " -o m", out,
                         sizeof out), MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "--speed: scenario.speed_kph: 22.5 km/h is below");
    /* the case, in a file */
    cli_write_text("s.ini", "[scenario]\nspeed_kph = 1\n");
    cr_expect_eq(cli_run("diagram s.ini " ONE " -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "s.ini:2: scenario.speed_kph: 1 km/h is below");
}

/* An unknown option gets the nearest one and a pointer to --help, not the
 * whole help; the same in every command. */
Test(cli, unknown_option_suggests_the_nearest)
{
    static const struct {
        const char *args, *want;
    } cases[] = {
        {"diagram --stear 1", "unknown option --stear; did you mean --steer? "
                              "(mmd diagram --help lists the options)"},
        {"maneuver --mdd x", "unknown option --mdd; did you mean --mmd?"},
        {"diagram --resum x", "unknown option --resum; did you mean --resume?"},
        {"compare a b --no-plt", "unknown option --no-plt; did you mean "
                                 "--no-plot? (mmd compare --help"},
        {"plot d --help-me", "unknown option --help-me; did you mean --help?"},
        {"sweep s.ini --shrd 0/2", "unknown option --shrd; did you mean "
                                   "--shard?"},
        {"sweep collect d --if-complet", "unknown option --if-complet; did you "
                                         "mean --if-complete?"},
        {"plugin check bicycle3dof --jsn", "unknown option --jsn; did you mean "
                                           "--json?"},
        {"plugin check --vehicle", "--vehicle needs a value"},
        {"diagram --beta", "--beta needs a value"},
        {"diagam", "unknown command 'diagam'; did you mean 'diagram'?"},
        {"plugin lst", "plugin: unknown subcommand 'lst'; did you mean "
                       "'list'?"},
    };
    char out[16384];

    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        cr_expect_eq(cli_run(cases[i].args, out, sizeof out), MMD_EXIT_USAGE,
                     "%s: %s", cases[i].args, out);
        expect_error(out, cases[i].want);
        cr_expect(!strstr(out, "usage:"), "%s printed the help:\n%s",
                  cases[i].args, out);
    }
}

/* [grd] is a section nobody reads: the nearest section is suggested. */
Test(cli, unknown_section_suggests_the_nearest)
{
    char out[8192];

    cli_write_text("s.ini", "[scenario]\nspeed_kph = 70\n[grd]\nbeta = 0\n");
    cr_expect_eq(cli_run("diagram s.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "s.ini:4: unknown section [grd] for key 'grd.beta' (did "
                      "you mean [grid]?)");
    cli_write_text("v.ini", "[tyre.front]\nmodel = linear\n");
    cr_expect_eq(cli_run("diagram --vehicle v.ini " ONE " -o o", out,
                         sizeof out), MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "v.ini:2: unknown section [tyre.front] for key "
                      "'tyre.front.model' (did you mean [tire.front]?)");
    /* a known section's unknown key still gets the nearest key */
    cli_write_text("k.ini", "[tire.front]\nmodl = linear\n");
    cr_expect_eq(cli_run("diagram --vehicle k.ini " ONE " -o o", out,
                         sizeof out), MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "k.ini:2: unknown key 'tire.front.modl' for model "
                      "bicycle3dof (did you mean 'tire.front.model'?)");
}

/* compare without -o writes out/compare-A-B, and says so. */
Test(cli, compare_without_o_writes_the_default_folder)
{
    char out[8192];

    cr_assert_eq(cli_run("diagram --steer -1:1:1 --beta -1:1:1 -q --no-plot "
                         "-o runs/a", out, sizeof out), MMD_EXIT_OK, "%s", out);
    cr_assert_eq(cli_run("diagram --steer -1:1:1 --beta -1:1:1 -q --no-plot "
                         "-o runs/b", out, sizeof out), MMD_EXIT_OK, "%s", out);
    cr_expect_eq(cli_run("compare runs/a runs/b/ --no-plot", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cr_expect(cli_exists("out/compare-a-b/compare.md"), "%s", out);
    cr_expect(cli_exists("out/compare-a-b/compare.csv"), "%s", out);
    cr_expect(strstr(out, "out/compare-a-b"), "%s", out);
    cr_expect_eq(cli_run("compare runs/a", out, sizeof out), MMD_EXIT_USAGE,
                 "%s", out);
    expect_error(out, "compare needs two diagram folders at least");
}

/* A file that is not INI, given as a scenario, vehicle or study, is said
 * to be so; a .ini file's errors keep their file:line. */
Test(cli, not_a_scenario_file)
{
    char out[8192];

    cli_write_text("notes.md", "# Notes\n\nSome text:\n\n    mmd diagram x\n"
                               "a = b\n    indented\n");
    cr_expect_eq(cli_run("diagram notes.md -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "notes.md: not a scenario file (an INI file of "
                      "[section] and key = value lines; line 5: ");
    cr_expect(!strstr(out, "notes.md:5:"), "%s", out);
    cr_expect_eq(cli_run("diagram --vehicle notes.md " ONE " -o o", out,
                         sizeof out), MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "notes.md: not a vehicle file (");
    cr_expect_eq(cli_run("sweep notes.md", out, sizeof out), MMD_EXIT_CONFIG,
                 "%s", out);
    expect_error(out, "notes.md: not a study file (");
    cli_write_text("s.ini", "[scenario]\nspeed_kph = 70\nthis is wrong\n");
    cr_expect_eq(cli_run("diagram s.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    expect_error(out, "s.ini:3: syntax error");
}

/* mmd-mpi, the MPI farm of mmd sweep, reads its options the same way. */
Test(cli, mmd_mpi_reads_the_same_grammar)
{
    char out[8192];
    const char *env = "LSAN_OPTIONS=detect_leaks=0 OMPI_ALLOW_RUN_AS_ROOT=1 "
                      "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 60 ";
    char cmd[2400];

    cr_assert_eq(access(BUILD_DIR "/mmd-mpi", X_OK), 0,
                 BUILD_DIR "/mmd-mpi is not built (mpicc?)");
    snprintf(cmd, sizeof cmd, "cd %s && %s%s/" BUILD_DIR "/mmd-mpi s.ini "
             "--no-plt", cli_dir, env, cli_repo);
    cr_expect_eq(cli_pipe(cmd, 1, out, sizeof out), MMD_EXIT_USAGE, "%s", out);
    expect_error(out, "unknown option --no-plt; did you mean --no-plot?");
    snprintf(cmd, sizeof cmd, "cd %s && %s%s/" BUILD_DIR "/mmd-mpi s.ini "
             "-o=x", cli_dir, env, cli_repo);
    cr_expect_eq(cli_pipe(cmd, 1, out, sizeof out), MMD_EXIT_USAGE, "%s", out);
    expect_error(out, "-o=x: a short option takes its value as -o x or -ox");
}
