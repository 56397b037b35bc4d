/*
 * run_args.c -- the command line of a run (see run.h): the options every
 * simulating command shares, where each value goes, and the parse that
 * hands a command its own flags and names the nearest known option.
 */
#include "run/run.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/datadir.h"
#include "base/log.h"
#include "core/args.h"
#include "core/status.h"

void mmd_run_options_init(struct mmd_run_options *o)
{
    memset(o, 0, sizeof *o);
}

/* The shared options that take a value, and where they go. */
static const struct {
    const char *flag;
    size_t off;
} run_opts[] = {
    {"--model", offsetof(struct mmd_run_options, model)},
    {"--vehicle", offsetof(struct mmd_run_options, vehicle)},
    {"-o", offsetof(struct mmd_run_options, out_dir)},
    {"--speed", offsetof(struct mmd_run_options, speed)},
    {"--steer", offsetof(struct mmd_run_options, steer)},
    {"--handwheel", offsetof(struct mmd_run_options, handwheel)},
    {"--beta", offsetof(struct mmd_run_options, beta)},
    {"--method", offsetof(struct mmd_run_options, method)},
    {"-j", offsetof(struct mmd_run_options, jobs)},
    {"--min-converged", offsetof(struct mmd_run_options, min_converged)},
    {"--isolate", offsetof(struct mmd_run_options, isolate)},
    {"--point-timeout", offsetof(struct mmd_run_options, point_timeout)},
    {"--fmu-interface", offsetof(struct mmd_run_options, fmu_interface)},
    {"--comm-step", offsetof(struct mmd_run_options, comm_step)},
    {"--max-points", offsetof(struct mmd_run_options, max_points)},
    {"--max-angle", offsetof(struct mmd_run_options, max_angle)},
    {"--set", 0},
};

static int option_index(const char *flag)
{
    for (size_t i = 0; i < sizeof run_opts / sizeof run_opts[0]; i++)
        if (strcmp(flag, run_opts[i].flag) == 0)
            return (int)i;
    return -1;
}

int mmd_run_option(struct mmd_run_options *o, const char *flag,
                   const char *value)
{
    int i = option_index(flag);
    char err[256];

    if (i < 0)
        return -1;
    if (strcmp(flag, "--set") == 0) {
        if (mmd_settings_put_arg(&o->cli, value, err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            o->bad_set = 1;
        }
        return 0;
    }
    *(const char **)((char *)o + run_opts[i].off) = value;
    return 0;
}

/* An unknown option, with the nearest of the shared, the common and the
 * command's own. */
static void unknown_option(const char *cmd, const char *arg,
                           const char *const *own_names)
{
    static const char *const common[] = {"--help", "-h", "-q", "-v",
                                         "--no-plot", "--no-report",
                                         "--jobs"};
    const char *known[sizeof run_opts / sizeof run_opts[0] +
                      sizeof common / sizeof common[0] + 16];
    size_t n = 0;

    for (size_t i = 0; i < sizeof run_opts / sizeof run_opts[0]; i++)
        known[n++] = run_opts[i].flag;
    for (size_t i = 0; i < sizeof common / sizeof common[0]; i++)
        known[n++] = common[i];
    for (size_t i = 0; own_names && own_names[i] && i < 16; i++)
        known[n++] = own_names[i];
    mmd_args_unknown(cmd, arg, known, n);
}

int mmd_run_parse_args(struct mmd_run_options *o, int argc, char **argv,
                       void (*usage)(FILE *out),
                       int (*own)(void *ctx, const char *flag,
                                  const char *value),
                       void *ctx, const char *const *own_names)
{
    mmd_run_options_init(o);
    o->argc = argc;
    o->argv = argv;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int took = own ? own(ctx, a, v) : -1;

        if (took == 0 && v) {
            i++;
            continue;
        }
        if (took == 1)
            continue;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            mmd_settings_free(&o->cli);
            return MMD_EXIT_OK;
        } else if (strcmp(a, "-q") == 0) {
            o->quiet = 1;
        } else if (strcmp(a, "--no-plot") == 0) {
            o->no_plot = 1;
        } else if (strcmp(a, "--no-report") == 0) {
            o->no_report = 1;
        } else if (strcmp(a, "-v") == 0) {
            mmd_log_set_verbosity(MMD_LOG_DEBUG);
        } else if (a[0] != '-') {
            if (o->scenario) {
                mmd_log(MMD_LOG_ERROR, "more than one scenario given ('%s' "
                        "and '%s'): one run takes one", o->scenario, a);
                mmd_settings_free(&o->cli);
                return MMD_EXIT_USAGE;
            }
            o->scenario = a;
        } else if (option_index(a) < 0) {
            unknown_option(argv[0], a, own_names);
            mmd_settings_free(&o->cli);
            return MMD_EXIT_USAGE;
        } else if (!v) {
            mmd_log(MMD_LOG_ERROR, "%s needs a value (mmd %s --help lists "
                    "the options)", a, argv[0]);
            mmd_settings_free(&o->cli);
            return MMD_EXIT_USAGE;
        } else {
            mmd_run_option(o, a, v);
            i++;
        }
    }
    /* A shipped scenario or vehicle file may be named by its name. */
    if (o->scenario)
        o->scenario = mmd_datadir_find("scenarios", o->scenario,
                                       o->scenario_path,
                                       sizeof o->scenario_path);
    if (o->vehicle && strcmp(o->vehicle, "none") != 0)
        o->vehicle = mmd_datadir_find("vehicles", o->vehicle, o->vehicle_path,
                                      sizeof o->vehicle_path);
    return -1;
}
