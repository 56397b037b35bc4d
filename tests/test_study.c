/*
 * test_study.c -- `mmd sweep`: studies of many diagrams.
 *
 * Physics against closed forms on the linear test bicycle (good.so), whose
 * steady states are exact: the understeer gradient of every case of a
 * speed sweep is K = (m g / l)(b / Cf - a / Cr), the steer gradient
 * K + l g / V^2, the characteristic speed sqrt(l g / K), and the
 * sensitivity dK/dCf = -(m g / l) b / Cf^2.  Then the machinery: ids from
 * settings, failed cases as rows, --resume, shards that partition the
 * cases, collect naming what is missing, the Slurm script, and the same
 * table from threads, shards and MPI.  Grids are tiny (5 x 5 points).
 */
#include <cjson/cJSON.h>
#include <criterion/criterion.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "plugin-api.h"
#include "core/status.h"
#include "study/study.h"
#include "json_check.h"

#define MMD BUILD_DIR "/mmd"
#define MMD_MPI BUILD_DIR "/mmd-mpi"
#define GOOD BUILD_DIR "/tests/plugins/good.so"

/* good.so's defaults (tests/plugins/linear_bicycle.h). */
#define M 1707.0
#define L 2.69
#define A 1.014
#define CF 158690.0
#define CR 119089.0
#define G 9.80665

static double understeer_deg_g(double cf, double cr)
{
    double b = L - A;
    return M * G / L * (b / cf - A / cr) / MMD_RAD_PER_DEG;
}

static char dir[64];

static void make_dir(void)
{
    snprintf(dir, sizeof dir, "/tmp/mmd-study-XXXXXX");
    cr_assert_not_null(mkdtemp(dir));
}

static void remove_dir(void)
{
    char cmd[128];
    json_check_teardown(dir);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    cr_expect_eq(system(cmd), 0);
}

static void write_file(const char *name, const char *text)
{
    char path[256];
    FILE *f;

    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "w");
    cr_assert_not_null(f, "%s", path);
    fputs(text, f);
    fclose(f);
}

/* A scenario on a model (path relative to the worktree), 5 x 5 grid. */
static void write_scenario(const char *model)
{
    char cwd[1024], text[2048];

    cr_assert_not_null(getcwd(cwd, sizeof cwd));
    snprintf(text, sizeof text,
             "[scenario]\nmodel = %s/%s\nspeed_kph = 70\n"
             "[grid]\nsteer = -2:2:1\nbeta = -2:2:1\n", cwd, model);
    write_file("scen.ini", text);
}

static void path_in(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", dir, name);
}

/* Load, run on `jobs` workers, make the tables (no plots). */
static void run_study(struct mmd_study *s, const char *file, int jobs,
                      size_t *ran, size_t *kept, size_t *failed)
{
    char path[256], out[256], err[4400];
    struct mmd_study_run_opts o = {.jobs = jobs, .shards = 1};
    size_t missing, r, k, f;
    int code;

    path_in(path, sizeof path, file);
    path_in(out, sizeof out, "out");
    cr_assert_eq(mmd_study_load(s, path, &code, err, sizeof err), 0, "%s", err);
    mkdir(out, 0755);
    cr_assert_eq(mmd_study_write_plan(s, out, err, sizeof err), 0, "%s", err);
    cr_assert_eq(mmd_study_run_local(s, out, &o, &r, &k, err, sizeof err), 0);
    cr_assert_eq(mmd_study_finish(s, out, 0, &missing, &f, err, sizeof err), 0,
                 "%s", err);
    cr_expect_eq(missing, 0);
    if (ran)
        *ran = r;
    if (kept)
        *kept = k;
    if (failed)
        *failed = f;
}

static double kph(const struct mmd_study_case *c)
{
    const char *v = mmd_study_case_value(c, "scenario.speed_kph");
    cr_assert_not_null(v);
    return atof(v);
}

Test(study, speed_sweep_matches_the_linear_bicycle, .init = make_dir,
     .fini = remove_dir)
{
    struct mmd_study s;
    struct mmd_study_result r;
    char out[256];
    size_t failed;
    double k = understeer_deg_g(CF, CR);

    write_scenario(GOOD);
    write_file("study.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                            "speed_kph = 100:200:20\n");
    run_study(&s, "study.ini", 2, NULL, NULL, &failed);
    cr_assert_eq(s.n_cases, 6);
    cr_expect_eq(failed, 0);
    path_in(out, sizeof out, "out");
    for (size_t i = 0; i < s.n_cases; i++) {
        double v = kph(&s.cases[i]) / MMD_KPH_PER_MPS;
        double ack = L * G / (v * v) / MMD_RAD_PER_DEG;
        cr_assert(mmd_study_read_case(out, s.cases[i].id, &r));
        cr_expect_str_eq(r.status, "ok");
        /* The closed form is small-angle; the slopes come from the grid
         * lines within 1 deg of the origin: O(1 deg^2) ~ 3e-4, and the
         * model's own trigonometry (beta = atan(vy/vx)).  2e-3. */
        cr_expect_float_eq(r.metric[MMD_SM_UNDERSTEER_GRADIENT], k, 2e-3 * k,
                           "K at %g km/h: %g, closed form %g", v * MMD_KPH_PER_MPS,
                           r.metric[MMD_SM_UNDERSTEER_GRADIENT], k);
        cr_expect_float_eq(r.metric[MMD_SM_STEER_GRADIENT], k + ack,
                           2e-3 * (k + ack));
        cr_expect_float_eq(r.converged, 25.0, 0);
    }
    /* The characteristic speed in study.json: sqrt(l g / K). */
    {
        char path[300], text[65536];
        FILE *f;
        size_t n;
        cJSON *j, *cs;
        double want = sqrt(L * G / (k * MMD_RAD_PER_DEG)) * MMD_KPH_PER_MPS, got;
        snprintf(path, sizeof path, "%s/study.json", out);
        f = fopen(path, "r");
        cr_assert_not_null(f);
        n = fread(text, 1, sizeof text - 1, f);
        fclose(f);
        text[n] = '\0';
        j = cJSON_Parse(text);
        cr_assert_not_null(j);
        cs = cJSON_GetArrayItem(cJSON_GetObjectItem(j, "characteristic_speed"), 0);
        cr_assert_not_null(cs);
        cr_expect_str_eq(cJSON_GetObjectItem(cs, "kind")->valuestring,
                         "characteristic");
        got = cJSON_GetObjectItem(cs, "speed_kph")->valuedouble;
        /* Linear interpolation between 20 km/h steps: within 0.5%. */
        cr_expect_float_eq(got, want, 5e-3 * want, "V_char %g, closed form %g",
                           got, want);
        cJSON_Delete(j);
    }
    mmd_study_free(&s);
}

Test(study, char_speed_understeer_and_oversteer)
{
    /* Constant K: V_char = sqrt(l g / K) where K = l g / V^2. */
    double v[13], k[13], ack[13], out, lg = 2.7 * G;
    for (int i = 0; i < 13; i++) {
        v[i] = 40 + 10 * i;
        ack[i] = lg / pow(v[i] / MMD_KPH_PER_MPS, 2) / MMD_RAD_PER_DEG;
        k[i] = 1.5;
    }
    cr_expect_eq(mmd_study_char_speed(13, v, k, ack, &out), 1);
    cr_expect_float_eq(out, sqrt(lg / (1.5 * MMD_RAD_PER_DEG)) * MMD_KPH_PER_MPS, 0.5);
    for (int i = 0; i < 13; i++)
        k[i] = -1.5;
    cr_expect_eq(mmd_study_char_speed(13, v, k, ack, &out), -1);
    cr_expect_float_eq(out, sqrt(lg / (1.5 * MMD_RAD_PER_DEG)) * MMD_KPH_PER_MPS, 0.5);
    /* |K| below l g / V^2 everywhere: no crossing, the estimate. */
    for (int i = 0; i < 13; i++)
        k[i] = 0.1;
    cr_expect_eq(mmd_study_char_speed(13, v, k, ack, &out), 0);
    cr_expect_float_eq(out, sqrt(lg / (0.1 * MMD_RAD_PER_DEG)) * MMD_KPH_PER_MPS, 1e-6 * out);
}

Test(study, sensitivity_matches_the_closed_form, .init = make_dir,
     .fini = remove_dir)
{
    struct mmd_study s;
    struct mmd_study_result *r;
    char out[256];
    double d, e, want, k = understeer_deg_g(CF, CR);

    write_scenario(GOOD);
    write_file("study.ini",
               "[sweep]\nscenario = scen.ini\n"
               "sensitivity = tire.front_cornering_stiffness vehicle.mass\n"
               "sensitivity_step = 0.01\n"
               "[sensitivity_step]\nvehicle.mass = 0.02\n");
    run_study(&s, "study.ini", 2, NULL, NULL, NULL);
    /* The base case once, two per key. */
    cr_assert_eq(s.n_cases, 5);
    cr_expect_float_eq(s.sens[0].rel_step, 0.01, 0);
    cr_expect_float_eq(s.sens[1].rel_step, 0.02, 0);
    cr_expect_float_eq(s.sens[0].base, CF, 0);
    path_in(out, sizeof out, "out");
    r = calloc(s.n_cases, sizeof *r);
    for (size_t i = 0; i < s.n_cases; i++)
        cr_assert(mmd_study_read_case(out, s.cases[i].id, &r[i]));
    mmd_study_sensitivity(&s, r, 0, MMD_SM_UNDERSTEER_GRADIENT, &d, &e);
    want = -M * G / L * (L - A) / (CF * CF) / MMD_RAD_PER_DEG;
    /* Central differences at h = 1%: O(h^2) = 1e-4 relative, plus the
     * small-angle difference of the closed form (see above). */
    cr_expect_float_eq(d, want, 3e-3 * fabs(want), "dK/dCf %g, closed %g", d,
                       want);
    cr_expect_float_eq(e, want * CF / k, 3e-3 * fabs(want * CF / k),
                       "elasticity %g, closed %g", e, want * CF / k);
    /* K is proportional to the mass: elasticity 1. */
    mmd_study_sensitivity(&s, r, 1, MMD_SM_UNDERSTEER_GRADIENT, &d, &e);
    cr_expect_float_eq(e, 1.0, 1e-3);
    free(r);
    mmd_study_free(&s);
}

Test(study, ids_come_from_settings_not_positions, .init = make_dir,
     .fini = remove_dir)
{
    struct mmd_study a, b, c;
    char path[256], err[4400];
    int code;

    write_scenario(GOOD);
    write_file("a.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                        "speed_kph = 60 80\n");
    write_file("b.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                        "speed_kph = 80.0 70 60\n");
    write_file("c.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                        "speed_kph = 60 80\n[grid]\nbeta = -3:3:1\n");
    path_in(path, sizeof path, "a.ini");
    cr_assert_eq(mmd_study_load(&a, path, &code, err, sizeof err), 0, "%s", err);
    path_in(path, sizeof path, "b.ini");
    cr_assert_eq(mmd_study_load(&b, path, &code, err, sizeof err), 0, "%s", err);
    path_in(path, sizeof path, "c.ini");
    cr_assert_eq(mmd_study_load(&c, path, &code, err, sizeof err), 0, "%s", err);
    cr_assert_eq(a.n_cases, 2);
    cr_assert_eq(b.n_cases, 3);
    cr_expect_str_eq(a.cases[0].id, b.cases[2].id, "60 km/h");
    cr_expect_str_eq(a.cases[1].id, b.cases[0].id, "80 and 80.0 km/h");
    cr_expect_str_neq(a.cases[0].id, a.cases[1].id);
    /* Another grid is another case. */
    cr_expect_str_neq(a.cases[0].id, c.cases[0].id);
    cr_expect_eq(strlen(a.cases[0].id), 16);
    mmd_study_free(&a);
    mmd_study_free(&b);
    mmd_study_free(&c);
}

Test(study, product_and_zip, .init = make_dir, .fini = remove_dir)
{
    struct mmd_study s;
    char path[256], err[4400];
    int code;

    write_scenario(GOOD);
    write_file("p.ini", "[sweep]\nscenario = scen.ini\n"
                        "vary = speed_kph vehicle.mass vehicle.yaw_inertia\n"
                        "zip = vehicle.mass vehicle.yaw_inertia\n"
                        "speed_kph = 60:100:20\n"
                        "vehicle.mass = 1500 1700\n"
                        "vehicle.yaw_inertia = 2500 2900\n");
    path_in(path, sizeof path, "p.ini");
    cr_assert_eq(mmd_study_load(&s, path, &code, err, sizeof err), 0, "%s", err);
    /* 3 speeds x 2 (mass, inertia) pairs, the last key fastest. */
    cr_assert_eq(s.n_cases, 6);
    for (size_t i = 0; i < 6; i++) {
        const char *m = mmd_study_case_value(&s.cases[i], "vehicle.mass");
        const char *iz = mmd_study_case_value(&s.cases[i], "vehicle.yaw_inertia");
        cr_assert(m && iz);
        cr_expect_float_eq(kph(&s.cases[i]), 60.0 + 20.0 * (double)(i / 2), 1e-9);
        cr_expect_str_eq(m, i % 2 ? "1700" : "1500");
        cr_expect_str_eq(iz, i % 2 ? "2900" : "2500");
    }
    cr_expect_str_eq(s.keys[1].header, "vehicle.mass_kg");
    cr_expect_str_eq(s.keys[2].header, "vehicle.yaw_inertia_kg_m2");
    mmd_study_free(&s);
}

Test(study, bad_study_files_say_where, .init = make_dir, .fini = remove_dir)
{
    static const struct {
        const char *text, *want;
    } bad[] = {
        {"[sweep]\nscenario = scen.ini\nvary = speed_kph\nspeed_kph = 60\n"
         "sensitivty = vehicle.mass\n",
         "bad.ini:5: 'sweep.sensitivty' is neither"},
        {"[sweep]\nscenario = scen.ini\nvary = speed_kph vehicle.mass\n"
         "speed_kph = 60\n",
         "bad.ini:3: 'vehicle.mass' is varied but has no values"},
        {"[sweep]\nscenario = scen.ini\nvary = speed_kph vehicle.mass\n"
         "zip = speed_kph vehicle.mass\nspeed_kph = 60 70\nvehicle.mass = 1 2 3\n",
         "bad.ini:4: zip: keys moving together need as many values"},
        {"[sweep]\nscenario = scen.ini\nvary = speed_kph\nspeed_kph = 90:60:10\n",
         "bad.ini:4: sweep.speed_kph: '90:60:10': need FROM <= TO"},
        {"[sweep]\nscenario = scen.ini\nsensitivity = steering.ratio\n"
         "sensitivity_step = 2\n",
         "bad.ini:4: sweep.sensitivity_step = 2 is outside"},
        {"[sweep]\nvary = speed_kph\nspeed_kph = 60\n",
         "bad.ini: [sweep] needs scenario"},
        {"[sweep]\nscenario = scen.ini\nvary = vehicle.mas\nvehicle.mas = 1 2\n",
         "bad.ini:3: unknown key 'vehicle.mas' for model good (did you mean "
         "'vehicle.mass'?)"},
        {"[sweep]\nscenario = scen.ini\n[vehicle]\nyaw_inertia = 2000\n"
         "cg_to_frnt = 1\n",
         "bad.ini:5: unknown key 'vehicle.cg_to_frnt' for model good"},
        /* the name is the folder out/<name>: no way out of out/ */
        {"[sweep]\nname = ../../x\nscenario = scen.ini\nvary = speed_kph\n"
         "speed_kph = 60\n",
         "bad.ini:2: sweep.name '../../x' must be a plain name"},
        {"[sweep]\nname = /tmp/x\nscenario = scen.ini\nvary = speed_kph\n"
         "speed_kph = 60\n",
         "bad.ini:2: sweep.name '/tmp/x' must be a plain name"},
    };
    char path[256], err[4400];
    struct mmd_study s;
    int code;

    write_scenario(GOOD);
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        write_file("bad.ini", bad[k].text);
        path_in(path, sizeof path, "bad.ini");
        cr_expect_eq(mmd_study_load(&s, path, &code, err, sizeof err), -1,
                     "case %zu loaded", k);
        cr_expect_eq(code, MMD_EXIT_CONFIG);
        cr_expect(strstr(err, bad[k].want) != NULL, "got '%s', want '%s'", err,
                  bad[k].want);
    }
}

/* A scenario or vehicle file that fails to read part-way: the error at
 * its line, and what was read before it freed (the sanitizer build
 * fails this test on a leak). */
Test(study, a_broken_base_file_says_where, .init = make_dir,
     .fini = remove_dir)
{
    char path[256], err[4400];
    struct mmd_study s;
    int code;

    write_file("scen.ini", "[scenario]\nspeed_kph = 80\nname = x\nbroken\n");
    write_file("st.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                         "speed_kph = 60 70\n");
    path_in(path, sizeof path, "st.ini");
    cr_expect_eq(mmd_study_load(&s, path, &code, err, sizeof err), -1);
    cr_expect_eq(code, MMD_EXIT_CONFIG);
    cr_expect(strstr(err, "scen.ini:4: syntax error"), "%s", err);

    write_file("car.ini", "[vehicle]\nsprung_mass = 1500\nbroken\n");
    write_file("scen.ini", "[scenario]\nspeed_kph = 80\nvehicle = car.ini\n");
    cr_expect_eq(mmd_study_load(&s, path, &code, err, sizeof err), -1);
    cr_expect_eq(code, MMD_EXIT_CONFIG);
    cr_expect(strstr(err, "car.ini:3: syntax error"), "%s", err);
}

Test(study, a_failed_case_is_a_row, .init = make_dir, .fini = remove_dir)
{
    struct mmd_study s;
    struct mmd_study_result r;
    char out[256];
    size_t failed;

    write_scenario(GOOD);
    /* A value the model refuses, and a time limit no point settles in. */
    write_file("f.ini", "[sweep]\nscenario = scen.ini\n"
                        "vary = vehicle.mass controller.t_max\n"
                        "vehicle.mass = 1700 -5\ncontroller.t_max = 30 0.02\n");
    run_study(&s, "f.ini", 2, NULL, NULL, &failed);
    cr_assert_eq(s.n_cases, 4);
    cr_expect_eq(failed, 3);
    path_in(out, sizeof out, "out");
    {
        static const char *const want[4] = {"ok", "few_converged", "bad_value",
                                            "bad_value"};
        for (size_t i = 0; i < 4; i++) {
            cr_assert(mmd_study_read_case(out, s.cases[i].id, &r));
            cr_expect_str_eq(r.status, want[i], "case %zu", i);
        }
        /* Each says why. */
        char msg[MMD_STUDY_MESSAGE_MAX];
        cr_assert(mmd_study_read_case_message(out, s.cases[2].id, &r, msg,
                                              sizeof msg));
        cr_expect(strstr(msg, "vehicle.mass") != NULL, "'%s'", msg);
        cr_assert(mmd_study_read_case_message(out, s.cases[1].id, &r, msg,
                                              sizeof msg));
        cr_expect(strstr(msg, "only 0 of 25 points converged") != NULL,
                  "'%s'", msg);
        cr_expect_float_eq(r.converged, 0, 0);
        cr_expect_float_eq(r.points, 25, 0);
        cr_expect(isnan(r.metric[MMD_SM_STABILITY]));
    }
    mmd_study_free(&s);
}

/* A model that crashes (beyond 5 deg of sideslip: tests/plugins/fault.h)
 * costs each case its own points, not the case and not the study: every
 * case is run again with every model call in worker processes and gives
 * the diagram `mmd diagram` gives, point for point (the same mmd.csv),
 * with the grid's metrics.  The once-per-process FMU, which refuses a
 * second instance in a process, runs at -j 2 with every case ok: each
 * case has a process of its own. */
Test(study, a_misbehaving_model_costs_its_points_not_the_case,
     .init = make_dir, .fini = remove_dir)
{
    struct mmd_study s;
    struct mmd_study_result r;
    char out[256], ref[256], cmd[1400], cwd[1024], text[2048];
    size_t failed;

    cr_assert_not_null(getcwd(cwd, sizeof cwd));
    snprintf(text, sizeof text,
             "[scenario]\nmodel = %s/%s\nspeed_kph = 70\n"
             "[grid]\nsteer = -2:2:2\nbeta = -7.5:7.5:1.5\n", cwd,
             BUILD_DIR "/tests/plugins/fault_null.so");
    write_file("scen.ini", text);
    write_file("f.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                        "speed_kph = 60 70 80\n");
    run_study(&s, "f.ini", 2, NULL, NULL, &failed);
    cr_assert_eq(s.n_cases, 3);
    path_in(out, sizeof out, "out");
    path_in(ref, sizeof ref, "ref");
    for (size_t i = 0; i < s.n_cases; i++) {
        cr_assert(mmd_study_read_case(out, s.cases[i].id, &r));
        cr_expect_float_eq(r.points, 33, 0);
        cr_expect_float_eq(r.converged, 21, 0, "case %zu", i); /* 12 lost */
        cr_expect(isfinite(r.metric[MMD_SM_UNDERSTEER_GRADIENT]), "case %zu", i);
        cr_expect_eq(r.exit_code, 4);
    }
    /* The 70 km/h case against mmd diagram. */
    snprintf(cmd, sizeof cmd, "%s diagram %s/scen.ini --no-plot -q -j 1 -o %s "
             ">/dev/null 2>&1", MMD, dir, ref);
    cr_expect_eq(WEXITSTATUS(system(cmd)), 4);
    for (size_t i = 0; i < s.n_cases; i++)
        if (kph(&s.cases[i]) == 70) {
            snprintf(cmd, sizeof cmd, "cmp %s/cases/%s/mmd.csv %s/mmd.csv", out,
                     s.cases[i].id, ref);
            cr_expect_eq(system(cmd), 0, "%s", cmd);
        }
    mmd_study_free(&s);

    snprintf(text, sizeof text,
             "[scenario]\nmodel = %s/%s\nspeed_kph = 70\n"
             "[grid]\nsteer = -4:4:1\nbeta = -4:4:1\n", cwd,
             BUILD_DIR "/tests/fmu/once.fmu");
    write_file("scen.ini", text);
    write_file("o.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                        "speed_kph = 50 60 70 80\n");
    run_study(&s, "o.ini", 2, NULL, NULL, &failed);
    cr_expect_eq(failed, 0);
    for (size_t i = 0; i < s.n_cases; i++) {
        char msg[MMD_STUDY_MESSAGE_MAX];
        cr_assert(mmd_study_read_case_message(out, s.cases[i].id, &r, msg,
                                              sizeof msg));
        cr_expect_str_eq(r.status, "ok", "case %zu: %s", i, msg);
    }
    mmd_study_free(&s);
}

/* A model's message is told once per study, not once per case, though
 * every case has a process of its own: the 14-DOF on a user's tire file
 * without combined-slip coefficients says so at setup, one line for both
 * axles (they share the file). */
Test(study, a_models_message_is_told_once, .init = make_dir,
     .fini = remove_dir)
{
    char cwd[1024], text[4096], cmd[3000], line[4096];
    int front = 0, rear = 0;
    FILE *p;

    cr_assert_not_null(getcwd(cwd, sizeof cwd));
    snprintf(text, sizeof text,
             "[sweep]\nscenario = %s/scenarios/paper-70kph.ini\n"
             "vary = speed_kph\nspeed_kph = 50 60 70 80\n"
             "[scenario]\nmodel = multibody14\n"
             "[grid]\nsteer = -1:1:1\nbeta = -1:1:1\n"
             "[tire.front]\nfile = %s/my.tir\n[tire.rear]\nfile = %s/my.tir\n",
             cwd, dir, dir);
    write_file("m.ini", text);
    /* a user's tire file without combined-slip coefficients (the
     * shipped one's gap is documented, not warned about) */
    snprintf(cmd, sizeof cmd, "cp %s/vehicles/tires/Sedan_Pac02Tire.tir "
             "%s/my.tir && echo >> %s/my.tir", cwd, dir, dir);
    cr_assert_eq(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "%s sweep %s/m.ini -j 2 -q -o %s/out 2>&1", MMD,
             dir, dir);
    cr_assert_not_null(p = popen(cmd, "r"));
    while (fgets(line, sizeof line, p)) {
        front += strstr(line, "tire.front") && strstr(line, "combined-slip");
        rear += strstr(line, "tire.rear") && strstr(line, "combined-slip");
    }
    cr_expect_eq(WEXITSTATUS(pclose(p)), 0);
    /* one line for both axles (they share the file), once per study */
    cr_expect_eq(front, 1);
    cr_expect_eq(rear, 1);
}

Test(study, resume_keeps_finished_cases, .init = make_dir, .fini = remove_dir)
{
    struct mmd_study s, s2;
    char path[300], err[4400], out[256];
    struct mmd_study_run_opts o = {.jobs = 2, .shards = 1, .resume = 1};
    size_t ran, kept, missing, failed;
    FILE *f;
    int code;

    write_scenario(GOOD);
    write_file("r.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                        "speed_kph = 60 70 80\n");
    run_study(&s, "r.ini", 1, &ran, &kept, NULL);
    cr_expect_eq(ran, 3);
    path_in(out, sizeof out, "out");
    /* A half-written case: no case.json, a truncated table. */
    snprintf(path, sizeof path, "%s/cases/%s/case.json", out, s.cases[1].id);
    cr_assert_eq(unlink(path), 0);
    snprintf(path, sizeof path, "%s/cases/%s/mmd.csv", out, s.cases[1].id);
    f = fopen(path, "w");
    fputs("delta_deg,be", f);
    fclose(f);
    path_in(path, sizeof path, "r.ini");
    cr_assert_eq(mmd_study_load(&s2, path, &code, err, sizeof err), 0);
    cr_assert_eq(mmd_study_run_local(&s2, out, &o, &ran, &kept, err, sizeof err), 0);
    cr_expect_eq(ran, 1);
    cr_expect_eq(kept, 2);
    cr_assert_eq(mmd_study_finish(&s2, out, 0, &missing, &failed, err, sizeof err), 0);
    cr_expect_eq(missing, 0);
    cr_expect_eq(failed, 0);
    {
        struct stat st;
        cr_expect_eq(stat(path, &st), 0);
        snprintf(path, sizeof path, "%s/cases/%s/mmd.csv", out, s.cases[1].id);
        cr_expect_eq(stat(path, &st), 0);
        cr_expect_gt(st.st_size, 1000, "mmd.csv was redone");
    }
    mmd_study_free(&s);
    mmd_study_free(&s2);
}

Test(study, shards_partition_the_cases, .init = make_dir, .fini = remove_dir)
{
    struct mmd_study s;
    char path[256], err[4400], out[256];
    size_t total = 0, ran, kept, missing, failed;
    int code;

    write_scenario(GOOD);
    write_file("sh.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                         "speed_kph = 50:110:10\n");
    path_in(path, sizeof path, "sh.ini");
    path_in(out, sizeof out, "out");
    mkdir(out, 0755);
    cr_assert_eq(mmd_study_load(&s, path, &code, err, sizeof err), 0);
    cr_assert_eq(mmd_study_write_plan(&s, out, err, sizeof err), 0);
    for (int i = 0; i < 3; i++) {
        struct mmd_study_run_opts o = {.jobs = 1, .shard = i, .shards = 3};
        cr_assert_eq(mmd_study_run_local(&s, out, &o, &ran, &kept, err, sizeof err), 0);
        cr_expect_eq(kept, 0);
        cr_expect_eq(ran, i == 0 ? 3u : 2u, "shard %d ran %zu of 7", i, ran);
        total += ran;
        if (i < 2) {
            cr_assert_eq(mmd_study_finish(&s, out, 0, &missing, &failed, err,
                                          sizeof err), 0);
            cr_expect_eq(missing, 7 - total);
        }
    }
    cr_expect_eq(total, 7);
    cr_assert_eq(mmd_study_finish(&s, out, 0, &missing, &failed, err, sizeof err), 0);
    cr_expect_eq(missing, 0);
    mmd_study_free(&s);
}

/* ---- through the command line ---------------------------------------- */

static int sh(const char *fmt, const char *a, const char *b)
{
    char cmd[4096];
    int status;

    snprintf(cmd, sizeof cmd, fmt, a, b);
    status = system(cmd);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* study.csv without its last column (the time), and sensitivity.csv. */
static void tables_equal(const char *x, const char *y)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "cmp -s <(sed 's/,[^,]*$//' %s/study.csv) "
             "<(sed 's/,[^,]*$//' %s/study.csv) && "
             "cmp -s %s/sensitivity.csv %s/sensitivity.csv", x, y, x, y);
    cr_expect_eq(sh("bash -c '%s'%s", cmd, ""), 0, "%s and %s differ", x, y);
}

Test(study, same_table_from_threads_shards_and_mpi, .init = make_dir,
     .fini = remove_dir, .timeout = 120)
{
    char a[256], b[256], c[256], study[256];
    /* Open MPI's components leak at exit and are unloaded before
     * LeakSanitizer could name them: no leak check for that run under
     * make san (the cases' code is checked by the other runs here). */
    const char *mpi_env = "LSAN_OPTIONS=detect_leaks=0 "
                          "OMPI_ALLOW_RUN_AS_ROOT=1 "
                          "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 100 "
                          "mpirun -np 2 --oversubscribe --mca pml ob1 "
                          "--mca btl "
                          "self,vader,tcp --mca btl_tcp_if_include lo --mca "
                          "oob_tcp_if_include lo ";
    char cmd[2048];

    write_scenario(GOOD);
    write_file("same.ini", "[sweep]\nscenario = scen.ini\n"
                           "vary = speed_kph vehicle.mass\n"
                           "speed_kph = 60 90\nvehicle.mass = 1500 1800\n"
                           "sensitivity = vehicle.cg_to_front\n");
    path_in(study, sizeof study, "same.ini");
    path_in(a, sizeof a, "a");
    path_in(b, sizeof b, "b");
    path_in(c, sizeof c, "c");
    /* Piped: no progress line (no carriage return), just the summary. */
    cr_assert_eq(sh(MMD " sweep %s -o %s -j 2 --no-plot 2>&1 | "
                    "grep -q \"$(printf '\\r')\" && exit 9 || exit 0", study, a),
                 0);
    cr_assert_eq(sh(MMD " sweep %s -o %s -q --shard 1/2", study, b), 0);
    /* Half the cases: collect says so and fails. */
    cr_expect_eq(sh(MMD " sweep collect %s --no-plot -q 2>/dev/null%s", b, ""),
                 MMD_EXIT_MODEL);
    cr_assert_eq(sh(MMD " sweep %s -o %s -q --shard 0/2", study, b), 0);
    cr_assert_eq(sh(MMD " sweep collect %s --no-plot -q%s", b, ""), 0);
    tables_equal(a, b);
    cr_assert_eq(access(MMD_MPI, X_OK), 0, MMD_MPI " is not built (mpicc?)");
    snprintf(cmd, sizeof cmd, "%s" MMD_MPI " %%s -o %%s -q --no-plot", mpi_env);
    cr_assert_eq(sh(cmd, study, c), 0);
    tables_equal(a, c);
}

Test(study, sbatch_script, .init = make_dir, .fini = remove_dir)
{
    char study[256], out[256], path[300], text[4096];
    FILE *f;
    size_t n;

    write_scenario(GOOD);
    write_file("sb.ini", "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                         "speed_kph = 50:110:10\n");
    path_in(study, sizeof study, "sb.ini");
    path_in(out, sizeof out, "out");
    cr_assert_eq(sh(MMD " sweep %s -o %s --sbatch --tasks 3 >/dev/null", study,
                    out), 0);
    snprintf(path, sizeof path, "%s/sweep.sbatch", out);
    f = fopen(path, "r");
    cr_assert_not_null(f);
    n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    cr_expect(strstr(text, "#SBATCH --array=0-2\n") != NULL, "%s", text);
    cr_expect(strstr(text, "--shard \"$SLURM_ARRAY_TASK_ID/3\"") != NULL);
    cr_expect(strstr(text, "sweep collect \"$DIR\" --if-complete") != NULL);
    /* Nothing ran: the plan is there, no case. */
    snprintf(path, sizeof path, "%s/study-plan.json", out);
    cr_expect_eq(access(path, R_OK), 0);
    snprintf(path, sizeof path, "%s/cases", out);
    cr_expect_neq(access(path, F_OK), 0);
    /* The script's own steps, as three array tasks would run them. */
    for (int t = 0; t < 3; t++) {
        char cmd[1200];
        snprintf(cmd, sizeof cmd,
                 "SLURM_ARRAY_TASK_ID=%d sh %s/sweep.sbatch >/dev/null 2>&1",
                 t, out);
        cr_expect_eq(system(cmd), 0);
        snprintf(path, sizeof path, "%s/study.csv", out);
        cr_expect_eq(access(path, R_OK) == 0, t == 2,
                     "the table appears with the last task only (task %d)", t);
    }
}

Test(study, plots_are_written, .init = make_dir, .fini = remove_dir)
{
    char study[256], out[256], path[300];
    static const char *const want[] = {
        "speed.png", "speed.svg", "understeer_gradient_deg_per_g-vs-speed_kph.png",
        "max_ay_g-vs-vehicle.mass.png", "tornado-stability_index_per_g.png"};

    write_scenario(GOOD);
    write_file("pl.ini", "[sweep]\nscenario = scen.ini\n"
                         "vary = speed_kph vehicle.mass\n"
                         "speed_kph = 60 120 180\nvehicle.mass = 1500 1800\n"
                         "sensitivity = vehicle.mass vehicle.cg_to_front\n");
    path_in(study, sizeof study, "pl.ini");
    path_in(out, sizeof out, "out");
    cr_assert_eq(sh(MMD " sweep %s -o %s -q", study, out), 0);
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        struct stat st;
        snprintf(path, sizeof path, "%s/plots/%s", out, want[k]);
        cr_expect_eq(stat(path, &st), 0, "%s", path);
        cr_expect_gt(st.st_size, 1000, "%s", path);
    }
}

/* The symbols `nm ARGS OBJ` prints in its last column, one per line,
 * into buf; returns 0. */
static int nm_symbols(const char *args, const char *obj, char *buf,
                      size_t len)
{
    char cmd[1024];
    size_t n;
    FILE *p;

    snprintf(cmd, sizeof cmd, "nm %s %s | awk '{print \"\\n\" $NF \"\\n\"}'",
             args, obj);
    p = popen(cmd, "r");
    if (!p)
        return -1;
    n = fread(buf, 1, len - 1, p);
    buf[n] = '\0';
    return pclose(p) == 0 ? 0 : -1;
}

/* The plots read the table through study_series.c, never through the
 * file that writes the tables (which calls the plots): no circle. */
Test(study, plots_do_not_call_the_table_writer)
{
    static char used[1 << 16], defined[1 << 16];
    char want[160];

    cr_assert_eq(nm_symbols("-u", BUILD_DIR "/obj/host/study/study_plot.o",
                            used, sizeof used), 0);
    cr_assert_eq(nm_symbols("--defined-only -g",
                            BUILD_DIR "/obj/host/study/study_table.o",
                            defined, sizeof defined), 0);
    cr_assert(strstr(defined, "\nmmd_study_finish\n"), "%s", defined);
    for (char *s = strtok(defined, "\n"); s; s = strtok(NULL, "\n")) {
        snprintf(want, sizeof want, "\n%s\n", s);
        cr_expect(!strstr(used, want), "study_plot.c calls %s of study_table.c",
                  s);
    }
}

Test(study, a_case_value_as_a_number)
{
    struct mmd_study_case c = {0};
    struct mmd_settings own = {0};

    cr_assert_eq(mmd_settings_put(&own, "scenario.speed_kph", "80", "x", 1),
                 0);
    cr_assert_eq(mmd_settings_put(&own, "scenario.model", "good", "x", 2),
                 0);
    cr_assert_eq(mmd_settings_put(&own, "vehicle.mass", "inf", "x", 3), 0);
    cr_assert_eq(mmd_study_case_set(&c, &own), 0);
    mmd_settings_free(&own);
    cr_expect_eq(mmd_study_case_number(&c, "scenario.speed_kph"), 80.0);
    cr_expect(isnan(mmd_study_case_number(&c, "scenario.model")));
    cr_expect(isnan(mmd_study_case_number(&c, "vehicle.mass")));
    cr_expect(isnan(mmd_study_case_number(&c, "vehicle.width")));
    mmd_study_case_free(&c);
}

/* The peak resident memory of this process (VmHWM), in kB. */
static long peak_kb(void)
{
    char line[256];
    long kb = -1;
    FILE *f = fopen("/proc/self/status", "r");

    cr_assert_not_null(f);
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "VmHWM: %ld kB", &kb) == 1)
            break;
    fclose(f);
    return kb;
}

/* A study of 100,000 cases plans (its cases made, duplicates found, the
 * plan written) and is read back (--resume, collect) in bounded memory
 * and time: each under 100 MB above what the process held before (about
 * 1 kB a case at most; a case's settings once took 118 kB, 12 GB for this
 * study, and reading the plan 1 kB a case), and every case is in it. */
Test(study, a_large_study_plans_in_bounded_memory, .init = make_dir,
     .fini = remove_dir, .timeout = 60)
{
    char path[256], out[256], err[4400];
    struct mmd_study s, back;
    long before, after;
    FILE *f;
    int code;

    write_scenario(GOOD);
    /* 100 speeds x 1000 (mass, inertia) pairs */
    write_file("big.ini", "[sweep]\nscenario = scen.ini\n"
                          "vary = speed_kph vehicle.mass vehicle.yaw_inertia\n"
                          "zip = vehicle.mass vehicle.yaw_inertia\n"
                          "speed_kph = 1:100:1\n"
                          "vehicle.mass = 1000:1999:1\n"
                          "vehicle.yaw_inertia = 2000:2999:1\n");
    path_in(path, sizeof path, "big.ini");
    path_in(out, sizeof out, "out");
    /* the peak from here on (writing 5 to clear_refs resets it) */
    f = fopen("/proc/self/clear_refs", "w");
    if (f) {
        fputs("5", f);
        fclose(f);
    }
    before = peak_kb();
    cr_assert_eq(mmd_study_load(&s, path, &code, err, sizeof err), 0, "%s",
                 err);
    cr_assert_eq(mkdir(out, 0755), 0);
    cr_assert_eq(mmd_study_write_plan(&s, out, err, sizeof err), 0, "%s", err);
    after = peak_kb();
    cr_expect_eq(s.n_cases, 100000);
    /* 100 MB with the C library's allocator; under make san, whose
     * allocator keeps up to 256 MB of freed memory in quarantine and pads
     * every block, the peak says nothing of mmd's own use, and only a
     * bound against runaway growth (118 kB a case, 12 GB at 10^5 cases,
     * before the cases were packed) is checked */
    cr_expect_lt(after - before,
                 (strstr(BUILD_DIR, "san") ? 800 : 100) * 1024,
                 "planning 100,000 cases took %ld kB at its peak",
                 after - before);
    /* read back as a stream too: the text and the cases, no whole tree */
    mmd_study_free(&s);
    cr_assert_eq(mmd_study_load(&s, path, &code, err, sizeof err), 0, "%s",
                 err);
    f = fopen("/proc/self/clear_refs", "w");
    if (f) {
        fputs("5", f);
        fclose(f);
    }
    before = peak_kb();
    cr_assert_eq(mmd_study_read_plan(&back, out, err, sizeof err), 0, "%s",
                 err);
    after = peak_kb();
    cr_expect_lt(after - before,
                 (strstr(BUILD_DIR, "san") ? 800 : 100) * 1024,
                 "reading the plan of 100,000 cases took %ld kB at its peak",
                 after - before);
    cr_expect_eq(back.n_cases, 100000);
    cr_expect_str_eq(back.cases[99999].id, s.cases[99999].id);
    cr_expect_str_eq(mmd_study_case_value(&back.cases[12345],
                                          "vehicle.yaw_inertia"),
                     mmd_study_case_value(&s.cases[12345],
                                          "vehicle.yaw_inertia"));
    mmd_study_free(&s);
    mmd_study_free(&back);
}

/* `cmd` (argv) run as a child; its peak resident set, kB (wait4's
 * ru_maxrss: this child's alone). */
static long child_peak_kb(char *const argv[])
{
    struct rusage ru;
    int status;
    pid_t pid = fork();

    cr_assert_geq(pid, 0);
    if (pid == 0) {
        int null = open("/dev/null", O_WRONLY);
        dup2(null, 1);
        /* under make san: no quarantine of freed blocks, whose 256 MB
         * would be counted as the peak of mmd's own memory */
        if (strstr(BUILD_DIR, "san")) {
            const char *o = getenv("ASAN_OPTIONS");
            char opts[1024];
            snprintf(opts, sizeof opts, "%s%squarantine_size_mb=0",
                     o ? o : "", o && *o ? ":" : "");
            setenv("ASAN_OPTIONS", opts, 1);
        }
        execv(argv[0], argv);
        _exit(127);
    }
    cr_assert_eq(wait4(pid, &status, 0, &ru), pid);
    cr_assert(WIFEXITED(status) && WEXITSTATUS(status) == 0, "%s %s %s: %d",
              argv[0], argv[1], argv[2], status);
    return ru.ru_maxrss;
}

/* Plans (mmd sweep --sbatch: the cases made, duplicates found, the plan
 * written, nothing run) and reads back (collect --if-complete: the plan
 * read, every case looked for) N = 10^4 and 10^5 cases, each in a process
 * of its own, and bounds what the 90,000 more cases cost at the peak:
 * planning at most 100 bytes a case (a case is 56 bytes and its slot in
 * the table by id 4 to 16; the settings of each case, packed, took 183),
 * reading at most 100 bytes a case too (the plan is read through a window
 * of 64 kB; the whole text, about 140 bytes a case, once was). */
Test(study, memory_per_case_is_bounded, .init = make_dir, .fini = remove_dir,
     .timeout = 60)
{
    long plan_kb[2], read_kb[2], text[2];
    const char *speeds[2] = {"1:10:1", "1:100:1"};
    double n[2] = {1e4, 1e5};

    write_scenario(GOOD);
    for (int k = 0; k < 2; k++) {
        char ini[256], out[256], name[32], text_ini[512], plan[300];
        struct stat sb;
        snprintf(name, sizeof name, "big%d.ini", k);
        snprintf(text_ini, sizeof text_ini,
                 "[sweep]\nscenario = scen.ini\n"
                 "vary = speed_kph vehicle.mass vehicle.yaw_inertia\n"
                 "zip = vehicle.mass vehicle.yaw_inertia\n"
                 "speed_kph = %s\nvehicle.mass = 1000:1999:1\n"
                 "vehicle.yaw_inertia = 2000:2999:1\n", speeds[k]);
        write_file(name, text_ini);
        path_in(ini, sizeof ini, name);
        snprintf(out, sizeof out, "%s/out%d", dir, k);
        {
            char *argv[] = {MMD, "sweep", ini, "-o", out, "--sbatch", "-q",
                            NULL};
            plan_kb[k] = child_peak_kb(argv);
        }
        {
            char *argv[] = {MMD, "sweep", "collect", out, "--if-complete",
                            "-q", NULL};
            read_kb[k] = child_peak_kb(argv);
        }
        snprintf(plan, sizeof plan, "%s/study-plan.json", out);
        cr_assert_eq(stat(plan, &sb), 0);
        text[k] = (long)sb.st_size;
    }
    {
        double plan_b = (plan_kb[1] - plan_kb[0]) * 1024.0 / (n[1] - n[0]);
        double read_b = (read_kb[1] - read_kb[0]) * 1024.0 / (n[1] - n[0]);
        /* the same bound under make san, whose quarantine child_peak_kb
         * turns off */
        double bound = 100;
        cr_expect_lt(plan_b, bound, "planning: %.0f bytes a case (%ld kB at "
                     "10^4 cases, %ld kB at 10^5)", plan_b, plan_kb[0],
                     plan_kb[1]);
        cr_expect_lt(read_b, bound, "reading the plan: %.0f bytes a case "
                     "(%ld kB, %ld kB; its text %ld, %ld bytes)",
                     read_b, read_kb[0], read_kb[1], text[0], text[1]);
    }
}

/* A case's id is mmd_study_id() of its whole settings list (vehicle file
 * < scenario < study overrides < the case's own values), however the
 * planner reaches it: here a varied grid.steer replacing the scenario's
 * grid.handwheel, a label key varied (not in the id), a model varied and
 * sensitivity cases, each checked against the list built in the test
 * from the files with the settings module. */
Test(study, ids_are_those_of_the_whole_settings, .init = make_dir,
     .fini = remove_dir)
{
    char path[256], scen[256], veh[256], err[4400];
    struct mmd_study s;
    int code;

    write_file("veh.ini", "[vehicle]\nmass = 1500\nyaw_inertia = 2500.0\n");
    {
        char cwd[1024], text[2048];
        cr_assert_not_null(getcwd(cwd, sizeof cwd));
        snprintf(text, sizeof text,
                 "[scenario]\nmodel = %s/%s\nvehicle = veh.ini\n"
                 "speed_kph = 70\n[grid]\nhandwheel = -32:32:16\n"
                 "beta = -2:2:1\n", cwd, GOOD);
        write_file("scen.ini", text);
    }
    write_file("ids.ini", "[sweep]\nscenario = scen.ini\n"
                          "vary = grid.steer scenario.description speed_kph\n"
                          "grid.steer = 1 2.0\n"
                          "scenario.description = a b\n"
                          "speed_kph = 50 60\n"
                          "sensitivity = vehicle.mass speed_kph\n"
                          "[vehicle]\nmass = 1600\n");
    path_in(path, sizeof path, "ids.ini");
    path_in(scen, sizeof scen, "scen.ini");
    path_in(veh, sizeof veh, "veh.ini");
    cr_assert_eq(mmd_study_load(&s, path, &code, err, sizeof err), 0, "%s",
                 err);
    /* 2 x 2 x 2 combinations; the descriptions label, so 4 cases; the
     * sensitivities' base case (no handwheel replaced) and 2 x 2 more */
    cr_expect_eq(s.n_cases, 4 + 1 + 4);
    for (size_t i = 0; i < s.n_cases; i++) {
        struct mmd_settings full = {0};
        char id[17];
        cr_assert_eq(mmd_settings_read_ini(&full, veh, err, sizeof err), 0);
        {
            struct mmd_settings sc = {0};
            cr_assert_eq(mmd_settings_read_ini(&sc, scen, err, sizeof err), 0);
            for (size_t k = 0; k < sc.n; k++)
                mmd_settings_put(&full, sc.v[k].key, sc.v[k].value, "", 0);
            mmd_settings_free(&sc);
        }
        mmd_settings_put(&full, "vehicle.mass", "1600", "", 0);
        for (size_t k = 0; k < s.cases[i].n; k++) {
            const char *key, *val;
            mmd_study_case_own(&s.cases[i], k, &key, &val);
            if (strcmp(key, "grid.steer") == 0)
                mmd_settings_remove(&full, "grid.handwheel");
            cr_assert_eq(mmd_settings_put(&full, key, val, "", 0), 0);
        }
        mmd_study_id(&full, id);
        cr_expect_str_eq(s.cases[i].id, id, "case %zu", i);
        mmd_settings_free(&full);
    }
    mmd_study_free(&s);
}

/* A file's text, NUL-terminated (NULL if it cannot be read). */
static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *text = NULL;
    long n;

    if (f && fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 &&
        fseek(f, 0, SEEK_SET) == 0 && (text = malloc((size_t)n + 1))) {
        text[fread(text, 1, (size_t)n, f)] = '\0';
    }
    if (f)
        fclose(f);
    return text;
}

/* Collects (the tables from every case.json: study.csv and study.json
 * written as they are read, no plots) N = 500 and 5,000 finished cases,
 * each in a process of its own, and bounds what the 4,500 more
 * cost at the peak: at most 400 bytes a case (the plan's text, about 140
 * bytes a case here, is freed before the results are read: a case's
 * result is 168 bytes, its case 56; with every case's message in its
 * result and study.json built as one tree, a case took 5.4 kB). */
Test(study, collecting_is_bounded_per_case, .init = make_dir,
     .fini = remove_dir, .timeout = 120)
{
    long kb[2], text[2];
    const char *speeds[2] = {"1:1:1", "1:10:1"};
    double n[2] = {5e2, 5e3};

    write_scenario(GOOD);
    for (int k = 0; k < 2; k++) {
        char ini[256], out[256], name[32], text_ini[512], path[400],
            err[4400];
        struct mmd_study s;
        struct stat sb;
        snprintf(name, sizeof name, "c%d.ini", k);
        snprintf(text_ini, sizeof text_ini,
                 "[sweep]\nscenario = scen.ini\n"
                 "vary = speed_kph vehicle.mass vehicle.yaw_inertia\n"
                 "zip = vehicle.mass vehicle.yaw_inertia\n"
                 "speed_kph = %s\nvehicle.mass = 1000:1499:1\n"
                 "vehicle.yaw_inertia = 2000:2499:1\n", speeds[k]);
        write_file(name, text_ini);
        path_in(ini, sizeof ini, name);
        snprintf(out, sizeof out, "%s/out%d", dir, k);
        {
            char *argv[] = {MMD, "sweep", ini, "-o", out, "--sbatch", "-q",
                            NULL};
            (void)child_peak_kb(argv);
        }
        /* every case finished: a case.json as a case writes it */
        cr_assert_eq(mmd_study_read_plan(&s, out, err, sizeof err), 0, "%s",
                     err);
        cr_assert_eq(s.n_cases, (size_t)n[k]);
        snprintf(path, sizeof path, "%s/cases", out);
        cr_assert_eq(mkdir(path, 0755), 0);
        for (size_t i = 0; i < s.n_cases; i++) {
            FILE *f;
            snprintf(path, sizeof path, "%s/cases/%s", out, s.cases[i].id);
            cr_assert_eq(mkdir(path, 0755), 0);
            snprintf(path, sizeof path, "%s/cases/%s/case.json", out,
                     s.cases[i].id);
            cr_assert_not_null(f = fopen(path, "w"));
            fprintf(f, "{\"id\":\"%s\",\"status\":\"ok\",\"message\":\"a "
                       "message of its own, case %zu\",\"exit_code\":0,"
                       "\"points\":25,\"converged\":25,\"metrics\":{"
                       "\"steer_gradient_deg_per_g\":%.6f,"
                       "\"max_ay_g\":0.9,\"positive.max_ay_g\":0.9,"
                       "\"negative.max_ay_g\":-0.9},\"limit_balance\":"
                       "\"understeer\",\"ackermann_deg_per_g\":4,"
                       "\"time_s\":0.1,\"cpu_s\":0.1}\n",
                    s.cases[i].id, i, 4 + 1e-4 * (double)i);
            fclose(f);
        }
        mmd_study_free(&s);
        {
            char *argv[] = {MMD, "sweep", "collect", out, "--no-plot", "-q",
                            NULL};
            kb[k] = child_peak_kb(argv);
        }
        snprintf(path, sizeof path, "%s/study-plan.json", out);
        cr_assert_eq(stat(path, &sb), 0);
        text[k] = (long)sb.st_size;
        /* every case is a row of study.json, with its message */
        snprintf(path, sizeof path, "%s/study.json", out);
        {
            char *json = slurp(path), want[64];
            cr_assert_not_null(json);
            snprintf(want, sizeof want, "a message of its own, case %zu\"",
                     (size_t)n[k] - 1);
            cr_expect_not_null(strstr(json, want));
            free(json);
        }
        /* the study's tables are checked against their schema by smaller
         * studies; this one's would take a minute */
        snprintf(path, sizeof path, "rm -rf %s", out);
        cr_assert_eq(system(path), 0);
    }
    {
        double b = (kb[1] - kb[0]) * 1024.0 / (n[1] - n[0]);
        /* Under make san the sanitizer's allocator keeps some 5.6 kB a
         * case of the blocks each case.json's reading frees, even without
         * its quarantine (measured): there the peak cannot tell mmd's
         * memory from the sanitizer's, and this bound holds in make test. */
        if (strstr(BUILD_DIR, "san"))
            cr_log_info("collecting under the sanitizer: %.0f bytes a case",
                        b);
        else
            cr_expect_lt(b, 400.0, "collecting: %.0f bytes a case (%ld kB "
                         "at 500 cases, %ld kB at 5,000; the plan's text %ld "
                         "and %ld bytes)", b, kb[0], kb[1], text[0],
                         text[1]);
    }
}
