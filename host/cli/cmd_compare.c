/*
 * cmd_compare.c -- `mmd compare DIR_A DIR_B [...] -o OUT`: the command line
 * of compare.h's job.
 */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "picture/compare.h"
#include "core/status.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: mmd compare DIR_A DIR_B [DIR...] -o OUT [--allow-speed-mismatch]\n"
            "                   [--no-plot]\n\n"
            "Compare 2 to %d MMDs computed by mmd diagram (each DIR holds mmd.csv,\n"
            "run.json and metrics.json, whose values the tables show; a DIR without\n"
            "metrics.json shows the grid's, marked \"grid\").  Writes\n"
            "OUT/compare.svg/.png (all diagrams),\n"
            "OUT/compare-zoom.svg/.png (the maximum-AY region), OUT/compare.md and\n"
            "OUT/compare.csv (metrics side by side, differences from DIR_A).\n"
            "Diagrams at different speeds are refused (exit 6) unless\n"
            "--allow-speed-mismatch.  --no-plot writes the tables only.\n",
            MMD_COMPARE_MAX);
}

int cmd_compare(int argc, char **argv)
{
    const char *dirs[MMD_COMPARE_MAX];
    const char *out = NULL;
    size_t n = 0;
    int allow = 0, plots = 1;

    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "-h") == 0 || strcmp(argv[k], "--help") == 0) {
            usage(stdout);
            return MMD_EXIT_OK;
        } else if (strcmp(argv[k], "-o") == 0 && k + 1 < argc) {
            out = argv[++k];
        } else if (strcmp(argv[k], "--allow-speed-mismatch") == 0) {
            allow = 1;
        } else if (strcmp(argv[k], "--no-plot") == 0) {
            plots = 0;
        } else if (argv[k][0] != '-' && n < MMD_COMPARE_MAX) {
            dirs[n++] = argv[k];
        } else {
            fprintf(stderr, "mmd compare: unexpected argument '%s'%s\n", argv[k],
                    n == MMD_COMPARE_MAX ? " (too many diagrams)" : "");
            usage(stderr);
            return MMD_EXIT_USAGE;
        }
    }
    if (n < 2 || !out) {
        usage(stderr);
        return MMD_EXIT_USAGE;
    }
    return mmd_compare(dirs, n, out, allow, plots);
}
