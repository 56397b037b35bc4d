/*
 * test_hostile.c -- hostile input through the real binary: every refusal
 * of issue 28's table, each with its message and its exit code, and
 * nothing left behind.  The hostile FMUs are built by tests/fmu/build.sh;
 * the plans and case files are written here.
 */
#include <criterion/criterion.h>

#include <dirent.h>
#include <malloc.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "core/status.h"
#include "study/study.h"

#define FMU BUILD_DIR "/tests/fmu/"

TestSuite(hostile, .init = cli_setup, .fini = cli_teardown);

/* `mmd ARGS` in the scratch folder (its own FMU cache there) exits with
 * `code` and says `what`, and did not crash. */
static void refused(const char *args, int code, const char *what)
{
    char cmd[4096], out[8192];
    int rc;

    snprintf(cmd, sizeof cmd, "cd %s && XDG_CACHE_HOME=%s/cache %s/" MMD " %s",
             cli_dir, cli_dir, cli_repo, args);
    rc = cli_pipe(cmd, 1, out, sizeof out);
    cr_expect_eq(rc, code, "%s: exit %d, not %d: %s", args, rc, code, out);
    cr_expect(strstr(out, what), "%s: expected '%s' in: %s", args, what, out);
    cr_expect(!strstr(out, "crashed"), "%s: %s", args, out);
}

/* `mmd plugin info` of a file the FMU build made. */
static void refused_fmu(const char *file, const char *what)
{
    char args[2048];

    snprintf(args, sizeof args, "plugin info %s/" FMU "%s", cli_repo, file);
    refused(args, MMD_EXIT_PLUGIN, what);
}

/* Nothing but the lock is left in the cache's fmu folder, and only the
 * finished unpacks (named by their hash) beside it. */
static void no_litter(void)
{
    char path[512];
    DIR *d;

    snprintf(path, sizeof path, "%s/cache/mmd/fmu", cli_dir);
    d = opendir(path);
    if (!d)
        return;
    for (struct dirent *e; (e = readdir(d));)
        cr_expect(strcmp(e->d_name, ".") == 0 ||
                      strcmp(e->d_name, "..") == 0 ||
                      strcmp(e->d_name, ".unpack.lock") == 0 ||
                      strlen(e->d_name) == 64,
                  "left in the cache: %s", e->d_name);
    closedir(d);
}

Test(hostile, fmu_model_descriptions)
{
    refused_fmu("depplus.fmu", "output 'vx': dependencies=\"11+11+11+11+11+11"
                               "+11+11+11+11\" is not a list of unsigned "
                               "integers separated by blanks");
    refused_fmu("vr1e300.fmu", "variable 'steer': no valid valueReference: "
                               "\"1e300\" is not an unsigned 32-bit integer");
    refused_fmu("vrshared.fmu", "variables 'vx' and 'steer' share "
                                "valueReference 10, and steer is an input");
    refused_fmu("vrzero.fmu", "share valueReference 0");
    refused_fmu("bigattr.fmu", "not well-formed XML (line 2: a value longer "
                               "than 10000000 bytes");
    no_litter();
}

Test(hostile, fmu_archives)
{
    refused_fmu("deep.fmu", "has more than 32 path components: refused");
    refused_fmu("longname.fmu", "has a name longer than 1024 bytes: refused");
    refused_fmu("dirbomb.fmu", "the archive unpacks to more than 10000 files "
                               "and folders (the folders its names imply "
                               "count): refused");
    refused_fmu("bomb.fmu", "unpacks to more than 268435456 bytes");
    refused_fmu("dotdot.fmu", "has a '..' path component");
    no_litter();
}

Test(hostile, mapping_files)
{
    refused_fmu("infcoef-map.ini", "infcoef-map.ini:13: ");
    refused_fmu("infcoef-map.ini", "a coefficient beyond the largest number");
    refused("plugin info /nonexistent/mmd/x.ini", MMD_EXIT_PLUGIN,
            "/nonexistent/mmd/x.ini: cannot open: No such file or directory");
}

/* A study folder whose plan is `plan` (and no case folder). */
static void plan_is(const char *plan)
{
    char cmd[256];

    snprintf(cmd, sizeof cmd, "mkdir -p %s/st/cases", cli_dir);
    cr_assert_eq(system(cmd), 0);
    cli_write("st/study-plan.json", plan, strlen(plan));
}

#define ID "0123456789abcdef"
#define CASE "{\"id\":\"" ID "\",\"in_table\":true,\"settings\":{\"scenario." \
             "speed_kph\":\"60\"}}"
#define COL "{\"name\":\"speed_kph\",\"key\":\"scenario.speed_kph\",\"header\":" \
            "\"speed_kph [km/h]\",\"unit\":\"km/h\",\"numeric\":true,"       \
            "\"zip_group\":-1,\"values\":[\"60\"]}"
#define PLAN(cases, cols)                                                    \
    "{\"name\":\"st\",\"scenario\":\"scen.ini\",\"min_converged\":0.5,"      \
    "\"columns\":[" cols "],\"sensitivity\":[],\"cases\":[" cases "]}"

/* Plans are checked against their schema before use: a case's settings
 * as an array once crashed collect (SIGSEGV), a missing zip_group was
 * turned from NaN into an int. */
Test(hostile, study_plans)
{
    plan_is(PLAN("{\"id\":\"" ID "\",\"in_table\":true,\"settings\":"
                 "[\"60\"]}", COL));
    refused("sweep collect st", MMD_EXIT_CONFIG,
            "study-plan.json: not a study plan: cases[0].settings is "
            "missing or not an object");
    plan_is(PLAN(CASE, "{\"name\":\"speed_kph\",\"key\":\"scenario.speed_kph\","
                       "\"header\":\"h\",\"unit\":\"\",\"numeric\":true,"
                       "\"values\":[\"60\"]}"));
    refused("sweep collect st", MMD_EXIT_CONFIG,
            "columns[0].zip_group is missing or not an integer");
    plan_is(PLAN("{\"id\":\"../../etc\",\"in_table\":true,\"settings\":{}}",
                 COL));
    refused("sweep collect st", MMD_EXIT_CONFIG,
            "cases[0].id is missing or not 16 hex digits");
    plan_is(PLAN("{\"id\":\"" ID "\",\"in_table\":true,\"settings\":"
                 "{\"scenario.speed_kph\":60}}", COL));
    refused("sweep collect st", MMD_EXIT_CONFIG,
            "cases[0].settings holds a value that is not a string");
    plan_is("[1, 2]");
    refused("sweep collect st", MMD_EXIT_CONFIG, "not a JSON object");
    /* cut in the middle of its cases, or followed by more */
    plan_is("{\"name\":\"st\",\"cases\":[" CASE ",{\"id\":");
    refused("sweep collect st", MMD_EXIT_CONFIG, "not a study plan: not JSON "
                                                 "(at byte");
    plan_is(PLAN(CASE, COL) "{}");
    refused("sweep collect st", MMD_EXIT_CONFIG, "not a study plan: not JSON "
                                                 "(at byte");
    plan_is("{\"name\":\"st\",\"cases\":[],\"cases\":[]}");
    refused("sweep collect st", MMD_EXIT_CONFIG, "cases given twice");
    plan_is(PLAN(CASE, COL));
    cli_write_text("st/study-plan.json",
                   "{\"name\":\"st\",\"scenario\":\"s\",\"cases\":[],"
                   "\"columns\":[],\"sensitivity\":[]}");
    refused("sweep collect st", MMD_EXIT_CONFIG,
            "min_converged is missing or not a number in [0, 1]");
}

/* A case file is checked against its schema: one without an exit code
 * (once turned from NaN into an int) counts as missing, and is run again
 * by --resume. */
Test(hostile, case_files)
{
    char *csv, path[512];

    plan_is(PLAN(CASE, COL));
    refused("sweep collect st --no-plot", MMD_EXIT_MODEL,
            "case " ID " is missing");
    snprintf(path, sizeof path, "mkdir -p %s/st/cases/" ID, cli_dir);
    cr_assert_eq(system(path), 0);
    cli_write_text("st/cases/" ID "/case.json",
                   "{\"id\":\"" ID "\",\"status\":\"ok\"}");
    refused("sweep collect st --no-plot", MMD_EXIT_MODEL,
            "case " ID " is missing");
    cli_write_text("st/cases/" ID "/case.json",
                   "{\"id\":\"" ID "\",\"status\":\"ok\",\"exit_code\":1e300}");
    refused("sweep collect st --no-plot", MMD_EXIT_MODEL,
            "case " ID " is missing");
    snprintf(path, sizeof path, "%s/st/study.csv", cli_dir);
    csv = cli_slurp(path, NULL);
    cr_assert_not_null(csv);
    cr_expect(strstr(csv, "missing"), "%s", csv);
    free(csv);
}

/* A scenario that fails to read frees what it read (139 KB leaked per
 * try once). */
Test(hostile, a_broken_scenario_leaks_nothing)
{
    char path[512], err[4400];
    struct mmd_study s;
    int code;
    size_t before;

    cli_write_text("scen.ini", "[scenario]\nspeed_kph = 80\nbroken\n");
    cli_write_text("st.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                             "speed_kph = 60 70\n");
    snprintf(path, sizeof path, "%s/st.ini", cli_dir);
    cr_assert_eq(mmd_study_load(&s, path, &code, err, sizeof err), -1);
    before = mallinfo2().uordblks;
    for (int i = 0; i < 20; i++)
        cr_assert_eq(mmd_study_load(&s, path, &code, err, sizeof err), -1);
    cr_expect_eq(code, MMD_EXIT_CONFIG);
    cr_expect(strstr(err, "scen.ini:3: syntax error"), "%s", err);
    cr_expect_lt(mallinfo2().uordblks, before + 16384,
                 "%zu bytes more in use after 20 failed loads",
                 mallinfo2().uordblks - before);
}
