/*
 * test_inputs.c -- no input is taken silently: each of these ran with exit
 * 0 and the wrong settings once; now each is an error (exit 2) naming the
 * file:line or the option, or (line endings) is read as meant.
 */
#include "cli.h"
#include "core/status.h"

TestSuite(inputs, .init = cli_setup, .fini = cli_teardown);

/* The tiny grid every run here uses: one point. */
#define ONE "--steer 0 --beta 0 -q --no-plot -j 1"

static void expect_config_error(const char *args, const char *needle)
{
    char out[8192];

    cr_expect_eq(cli_run(args, out, sizeof out), MMD_EXIT_CONFIG,
                 "mmd %s: %s", args, out);
    cr_expect(strstr(out, needle), "mmd %s: '%s' not in: %s", args, needle,
              out);
}

Test(inputs, a_directory_is_not_a_settings_file)
{
    cr_assert_eq(mkdir(strcat(strcpy((char[600]){0}, cli_dir), "/somedir"),
                       0755), 0);
    expect_config_error("diagram somedir " ONE " -o o",
                        "somedir: is a directory");
    expect_config_error("diagram --vehicle somedir " ONE " -o o",
                        "somedir: is a directory");
    /* A device reads without end; refused before reading. */
    expect_config_error("diagram --vehicle /dev/zero " ONE " -o o",
                        "/dev/zero: is a character device");
    cr_expect(!cli_exists("o"));
}

/* CR-only (old Mac) and CR LF endings read like LF: the speed and grid of
 * the file, not the defaults. */
Test(inputs, every_line_ending_is_read)
{
    const char *names[] = {"cr.ini", "crlf.ini"};
    const char *text[] = {
        "[scenario]\rspeed_kph = 90\r[grid]\rsteer = 1\rbeta = -1:1:1\r",
        "[scenario]\r\nspeed_kph = 90\r\n[grid]\r\nsteer = 1\r\nbeta = -1:1:1\r\n"};
    char out[8192], args[256], json[600], *buf = NULL;
    size_t cap = 0;

    for (int k = 0; k < 2; k++) {
        FILE *f;
        cli_write_text(names[k], text[k]);
        snprintf(args, sizeof args, "diagram %s -q --no-plot -j 1 -o o%d",
                 names[k], k);
        cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_OK, "%s", out);
        cr_expect_eq(cli_json_points(k ? "o1" : "o0"), 3);
        snprintf(json, sizeof json, "%s/o%d/run.json", cli_dir, k);
        f = fopen(json, "r");
        cr_assert(f);
        cr_assert(getdelim(&buf, &cap, '\0', f) > 0);
        fclose(f);
        cr_expect(strstr(buf, "\"speed_kph\":\t90"), "%s", buf);
    }
    free(buf);
}

/* inih appends an indented line to the key above ("name = x\n  speed_kph
 * = 90" made the name "x speed_kph = 90" and left the speed at 70). */
Test(inputs, an_indented_line_after_a_key_is_refused)
{
    cli_write_text("s.ini", "[scenario]\nname = x\n  speed_kph = 90\n");
    expect_config_error("diagram s.ini " ONE " -o o", "s.ini:3: indented line");
    /* Blank lines and comments do not separate it from the key. */
    cli_write_text("t.ini", "[vehicle]\nwheelbase = 2.7\n\n  ; note\n\tmass = 9\n");
    expect_config_error("diagram --vehicle t.ini " ONE " -o o",
                        "t.ini:5: indented line");
}

Test(inputs, a_key_given_twice_in_one_file_is_refused)
{
    cli_write_text("s.ini", "[scenario]\nspeed_kph = 80\n[grid]\nbeta = 0\n"
                            "[scenario]\nspeed_kph = 90\n");
    expect_config_error("diagram s.ini " ONE " -o o",
                        "s.ini:6: scenario.speed_kph given twice (first at "
                        "line 2)");
}

/* "9\0" + "0" was read as 9. */
Test(inputs, a_nul_byte_is_refused)
{
    cli_write("s.ini", "[scenario]\nspeed_kph = 9\0" "0\n", 25);
    expect_config_error("diagram s.ini " ONE " -o o", "s.ini:2: NUL byte");
}

/* Blanks read as 0 once. */
Test(inputs, blank_numbers_are_refused)
{
    expect_config_error("diagram " ONE " -o o --set 'suspension.roll_center_front= '",
                        "suspension.roll_center_front: ' ' is not a number");
    expect_config_error("diagram --steer 0 -q -o o --beta ' '",
                        "grid.beta: ' ': ' ' is not a number");
    expect_config_error("diagram " ONE " -o o --min-converged ''",
                        "--min-converged '': expects a fraction");
    cli_write_text("s.ini", "[scenario]\nspeed_kph =   \n");
    expect_config_error("diagram s.ini " ONE " -o o",
                        "s.ini:2: scenario.speed_kph: '' is not a number");
}

Test(inputs, malformed_ranges_are_refused)
{
    char args[512], big[200];

    expect_config_error("diagram --steer 0 -q -o o --beta 1:2:3:4",
                        "'1:2:3:4' has more than three fields");
    expect_config_error("diagram --beta 0 -q -o o --steer -1::1::0.5",
                        "'-1::1::0.5' has more than three fields");
    expect_config_error("diagram --beta 0 -q -o o --steer 1:2",
                        "'1:2' is not FROM:TO:STEP");
    /* Over 127 characters: refused whole, not cut (it was cut at 127). */
    memset(big, '0', 140);
    memcpy(big, "-1:1:0.5", 8);
    big[140] = '\0';
    snprintf(args, sizeof args, "diagram --steer 0 -q -o o --beta %s", big);
    expect_config_error(args, "longer than 127 characters");
}

/* 41 x 900,001 once reserved 9.5 GB; the cap says how to go past it. */
Test(inputs, the_number_of_points_is_capped)
{
    char out[8192];

    expect_config_error("diagram -q -o o --steer -20:20:1 --beta -9:9:0.00002",
                        "--max-points N");
    expect_config_error("diagram -q -o o --steer -1:1:1 --beta -1:1:1 "
                        "--max-points 8", "9 points");
    cr_expect_eq(cli_run("diagram -q --no-plot -j 1 -o o --steer -1:1:1 "
                         "--beta -1:1:1 --max-points 9", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cli_write_text("s.ini", "[grid]\nmax_points = 2\nsteer = -1:1:1\nbeta = 0\n");
    expect_config_error("diagram s.ini -q -o o", "grid.max_points");
}

/* beta 170..190 deg ran; the limit says how to raise it. */
Test(inputs, implausible_angles_are_refused)
{
    char out[8192];

    expect_config_error("diagram --steer 0 -q -o o --beta 170:190:1",
                        "sideslip reaches 190 deg, past the plausibility "
                        "limit of 45 deg (--max-angle DEG");
    expect_config_error("diagram --beta 0 -q -o o --steer -50:0:10",
                        "road-wheel steer reaches 50 deg");
    /* Through a steering-wheel grid: the road-wheel angle counts (ratio
     * 16: 960 deg at the wheel is 60 deg at the road). */
    expect_config_error("diagram --beta 0 -q -o o --handwheel 0:960:960",
                        "grid.handwheel: the road-wheel steer reaches 60 deg");
    cli_write_text("s.ini", "[grid]\nsteer = 0\nbeta = 0:60:60\n");
    expect_config_error("diagram s.ini -q -o o", "s.ini:3: grid.beta");
    cr_expect_eq(cli_run("diagram -q --no-plot -j 1 -o o --steer 0 --beta "
                         "0:60:60 --max-angle 60", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    expect_config_error("diagram -q -o o --steer 0 --beta 0 --max-angle 95",
                        "grid.max_angle_deg = 95 is outside");
}

/* ../../x put the default folder outside out/. */
Test(inputs, a_scenario_name_stays_inside_out)
{
    char out[8192];

    cli_write_text("s.ini", "[scenario]\nname = ../../x\n[grid]\nsteer = 0\nbeta = 0\n");
    expect_config_error("diagram s.ini -q --no-plot", "s.ini:2: scenario.name "
                        "'../../x' must be a plain name");
    cli_write_text("f.ini", "[scenario]\nname = ../up\nmodels = bicycle3dof "
                            "multibody14\n");
    expect_config_error("diagram f.ini -q --no-plot", "f.ini:2: scenario.name");
    cli_write_text("t.ini", "[scenario]\nname = fine-1\n[grid]\nsteer = 0\nbeta = 0\n");
    cr_assert_eq(cli_run("diagram t.ini -q --no-plot -j 1", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cr_expect(cli_exists("out/fine-1/mmd.csv"));
}

/* Each value that took part names its file:line, so the message points at
 * the lines to change. */
Test(inputs, cross_parameter_errors_name_the_lines)
{
    cli_write_text("car.ini", "[vehicle]\n; the wheelbase\nwheelbase = 2.0\n"
                              "cg_to_front_axle = 2.5\n");
    expect_config_error("diagram --vehicle car.ini " ONE " -o o",
                        "car.ini:3: vehicle.cg_to_front_axle = 2.5 m must lie "
                        "strictly inside vehicle.wheelbase = 2 m");
    expect_config_error("diagram --vehicle car.ini " ONE " -o o",
                        "vehicle.cg_to_front_axle at car.ini:4");
}

Test(inputs, tire_file_errors_name_the_line_that_chose_the_file)
{
    cli_write_text("bad.tir", "[MODEL]\nFITTYP = 7\n");
    cli_write_text("car.ini", "[tire.front]\nmodel = mf\n\nfile = bad.tir\n");
    expect_config_error("diagram --vehicle car.ini " ONE " -o o",
                        "car.ini:4: tire.front: bad.tir:2: FITTYP 7");
    cli_write_text("dir.ini", "[tire.rear]\nmodel = mf\nfile = .\n");
    expect_config_error("diagram --vehicle dir.ini " ONE " -o o",
                        "dir.ini:3: tire.rear: .: not a regular file");
}

/* %g showed 1.0000001 as 1, which looked inside [1, ...]. */
Test(inputs, an_out_of_range_value_is_shown_as_given)
{
    cli_write_text("car.ini", "[vehicle]\nsprung_mass = 9.99999999\n");
    expect_config_error("diagram --vehicle car.ini " ONE " -o o",
                        "car.ini:2: vehicle.sprung_mass = 9.99999999 kg is "
                        "outside [10, 100000]");
    expect_config_error("diagram " ONE " -o o --speed 500.0001",
                        "scenario.speed_kph = 500.0001 is outside [1, 500]");
}

/* mmd.csv and run.json: regular files of a size their run can have. */
Test(inputs, result_readers_refuse_devices_and_oversized_files)
{
    char out[8192];

    cr_assert_eq(cli_run("diagram --steer -1:1:1 --beta -1:1:1 -q --no-plot "
                         "-j 1 -o d", out, sizeof out), MMD_EXIT_OK, "%s", out);
    /* An endless device where the table should be: refused, not read. */
    cr_assert_eq(cli_sh("cp -r d e && rm e/mmd.csv && ln -s /dev/zero e/mmd.csv"), 0);
    cr_expect_eq(cli_run("plot e", out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "e/mmd.csv: is a character device"), "%s", out);
    /* A table far larger than its run.json's 9 points allow (sparse). */
    cr_assert_eq(cli_sh("cp -r d f && truncate -s 2G f/mmd.csv"), 0);
    cr_expect_eq(cli_run("plot f", out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "f/mmd.csv: 2147483648 bytes, more than"), "%s", out);
    /* Rows beyond the count, within the size: stopped at the first. */
    cr_assert_eq(cli_sh("cp -r d g && tail -n 1 g/mmd.csv >> g/mmd.csv"), 0);
    cr_expect_eq(cli_run("plot g", out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "g/mmd.csv:11: more rows than the 9 points"), "%s", out);
    /* run.json: a size cap of its own. */
    cr_assert_eq(cli_sh("cp -r d h && truncate -s 100M h/run.json"), 0);
    cr_expect_eq(cli_run("plot h", out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "h/run.json: 104857600 bytes"), "%s", out);
    /* h/run.json was padded past its cap here, not by mmd: not checked */
    cr_assert_eq(cli_sh("rm -r h"), 0);
    cr_assert_eq(cli_sh("mkdir -p i/run.json"), 0);
    cr_expect_eq(cli_run("plot i", out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "i/run.json: is a directory"), "%s", out);
}

/* A number is decimal, finite and the whole value: inf, nan, hexadecimal
 * and a decimal comma are errors wherever a number is read. */
Test(inputs, non_numbers_are_refused_everywhere)
{
    char out[8192];

    expect_config_error("diagram " ONE " -o o --speed inf",
                        "scenario.speed_kph: 'inf' is not a number");
    expect_config_error("diagram " ONE " -o o --speed 0x46",
                        "scenario.speed_kph: '0x46' is not a number");
    expect_config_error("diagram " ONE " -o o --speed 70,5",
                        "scenario.speed_kph: '70,5' is not a number");
    expect_config_error("diagram --steer 0 -q -o o --beta -1:nan:1",
                        "'-1:nan:1': 'nan' is not a number");
    expect_config_error("diagram " ONE " -o o --min-converged nan",
                        "--min-converged 'nan': expects a fraction");
    cli_write_text("s.ini", "[scenario]\nspeed_kph = 1e400\n");
    expect_config_error("diagram s.ini " ONE " -o o",
                        "s.ini:2: scenario.speed_kph: '1e400' is not a number");
    expect_config_error("diagram " ONE " -o o --point-timeout inf",
                        "--point-timeout expects seconds");
    cr_expect_eq(cli_run("sweep -j 4294967297 s.ini -o s", out, sizeof out),
                 MMD_EXIT_USAGE, "%s", out);
    cr_expect(strstr(out, "-j expects 1..256"), "%s", out);
    cr_expect(!cli_exists("o"));
}

/* mmd's output under a time limit: SIGTERM after 20 s, SIGKILL 5 s
 * later (timeout(1) then says 124 or 137, never mmd's own codes). */
static int run_bounded(const char *args, char *out, size_t outlen)
{
    char path[600];
    FILE *f;
    size_t n = 0;
    int rc = cli_sh("timeout -k 5 20 %s/" MMD " %s > bounded.out 2>&1",
                    cli_repo, args);

    snprintf(path, sizeof path, "%s/bounded.out", cli_dir);
    if ((f = fopen(path, "r"))) {
        n = fread(out, 1, outlen - 1, f);
        fclose(f);
    }
    out[n] = '\0';
    return rc;
}

static void expect_refused_at_once(const char *args, const char *needle)
{
    char out[8192];
    int rc = run_bounded(args, out, sizeof out);

    cr_expect_neq(rc, 124, "mmd %s hung (ended by SIGTERM): %s", args, out);
    cr_expect_neq(rc, 137, "mmd %s hung through SIGTERM: %s", args, out);
    cr_expect_eq(rc, MMD_EXIT_CONFIG, "mmd %s: %d: %s", args, rc, out);
    cr_expect(strstr(out, needle), "mmd %s: '%s' not in: %s", args, needle,
              out);
}

/* A named pipe with no writer once blocked mmd in open() for good (the
 * restarted open outlived SIGTERM): every file a user names is refused at
 * once if it is not a regular file. */
Test(inputs, a_fifo_is_refused_at_once, .timeout = 120)
{
    cr_assert_eq(cli_sh("mkfifo fifo.ini fifo.tir && "
                        "mkdir -p somedir res && mkfifo res/run.json"), 0);
    expect_refused_at_once("diagram --vehicle fifo.ini " ONE " -o o",
                           "fifo.ini: is a FIFO, not a regular file");
    expect_refused_at_once("diagram fifo.ini " ONE " -o o",
                           "fifo.ini: is a FIFO, not a regular file");
    expect_refused_at_once("diagram --vehicle somedir " ONE " -o o",
                           "somedir: is a directory, not a regular file");
    cli_write_text("car.ini", "[tire.front]\nmodel = mf\nfile = fifo.tir\n");
    expect_refused_at_once("diagram --vehicle car.ini " ONE " -o o",
                           "car.ini:3: tire.front: fifo.tir: not a regular "
                           "file");
    expect_refused_at_once("sweep fifo.ini -q -o s",
                           "fifo.ini: is a FIFO, not a regular file");
    expect_refused_at_once("plot res", "res/run.json: is a FIFO, not a "
                                       "regular file");
    cr_expect(!cli_exists("o"));
    cr_expect(!cli_exists("s"));
}

Test(inputs, a_fifo_for_an_fmu_is_refused_at_once, .timeout = 60)
{
    char out[8192];
    int rc;

    cr_assert_eq(cli_sh("mkfifo fifo.fmu"), 0);
    rc = run_bounded("diagram --model ./fifo.fmu " ONE " -o o", out,
                     sizeof out);
    cr_expect_eq(rc, MMD_EXIT_PLUGIN, "%d: %s", rc, out);
    cr_expect(strstr(out, "fifo.fmu: the archive: is a FIFO, not a regular "
                          "file"), "%s", out);
}
