/*
 * cmd_metrics.c -- `mmd metrics`: the headline metrics of a scenario from
 * the dedicated steady solves alone, with no grid (run.h,
 * mmd_run_metrics).
 */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "analysis/dedicated.h"
#include "base/log.h"
#include "base/outdir.h"
#include "base/proc.h"
#include "core/status.h"
#include "run/run.h"

static void usage(FILE *out)
{
    fprintf(out,
"usage: mmd metrics [SCENARIO.ini] [options]\n"
"\n"
"The headline metrics of a diagram (understeer gradient K, stability index,\n"
"control, the trim line's and the diagram's largest AY) from the dedicated\n"
"steady solves alone, with no grid: the same values as mmd diagram's\n"
"metrics.json, in milliseconds.  The saturation boundaries follow the\n"
"grid's lines and are left out (mmd diagram finds them).\n"
"\n"
"  --model M          plugin path or name\n"
"  --vehicle FILE     vehicle INI\n"
"  --set KEY=VALUE    override any model or scenario key (repeatable)\n"
"  --speed KPH        speed, km/h\n"
"  --method M         dynamic or steady: the method written in metrics.json\n"
"                     (the dedicated solves are steady solves either way)\n"
"  --only LIST        compute only these (comma list): K, SI, control\n"
"                     (one linearisation at the origin gives all three and\n"
"                     the steer gradient), max_ay_trim, max_ay (with the\n"
"                     trim line it starts from); the rest is null\n"
"  -o DIR             output folder (default out/<scenario name>-metrics)\n"
"  --isolate MODE     process (default): the model called in a worker\n"
"                     process, so that a crash costs the values, not mmd;\n"
"                     off: in this process (for gdb)\n"
"  --point-timeout S  kill the worker when no model call returned for S s\n"
"  --fmu-interface I  me or cs (a Co-Simulation FMU has no steady solves)\n"
"  -q                 no summary\n"
"  -v                 debug messages\n"
"\n"
"Writes DIR/metrics.json and DIR/run.json.\n"
"Exit codes: 0 ok, 1 usage, 2 config, 3 plugin load, 4 the model failed\n"
"or misbehaved (the call and the speed are named; what was found is\n"
"written, null elsewhere), 5 output not written or the folder in use,\n"
"7 out of memory, 130/143 interrupted.\n");
}

struct own {
    const char *only;
};

static int own_flag(void *ctx, const char *flag, const char *value)
{
    if (strcmp(flag, "--only") != 0)
        return -1;
    ((struct own *)ctx)->only = value;
    return 0;
}

static const char *const own_names[] = {"--only", NULL};

int cmd_metrics(int argc, char **argv)
{
    struct mmd_run run;
    struct mmd_run_options opt;
    struct mmd_outdir od;
    struct own own = {NULL};
    unsigned what = MMD_DED_ORIGIN | MMD_DED_TRIM | MMD_DED_MAXAY;
    char err[512], dir[4096];
    int rc;

    mmd_interrupt_install();
    rc = mmd_run_parse_args(&opt, argc, argv, usage, own_flag, &own,
                            own_names);
    if (rc >= 0)
        return rc;
    /* no grid: a grid option would do nothing */
    {
        static const char *const flags[] = {"--steer", "--handwheel",
                                            "--beta", "--min-converged",
                                            "--max-points", "-j"};
        const char *given[] = {opt.steer, opt.handwheel, opt.beta,
                               opt.min_converged, opt.max_points, opt.jobs};
        for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++)
            if (given[k]) {
                mmd_log(MMD_LOG_ERROR, "mmd metrics has no grid, so %s would "
                        "do nothing (mmd diagram takes it)", flags[k]);
                mmd_settings_free(&opt.cli);
                return MMD_EXIT_USAGE;
            }
        if (opt.no_plot) {
            mmd_log(MMD_LOG_ERROR, "mmd metrics draws no picture, so "
                    "--no-plot would do nothing");
            mmd_settings_free(&opt.cli);
            return MMD_EXIT_USAGE;
        }
    }
    if (own.only && mmd_run_metrics_only(own.only, &what, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_settings_free(&opt.cli);
        return MMD_EXIT_USAGE;
    }
    opt.jobs = "1";
    rc = mmd_run_prepare(&run, &opt);
    if (rc != MMD_EXIT_OK)
        return rc;
    if (!opt.out_dir) {
        /* beside the diagram's folder, never in place of it */
        snprintf(dir, sizeof dir, "out/%.255s-metrics", run.name);
        snprintf(run.out_dir, sizeof run.out_dir, "%s", dir);
        snprintf(run.write_dir, sizeof run.write_dir, "%s", dir);
    }
    rc = mmd_run_outdir_begin(&run, &od);
    if (rc == MMD_EXIT_OK) {
        rc = mmd_run_metrics(&run, what);
        rc = mmd_run_outdir_end(&run, &od, rc,
                                run.wrote && (rc == MMD_EXIT_OK ||
                                              rc == MMD_EXIT_MODEL ||
                                              mmd_interrupted()));
    }
    mmd_run_free(&run);
    return rc;
}
