/*
 * test_config.c -- bad input gets a clear error naming file:line and the
 * key, with the nearest valid key suggested, and the documented exit code;
 * nothing half-written is left behind.  Runs the mmd binary as a user would.
 */
#include <criterion/criterion.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/settings.h"
#include "core/limits.h"
#include "core/status.h"
#include "cli.h"

#define MMD BUILD_DIR "/mmd"

static char dir[] = "/tmp/mmd-config-XXXXXX";

static void setup(void)
{
    cr_assert_not_null(mkdtemp(dir));
}

static void teardown(void)
{
    char cmd[256];
    json_check_teardown(dir);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    cr_assert_eq(system(cmd), 0);
}

static void write_file(const char *name, const char *text)
{
    char path[512];
    FILE *f;

    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "w");
    cr_assert_not_null(f);
    fputs(text, f);
    fclose(f);
}

/* Run mmd with args (shell words), capture stderr+stdout, return exit code. */
static int run_mmd(const char *args, char *out, size_t outlen)
{
    char cmd[2048], cwd[1024];

    cr_assert_not_null(getcwd(cwd, sizeof cwd));
    snprintf(cmd, sizeof cmd, "cd %s && %s/" MMD " %s", dir, cwd, args);
    return cli_pipe(cmd, 1, out, outlen);
}

TestSuite(config, .init = setup, .fini = teardown);

Test(config, unknown_host_key_names_file_line_and_suggests)
{
    char out[4096];

    write_file("s.ini", "[scenario]\nspeed_kph = 70\n[grid]\nbta = -1:1:1\n");
    cr_assert_eq(run_mmd("diagram s.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "s.ini:4:"), "%s", out);
    cr_expect(strstr(out, "grid.bta"), "%s", out);
    cr_expect(strstr(out, "did you mean 'grid.beta'"), "%s", out);
}

/* -j takes 1..MMD_JOBS_MAX workers, and the message tells the limit. */
Test(config, jobs_limit_is_told_and_kept)
{
    char out[4096], cmd[128], want[64];

    snprintf(cmd, sizeof cmd, "diagram -q --no-plot -o o -j %d", MMD_JOBS_MAX + 1);
    cr_assert_eq(run_mmd(cmd, out, sizeof out), MMD_EXIT_USAGE, "%s", out);
    snprintf(want, sizeof want, "1..%d", MMD_JOBS_MAX);
    cr_expect(strstr(out, want), "%s", out);
}

/* The [maneuver], [driver] and [course] keys are listed beside their
 * reader (maneuver/); run/'s check knows them and suggests from them. */
Test(config, maneuver_keys_are_known_and_suggested)
{
    char out[4096];

    write_file("m.ini", "[scenario]\nspeed_kph = 70\n[grid]\nbeta = -1:1:1\n"
               "steer = -1:1:1\n[driver]\nlag_s = 0.1\n[course]\n"
               "offset_m = 3.5\n[maneuver]\ntype = step_steer\n");
    cr_assert_eq(run_mmd("diagram m.ini -q --no-plot -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    write_file("s.ini", "[scenario]\nspeed_kph = 70\n[driver]\nlagg_s = 1\n");
    cr_assert_eq(run_mmd("diagram s.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "s.ini:4:"), "%s", out);
    cr_expect(strstr(out, "did you mean 'driver.lag_s'"), "%s", out);
}

Test(config, unknown_model_key_suggests_the_parameter)
{
    char out[4096];

    write_file("car.ini", "; a car\n[vehicle]\nsprung_mass = 1500\nwheelbse = 2.7\n");
    cr_assert_eq(run_mmd("diagram --vehicle car.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "car.ini:4:"), "%s", out);
    cr_expect(strstr(out, "vehicle.wheelbase"), "%s", out);
}

Test(config, out_of_range_value_names_file_line)
{
    char out[4096];

    write_file("car.ini", "[vehicle]\n\nwheelbase = -2\n");
    cr_assert_eq(run_mmd("diagram --vehicle car.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "car.ini:3:"), "%s", out);
    cr_expect(strstr(out, "vehicle.wheelbase"), "%s", out);
}

Test(config, syntax_error_names_file_line)
{
    char out[4096];

    write_file("s.ini", "[scenario]\nspeed_kph = 70\nthis line is wrong\n");
    cr_assert_eq(run_mmd("diagram s.ini -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "s.ini:3:"), "%s", out);
}

Test(config, bad_range_and_bad_set)
{
    char out[4096];

    cr_assert_eq(run_mmd("diagram --beta 1:x:2 -q -o o", out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "grid.beta"), "%s", out);
    cr_assert_eq(run_mmd("diagram --set novalue -q -o o", out, sizeof out),
                 MMD_EXIT_USAGE, "%s", out);
    cr_assert_eq(run_mmd("diagram --frobnicate 1", out, sizeof out),
                 MMD_EXIT_USAGE, "%s", out);
}

Test(config, missing_plugin_is_a_plugin_error)
{
    char out[4096];

    cr_assert_eq(run_mmd("diagram --model no_such_model -q -o o", out,
                         sizeof out), MMD_EXIT_PLUGIN, "%s", out);
    cr_expect(strstr(out, "no_such_model"), "%s", out);
}

Test(config, unwritable_output_is_an_io_error_and_leaves_nothing)
{
    char out[4096], path[512];
    struct stat st;

    /* A file where the output folder should be. */
    write_file("blocker", "x");
    cr_assert_eq(run_mmd("diagram --steer 0 --beta 0 -q -o blocker/sub", out,
                         sizeof out), MMD_EXIT_IO, "%s", out);
    snprintf(path, sizeof path, "%s/blocker/sub/mmd.csv", dir);
    cr_expect_neq(stat(path, &st), 0);
}

Test(config, tiny_run_writes_every_file)
{
    char out[4096], path[512];
    const char *files[] = {"mmd.csv", "run.json", "metrics.json", "mmd.svg",
                           "mmd.png"};
    struct stat st;

    cr_assert_eq(run_mmd("diagram --steer -2:2:1 --beta -2:2:1 -q -o o", out,
                         sizeof out), MMD_EXIT_OK, "%s", out);
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(path, sizeof path, "%s/o/%s", dir, files[i]);
        cr_expect_eq(stat(path, &st), 0, "missing %s", files[i]);
    }
    /* No temporaries left over. */
    snprintf(path, sizeof path, "ls %s/o | grep -q tmp", dir);
    cr_expect_neq(system(path), 0);
}

/* Batch runs: the tables and nothing to look at, and still no temporaries;
 * mmd plot draws the pictures from them afterwards. */
Test(config, no_plot_writes_tables_only)
{
    char out[4096], path[512];
    const char *files[] = {"mmd.csv", "run.json", "metrics.json"};
    const char *pictures[] = {"mmd.svg", "mmd.png"};
    struct stat st;

    cr_assert_eq(run_mmd("diagram --steer -2:2:1 --beta -2:2:1 -q --no-plot "
                         "-o np", out, sizeof out), MMD_EXIT_OK, "%s", out);
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(path, sizeof path, "%s/np/%s", dir, files[i]);
        cr_expect_eq(stat(path, &st), 0, "missing %s", files[i]);
    }
    for (size_t i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "%s/np/%s", dir, pictures[i]);
        cr_expect_neq(stat(path, &st), 0, "%s written", pictures[i]);
    }
    snprintf(path, sizeof path, "ls %s/np | grep -q tmp", dir);
    cr_expect_neq(system(path), 0);
    cr_assert_eq(run_mmd("plot np", out, sizeof out), MMD_EXIT_OK, "%s", out);
    for (size_t i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "%s/np/%s", dir, pictures[i]);
        cr_expect_eq(stat(path, &st), 0, "mmd plot left out %s", pictures[i]);
    }
}

Test(config, ranges_count_and_snap)
{
    struct mmd_range r;
    char err[128];

    cr_assert_eq(mmd_range_parse("-9:9:0.1", &r, err, sizeof err), 0);
    cr_expect_eq(mmd_range_count(&r), 181);
    cr_expect_eq(mmd_range_value(&r, 90), 0.0);
    cr_assert_eq(mmd_range_parse("-320:320:16", &r, err, sizeof err), 0);
    cr_expect_eq(mmd_range_count(&r), 41);
    cr_expect_neq(mmd_range_parse("3:1:1", &r, err, sizeof err), 0);
    cr_expect_neq(mmd_range_parse("0:1:0", &r, err, sizeof err), 0);
}
