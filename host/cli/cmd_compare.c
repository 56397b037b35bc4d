/*
 * cmd_compare.c -- `mmd compare DIR_A DIR_B [...] -o OUT`: the command line
 * of compare.h's job.
 */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "picture/compare.h"
#include "run/run.h"
#include "base/log.h"
#include "report/report.h"
#include "core/args.h"
#include "core/status.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: mmd compare DIR_A DIR_B [DIR...] [-o OUT] [--allow-speed-mismatch]\n"
            "                   [--no-plot] [--no-report]\n\n"
            "Compare 2 to %d MMDs computed by mmd diagram (each DIR holds mmd.csv,\n"
            "run.json and metrics.json, whose values the tables show; a DIR without\n"
            "metrics.json shows the grid's, marked \"grid\").  Writes\n"
            "OUT/compare.svg/.png (all diagrams),\n"
            "OUT/compare-zoom.svg/.png (the maximum-AY region), OUT/compare.md and\n"
            "OUT/compare.csv (metrics side by side, differences from DIR_A) and\n"
"OUT/report.html (the diagrams overlaid in a browser).\n"
            "Without -o, OUT is out/compare-A-B (the last parts of the\n"
            "DIRs' paths, joined by '-'; out/compare if they make no plain name).\n"
            "Diagrams at different speeds are refused (exit 6) unless\n"
            "--allow-speed-mismatch.  --no-plot writes no pictures, --no-report\n"
"no report.html.\n",
            MMD_COMPARE_MAX);
}

/* out/compare-A-B...: the last part of each folder's path, or
 * out/compare when those make no plain name. */
static void default_out(const char *const *dirs, size_t n, char *buf,
                        size_t len)
{
    char name[256] = "compare";

    for (size_t i = 0; i < n; i++) {
        const char *d = dirs[i];
        size_t end = strlen(d), start;
        size_t used = strlen(name);

        while (end > 1 && d[end - 1] == '/')
            end--;
        start = end;
        while (start > 0 && d[start - 1] != '/')
            start--;
        snprintf(name + used, sizeof name - used, "-%.*s", (int)(end - start),
                 d + start);
    }
    if (!mmd_run_name_ok(name) || strlen(name) >= sizeof name - 1)
        snprintf(name, sizeof name, "compare");
    snprintf(buf, len, "out/%s", name);
}

/* OUT/report.html, into the new set before it is switched in. */
struct report_of {
    const char *out;
    const char *const *dirs;
    size_t n;
};

static int write_report(const char *aside, void *ctx)
{
    const struct report_of *r = ctx;
    char err[4400];

    if (mmd_report_compare(aside, r->out, r->dirs, r->n, err, sizeof err) <
        0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    return MMD_EXIT_OK;
}

static int compare_with_report(const char *const *dirs, size_t n,
                               const char *out, int allow, int plots,
                               int report)
{
    struct report_of r = {out, dirs, n};

    return mmd_compare(dirs, n, out, allow, plots,
                       report ? write_report : NULL, &r);
}

int cmd_compare(int argc, char **argv)
{
    static const char *const known[] = {"-o", "--allow-speed-mismatch",
                                        "--no-plot", "--no-report", "--help",
                                        "-h"};
    const char *dirs[MMD_COMPARE_MAX];
    const char *out = NULL;
    char dflt[300];
    size_t n = 0;
    int allow = 0, plots = 1, report = 1;

    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "-h") == 0 || strcmp(argv[k], "--help") == 0) {
            usage(stdout);
            return MMD_EXIT_OK;
        } else if (strcmp(argv[k], "-o") == 0) {
            if (k + 1 >= argc) {
                mmd_log(MMD_LOG_ERROR, "-o needs a value (the folder to "
                        "write)");
                return MMD_EXIT_USAGE;
            }
            out = argv[++k];
        } else if (strcmp(argv[k], "--allow-speed-mismatch") == 0) {
            allow = 1;
        } else if (strcmp(argv[k], "--no-plot") == 0) {
            plots = 0;
        } else if (strcmp(argv[k], "--no-report") == 0) {
            report = 0;
        } else if (argv[k][0] == '-') {
            mmd_args_unknown("compare", argv[k], known,
                             sizeof known / sizeof known[0]);
            return MMD_EXIT_USAGE;
        } else if (n < MMD_COMPARE_MAX) {
            dirs[n++] = argv[k];
        } else {
            mmd_log(MMD_LOG_ERROR, "'%s': more than %d diagrams to compare",
                    argv[k], MMD_COMPARE_MAX);
            return MMD_EXIT_USAGE;
        }
    }
    if (n < 2) {
        mmd_log(MMD_LOG_ERROR, "compare needs two diagram folders at least "
                "(mmd compare DIR_A DIR_B; mmd compare --help)");
        return MMD_EXIT_USAGE;
    }
    if (!out) {
        default_out(dirs, n, dflt, sizeof dflt);
        out = dflt;
    }
    return compare_with_report(dirs, n, out, allow, plots, report);
}
