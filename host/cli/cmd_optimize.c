/*
 * cmd_optimize.c -- `mmd optimize STUDY.ini`: optimal design over model
 * and scenario keys (optimize/optimize.h).
 */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "base/datadir.h"
#include "base/log.h"
#include "base/num.h"
#include "base/proc.h"
#include "cli/commands.h"
#include "core/args.h"
#include "core/limits.h"
#include "core/status.h"
#include "optimize/optimize.h"

static void usage(FILE *out)
{
    fprintf(out,
"usage: mmd optimize STUDY.ini [-j N] [-o DIR] [--resume] [--no-plot]\n"
"                    [--no-diagrams] [-q] [-v]\n"
"\n"
"Tune design variables (any model or scenario key, within bounds) for an\n"
"objective on the headline metrics (targets, or a metric to maximise or\n"
"minimise) under constraints on any metric, at one or several speeds,\n"
"with NLopt: bobyqa (default, bounds only), cobyla (default with\n"
"constraints), slsqp (finite-difference gradients, their points evaluated\n"
"in parallel), isres or multistart (global, seeded).  Each evaluation is\n"
"mmd metrics' work (dedicated solves, no grid) in a process of its own.\n"
"docs/optimize.md describes the file.\n"
"\n"
"  -j N            evaluations at once (default: all cores)\n"
"  -o DIR          output folder (default out/<name>)\n"
"  --resume        go on from DIR's history.csv (the same problem)\n"
"  --no-plot       no pictures (convergence plot, diagrams, comparison)\n"
"  --no-diagrams   no full diagrams of the start and the optimum\n"
"  -q              no progress line or summary\n"
"  -v              debug messages\n"
"\n"
"Writes DIR/history.csv, DIR/optimum.json, DIR/convergence.svg/png and\n"
"DIR/diagrams/{start,optimum}/ with their comparison in DIR/diagrams/.\n"
"Exit codes: 0 ok, 1 usage or an NLopt call refused, 2 config, 3 plugin\n"
"load, 4 no feasible evaluation succeeded, 5 output not written or the\n"
"folder in use, 7 out of memory, 130/143 interrupted (what was done is\n"
"written; --resume goes on).\n");
}

int cmd_optimize(int argc, char **argv)
{
    static char file_path[4096];
    struct mmd_opt_run_opts ro = {0};
    struct mmd_opt o;
    const char *file = NULL;
    char err[4400];
    int code;
    long n = sysconf(_SC_NPROCESSORS_ONLN);

    ro.jobs = n > 0 ? (int)(n > MMD_JOBS_MAX ? MMD_JOBS_MAX : n) : 1;
    ro.diagrams = 1;
    mmd_interrupt_install();
    for (int k = 1; k < argc; k++) {
        const char *a = argv[k], *v = k + 1 < argc ? argv[k + 1] : NULL;
        long j;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return MMD_EXIT_OK;
        } else if (strcmp(a, "--no-plot") == 0) {
            ro.no_plot = 1;
        } else if (strcmp(a, "--no-diagrams") == 0) {
            ro.diagrams = 0;
        } else if (strcmp(a, "--resume") == 0) {
            ro.resume = 1;
        } else if (strcmp(a, "-q") == 0) {
            ro.quiet = 1;
        } else if (strcmp(a, "-v") == 0) {
            mmd_log_set_verbosity(MMD_LOG_DEBUG);
        } else if (strcmp(a, "-j") == 0 && v) {
            if (mmd_num_parse_long(v, 1, MMD_JOBS_MAX, &j) < 0) {
                mmd_log(MMD_LOG_ERROR, "-j expects 1..%d evaluations at "
                        "once, got '%s'", MMD_JOBS_MAX, v);
                return MMD_EXIT_USAGE;
            }
            ro.jobs = (int)j;
            k++;
        } else if (strcmp(a, "-o") == 0 && v) {
            ro.out_dir = v;
            k++;
        } else if (a[0] == '-') {
            static const char *const known[] = {
                "--help", "-h", "--no-plot", "--no-diagrams", "--resume",
                "-q", "-v", "-j", "--jobs", "-o"};
            mmd_args_unknown("optimize", a, known,
                             sizeof known / sizeof known[0]);
            return MMD_EXIT_USAGE;
        } else if (!file) {
            file = a;
        } else {
            mmd_log(MMD_LOG_ERROR, "'%s': optimize runs one file (already "
                    "given '%s')", a, file);
            return MMD_EXIT_USAGE;
        }
    }
    if (!file) {
        mmd_log(MMD_LOG_ERROR, "which optimisation file? (mmd optimize "
                "STUDY.ini; mmd optimize --help)");
        return MMD_EXIT_USAGE;
    }
    file = mmd_datadir_find("scenarios", file, file_path, sizeof file_path);
    if (mmd_opt_load(&o, file, &code, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return code;
    }
    code = mmd_opt_run(&o, &ro);
    mmd_opt_free(&o);
    return code;
}
