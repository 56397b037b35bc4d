/*
 * test_install.c -- the plugin kit as a vendor meets it: `make install`
 * into a temporary PREFIX, `mmd plugin new`, an out-of-tree build through
 * `pkg-config mmd-plugin` (PKG_CONFIG_PATH to the temporary prefix),
 * `mmd plugin check` on the result, a small diagram with it, driven by the
 * shipped vehicle file too, the shipped plugins, scenarios and vehicle
 * files found by the installed mmd without MMD_PLUGIN_PATH, and
 * `make uninstall` leaving nothing behind.
 *
 * Runs make in the repository (the working directory of `make test`) on
 * the already built BUILD_DIR.
 */
#include <criterion/criterion.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"

/* Run a shell command; its output (both streams) into out.  Returns the
 * exit status. */
static int sh(const char *cmd, char *out, size_t len)
{
    char full[8000];
    int st;

    snprintf(full, sizeof full, "(%s)", cmd);
    st = cli_pipe(full, 1, out, len);
    cr_assert(st >= 0, "%s did not exit normally", cmd);
    return st;
}

static int exists(const char *dir, const char *file)
{
    char path[4096];
    struct stat st;

    snprintf(path, sizeof path, "%s/%s", dir, file);
    return stat(path, &st) == 0;
}

/* Files (not directories) left under dir, counted. */
static int count_files(const char *dir)
{
    char cmd[4200], out[4096];

    snprintf(cmd, sizeof cmd, "find '%s' -type f | wc -l", dir);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s", out);
    return atoi(out);
}

static void destdir_stages_under_prefix(void);

Test(install, kit_builds_checks_and_runs_a_new_plugin, .timeout = 240)
{
    static char out[1 << 17];
    char pfx[64] = "/tmp/mmd-test-install-XXXXXX", cmd[8192];
    /* make from the repository without the outer make's jobserver */
    const char *make = "env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS make -s";

    cr_assert_not_null(mkdtemp(pfx));
    snprintf(cmd, sizeof cmd, "%s install BUILD=%s PREFIX=%s/usr", make,
             BUILD_DIR, pfx);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s\n%s", cmd, out);
    {
        char usr[128];
        snprintf(usr, sizeof usr, "%s/usr", pfx);
        const char *want[] = {"bin/mmd", "lib/mmd/plugins/bicycle3dof.so",
                              "lib/mmd/plugins/multibody14.so",
                              "include/mmd/plugin-api.h",
                              "lib/pkgconfig/mmd-plugin.pc",
                              "share/mmd/template/template.c",
                              "share/mmd/vehicles/bigcar.ini",
                              "share/mmd/vehicles/tires/Sedan_Pac02Tire.tir",
                              "share/mmd/scenarios/paper-70kph.ini",
                              "share/mmd/scenarios/fidelity-70kph.ini",
                              "share/mmd/scenarios/study-speed-bigcar.ini"};
        for (size_t i = 0; i < sizeof want / sizeof *want; i++)
            cr_expect(exists(usr, want[i]), "not installed: %s", want[i]);
    }

    /* pkg-config sees the kit */
    snprintf(cmd, sizeof cmd,
             "PKG_CONFIG_PATH=%s/usr/lib/pkgconfig pkg-config "
             "--variable=plugindir mmd-plugin && "
             "PKG_CONFIG_PATH=%s/usr/lib/pkgconfig pkg-config --cflags "
             "mmd-plugin",
             pfx, pfx);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s", out);
    {
        char want[256];
        snprintf(want, sizeof want, "%s/usr/lib/mmd/plugins\n-I%s/usr/include/mmd",
                 pfx, pfx);
        cr_expect(strstr(out, want), "expected '%s' in:\n%s", want, out);
    }

    /* the installed mmd finds its shipped plugins by name, with no
     * MMD_PLUGIN_PATH and from another directory */
    snprintf(cmd, sizeof cmd, "cd / && env -u MMD_PLUGIN_PATH %s/usr/bin/mmd "
             "plugin list", pfx);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s", out);
    cr_expect(strstr(out, "/usr/lib/mmd/plugins/bicycle3dof.so") &&
                  strstr(out, "/usr/lib/mmd/plugins/multibody14.so"),
              "%s", out);

    /* ... and its shipped scenarios and vehicle files by name, whose
     * relative paths (the scenario's vehicle, the vehicle's tire file)
     * resolve within share/mmd */
    snprintf(cmd, sizeof cmd, "cd %s && mkdir -p elsewhere && cd elsewhere && "
             "env -u MMD_PLUGIN_PATH ../usr/bin/mmd diagram paper-70kph "
             "--steer -1:1:1 --beta -1:1:1 --no-plot -q -o s && grep "
             "-F 'share/mmd/scenarios/../vehicles/bigcar.ini' s/run.json && env -u "
             "MMD_PLUGIN_PATH ../usr/bin/mmd diagram --vehicle bigcar --model "
             "multibody14 --steer -1:1:1 --beta -1:1:1 --no-plot -q -o v && "
             "grep -c ',ok,' v/mmd.csv", pfx);
    cr_expect_eq(sh(cmd, out, sizeof out), 0, "%s\n%s", cmd, out);
    cr_expect(strstr(out, "\n9\n"), "%s", out);

    /* a new plugin, built out of tree with the kit alone, as plugin new
     * says */
    snprintf(cmd, sizeof cmd,
             "cd %s && usr/bin/mmd plugin new tirelag -o vendor/tirelag && "
             "PKG_CONFIG_PATH=%s/usr/lib/pkgconfig %s -C vendor/tirelag",
             pfx, pfx, make);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s\n%s", cmd, out);
    cr_expect(strstr(out, "pkg-config --cflags mmd-plugin") &&
                  strstr(out, "PKG_CONFIG_PATH=PREFIX/lib/pkgconfig") &&
                  strstr(out, "make -C vendor/tirelag install"),
              "%s", out);
    {
        char work[128];
        snprintf(work, sizeof work, "%s/vendor/tirelag", pfx);
        cr_expect(exists(work, "tirelag.c") && exists(work, "Makefile") &&
                      exists(work, "tirelag.so"),
                  "%s", out);
    }
    /* not over an existing one */
    snprintf(cmd, sizeof cmd, "cd %s && usr/bin/mmd plugin new tirelag -o "
             "vendor/tirelag", pfx);
    cr_expect_eq(sh(cmd, out, sizeof out), 5, "%s", out);
    cr_expect(strstr(out, "not overwritten"), "%s", out);
    snprintf(cmd, sizeof cmd, "%s/usr/bin/mmd plugin new Bad-Name", pfx);
    cr_expect_eq(sh(cmd, out, sizeof out), 1, "%s", out);

    /* it exports the entry point only, and conforms */
    snprintf(cmd, sizeof cmd, "nm -D --defined-only %s/vendor/tirelag/tirelag.so"
             " | awk '{print $3}'", pfx);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s", out);
    cr_expect_str_eq(out, "mmd_model_get\n");
    snprintf(cmd, sizeof cmd, "cd %s/vendor/tirelag && PKG_CONFIG_PATH=%s/usr/"
             "lib/pkgconfig %s check MMD=%s/usr/bin/mmd", pfx, pfx, make, pfx);
    cr_expect_eq(sh(cmd, out, sizeof out), 0, "%s\n%s", cmd, out);
    cr_expect(strstr(out, "tirelag (org.example.tirelag, version 0.1.0)"),
              "%s", out);
    cr_expect(strstr(out, "0 failed"), "%s", out);

    /* a small diagram with it, found by its name once installed into
     * plugindir */
    snprintf(cmd, sizeof cmd,
             "cd %s/vendor/tirelag && PKG_CONFIG_PATH=%s/usr/lib/pkgconfig %s "
             "install && cd %s && env -u MMD_PLUGIN_PATH usr/bin/mmd diagram "
             "--model tirelag --steer -2:2:1 --beta -2:2:1 -o out --no-plot "
             "-q",
             pfx, pfx, make, pfx);
    cr_expect_eq(sh(cmd, out, sizeof out), 0, "%s\n%s", cmd, out);
    snprintf(cmd, sizeof cmd, "head -1 %s/out/mmd.csv && grep -c ',ok,' "
             "%s/out/mmd.csv && grep tirelag %s/out/run.json", pfx, pfx, pfx);
    cr_expect_eq(sh(cmd, out, sizeof out), 0, "%s", out);
    cr_expect(strstr(out, ",alpha_front_deg,alpha_rear_deg\n25\n"), "%s",
              out);
    cr_expect(strstr(out, "lib/mmd/plugins/tirelag.so"), "%s", out);

    /* the shipped vehicle file drives the new plugin (its parameter names
     * are the shipped models'), found by name */
    snprintf(cmd, sizeof cmd,
             "cd %s && env -u MMD_PLUGIN_PATH usr/bin/mmd diagram --model "
             "tirelag --vehicle bigcar --steer -2:2:1 --beta -2:2:1 -o outv "
             "--no-plot -q && grep -c ',ok,' outv/mmd.csv && grep "
             "'\"vehicle.sprung_mass\"' outv/run.json", pfx);
    cr_expect_eq(sh(cmd, out, sizeof out), 0, "%s\n%s", cmd, out);
    cr_expect(strstr(out, "25\n"), "%s", out);

    /* uninstall removes what install wrote (the vendor's plugin stays) */
    snprintf(cmd, sizeof cmd, "%s uninstall BUILD=%s PREFIX=%s/usr", make,
             BUILD_DIR, pfx);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s\n%s", cmd, out);
    {
        char usr[128];
        snprintf(usr, sizeof usr, "%s/usr", pfx);
        cr_expect(!exists(usr, "bin/mmd"));
        cr_expect(!exists(usr, "include/mmd/plugin-api.h"));
        cr_expect(!exists(usr, "lib/pkgconfig/mmd-plugin.pc"));
        cr_expect_eq(count_files(usr), 1, "left behind: the vendor's "
                     "tirelag.so only");
    }
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", pfx);
    sh(cmd, out, sizeof out);
    destdir_stages_under_prefix();
}

/* DESTDIR stages the tree; the files still name PREFIX.  (Run from the
 * test above: two makes at once in one tree could race.) */
static void destdir_stages_under_prefix(void)
{
    static char out[1 << 16];
    char dir[64] = "/tmp/mmd-test-install-XXXXXX", cmd[2048], pc[256];

    cr_assert_not_null(mkdtemp(dir));
    snprintf(cmd, sizeof cmd, "env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS make "
             "-s install BUILD=%s PREFIX=/opt/mmd DESTDIR=%s/stage",
             BUILD_DIR, dir);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s\n%s", cmd, out);
    snprintf(pc, sizeof pc, "%s/stage/opt/mmd/lib/pkgconfig/mmd-plugin.pc",
             dir);
    snprintf(cmd, sizeof cmd, "cat '%s'", pc);
    cr_assert_eq(sh(cmd, out, sizeof out), 0, "%s", out);
    cr_expect(strstr(out, "prefix=/opt/mmd\n"), "%s", out);
    cr_expect(strstr(out, "plugindir=${prefix}/lib/mmd/plugins"), "%s", out);
    cr_expect(strstr(out, "Version: 1."), "%s", out);
    {
        char stage[128];
        snprintf(stage, sizeof stage, "%s/stage/opt/mmd", dir);
        cr_expect(exists(stage, "bin/mmd") &&
                      exists(stage, "include/mmd/plugin-api.h"));
    }
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    sh(cmd, out, sizeof out);
}
