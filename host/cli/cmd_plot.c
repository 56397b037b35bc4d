/*
 * cmd_plot.c -- `mmd plot DIR [-o OUTSTEM]`: redraw the picture and the
 * metrics of a computed MMD from DIR/mmd.csv and DIR/run.json, e.g. after
 * a change to the analysis or the plotting, without simulating again.
 */
#include <stdio.h>
#include <string.h>

#include "analysis/analysis.h"
#include "analysis/metrics_json.h"
#include "base/atomic.h"
#include "cli/commands.h"
#include "core/diagram.h"
#include "base/log.h"
#include "base/outdir.h"
#include "picture/plot.h"
#include "core/args.h"
#include "core/status.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: mmd plot DIR [-o OUTSTEM]\n\n"
            "Redraw the MMD in DIR (DIR/mmd.csv and DIR/run.json, as written by\n"
            "mmd diagram): DIR/mmd.svg, DIR/mmd.png and DIR/metrics.json.\n"
            "  -o OUTSTEM   write OUTSTEM.svg, OUTSTEM.png and OUTSTEM-metrics.json\n"
            "               instead (folders are created)\n");
}

/* Create the folder part of a path, if it has one. */
static int make_parent(const char *path, char *err, size_t errlen)
{
    char dir[4096];
    const char *slash = strrchr(path, '/');

    if (!slash || slash == path)
        return 0;
    if ((size_t)(slash - path) >= sizeof dir) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    memcpy(dir, path, (size_t)(slash - path));
    dir[slash - path] = '\0';
    return mmd_make_dirs(dir, err, errlen);
}

int cmd_plot(int argc, char **argv)
{
    const char *dir = NULL, *stem = NULL;
    char err[4400], pic[4200], json[4300];
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct mmd_outdir od = {.lock_fd = -1};
    int rc = MMD_EXIT_IO, busy;

    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "-h") == 0 || strcmp(argv[k], "--help") == 0) {
            usage(stdout);
            return MMD_EXIT_OK;
        } else if (strcmp(argv[k], "-o") == 0 && k + 1 < argc) {
            stem = argv[++k];
        } else if (argv[k][0] == '-') {
            static const char *const known[] = {"-o", "--help", "-h"};
            mmd_args_unknown("plot", argv[k], known,
                             sizeof known / sizeof known[0]);
            return MMD_EXIT_USAGE;
        } else if (!dir) {
            dir = argv[k];
        } else {
            mmd_log(MMD_LOG_ERROR, "'%s': plot redraws one diagram folder "
                    "(already given '%s')", argv[k], dir);
            return MMD_EXIT_USAGE;
        }
    }
    if (!dir) {
        mmd_log(MMD_LOG_ERROR, "which diagram folder? (mmd plot DIR; mmd plot "
                "--help)");
        return MMD_EXIT_USAGE;
    }
    if (stem) {
        snprintf(pic, sizeof pic, "%s", stem);
        snprintf(json, sizeof json, "%s-metrics.json", stem);
    } else {
        /* Redrawn in place: the folder's set is rebuilt aside, its tables
         * carried over, and switched in whole (outdir.h). */
        if (mmd_outdir_begin(&od, dir, &busy, err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            return MMD_EXIT_IO;
        }
        if (mmd_outdir_keep(&od, dir, err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            mmd_outdir_abort(&od);
            return MMD_EXIT_IO;
        }
        snprintf(pic, sizeof pic, "%s/mmd", od.aside);
        snprintf(json, sizeof json, "%s/metrics.json", od.aside);
    }
    if (mmd_diagram_read(&d, dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_outdir_abort(&od);
        return MMD_EXIT_CONFIG;
    }
    if (mmd_analyze(&d, &a, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s: %s", dir, err);
        mmd_diagram_free(&d);
        mmd_outdir_abort(&od);
        return MMD_EXIT_MODEL;
    }
    if (make_parent(pic, err, sizeof err) == 0 &&
        mmd_analysis_write_json(&d, &a, json, err, sizeof err) == 0 &&
        mmd_plot_diagram(&d, &a, pic, err, sizeof err) == 0 &&
        (stem || mmd_outdir_commit(&od, err, sizeof err) == 0)) {
        if (stem)
            mmd_log(MMD_LOG_INFO, "wrote %s.svg, %s.png, %s", pic, pic, json);
        else
            mmd_log(MMD_LOG_INFO, "wrote %s/mmd.svg, mmd.png, metrics.json",
                    dir);
        rc = MMD_EXIT_OK;
    } else {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_outdir_abort(&od);
    }
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
    return rc;
}
