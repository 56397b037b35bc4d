/*
 * test_maneuver.c -- the manoeuvre machinery: the ISO 3888-1 course against
 * the dimensions of docs/models.md §3.2, the reference line, the gate check on
 * poses whose clearances are known, the driver's law on a straight path,
 * the open-loop inputs; closed loop the linear bicycle's steady turn
 * against its closed forms, the Big Car's step steer ending on its own
 * MMD's trim line, the Big Car through the course at 70 km/h, and --mmd
 * refused when it is not an MMD of the same car and speed.
 */
#include <criterion/criterion.h>

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/analysis.h"
#include "cli/commands.h"
#include "maneuver/course.h"
#include "maneuver/driver.h"
#include "model/loader.h"
#include "maneuver/maneuver.h"
#include "model/model.h"
#include "core/status.h"
#include "solve/sweep.h"
#include "json_check.h"

#define GOOD BUILD_DIR "/tests/plugins/good.so"
#define PEAKED BUILD_DIR "/tests/plugins/peaked.so"
#define BICYCLE BUILD_DIR "/plugins/bicycle3dof.so"

static void course(struct mmd_course *c, double b, int datum)
{
    char err[256] = "";
    cr_assert_eq(mmd_course_iso3888_1(c, b, 3.5, datum, 5.0, err, sizeof err),
                 0, "%s", err);
}

/* ---- course --------------------------------------------------------- */

Test(course, lanes_follow_the_standard)
{
    struct mmd_course c;
    const double b = 1.85;

    course(&c, b, MMD_DATUM_RIGHT_EDGES);
    /* docs/models.md §3.2: 15/30/25/25/15+15 m, 125 m; widths for b = 1.85 m
     * are 2.285, 2.47 and 2.655 m. */
    cr_assert_float_eq(c.x_end, 125.0, 1e-12);
    cr_assert_float_eq(c.lane[0].x0, 0.0, 1e-12);
    cr_assert_float_eq(c.lane[0].x1, 15.0, 1e-12);
    cr_assert_float_eq(c.lane[1].x0, 45.0, 1e-12);
    cr_assert_float_eq(c.lane[1].x1, 70.0, 1e-12);
    cr_assert_float_eq(c.lane[2].x0, 95.0, 1e-12);
    cr_assert_float_eq(c.lane[2].x1, 110.0, 1e-12);
    cr_assert_float_eq(c.lane[0].y_left - c.lane[0].y_right, 2.285, 1e-12);
    cr_assert_float_eq(c.lane[1].y_left - c.lane[1].y_right, 2.47, 1e-12);
    cr_assert_float_eq(c.lane[2].y_left - c.lane[2].y_right, 2.655, 1e-12);
    /* Lane 1 centred on y = 0; right cone lines 3.5 m apart; lane 5 on
     * lane 1's right cone line. */
    cr_assert_float_eq(c.lane[0].y_right + c.lane[0].y_left, 0.0, 1e-12);
    cr_assert_float_eq(c.lane[1].y_right - c.lane[0].y_right, 3.5, 1e-12);
    cr_assert_float_eq(c.lane[2].y_right, c.lane[0].y_right, 1e-12);
    /* Gates every 5 m along each lane, ends included: 4 + 6 + 4. */
    cr_assert_eq(c.n_gates, 14);
    cr_assert_float_eq(c.gate[4].x, 45.0, 1e-12);
    cr_assert_eq(c.gate[4].lane, 3);
    cr_assert_float_eq(c.gate[13].x, 110.0, 1e-12);

    /* Chrono's reading: lane 3's right line 3.5 m from lane 1's centre,
     * lane 5 centred. */
    course(&c, b, MMD_DATUM_LANE1_CENTRE);
    cr_assert_float_eq(c.lane[1].y_right, 3.5, 1e-12);
    cr_assert_float_eq(c.lane[2].y_right + c.lane[2].y_left, 0.0, 1e-12);
    cr_assert_eq(mmd_course_datum_parse("lane1_centre"), MMD_DATUM_LANE1_CENTRE);
    cr_assert_eq(mmd_course_datum_parse("centre"), -1);
}

Test(course, reference_line_uses_half_the_slack_at_the_lane_ends)
{
    struct mmd_course c;
    const double b = 1.85;
    double slope;

    course(&c, b, MMD_DATUM_RIGHT_EDGES);
    double c1 = 0.0, c3 = c.lane[1].y_right + 0.5 * (1.2 * b + 0.25);
    double c5 = c.lane[2].y_right + 0.5 * (1.3 * b + 0.25);
    double s1 = 0.5 * (1.1 * b + 0.25 - b), s3 = 0.5 * (1.2 * b + 0.25 - b);
    double s5 = 0.5 * (1.3 * b + 0.25 - b);

    /* On each lane's centre inside the lane, flat before and after. */
    cr_assert_float_eq(mmd_course_path(&c, -30.0, &slope), c1, 1e-12);
    cr_assert_float_eq(slope, 0.0, 1e-15);
    cr_assert_float_eq(mmd_course_path(&c, 5.0, NULL), c1, 1e-12);
    cr_assert_float_eq(mmd_course_path(&c, 57.5, NULL), c3, 1e-12);
    cr_assert_float_eq(mmd_course_path(&c, 102.5, NULL), c5, 1e-12);
    cr_assert_float_eq(mmd_course_path(&c, 200.0, NULL), c5, 1e-12);
    /* At the lane ends the line is off centre by half the smaller slack of
     * the two lanes it joins, the same at both ends (the S is symmetric). */
    cr_assert_float_eq(mmd_course_path(&c, 15.0, NULL) - c1,
                       0.5 * fmin(s1, s3), 1e-9);
    cr_assert_float_eq(c3 - mmd_course_path(&c, 45.0, NULL),
                       0.5 * fmin(s1, s3), 1e-9);
    cr_assert_float_eq(c3 - mmd_course_path(&c, 70.0, NULL),
                       0.5 * fmin(s3, s5), 1e-9);
    /* Continuous and monotone through the first lane change, slope from a
     * central difference. */
    double prev = mmd_course_path(&c, 0.0, NULL);
    for (double x = 0.1; x <= 57.5; x += 0.1) {
        double y = mmd_course_path(&c, x, &slope);
        double fd = (mmd_course_path(&c, x + 1e-6, NULL) -
                     mmd_course_path(&c, x - 1e-6, NULL)) / 2e-6;
        cr_assert_geq(y, prev - 1e-12);
        cr_assert_lt(y - prev, 0.1 * 0.25, "jump at x = %g", x);
        cr_assert_float_eq(slope, fd, 1e-6, "slope at x = %g", x);
        prev = y;
    }
}

Test(course, gate_check_measures_clearance)
{
    struct mmd_course c;
    struct mmd_gate_result res[MMD_COURSE_MAX_GATES];
    struct mmd_footprint fp = {1.014, 1.676, 0.925};

    course(&c, 1.85, MMD_DATUM_RIGHT_EDGES);
    mmd_course_check_init(&c, res);
    /* Straight along y = 0 from -10 to 130 m. */
    for (double x = -10; x <= 130; x += 0.05)
        mmd_course_check_pose(&c, &fp, x, x, 0.0, 0.0, res);
    for (size_t g = 0; g < c.n_gates; g++) {
        cr_assert(res[g].crossed);
        if (c.gate[g].lane == 1) {
            cr_assert(mmd_gate_passed(&res[g]));
            cr_assert_float_eq(res[g].clearance, 0.2175, 1e-12);
        } else if (c.gate[g].lane == 3) {
            /* The right cone of lane 3 stands 3.5 - 1.1425 m left of the
             * centre line: the car's right side would have to move that
             * and its half width to the left to pass. */
            cr_assert_not(mmd_gate_passed(&res[g]));
            cr_assert_float_eq(res[g].clearance, -(0.925 + (3.5 - 1.1425)),
                               1e-12);
        } else {
            cr_assert(mmd_gate_passed(&res[g]));
            cr_assert_float_eq(res[g].clearance, 1.1425 - 0.925, 1e-12);
        }
    }
    /* Coming back over the lines far to the side (a car that spun) does
     * not undo the first passage. */
    for (double x = 130; x >= -10; x -= 0.05)
        mmd_course_check_pose(&c, &fp, 300 - x, x, -50.0, M_PI, res);
    cr_assert(mmd_gate_passed(&res[0]));
    cr_assert_float_eq(res[0].clearance, 0.2175, 1e-12);
    /* A car yawed by 10 deg at a gate: its section by the gate line is
     * w / cos(10 deg) wide around its axis. */
    mmd_course_check_init(&c, res);
    mmd_course_check_pose(&c, &fp, 0.0, 5.0, 0.0, 10 * MMD_RAD_PER_DEG, res);
    cr_assert(res[1].crossed);
    cr_assert_float_eq(res[1].clearance, 1.1425 - 0.925 / cos(10 * MMD_RAD_PER_DEG),
                       1e-12);
    cr_assert_not(res[0].crossed);
}

/* ---- driver and inputs ---------------------------------------------- */

Test(driver, straight_path_correction_is_the_closed_form)
{
    struct mmd_course c;
    struct mmd_driver_config cfg;
    struct mmd_driver d;
    struct mmd_constants k = {.mass = 1707, .wheelbase = 2.69,
                              .cg_to_front = 1.014, .steering_ratio = 16,
                              .wheel_radius = 0.33, .width = 1.85};
    double v = 20.0;

    course(&c, 1.85, MMD_DATUM_RIGHT_EDGES);
    mmd_driver_default(&cfg);
    cfg.curvature_gain = 3.2;
    mmd_driver_init(&d, &cfg, &k, v, &c);
    double lp = cfg.preview_time * v;
    cr_assert_float_eq(d.preview, lp, 1e-12);
    /* 0.3 m right of the straight line before the course, heading along
     * it, not turning: the correction that curves the car back onto the
     * line at the preview point, 2 Leff e / Lp^2. */
    double cmd = mmd_driver_steer_command(&d, -60.0, -0.3, 0.0, 0.0, 0.01);
    cr_assert_float_eq(cmd, 0.01 + 2 * 3.2 * 0.3 / (lp * lp), 1e-12);
    /* Already turning onto the line on the arc that meets it at P: no
     * correction. */
    double kappa = 2 * 0.3 / (lp * lp);
    cmd = mmd_driver_steer_command(&d, -60.0, -0.3, 0.0, kappa, 0.01);
    cr_assert_float_eq(cmd, 0.01, 1e-12);
    /* The limit is the handwheel's. */
    cmd = mmd_driver_steer_command(&d, -60.0, -30.0, 0.0, 0.0, 0.0);
    cr_assert_float_eq(cmd, cfg.handwheel_max / 16, 1e-12);
    cr_assert_float_eq(mmd_driver_steer_rate(&d, 0.1, 0.05),
                       0.05 / cfg.lag, 1e-12);
    /* Speed loop: a double pole at -wv for drive / (m R) = acceleration. */
    double mr = 1707 * 0.33, wv = cfg.speed_bandwidth;
    cr_assert_float_eq(mmd_driver_drive(&d, v - 0.1, 2.0),
                       2 * wv * mr * 0.1 + wv * wv * mr * 2.0, 1e-9);
}

Test(maneuver, open_loop_inputs)
{
    struct mmd_maneuver_config c;
    char err[256];

    cr_assert_eq(mmd_maneuver_default(&c, MMD_MAN_STEP_STEER, 20, 1.85, err,
                                      sizeof err), 0);
    c.handwheel = 30 * MMD_RAD_PER_DEG;
    c.start = 1.0;
    c.ramp = 0.2;
    cr_assert_float_eq(mmd_maneuver_handwheel(&c, 0.9), 0.0, 1e-15);
    cr_assert_float_eq(mmd_maneuver_handwheel(&c, 1.1), 15 * MMD_RAD_PER_DEG, 1e-12);
    cr_assert_float_eq(mmd_maneuver_handwheel(&c, 5.0), 30 * MMD_RAD_PER_DEG, 1e-12);
    c.type = MMD_MAN_SINE_STEER;
    c.frequency = 0.5;
    c.cycles = 1;
    cr_assert_float_eq(mmd_maneuver_handwheel(&c, 1.5), 30 * MMD_RAD_PER_DEG, 1e-12);
    cr_assert_float_eq(mmd_maneuver_handwheel(&c, 2.5), -30 * MMD_RAD_PER_DEG, 1e-12);
    cr_assert_float_eq(mmd_maneuver_handwheel(&c, 3.5), 0.0, 1e-15);
    cr_assert_eq(mmd_maneuver_type_parse("sine_steer"), MMD_MAN_SINE_STEER);
    cr_assert_eq(mmd_maneuver_type_parse("moose"), -1);
}

/* ---- closed loop ---------------------------------------------------- */

static void load(struct mmd_plugin *pl, struct mmd_instance *mi,
                 const char *path)
{
    static const char *const host_sections[] = {"scenario", NULL};
    struct mmd_settings s = {0};
    char err[512] = "";
    int code;

    cr_assert_eq(mmd_plugin_open(pl, path, err, sizeof err), 0, "%s", err);
    cr_assert_eq(mmd_instance_create(mi, pl, &s, host_sections, &code, err,
                                     sizeof err), 0, "%s", err);
    mmd_settings_free(&s);
}

Test(maneuver, linear_bicycle_step_steer_reaches_the_closed_form_turn)
{
    struct mmd_plugin pl;
    struct mmd_instance mi;
    struct mmd_maneuver_config c;
    struct mmd_trajectory tr;
    char err[256] = "";
    const double v = 70 / MMD_KPH_PER_MPS, delta = 1 * MMD_RAD_PER_DEG;

    load(&pl, &mi, GOOD);
    cr_assert_eq(mmd_maneuver_default(&c, MMD_MAN_STEP_STEER, v, 1.85, err,
                                      sizeof err), 0);
    c.handwheel = delta * 16;
    c.duration = 6.0;
    c.rtol = 1e-8;
    cr_assert_eq(mmd_maneuver_run(&mi, &c, &tr, err, sizeof err), 0, "%s %s",
                 err, tr.failure);
    /* docs/models.md §4: r/delta = 6.1125 1/s, beta/delta = -0.1153 for the Big
     * Car's axle stiffnesses at 70 km/h (the plugin's defaults). */
    const struct mmd_sample *e = &tr.s[tr.n - 1];
    cr_assert_float_eq(e->t, 6.0, 1e-9);
    cr_assert_float_eq(e->r / delta, 6.1125, 2e-3 * 6.1125);
    cr_assert_float_eq(e->beta / delta, -0.1153, 2e-3 * 0.1153);
    cr_assert_float_eq(e->speed, v, 1e-4 * v);
    /* The host's kinematics: heading advances at the yaw rate and the CG
     * at the speed (one second of the steady turn). */
    const struct mmd_sample *a = &tr.s[tr.n - 101];
    double arc = 0.0;
    for (size_t k = tr.n - 100; k < tr.n; k++)
        arc += hypot(tr.s[k].x - tr.s[k - 1].x, tr.s[k].y - tr.s[k - 1].y);
    cr_assert_float_eq(e->psi - a->psi, e->r * (e->t - a->t), 1e-6);
    cr_assert_float_eq(arc, v * (e->t - a->t), 1e-4 * v);
    cr_assert_float_eq(e->ay, v * e->r, 1e-5 * e->ay);
    mmd_trajectory_free(&tr);
    mmd_instance_destroy(&mi);
    mmd_plugin_close(&pl);
}

/* The principal trim point on delta-line i. */
static const struct mmd_trim_point *trim_on(const struct mmd_analysis *a,
                                            size_t i)
{
    for (size_t k = 0; k < a->n_trim; k++)
        if (a->trim[k].principal && a->trim[k].i_steer == i)
            return &a->trim[k];
    return NULL;
}

Test(maneuver, step_steer_ends_on_the_mmd_trim_line, .timeout = 60)
{
    struct mmd_plugin pl;
    struct mmd_instance mi;
    struct mmd_maneuver_config c;
    struct mmd_trajectory tr;
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct mmd_solver_config sc;
    struct mmd_sweep_stats st;
    char err[512] = "";
    const double v = 70 / MMD_KPH_PER_MPS;
    const size_t nb = 73, ns = 11;   /* beta -9..9 by 0.25, delta 0..5 by 0.5 */

    load(&pl, &mi, BICYCLE);
    /* The MMD of the same instance at the same speed. */
    cr_assert_eq(mmd_diagram_alloc(&d, ns, nb, mi.ny), 0);
    d.speed = v;
    d.k = mi.k;
    for (size_t i = 0; i < ns; i++)
        d.steer[i] = 0.5 * (double)i * MMD_RAD_PER_DEG;
    for (size_t j = 0; j < nb; j++)
        d.beta[j] = (-9.0 + 0.25 * (double)j) * MMD_RAD_PER_DEG;
    for (size_t k = 0; k < mi.ny; k++)
        snprintf(d.out_name[k], sizeof d.out_name[k], "%s",
                 k < MMD_NUM_STD_OUTPUTS ? mmd_std_output_names[k]
                 : mi.m->extra_outputs[k - MMD_NUM_STD_OUTPUTS].name);
    mmd_solver_config_default(&sc, v);
    cr_assert_eq(mmd_sweep_run(&d, &mi, 1, mmd_dynamic_solver, &sc, NULL, NULL, &st,
                               err, sizeof err), 0, "%s", err);
    cr_assert_eq(mmd_analyze(&d, &a, err, sizeof err), 0, "%s", err);

    /* Step to delta = 2 deg (a grid line), held 5.5 s. */
    cr_assert_eq(mmd_maneuver_default(&c, MMD_MAN_STEP_STEER, v, mi.k.width,
                                      err, sizeof err), 0);
    c.handwheel = 2.0 * MMD_RAD_PER_DEG * mi.k.steering_ratio;
    c.duration = 6.0;
    cr_assert_eq(mmd_maneuver_run(&mi, &c, &tr, err, sizeof err), 0, "%s %s",
                 err, tr.failure);
    const struct mmd_sample *e = &tr.s[tr.n - 1];
    const struct mmd_trim_point *tp = trim_on(&a, 4);
    cr_assert(tp, "no trim point on the 2 deg delta-line");
    cr_assert_float_eq(tp->delta, 2.0 * MMD_RAD_PER_DEG, 1e-12);
    cr_assert_float_eq(e->delta, 2.0 * MMD_RAD_PER_DEG, 1e-12);
    cr_assert_float_eq(e->ay / MMD_GRAVITY, tp->ay_g, 2e-3, "AY %.5f g, trim %.5f g",
                       e->ay / MMD_GRAVITY, tp->ay_g);
    cr_assert_float_eq(e->beta / MMD_RAD_PER_DEG, tp->beta / MMD_RAD_PER_DEG, 0.01,
                       "beta %.5f deg, trim %.5f deg", e->beta / MMD_RAD_PER_DEG,
                       tp->beta / MMD_RAD_PER_DEG);
    /* Steady: no yaw moment left (CN on the trim line is 0). */
    cr_assert_lt(fabs(e->cn), 1e-4);
    mmd_trajectory_free(&tr);
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
    mmd_instance_destroy(&mi);
    mmd_plugin_close(&pl);
}

/* Remove a test's output folder (mkdtemp names: no quoting needed). */
static void remove_dir(const char *dir)
{
    char cmd[512];

    json_check_dir(dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    cr_expect_eq(system(cmd), 0, "%s", cmd);
}

static cJSON *read_json(const char *dir, const char *name)
{
    char path[512], *buf;
    FILE *f;
    long n;
    cJSON *root;

    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "rb");
    cr_assert(f, "no %s", path);
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    cr_assert(buf && fread(buf, 1, (size_t)n, f) == (size_t)n);
    buf[n] = '\0';
    fclose(f);
    root = cJSON_Parse(buf);
    free(buf);
    cr_assert(root, "%s is not JSON", path);
    return root;
}

Test(maneuver, big_car_passes_iso3888_1_at_70kph, .timeout = 60)
{
    char dir[] = "/tmp/mmd-man-XXXXXX";
    char *argv[] = {"maneuver", "scenarios/iso3888-1-70kph.ini", "--model",
                    BICYCLE, "--beta", "-9:9:1", "--handwheel",
                    "-320:320:32", "-j", "1", "-q", "-o", dir};
    cJSON *m, *gates, *g;

    cr_assert(mkdtemp(dir));
    cr_assert_eq(cmd_maneuver(sizeof argv / sizeof argv[0], argv), 0);
    m = read_json(dir, "maneuver.json");
    gates = cJSON_GetObjectItem(m, "gates");
    cr_assert_eq(cJSON_GetArraySize(gates), 14);
    cJSON_ArrayForEach(g, gates)
        cr_expect(cJSON_IsTrue(cJSON_GetObjectItem(g, "passed")),
                  "gate at x = %g m: clearance %g m",
                  cJSON_GetObjectItem(g, "x_m")->valuedouble,
                  cJSON_GetObjectItem(g, "min_clearance_m")->valuedouble);
    cr_assert(cJSON_IsTrue(cJSON_GetObjectItem(m, "all_gates_passed")));
    cr_assert_gt(cJSON_GetObjectItem(m, "min_clearance_m")->valuedouble, 0.0);
    /* The paper's manoeuvre holds the speed within 0.3 %. */
    cr_assert_lt(cJSON_GetObjectItem(m, "speed_deviation_max_pct")->valuedouble,
                 0.3);
    cr_assert(cJSON_IsTrue(cJSON_GetObjectItem(m, "completed")));
    cJSON_Delete(m);
    /* The margins came from an MMD built on the fly, saved for reuse. */
    m = read_json(dir, "ssab.json");
    cr_assert_str_eq(cJSON_GetObjectItem(cJSON_GetObjectItem(m, "mmd"),
                                         "source")->valuestring, "built");
    cJSON_Delete(m);
    char path[512];
    snprintf(path, sizeof path, "%s/mmd/mmd.csv", dir);
    cr_assert_eq(access(path, R_OK), 0);
    snprintf(path, sizeof path, "%s/mmd-with-trajectory.png", dir);
    cr_assert_eq(access(path, R_OK), 0);
    snprintf(path, sizeof path, "%s/margins.svg", dir);
    cr_assert_eq(access(path, R_OK), 0);
    remove_dir(dir);
}

/* An MMD of the peaked car at 70 km/h in dir. */
static void peaked_mmd(char *dir)
{
    char *argv[] = {"diagram", "--model", PEAKED, "--speed", "70",
                    "--beta", "-12:12:1", "--handwheel", "-320:320:32",
                    "-j", "1", "-q", "-o", dir};

    cr_assert(mkdtemp(dir));
    cr_assert_eq(cmd_diagram(sizeof argv / sizeof argv[0], argv), 0);
}

static int maneuver_with(const char *mmd, const char *set, const char *kph,
                         int force)
{
    char out[] = "/tmp/mmd-man-XXXXXX";
    char *argv[16] = {"maneuver", "scenarios/step-steer-70kph.ini",
                      "--model", PEAKED, "--vehicle", "none",
                      "--mmd", (char *)mmd, "--speed", (char *)kph,
                      "-q", "-o", out};
    int argc = 13, rc;

    cr_assert(mkdtemp(out));
    if (set) {
        argv[argc++] = "--set";
        argv[argc++] = (char *)set;
    }
    if (force)
        argv[argc++] = "--force";
    rc = cmd_maneuver(argc, argv);
    remove_dir(out);
    return rc;
}

Test(maneuver, mmd_of_another_car_or_speed_is_refused, .timeout = 60)
{
    char dir[] = "/tmp/mmd-mmd-XXXXXX";

    peaked_mmd(dir);
    cr_assert_eq(maneuver_with(dir, NULL, "70", 0), MMD_EXIT_OK);
    cr_assert_eq(maneuver_with(dir, "tire.rear_mu=0.8", "70", 0),
                 MMD_EXIT_MISMATCH);
    cr_assert_eq(maneuver_with(dir, NULL, "80", 0), MMD_EXIT_MISMATCH);
    /* A value written differently but equal is the same parameter. */
    cr_assert_eq(maneuver_with(dir, "tire.rear_mu=0.90", "70", 0),
                 MMD_EXIT_OK);
    cr_assert_eq(maneuver_with(dir, "tire.rear_mu=0.8", "70", 1),
                 MMD_EXIT_OK);
    remove_dir(dir);
}
