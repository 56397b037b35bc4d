/*
 * test_effect.c -- no setting taken in vain, and a model's reason reaches
 * the user:
 *   - a parameter the chosen tire model does not read, or one `plugin
 *     info` marks UNUSED, given on the command line or in a scenario, is
 *     a config error (exit 2) at its file:line naming what would have an
 *     effect; the same keys in a vehicle file (shared by several models)
 *     are taken;
 *   - the model's own message for failed points is printed without -v,
 *     once per kind with the count.
 */
#include <criterion/criterion.h>

#include <string.h>

#include "cli.h"
#include "core/status.h"

TestSuite(effect, .init = cli_setup, .fini = cli_teardown);

#define TINY "--steer -1:1:1 --beta -1:1:1 --no-plot -q -o o"

Test(effect, linear_stiffness_under_mf_names_the_mf_scale)
{
    char out[8192];

    cr_assert_eq(cli_run("diagram " TINY
                         " --set tire.front.cornering_stiffness=40000",
                         out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "command line: tire.front.cornering_stiffness has "
                          "no effect in model bicycle3dof"), "%s", out);
    cr_expect(strstr(out, "the MF tire takes its cornering stiffness from "
                          "the .tir file; scale it with "
                          "tire.front.scale.lky"), "%s", out);
    cr_expect(!cli_exists("o"), "a refused run wrote its folder");
    cr_assert_eq(cli_run("diagram " TINY " --model multibody14"
                         " --set tire.rear.longitudinal_stiffness=40000",
                         out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "tire.rear.scale.lkx"), "%s", out);
}

Test(effect, unused_parameter_in_a_scenario_names_its_line)
{
    char out[8192];

    cli_write_text("s.ini", "[scenario]\nspeed_kph = 70\n\n[vehicle]\n"
                            "roll_inertia = 999\n");
    cr_assert_eq(cli_run("diagram s.ini " TINY, out, sizeof out),
                 MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "s.ini:5: vehicle.roll_inertia has no effect in "
                          "model bicycle3dof"), "%s", out);
    cr_expect(strstr(out, "UNUSED"), "%s", out);
    cr_assert_eq(cli_run("diagram " TINY " --set vehicle.roll_inertia=999",
                         out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    /* the model that has roll takes it */
    cr_assert_eq(cli_run("diagram s.ini " TINY " --model multibody14", out,
                         sizeof out), MMD_EXIT_OK, "%s", out);
}

Test(effect, mf_keys_under_another_tire_model_are_refused)
{
    char out[8192];

    cr_assert_eq(cli_run("diagram " TINY " --set tire.front.model=linear"
                         " --set tire.front.scale.lky=1.3",
                         out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "tire.front.scale.lky has no effect"), "%s", out);
    cr_expect(strstr(out, "set tire.front.model = mf"), "%s", out);
    cr_assert_eq(cli_run("diagram " TINY " --set tire.rear.model=linear"
                         " --set tire.rear.mu_scale=0.8",
                         out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "no friction limit"), "%s", out);
    cr_assert_eq(cli_run("diagram " TINY " --set tire.rear.model=pacejka89"
                         " --set tire.rear.cornering_stiffness=50000",
                         out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "pacejka89 tire has its own stiffnesses"), "%s",
              out);
    /* MF 5.2 has no pressure terms */
    cr_assert_eq(cli_run("diagram " TINY " --set tire.rear.pressure=200000",
                         out, sizeof out), MMD_EXIT_CONFIG, "%s", out);
    cr_expect(strstr(out, "MF 5.2"), "%s", out);
}

/* vehicles/bigcar.ini carries the linear stiffnesses under mf, and the
 * 14-DOF's keys: shared by both models, it is taken as it is, also with
 * a tire model that leaves its MF keys unread. */
Test(effect, a_vehicle_file_may_carry_keys_another_choice_uses)
{
    char out[8192], args[2200];

    snprintf(args, sizeof args, "diagram --vehicle %s/vehicles/bigcar.ini "
             TINY, cli_repo);
    cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_OK, "%s", out);
    snprintf(args, sizeof args, "diagram --vehicle %s/vehicles/bigcar.ini "
             TINY " --set tire.front.model=linear --set tire.rear.model="
             "linear", cli_repo);
    cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_OK, "%s", out);
    /* the scale itself is an ordinary setting that acts */
    cr_assert_eq(cli_run("diagram " TINY " --set tire.front.scale.lky=1.3",
                         out, sizeof out), MMD_EXIT_OK, "%s", out);
}

/* The README's linear-front-tire example runs (exit 0, every point);
 * over the paper's steer range the same car lifts a wheel, and the
 * model's own words say so without -v, once per kind with the count. */
Test(effect, readme_linear_example_runs_and_wheel_lift_is_told)
{
    char out[16384], args[2200], *readme, *line, *end;
    int n_warn = 0;

    readme = cli_slurp("README.md", NULL);
    cr_assert_not_null(readme);
    line = strstr(readme, "build/mmd diagram --vehicle vehicles/bigcar.ini "
                          "--set tire.front.model=linear");
    cr_assert_not_null(line, "the README example is gone");
    end = strchr(line, '\n');
    cr_assert_not_null(end);
    *end = '\0';
    snprintf(args, sizeof args, "cd %s && %s -o %s/o --no-plot", cli_repo,
             line, cli_dir);
    free(readme);
    cr_assert_eq(cli_pipe(args, 1, out, sizeof out), MMD_EXIT_OK, "%s", out);
    cr_expect(strstr(out, "points converged") && !strstr(out, "warning"),
              "%s", out);

    snprintf(args, sizeof args, "diagram --vehicle %s/vehicles/bigcar.ini "
             "--set tire.front.model=linear --beta -4:4:0.5 --no-plot -o o2",
             cli_repo);
    cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_MODEL, "%s", out);
    cr_expect(strstr(out, "returned an error (model_error) at "), "%s", out);
    cr_expect(strstr(out, "the model says: wheel lift: "), "%s", out);
    cr_expect(strstr(out, "a linear tire has no friction limit"), "%s", out);
    for (const char *p = out; (p = strstr(p, "(model_error) at ")); p++)
        n_warn++;
    cr_expect_eq(n_warn, 1, "told once: %s", out);
    cr_expect(!strstr(out, "debug:"), "%s", out);
    /* the same in threads of mmd itself */
    strcat(args, " --isolate off");
    cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_MODEL, "%s", out);
    cr_expect(strstr(out, "the model says: wheel lift: "), "%s", out);
}
