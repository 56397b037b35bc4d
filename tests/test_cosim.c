/*
 * test_cosim.c -- Co-Simulation FMUs run by the dynamic method: the test
 * bicycle stepping itself (tests/fmu/bicycle_fmu.c -DCOSIM, its own RK4 at
 * 1 ms) against the same equations as Model Exchange (the dual FMU's other
 * interface) and as a native plugin (tests/plugins/fmu_twin.so), on the
 * paper's grid; the refusals with their exit codes; a fixed-step FMU; a
 * Discard band.
 *
 * Every run goes through the mmd binary as a user's would, into folders of
 * its own under a scratch folder; FMUs unpack into the build's cache.
 */
#include <cjson/cJSON.h>
#include <criterion/criterion.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "core/diagram.h"
#include "core/point_status.h"
#include "json_check.h"

#define MMDBIN BUILD_DIR "/mmd"
#define FMU_DIR BUILD_DIR "/tests/fmu/"
#define TWIN BUILD_DIR "/tests/plugins/fmu_twin.so"
#define CACHE BUILD_DIR "/tests/fmu-cache"

static char scratch[] = "/tmp/mmd-cosim-XXXXXX";

static void setup(void)
{
    char abs[4096];

    mkdir(CACHE, 0700);
    cr_assert(realpath(CACHE, abs));
    cr_assert_eq(setenv("XDG_CACHE_HOME", abs, 1), 0);
    cr_assert_not_null(mkdtemp(scratch));
}

static void teardown(void)
{
    char cmd[256];

    json_check_teardown(scratch);
    snprintf(cmd, sizeof cmd, "rm -rf %s", scratch);
    cr_assert_eq(system(cmd), 0);
}

TestSuite(cosim, .init = setup, .fini = teardown, .timeout = 600);

/* `mmd ARGS` with stderr and stdout into out; the exit code. */
static int run(char *out, size_t outlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static int run(char *out, size_t outlen, const char *fmt, ...)
{
    char args[3000], cmd[4096];
    size_t used = 0, n;
    va_list ap;
    FILE *p;
    int st;

    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(cmd, sizeof cmd, "%s %s 2>&1", MMDBIN, args);
    cr_assert_not_null(p = popen(cmd, "r"));
    while (used + 1 < outlen && (n = fread(out + used, 1, outlen - 1 - used, p)) > 0)
        used += n;
    out[used] = '\0';
    st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The paper's grid (the default) of `model` and its options into
 * scratch/name, read back. */
static void paper_grid(struct mmd_diagram *d, const char *name,
                       const char *model)
{
    char out[8192], dir[512], err[1024];

    snprintf(dir, sizeof dir, "%s/%s", scratch, name);
    cr_assert_eq(run(out, sizeof out, "diagram --model %s -j 2 --no-plot -q "
                     "-o %s", model, dir), 0, "%s: %s", name, out);
    cr_assert_eq(mmd_diagram_read(d, dir, err, sizeof err), 0, "%s", err);
}

/* |dAY| <= tol g and |dCN| <= tol where both converged, the same points
 * converged. */
static void agree_to(const struct mmd_diagram *a, const struct mmd_diagram *b,
                     const char *what, double tol)
{
    double day = 0, dcn = 0;
    size_t both = 0;

    cr_assert_eq(a->n_steer, b->n_steer);
    cr_assert_eq(a->n_beta, b->n_beta);
    for (size_t k = 0; k < a->n_steer * a->n_beta; k++) {
        const struct mmd_point *p = &a->pt[k], *q = &b->pt[k];
        cr_expect_eq(p->converged, q->converged, "%s: point %zu converged "
                     "%d against %d", what, k, q->converged, p->converged);
        if (!p->converged || !q->converged)
            continue;
        both++;
        day = fmax(day, fabs(p->ay_g - q->ay_g));
        dcn = fmax(dcn, fabs(p->cn - q->cn));
    }
    cr_expect_gt(both, 0);
    cr_expect_leq(day, tol, "%s: |dAY| %g g", what, day);
    cr_expect_leq(dcn, tol, "%s: |dCN| %g", what, dcn);
}

/* To 1e-4, the tolerance of the paper's grid. */
static void agree(const struct mmd_diagram *a, const struct mmd_diagram *b,
                  const char *what)
{
    agree_to(a, b, what, 1e-4);
}

/* The whole of scratch/name (NUL-terminated, to be freed). */
static char *slurp(const char *name)
{
    char path[700];
    char *t;
    FILE *f;
    long n;

    snprintf(path, sizeof path, "%s/%s", scratch, name);
    cr_assert_not_null(f = fopen(path, "rb"), "%s", path);
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    rewind(f);
    cr_assert_not_null(t = calloc(1, (size_t)n + 1));
    cr_assert_eq(fread(t, 1, (size_t)n, f), (size_t)n, "%s", path);
    fclose(f);
    return t;
}

static void write_scratch(const char *name, const char *text)
{
    char path[700];
    FILE *f;

    snprintf(path, sizeof path, "%s/%s", scratch, name);
    cr_assert_not_null(f = fopen(path, "w"), "%s", path);
    fputs(text, f);
    fclose(f);
}

/* Table 1's headline metrics of two runs within 0.1%. */
static void metrics_agree(const char *ref, const char *other)
{
    static const char *const key[] = {
        "steer_gradient_deg_per_g", "understeer_gradient_deg_per_g",
        "stability_index_per_g",    "control_per_deg",
        "max_ay_trim_g",            "max_ay_g",
        "cn_at_max_ay"};
    char path[600];
    char *ta, *tb;
    cJSON *a, *b;
    FILE *f;
    long n;

    snprintf(path, sizeof path, "%s/%s/metrics.json", scratch, ref);
    cr_assert_not_null(f = fopen(path, "rb"), "%s", path);
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    rewind(f);
    ta = calloc(1, (size_t)n + 1);
    cr_assert_eq(fread(ta, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    snprintf(path, sizeof path, "%s/%s/metrics.json", scratch, other);
    cr_assert_not_null(f = fopen(path, "rb"), "%s", path);
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    rewind(f);
    tb = calloc(1, (size_t)n + 1);
    cr_assert_eq(fread(tb, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    cr_assert_not_null(a = cJSON_Parse(ta));
    cr_assert_not_null(b = cJSON_Parse(tb));
    for (size_t i = 0; i < sizeof key / sizeof key[0]; i++) {
        static const char *const side[] = {NULL, "positive", "negative"};
        for (int s = 0; s < 3; s++) {
            const cJSON *oa = side[s] ? cJSON_GetObjectItem(a, side[s]) : a;
            const cJSON *ob = side[s] ? cJSON_GetObjectItem(b, side[s]) : b;
            const cJSON *va = cJSON_GetObjectItem(oa, key[i]);
            const cJSON *vb = cJSON_GetObjectItem(ob, key[i]);
            cr_assert(cJSON_IsNumber(va) && cJSON_IsNumber(vb), "%s %s",
                      side[s] ? side[s] : "", key[i]);
            cr_expect_leq(fabs(vb->valuedouble - va->valuedouble),
                          1e-3 * fabs(va->valuedouble),
                          "%s: %s %s %.9g against %.9g", other,
                          side[s] ? side[s] : "", key[i], vb->valuedouble,
                          va->valuedouble);
        }
    }
    cJSON_Delete(a);
    cJSON_Delete(b);
    free(ta);
    free(tb);
}

Test(cosim, paper_grid_agrees_with_its_model_exchange_twin_and_the_native_plugin)
{
    struct mmd_diagram nat, me, cs;

    paper_grid(&nat, "native", TWIN);
    paper_grid(&me, "me", FMU_DIR "dual.fmu --fmu-interface me");
    paper_grid(&cs, "cs", FMU_DIR "dual.fmu --fmu-interface cs");
    agree(&nat, &cs, "Co-Simulation against the native plugin");
    agree(&me, &cs, "Co-Simulation against Model Exchange");
    metrics_agree("native", "cs");
    metrics_agree("me", "cs");
    cr_expect_eq(strcmp(cs.method, "dynamic"), 0);
    mmd_diagram_free(&nat);
    mmd_diagram_free(&me);
    mmd_diagram_free(&cs);
}

/* The same with each warm start: the kept FMU state (cskeep: vy has no
 * start value, so a restart could not set it), a restart without the FMU
 * state functions, and a DefaultExperiment step of 10 ms. */
Test(cosim, every_warm_start_and_a_10_ms_step_agree_with_the_native_plugin)
{
    struct mmd_diagram nat, d;
    static const char *const fmu[] = {"cskeep", "csnostate", "cs10"};
    char out[4096];

    cr_assert_eq(run(out, sizeof out, "plugin info " FMU_DIR "cskeep.fmu"), 0,
                 "%s", out);
    cr_expect(strstr(out, "each point starts from its neighbour's kept FMU "
                          "state"), "%s", out);
    cr_assert_eq(run(out, sizeof out, "plugin info " FMU_DIR "csnostate.fmu"),
                 0, "%s", out);
    cr_expect(strstr(out, "each point restarts the FMU"), "%s", out);
    paper_grid(&nat, "native", TWIN);
    for (size_t i = 0; i < 3; i++) {
        char model[256];
        snprintf(model, sizeof model, FMU_DIR "%s.fmu", fmu[i]);
        paper_grid(&d, fmu[i], model);
        agree(&nat, &d, fmu[i]);
        metrics_agree("native", fmu[i]);
        mmd_diagram_free(&d);
    }
    mmd_diagram_free(&nat);
}

/* FMI 3.0 Co-Simulation: the same bicycle (bicycle_fmu3.c -DCOSIM). */
Test(cosim, fmi3_co_simulation_agrees_with_the_native_plugin)
{
    struct mmd_diagram nat, d;

    paper_grid(&nat, "native", TWIN);
    paper_grid(&d, "cs3", FMU_DIR "cs3.fmu");
    agree(&nat, &d, "FMI 3.0 Co-Simulation");
    metrics_agree("native", "cs3");
    mmd_diagram_free(&nat);
    mmd_diagram_free(&d);
}

#define SMALL "--steer -4:4:1 --beta -4:4:0.5 -j 2 --no-plot -q"

Test(cosim, what_a_co_simulation_model_cannot_do_is_refused_with_its_exit_code)
{
    char out[4096];

    cr_expect_eq(run(out, sizeof out, "diagram --model " FMU_DIR "cs.fmu "
                     "--method steady " SMALL " -o %s/a", scratch), 2, "%s", out);
    cr_expect(strstr(out, "the steady method needs a Model Exchange FMU or a "
                          "plugin; the dynamic method"), "%s", out);
    cr_expect_eq(run(out, sizeof out, "diagram --model " FMU_DIR "cs.fmu "
                     "--method both " SMALL " -o %s/a", scratch), 2, "%s", out);
    cr_expect(strstr(out, "--method both"), "%s", out);
    /* the interface an FMU does not have */
    cr_expect_eq(run(out, sizeof out, "diagram --model " FMU_DIR "cs.fmu "
                     "--fmu-interface me " SMALL " -o %s/a", scratch), 3, "%s",
                 out);
    cr_expect(strstr(out, "Co-Simulation only"), "%s", out);
    cr_expect_eq(run(out, sizeof out, "diagram --model " FMU_DIR "bicycle.fmu "
                     "--fmu-interface cs " SMALL " -o %s/a", scratch), 3, "%s",
                 out);
    cr_expect(strstr(out, "Model Exchange only"), "%s", out);
    cr_expect_eq(run(out, sizeof out, "diagram --model " FMU_DIR "dual.fmu "
                     "--fmu-interface xx " SMALL " -o %s/a", scratch), 1, "%s",
                 out);
    /* settings that would do nothing */
    cr_expect_eq(run(out, sizeof out, "diagram --model " TWIN " --fmu-interface"
                     " cs " SMALL " -o %s/a", scratch), 2, "%s", out);
    cr_expect(strstr(out, "is not an FMU"), "%s", out);
    cr_expect_eq(run(out, sizeof out, "diagram --model " FMU_DIR "dual.fmu "
                     "--comm-step 0.002 " SMALL " -o %s/a", scratch), 2, "%s",
                 out);
    cr_expect(strstr(out, "has no communication step"), "%s", out);
    cr_expect_eq(run(out, sizeof out, "diagram --model " FMU_DIR "cs.fmu "
                     "--comm-step 1 " SMALL " -o %s/a", scratch), 2, "%s", out);
    /* an ME-only binary behind a CoSimulation element */
    cr_expect_eq(run(out, sizeof out, "diagram --model " FMU_DIR "cosim.fmu "
                     SMALL " -o %s/a", scratch), 3, "%s", out);
    cr_expect(strstr(out, "does not export fmi2DoStep"), "%s", out);
    cr_expect(!strstr(out, "mmd: bicycle"), "a diagram was made: %s", out);
}

/* csfixed takes 1 ms steps only (it says no variable steps, and its
 * doStep refuses others with fmi2Error): at its own step every point
 * converges, at another every point fails with the FMU's reason. */
Test(cosim, a_fixed_step_fmu_runs_at_its_step_and_its_refusal_of_another_is_told)
{
    char out[8192], dir[512], err[1024];
    struct mmd_diagram d;
    size_t n;

    snprintf(dir, sizeof dir, "%s/fixed", scratch);
    cr_assert_eq(run(out, sizeof out, "diagram --model " FMU_DIR "csfixed.fmu "
                     SMALL " -o %s", dir), 0, "%s", out);
    cr_assert_eq(mmd_diagram_read(&d, dir, err, sizeof err), 0, "%s", err);
    n = d.n_steer * d.n_beta;
    for (size_t k = 0; k < n; k++)
        cr_expect(d.pt[k].converged, "point %zu", k);
    mmd_diagram_free(&d);
    snprintf(dir, sizeof dir, "%s/fixed2", scratch);
    cr_expect_neq(run(out, sizeof out, "diagram --model " FMU_DIR
                      "csfixed.fmu --comm-step 0.002 " SMALL " -o %s", dir), 0,
                  "%s", out);
    cr_expect(strstr(out, "fixed communication step 0.001 s only, not 0.002 s"),
              "%s", out);
    cr_assert_eq(mmd_diagram_read(&d, dir, err, sizeof err), 0, "%s", err);
    n = 0;
    for (size_t k = 0; k < d.n_steer * d.n_beta; k++) {
        cr_expect(!d.pt[k].converged &&
                      (d.pt[k].status == MMD_POINT_MODEL_ERROR ||
                       d.pt[k].status == MMD_POINT_ABANDONED),
                  "point %zu: %s", k, mmd_point_status_name(d.pt[k].status));
        n += d.pt[k].status == MMD_POINT_MODEL_ERROR;
    }
    cr_expect_gt(n, 0);
    mmd_diagram_free(&d);
}

/* csband returns fmi2Discard from doStep while the sideslip is in
 * [2, 3] deg: those points fail (tried at half the step, a bounded number
 * of times), every other point converges as the native plugin's does. */
Test(cosim, a_discard_band_costs_only_its_points)
{
    char out[8192], dir[512], err[1024];
    struct mmd_diagram d, nat;
    size_t lost = 0;

    snprintf(dir, sizeof dir, "%s/band", scratch);
    cr_assert_eq(run(out, sizeof out, "diagram --model " FMU_DIR "csband.fmu "
                     "--steer -4:4:1 --beta -4:6:0.25 -j 2 --no-plot -q "
                     "--min-converged 0.5 -o %s", dir), 0, "%s", out);
    cr_assert_eq(mmd_diagram_read(&d, dir, err, sizeof err), 0, "%s", err);
    snprintf(dir, sizeof dir, "%s/bandnat", scratch);
    cr_assert_eq(run(out, sizeof out, "diagram --model " TWIN " --steer -4:4:1 "
                     "--beta -4:6:0.25 -j 2 --no-plot -q -o %s", dir), 0, "%s",
                 out);
    cr_assert_eq(mmd_diagram_read(&nat, dir, err, sizeof err), 0, "%s", err);
    for (size_t i = 0; i < d.n_steer; i++)
        for (size_t j = 0; j < d.n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(&d, i, j);
            const struct mmd_point *q = mmd_diagram_at(&nat, i, j);
            double b = d.beta[j] * 180.0 / M_PI;
            /* on the band's edges the FMU's own sideslip decides */
            if (fabs(b - 2.0) < 1e-9 || fabs(b - 3.0) < 1e-9)
                continue;
            if (b > 2.0 && b < 3.0) {
                cr_expect(!p->converged && p->status == MMD_POINT_MODEL_RETRIES,
                          "beta %g: %s", b, mmd_point_status_name(p->status));
                lost++;
                continue;
            }
            cr_expect(p->converged, "beta %g deg, steer %zu: %s", b, i,
                      mmd_point_status_name(p->status));
            if (p->converged && q->converged) {
                cr_expect_leq(fabs(p->ay_g - q->ay_g), 1e-4);
                cr_expect_leq(fabs(p->cn - q->cn), 1e-4);
            }
        }
    cr_expect_eq(lost, 3 * d.n_steer);
    mmd_diagram_free(&d);
    mmd_diagram_free(&nat);
}

/* plugin check runs what applies to a model that steps itself and skips
 * the rest with the reason; and skips the step check on a model mmd
 * integrates. */
Test(cosim, plugin_check_runs_the_checks_that_apply_and_skips_the_rest)
{
    static const char *const me_only[] = {
        "buffers", "finite", "velocities", "state_outputs", "accel_mz_ext",
        "pure", "thread_safe", "initial_state", "nominals", "cost"};
    char out[16384], line[64];

    cr_assert_eq(run(out, sizeof out, "plugin check " FMU_DIR "cs.fmu"), 0,
                 "%s", out);
    cr_expect(strstr(out, "PASS  step             200 steps of 0.001 s"),
              "%s", out);
    cr_expect(strstr(out, "repeat bit for bit"), "%s", out);
    for (size_t i = 0; i < sizeof me_only / sizeof me_only[0]; i++) {
        snprintf(line, sizeof line, "SKIP  %-17s", me_only[i]);
        cr_expect(strstr(out, line), "%s not skipped: %s", me_only[i], out);
    }
    cr_expect(strstr(out, "not run: the model steps itself (a Co-Simulation "
                          "FMU), so it has no outputs"), "%s", out);
    cr_expect(strstr(out, "the model conforms"), "%s", out);
    cr_assert_eq(run(out, sizeof out, "plugin check " FMU_DIR "dual.fmu"), 0,
                 "%s", out);
    cr_expect(strstr(out, "SKIP  step             not run: the model is "
                          "integrated by mmd"), "%s", out);
}

/* A crash and a hang inside fmi2DoStep (sideslip in [2, 3] deg) cost
 * their points only, as a plugin's do: the worker is replaced, the rest
 * of each line converges, the run exits 4 after writing everything and
 * names the call. */
static void fault_band(const char *fmu, const char *opts,
                       enum mmd_point_status want, const char *told)
{
    char out[8192], dir[512], err[1024], model[256];
    struct mmd_diagram d;
    size_t lost = 0;

    snprintf(dir, sizeof dir, "%s/%s", scratch, fmu);
    snprintf(model, sizeof model, FMU_DIR "%s.fmu", fmu);
    cr_assert_eq(run(out, sizeof out, "diagram --model %s --steer -2:2:2 "
                     "--beta 1:4:0.5 -j 2 --no-plot -q --min-converged 0.5 %s "
                     "-o %s", model, opts, dir), 4, "%s", out);
    cr_expect(strstr(out, told), "%s", out);
    cr_assert_eq(mmd_diagram_read(&d, dir, err, sizeof err), 0, "%s", err);
    for (size_t i = 0; i < d.n_steer; i++)
        for (size_t j = 0; j < d.n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(&d, i, j);
            double b = d.beta[j] * 180.0 / M_PI;
            if (b > 2.0 + 1e-9 && b < 3.0 - 1e-9) {
                cr_expect_eq(p->status, want, "beta %g: %s", b,
                             mmd_point_status_name(p->status));
                lost++;
            } else if (b < 2.0 - 1e-9 || b > 3.0 + 1e-9) {
                cr_expect(p->converged, "beta %g: %s", b,
                          mmd_point_status_name(p->status));
            }
        }
    cr_expect_eq(lost, d.n_steer);
    mmd_diagram_free(&d);
}

Test(cosim, a_crash_in_do_step_costs_only_its_points)
{
    fault_band("cscrash", "", MMD_POINT_CRASHED_SIGSEGV,
               "crashed in step (crashed:SIGSEGV)");
}

Test(cosim, a_hang_in_do_step_costs_only_its_points)
{
    fault_band("cshang", "--point-timeout 0.5", MMD_POINT_HUNG, "hung");
}

/* The communication step: the FMU's DefaultExperiment stepSize, or
 * --comm-step; run.json records the one a run took, and the points
 * converge to the native plugin's at either. */
Test(cosim, the_communication_step_is_the_fmus_or_the_one_asked_for)
{
    static const struct {
        const char *fmu, *opt, *want;
    } c[] = {{"cs10", "", "\"comm_step_s\":\t0.01"},
             {"cs", "", "\"comm_step_s\":\t0.001"},
             {"cs10", "--comm-step 0.002", "\"comm_step_s\":\t0.002"}};
    char out[8192], dir[512], err[1024], path[600], *json;
    struct mmd_diagram d, nat;
    long n;
    FILE *f;

    snprintf(dir, sizeof dir, "%s/stepnat", scratch);
    cr_assert_eq(run(out, sizeof out, "diagram --model " TWIN " " SMALL
                     " -o %s", dir), 0, "%s", out);
    cr_assert_eq(mmd_diagram_read(&nat, dir, err, sizeof err), 0, "%s", err);
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        snprintf(dir, sizeof dir, "%s/step%zu", scratch, i);
        cr_assert_eq(run(out, sizeof out, "diagram --model " FMU_DIR "%s.fmu "
                         "%s " SMALL " -o %s", c[i].fmu, c[i].opt, dir), 0,
                     "%s", out);
        snprintf(path, sizeof path, "%s/run.json", dir);
        cr_assert_not_null(f = fopen(path, "rb"));
        fseek(f, 0, SEEK_END);
        n = ftell(f);
        rewind(f);
        json = calloc(1, (size_t)n + 1);
        cr_assert_eq(fread(json, 1, (size_t)n, f), (size_t)n);
        fclose(f);
        cr_expect(strstr(json, c[i].want), "%s %s: no %s in run.json",
                  c[i].fmu, c[i].opt, c[i].want);
        free(json);
        cr_assert_eq(mmd_diagram_read(&d, dir, err, sizeof err), 0, "%s", err);
        agree(&nat, &d, c[i].fmu);
        mmd_diagram_free(&d);
    }
    mmd_diagram_free(&nat);
}

/* A step-steer manoeuvre on the Co-Simulation bicycle follows the native
 * plugin's: once the step has settled (t >= 1.5 s; the step is at 0.5 s)
 * to 1e-4 g of AY and 1e-3 deg/s of yaw rate; during it, within what
 * holding the steer over one 1 ms communication step costs. */
Test(cosim, a_step_steer_maneuver_follows_the_native_one)
{
    char out[8192], ini[600], path[2][700], line[2][4096];
    FILE *f[2];
    double worst_late_ay = 0, worst_late_r = 0, worst_ay = 0;
    size_t rows = 0;

    snprintf(ini, sizeof ini, "%s/step.ini", scratch);
    cr_assert_not_null(f[0] = fopen(ini, "w"));
    fputs("[maneuver]\ntype = step_steer\n", f[0]);
    fclose(f[0]);
    cr_assert_eq(run(out, sizeof out, "maneuver %s --model " FMU_DIR "cs.fmu "
                     "--no-plot -q -o %s/mcs", ini, scratch), 0, "%s", out);
    cr_assert_eq(run(out, sizeof out, "maneuver %s --model " TWIN " --no-plot "
                     "-q -o %s/mnat", ini, scratch), 0, "%s", out);
    snprintf(path[0], sizeof path[0], "%s/mnat/trajectory.csv", scratch);
    snprintf(path[1], sizeof path[1], "%s/mcs/trajectory.csv", scratch);
    for (int k = 0; k < 2; k++) {
        cr_assert_not_null(f[k] = fopen(path[k], "r"), "%s", path[k]);
        cr_assert_not_null(fgets(line[k], sizeof line[k], f[k]));
    }
    /* t_s,x_m,y_m,heading_deg,vx_m_s,beta_deg,r_deg_s,delta_deg,
     * handwheel_deg,ay_g,... */
    cr_assert(strncmp(line[1], "t_s,x_m,y_m,heading_deg,vx_m_s,beta_deg,"
                               "r_deg_s,delta_deg,handwheel_deg,ay_g,", 60) == 0,
              "%s", line[1]);
    while (fgets(line[0], sizeof line[0], f[0])) {
        double v[2][10];
        cr_assert_not_null(fgets(line[1], sizeof line[1], f[1]),
                           "the Co-Simulation trajectory is shorter");
        for (int k = 0; k < 2; k++) {
            char *p = line[k];
            for (int c = 0; c < 10; c++) {
                v[k][c] = strtod(p, &p);
                if (*p == ',')
                    p++;
            }
        }
        cr_expect_eq(v[0][0], v[1][0], "sample times %g and %g", v[0][0],
                     v[1][0]);
        worst_ay = fmax(worst_ay, fabs(v[0][9] - v[1][9]));
        if (v[0][0] >= 1.5) {
            worst_late_ay = fmax(worst_late_ay, fabs(v[0][9] - v[1][9]));
            worst_late_r = fmax(worst_late_r, fabs(v[0][6] - v[1][6]));
        }
        rows++;
    }
    cr_expect_gt(rows, 100);
    cr_expect_leq(worst_late_ay, 1e-4, "AY after the step: %g g", worst_late_ay);
    cr_expect_leq(worst_late_r, 1e-3, "r after the step: %g deg/s",
                  worst_late_r);
    cr_expect_leq(worst_ay, 1e-2, "AY during the step: %g g", worst_ay);
    fclose(f[0]);
    fclose(f[1]);
}

/* A vendor's names through its mapping file, as Co-Simulation:
 * vendorcarcs.fmu (bicycle_fmu.c -DVENDOR -DCOSIM: its own RK4 at 1 ms over
 * all six of its states) through vendorcs-map.ini (vendor-map.ini but for
 * that FMU) gives the diagram of the mmd-named cs.fmu.  The mapping ignores
 * X, Y and psi, and each point still restarts from the extrapolated state
 * (the ignored states at their initial values).  Not bit for bit in
 * principle: the mapping's SWA = -916.73... * steer and the FMU's way back
 * to radians, and lf + lr for the wheelbase, each round; 1e-9. */
Test(cosim, a_vendor_fmu_through_its_mapping_file_gives_the_mmd_named_diagram)
{
    struct mmd_diagram cs, v;
    char out[4096];

    cr_assert_eq(run(out, sizeof out, "plugin info " FMU_DIR
                     "vendorcs-map.ini"), 0, "%s", out);
    cr_expect(strstr(out, "FMI 2.0 Co-Simulation"), "%s", out);
    cr_expect(strstr(out, "ignored: X Y psi"), "%s", out);
    cr_expect(strstr(out, "each point restarts the FMU from the state "
                          "extrapolated from its neighbours"), "%s", out);
    paper_grid(&cs, "cs", FMU_DIR "cs.fmu");
    paper_grid(&v, "vendor", FMU_DIR "vendorcs-map.ini");
    cr_expect_eq(strcmp(v.method, "dynamic"), 0, "%s", v.method);
    agree_to(&cs, &v, "the vendor's names through the mapping", 1e-9);
    metrics_agree("cs", "vendor");
    mmd_diagram_free(&cs);
    mmd_diagram_free(&v);
}

/* `mmd compare` of a Co-Simulation run against its Model Exchange twin's
 * folder: compare.csv's headline metrics, whole and on each side, within
 * the paper grid's 0.1%, its difference column with them, and the same
 * limit balance. */
Test(cosim, compare_shows_a_co_simulation_run_agrees_with_its_twin)
{
    static const char *const key[] = {
        "steer_gradient_deg_per_g", "understeer_gradient_deg_per_g",
        "stability_index_per_g",    "control_per_deg",
        "max_ay_trim_g",            "max_ay_g",
        "cn_at_max_ay"};
    static const char *const side[] = {"", "positive.", "negative."};
    struct mmd_diagram me, cs;
    char out[8192];
    char *csv;
    size_t seen = 0;

    paper_grid(&me, "me", FMU_DIR "dual.fmu --fmu-interface me");
    paper_grid(&cs, "cs", FMU_DIR "dual.fmu --fmu-interface cs");
    cr_assert_eq(run(out, sizeof out, "compare %s/me %s/cs -o %s/cmp "
                     "--no-plot", scratch, scratch, scratch), 0, "%s", out);
    csv = slurp("cmp/compare.csv");
    cr_assert(strncmp(csv, "metric,unit,me,cs,cs-me\n", 24) == 0, "%s", csv);
    for (size_t s = 0; s < 3; s++) {
        char row[128], *at, a[64], b[64];
        double va, vb, d;
        snprintf(row, sizeof row, "\n%slimit_balance,,", side[s]);
        cr_assert_not_null(at = strstr(csv, row), "no row %s", row + 1);
        cr_assert_eq(sscanf(at + strlen(row), "%63[^,],%63[^,\n]", a, b), 2);
        cr_expect_str_eq(a, b, "%slimit_balance", side[s]);
        for (size_t i = 0; i < sizeof key / sizeof key[0]; i++) {
            snprintf(row, sizeof row, "\n%s%s,", side[s], key[i]);
            cr_assert_not_null(at = strstr(csv, row), "no row %s", row + 1);
            at = strchr(at + strlen(row), ',');   /* past the unit */
            cr_assert_eq(sscanf(at, ",%lf,%lf,%lf", &va, &vb, &d), 3,
                         "%s%s", side[s], key[i]);
            cr_expect_leq(fabs(vb - va), 1e-3 * fabs(va), "%s%s: %.9g "
                          "against %.9g", side[s], key[i], vb, va);
            cr_expect_leq(fabs(d), 1e-3 * fabs(va), "%s%s: difference %g",
                          side[s], key[i], d);
            seen++;
        }
    }
    cr_expect_eq(seen, 21);
    free(csv);
    mmd_diagram_free(&me);
    mmd_diagram_free(&cs);
}

/* `mmd sweep` over two speeds on a Co-Simulation FMU: every case ok, and
 * each case's mmd.csv the one `mmd diagram` writes at its speed. */
Test(cosim, a_speed_sweep_gives_each_speeds_diagram)
{
    static const char *const kph[] = {"60", "90"};
    char out[8192], text[5000], name[700], fmu[4096];
    char *study;
    size_t found = 0;

    cr_assert_not_null(realpath(FMU_DIR "cs10.fmu", fmu));
    snprintf(text, sizeof text, "[scenario]\nmodel = %s\nspeed_kph = 70\n"
             "[grid]\nsteer = -2:2:1\nbeta = -2:2:1\n", fmu);
    write_scratch("scen.ini", text);
    write_scratch("study.ini", "[sweep]\nscenario = scen.ini\n"
                               "vary = speed_kph\nspeed_kph = 60 90\n");
    cr_assert_eq(run(out, sizeof out, "sweep %s/study.ini -o %s/st -q -j 2",
                     scratch, scratch), 0, "%s", out);
    study = slurp("st/study.csv");
    for (size_t k = 0; k < 2; k++) {
        char *a, *b, id[64], *line;
        cr_assert_eq(run(out, sizeof out, "diagram %s/scen.ini --speed %s "
                         "-j 2 --no-plot -q -o %s/d%s", scratch, kph[k],
                         scratch, kph[k]), 0, "%s", out);
        /* study.csv: id,speed_kph,... with its status among the cells */
        for (line = strchr(study, '\n'); line && line[1]; line = strchr(line + 1, '\n')) {
            char v[32];
            if (sscanf(line + 1, "%63[^,],%31[^,]", id, v) == 2 &&
                strcmp(v, kph[k]) == 0)
                break;
        }
        cr_assert(line && line[1], "no case at %s km/h in\n%s", kph[k], study);
        {
            char *end = strchr(line + 1, '\n');
            if (end)
                *end = '\0';
            cr_expect(strstr(line + 1, ",ok,"), "%s", line + 1);
            if (end)
                *end = '\n';
        }
        snprintf(name, sizeof name, "st/cases/%s/mmd.csv", id);
        a = slurp(name);
        snprintf(name, sizeof name, "d%s/mmd.csv", kph[k]);
        b = slurp(name);
        cr_expect(strcmp(a, b) == 0, "case %s (%s km/h): mmd.csv differs "
                  "from the diagram's", id, kph[k]);
        free(a);
        free(b);
        found++;
    }
    cr_expect_eq(found, 2);
    free(study);
}
