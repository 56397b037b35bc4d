/*
 * main.c -- mmd: Milliken Moment Diagrams by controlled simulation of
 * vehicle models loaded from shared objects.  Dispatches to a subcommand.
 */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "base/json.h"
#include "base/log.h"
#include "base/version.h"
#include "core/args.h"
#include "core/settings.h"
#include "core/status.h"

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    {"diagram", cmd_diagram, "compute an MMD over a steer x sideslip grid"},
    {"metrics", cmd_metrics, "the headline metrics alone, from dedicated solves (no grid)"},
    {"plugin", cmd_plugin, "model plugins: info PATH|NAME, list, check MODEL, new NAME"},
    {"plot", cmd_plot, "redraw an MMD's pictures and metrics (plot DIR)"},
    {"compare", cmd_compare, "compare MMDs (compare DIR_A DIR_B -o OUT)"},
    {"maneuver", cmd_maneuver, "simulate a manoeuvre and its SSAB margins off the MMD"},
    {"sweep", cmd_sweep, "run a study of many MMDs (sweep STUDY.ini; sweep collect DIR)"},
    {"optimize", cmd_optimize, "tune design variables for target metrics (optimize STUDY.ini)"},
    {"report", cmd_report, "write a folder's report.html for a browser (report DIR)"},
};

static void usage(FILE *out)
{
    fprintf(out, "usage: mmd COMMAND [ARGS...]   (mmd COMMAND --help for more)\n"
                 "       mmd --version\n\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(out, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(out,
            "\nexit codes: 0 ok, 1 usage, 2 config/input, 3 plugin load,\n"
            "            4 model failure, too few points converged, or a\n"
            "              failed `plugin check`,\n"
            "            5 output not written, 6 inputs that must agree differ,\n"
            "            7 out of memory\n");
}

int main(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? MMD_EXIT_USAGE : MMD_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("mmd %s\n", mmd_version());
        return MMD_EXIT_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0) {
            char err[1024];
            char **args;
            int n_args, rc;

            mmd_json_init();
            args = mmd_args_normalise(argc, argv, 2, &n_args, err, sizeof err);
            if (!args && err[0]) {
                mmd_log(MMD_LOG_ERROR, "%s", err);
                return MMD_EXIT_USAGE;
            }
            rc = args ? commands[i].run(n_args - 1, args + 1) : MMD_EXIT_NOMEM;
            if (args != argv)
                mmd_args_free(args, n_args);
            /* However the command went on, something is missing. */
            if (mmd_nomem_seen() || !args) {
                if (rc != MMD_EXIT_NOMEM || !args)
                    mmd_log(MMD_LOG_ERROR, "out of memory: what this run "
                            "wrote is incomplete");
                return MMD_EXIT_NOMEM;
            }
            return rc;
        }
    {
        const char *names[sizeof commands / sizeof commands[0]];
        const char *near;

        for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
            names[i] = commands[i].name;
        near = mmd_nearest(argv[1], names, sizeof names / sizeof names[0]);
        if (near)
            mmd_log(MMD_LOG_ERROR, "unknown command '%s'; did you mean '%s'? "
                    "(mmd --help lists the commands)", argv[1], near);
        else
            mmd_log(MMD_LOG_ERROR, "unknown command '%s' (mmd --help lists "
                    "the commands)", argv[1]);
    }
    return MMD_EXIT_USAGE;
}
