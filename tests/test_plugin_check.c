/*
 * test_plugin_check.c -- `mmd plugin check`: each known-bad test plugin in
 * tests/plugins/ fails exactly the checks its one flaw breaks (and no
 * other), the shipped models, the template and the known-good test plugins
 * pass, and the exit codes and the JSON report follow the README.
 *
 * Each case runs BUILD/mmd plugin check --json and reads the report back
 * with cJSON; the set of failing check names is compared whole.
 */
#include <criterion/criterion.h>

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"

#define TP BUILD_DIR "/tests/plugins/"
#define MMD BUILD_DIR "/mmd"

/* Run cmd; stdout into out, the exit status returned. */
static int run(const char *cmd, char *out, size_t len)
{
    int st;

    cr_assert_eq(access(MMD, X_OK), 0, "%s is not built", MMD);
    st = cli_pipe(cmd, 0, out, len);
    cr_assert(st >= 0, "%s did not exit normally", cmd);
    return st;
}

struct report {
    int code;
    cJSON *root;
    char fails[512];   /* failing check names, space-separated, in order */
    char warns[512];
    int n_checks;
};

/* The JSON report of `mmd plugin check ARGS --json`. */
static void check(const char *args, struct report *r)
{
    static char out[1 << 18];
    char cmd[1024];
    cJSON *arr, *e;

    snprintf(cmd, sizeof cmd, MMD " plugin check %s --json 2>/dev/null",
             args);
    r->code = run(cmd, out, sizeof out);
    r->root = cJSON_Parse(out);
    cr_assert_not_null(r->root, "not JSON:\n%s", out);
    arr = cJSON_GetObjectItem(r->root, "checks");
    cr_assert(cJSON_IsArray(arr), "%s", out);
    r->fails[0] = r->warns[0] = '\0';
    r->n_checks = 0;
    cJSON_ArrayForEach(e, arr) {
        const char *name = cJSON_GetStringValue(cJSON_GetObjectItem(e, "name"));
        const char *st = cJSON_GetStringValue(cJSON_GetObjectItem(e, "status"));
        const char *msg = cJSON_GetStringValue(cJSON_GetObjectItem(e, "message"));
        cr_assert(name && st && msg, "%s", out);
        cr_expect(msg[0], "check %s has no message", name);
        r->n_checks++;
        if (strcmp(st, "fail") == 0)
            snprintf(r->fails + strlen(r->fails),
                     sizeof r->fails - strlen(r->fails), "%s%s",
                     r->fails[0] ? " " : "", name);
        else if (strcmp(st, "warn") == 0)
            snprintf(r->warns + strlen(r->warns),
                     sizeof r->warns - strlen(r->warns), "%s%s",
                     r->warns[0] ? " " : "", name);
    }
}

/* The message of check `name`. */
static const char *message(const struct report *r, const char *name)
{
    cJSON *e;

    cJSON_ArrayForEach(e, cJSON_GetObjectItem(r->root, "checks"))
        if (strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(e, "name")),
                   name) == 0)
            return cJSON_GetStringValue(cJSON_GetObjectItem(e, "message"));
    cr_assert_fail("no check %s", name);
    return NULL;
}

/* `args` fails exactly `fails` (exit 4), with `phrase` in the first one's
 * message. */
static void expect_fails(const char *args, const char *fails,
                         const char *phrase)
{
    struct report r;
    char first[64];

    check(args, &r);
    cr_expect_eq(r.code, 4, "%s: exit %d", args, r.code);
    cr_expect_str_eq(r.fails, fails, "%s", args);
    cr_expect(!cJSON_IsTrue(cJSON_GetObjectItem(r.root, "conforms")));
    snprintf(first, sizeof first, "%.*s", (int)strcspn(fails, " "), fails);
    cr_expect(strstr(message(&r, first), phrase), "%s: %s: %s", args, first,
              message(&r, first));
    cJSON_Delete(r.root);
}

static void expect_conforms(const char *args)
{
    struct report r;

    check(args, &r);
    cr_expect_eq(r.code, 0, "%s: exit %d, failing: %s", args, r.code,
                 r.fails);
    cr_expect_str_eq(r.fails, "", "%s", args);
    cr_expect_eq(r.n_checks, 18, "%s", args);
    cr_expect(cJSON_IsTrue(cJSON_GetObjectItem(r.root, "conforms")));
    cr_expect(cJSON_IsNumber(cJSON_GetObjectItem(
        cJSON_GetObjectItem(r.root, "cost_ns_per_call"), "derivatives")));
    cJSON_Delete(r.root);
}

/* ------------------------------------------------------------------ */
/* Good models pass */

Test(check, shipped_models_and_template_conform, .timeout = 120)
{
    expect_conforms("bicycle3dof");
    expect_conforms("multibody14");
    expect_conforms("template");
}

Test(check, test_bicycles_conform, .timeout = 60)
{
    expect_conforms(TP "good.so");
    expect_conforms(TP "peaked.so");
}

/* The check runs on any model the loader gives, an FMU through the bridge
 * too (issue 15's test FMU; its cache in a temporary folder). */
Test(check, fmu_conforms, .timeout = 60)
{
    char cache[64] = "/tmp/mmd-test-check-XXXXXX", cmd[128], out[64];

    cr_assert_not_null(mkdtemp(cache));
    setenv("XDG_CACHE_HOME", cache, 1);
    expect_conforms(BUILD_DIR "/tests/fmu/bicycle.fmu");
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", cache);
    run(cmd, out, sizeof out);
}

/* Settings reach the checked instance: a vehicle file and --set. */
Test(check, vehicle_and_set, .timeout = 60)
{
    struct report r;

    expect_conforms("bicycle3dof --vehicle vehicles/bigcar.ini --set "
                    "tire.front.model=linear");
    check("template --set vehicle.sprung_mass=1320.5", &r); /* + 180 unsprung */
    cr_expect_eq(r.code, 0, "%s", r.fails);
    cr_expect(strstr(message(&r, "instance"), "mass 1500.5 kg"), "%s",
              message(&r, "instance"));
    cJSON_Delete(r.root);
    /* a key the model does not have is the user's error: exit 2 */
    check("template --set vehicle.nope=1", &r);
    cr_expect_eq(r.code, 2);
    cr_expect_str_eq(r.fails, "instance");
    cr_expect(strstr(message(&r, "instance"), "vehicle.nope"));
    cJSON_Delete(r.root);
}

/* ------------------------------------------------------------------ */
/* Each known-bad plugin fails the check its flaw breaks, and only that */

Test(check, global_scratch_fails_thread_safety, .timeout = 60)
{
    expect_fails(TP "global_scratch.so", "thread_safe",
                 "keep all of it in the instance");
}

Test(check, tether_in_ay_fails, .timeout = 60)
{
    expect_fails(TP "tether_ay.so", "accel_mz_ext",
                 "must not depend on u[MMD_IN_MZ_EXT]");
}

Test(check, reserved_output_names_fail, .timeout = 60)
{
    expect_fails(TP "reserved_outputs.so", "output_names",
                 "'beta' is reserved: the host writes 'beta_deg'");
}

Test(check, host_section_parameter_fails, .timeout = 60)
{
    expect_fails(TP "host_section_param.so", "param_names",
                 "'controller.bandwidth' is in the host's [controller] "
                 "section");
}

/* The host refuses the instance too, so the probes are skipped. */
Test(check, failing_get_param_fails, .timeout = 60)
{
    struct report r;

    expect_fails(TP "get_param_fails.so", "param_roundtrip instance",
                 "get_param(\"vehicle.width\") returned -1");
    check(TP "get_param_fails.so", &r);
    cr_expect(strstr(message(&r, "thread_safe"), "not run: needs "
                                                 "'instance'"));
    cJSON_Delete(r.root);
}

Test(check, lossy_get_param_fails, .timeout = 60)
{
    expect_fails(TP "get_param_lossy.so", "param_roundtrip",
                 "print with \"%.17g\"");
}

/* The old template's overflow aborts the check process: reported, not
 * fatal, and the later checks are skipped. */
Test(check, old_template_with_extra_output_fails, .timeout = 60)
{
    struct report r;

    expect_fails(TP "template_extra.so", "buffers", "during this check");
    check(TP "template_extra.so", &r);
    cr_expect(strstr(message(&r, "cost"), "not run"), "%s",
              message(&r, "cost"));
    cr_expect_eq(r.n_checks, 18);
    cJSON_Delete(r.root);
}

/* A malformed descriptor fails "descriptor"; what needs it is skipped. */
Test(check, malformed_descriptor, .timeout = 30)
{
    struct report r;

    expect_fails(TP "bad_nominal.so", "descriptor", "nominal = 0");
    check(TP "bad_nominal.so", &r);
    cr_expect(strstr(message(&r, "instance"), "not run"));
    cJSON_Delete(r.root);
}

/* ------------------------------------------------------------------ */
/* Exit codes and the text report */

Test(check, not_loadable_exits_3)
{
    struct report r;

    check(TP "abi_major2.so", &r);
    cr_expect_eq(r.code, 3);
    cr_expect_str_eq(r.fails, "load");
    cr_expect(strstr(message(&r, "load"), "ABI major version mismatch"));
    cJSON_Delete(r.root);
    check(TP "nope.so", &r);
    cr_expect_eq(r.code, 3);
    cr_expect_str_eq(r.fails, "load");
    cJSON_Delete(r.root);
}

Test(check, usage_exits_1)
{
    static char out[4096];

    cr_expect_eq(run(MMD " plugin check 2>&1", out, sizeof out), 1, "%s",
                 out);
    cr_expect_eq(run(MMD " plugin check template --bogus 2>&1", out,
                     sizeof out),
                 1, "%s", out);
}

Test(check, text_report_names_every_check, .timeout = 60)
{
    static char out[1 << 16];
    static const char *const names[] = {
        "load", "descriptor", "output_names", "param_names",
        "param_roundtrip", "param_refusal", "instance", "buffers", "finite",
        "velocities", "state_outputs", "accel_mz_ext", "pure", "thread_safe",
        "initial_state", "nominals", "cost"};
    char line[64];

    cr_expect_eq(run(MMD " plugin check " TP "tether_ay.so 2>/dev/null", out,
                     sizeof out),
                 4);
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        snprintf(line, sizeof line, "  %-16s ", names[i]);
        cr_expect(strstr(out, line), "no line for %s in:\n%s", names[i], out);
    }
    cr_expect(strstr(out, "FAIL  accel_mz_ext"), "%s", out);
    cr_expect(strstr(out, "1 failed"), "%s", out);
}

/* ------------------------------------------------------------------ */
/* What the check finds fatal and cheap to see, every command refuses */

static char outdir[64];

static int diagram(const char *model, const char *extra, char *out,
                   size_t len)
{
    char cmd[1024];

    snprintf(cmd, sizeof cmd, MMD " diagram --model %s %s --steer 0:1:1 "
             "--beta 0:1:1 -q --no-plot -o %s/out 2>&1",
             model, extra, outdir);
    return run(cmd, out, len);
}

Test(host, refuses_what_the_check_finds_fatal, .timeout = 60)
{
    static char out[8192];
    char cmd[128];

    snprintf(outdir, sizeof outdir, "/tmp/mmd-test-check-XXXXXX");
    cr_assert_not_null(mkdtemp(outdir));
    cr_expect_eq(diagram(TP "reserved_outputs.so", "", out, sizeof out), 3,
                 "%s", out);
    cr_expect(strstr(out, "'beta' is reserved"), "%s", out);
    cr_expect_eq(diagram(TP "host_section_param.so", "", out, sizeof out), 3,
                 "%s", out);
    cr_expect(strstr(out, "[controller] section"), "%s", out);
    cr_expect_eq(diagram(TP "get_param_fails.so", "", out, sizeof out), 3,
                 "%s", out);
    cr_expect(strstr(out, "get_param(\"vehicle.width\") returned -1"), "%s",
              out);
    /* a value that reads back otherwise than it was set */
    cr_expect_eq(diagram(TP "get_param_lossy.so",
                         "--set vehicle.mass=1500.123456", out, sizeof out),
                 3, "%s", out);
    cr_expect(strstr(out, "vehicle.mass = 1500.123456 reads back as "
                          "\"1500.12\""),
              "%s", out);
    /* one that survives %g is not the host's business (the check's) */
    cr_expect_eq(diagram(TP "get_param_lossy.so", "--set vehicle.mass=1500.5",
                         out, sizeof out),
                 0, "%s", out);
    json_check_dir(outdir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", outdir);
    run(cmd, out, sizeof out);
}
