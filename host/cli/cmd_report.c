/*
 * cmd_report.c -- `mmd report DIR`: (re)write DIR/report.html from the
 * files in DIR (report/report.h).
 */
#include <stdio.h>
#include <string.h>

#include "base/log.h"
#include "cli/commands.h"
#include "core/args.h"
#include "core/status.h"
#include "report/report.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: mmd report DIR [-q]\n\n"
            "Write DIR/report.html, one self-contained page for a browser, from\n"
            "the files in DIR: a diagram's (mmd.csv, run.json, metrics.json), a\n"
            "comparison's (compare.csv and the diagrams it names), a maneuver's\n"
            "(trajectory.csv, maneuver.json, ssab.json and its MMD) or a study's\n"
            "(study.csv, study.json).  mmd diagram, compare, maneuver and sweep\n"
            "write it themselves unless --no-report.\n"
            "Exit codes: 0 written, 1 usage, 5 not written (DIR holds no mmd\n"
            "output, or a file of it cannot be read).\n");
}

int cmd_report(int argc, char **argv)
{
    static const char *const known[] = {"-q", "--help", "-h"};
    const char *dir = NULL;
    char err[4400];
    int quiet = 0;

    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "-h") == 0 || strcmp(argv[k], "--help") == 0) {
            usage(stdout);
            return MMD_EXIT_OK;
        } else if (strcmp(argv[k], "-q") == 0) {
            quiet = 1;
        } else if (argv[k][0] == '-') {
            mmd_args_unknown("report", argv[k], known,
                             sizeof known / sizeof known[0]);
            return MMD_EXIT_USAGE;
        } else if (!dir) {
            dir = argv[k];
        } else {
            mmd_log(MMD_LOG_ERROR, "'%s': report takes one folder (already "
                    "given '%s')", argv[k], dir);
            return MMD_EXIT_USAGE;
        }
    }
    if (!dir) {
        mmd_log(MMD_LOG_ERROR, "which folder? (mmd report DIR)");
        return MMD_EXIT_USAGE;
    }
    if (mmd_report_folder(dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    if (!quiet)
        mmd_log(MMD_LOG_INFO, "wrote %s/%s", dir, MMD_REPORT_FILE);
    return MMD_EXIT_OK;
}
