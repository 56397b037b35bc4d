/*
 * cmd_plot.c -- `mmd plot DIR [-o OUTSTEM] [--refit]`: redraw the pictures
 * of a computed MMD from DIR/mmd.csv, DIR/run.json and DIR/metrics.json,
 * without simulating again.  The metrics and the saturation boundaries
 * drawn are metrics.json's (the model's, written by the run that had the
 * model); plot never rewrites them.  A folder without metrics.json gets
 * the grid's, which say so ("source": "grid").
 */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "analysis/analysis.h"
#include "analysis/metrics_json.h"
#include "base/json.h"
#include "base/atomic.h"
#include "cli/commands.h"
#include "core/diagram.h"
#include "base/log.h"
#include "base/outdir.h"
#include "picture/plot.h"
#include "report/report.h"
#include "core/args.h"
#include "core/status.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: mmd plot DIR [-o OUTSTEM] [--refit] [--handwheel-labels]\n\n"
            "Redraw the MMD in DIR (DIR/mmd.csv, DIR/run.json and DIR/metrics.json,\n"
            "as written by mmd diagram): DIR/mmd.svg and DIR/mmd.png, with the\n"
            "boundaries and metrics of DIR/metrics.json, which is kept as it is.\n"
            "A folder without metrics.json gets the grid's (\"source\": \"grid\").\n"
            "DIR/report.html, if there, is written again from the files.\n"
            "  -o OUTSTEM   write OUTSTEM.svg, OUTSTEM.png and OUTSTEM-metrics.json\n"
            "               (metrics.json's values) instead (folders are created)\n"
            "  --refit      add the grid's own values to metrics.json as grid_fit,\n"
            "               beside the model's (never instead of them)\n"
            "  --handwheel-labels  label the delta-lines by steering-wheel angle\n"
            "               (road-wheel steer times the steering ratio)\n");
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

/* The metrics file of the redrawn set at json_path: metrics.json's own
 * document (kept as it is in place, unless --refit adds grid_fit), or the
 * grid's when the folder had none.  0 or -1 with a message. */
static int write_metrics(const struct mmd_diagram *d,
                         const struct mmd_analysis *a, cJSON *json,
                         int in_place, int refit, const char *json_path,
                         char *err, size_t errlen)
{
    struct mmd_analysis g;

    if (!json)
        return mmd_analysis_write_json(d, a, json_path, err, errlen);
    if (!refit && in_place) {
        cJSON_Delete(json);   /* carried over into the new set unchanged */
        return 0;
    }
    if (refit) {
        if (mmd_analyze(d, &g, err, errlen) < 0) {
            cJSON_Delete(json);
            return -1;
        }
        mmd_analysis_put_grid_fit(json, &g);
        mmd_analysis_free(&g);
    }
    return mmd_json_write(json, json_path, err, errlen);
}

/* A report.html carried over into the new set is written again from it,
 * so that it shows the metrics.json now there (report/report.h); a folder
 * without one (--no-report) stays without. */
static int same_report(const struct mmd_outdir *od, const char *dir,
                       char *err, size_t errlen)
{
    char path[4400];
    struct stat st;

    snprintf(path, sizeof path, "%.4000s/%s", od->aside, MMD_REPORT_FILE);
    if (stat(path, &st) != 0)
        return 0;
    return mmd_report_diagram(od->aside, dir, err, errlen);
}

int cmd_plot(int argc, char **argv)
{
    const char *dir = NULL, *stem = NULL;
    char err[4400] = "", pic[4200], json_path[4300];
    struct mmd_diagram d;
    struct mmd_analysis a;
    struct mmd_outdir od = {.lock_fd = -1};
    cJSON *json = NULL;
    int rc = MMD_EXIT_IO, busy, refit = 0;
    struct mmd_plot_opts po = {0};

    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "-h") == 0 || strcmp(argv[k], "--help") == 0) {
            usage(stdout);
            return MMD_EXIT_OK;
        } else if (strcmp(argv[k], "-o") == 0 && k + 1 < argc) {
            stem = argv[++k];
        } else if (strcmp(argv[k], "--refit") == 0) {
            refit = 1;
        } else if (strcmp(argv[k], "--handwheel-labels") == 0) {
            po.handwheel_labels = 1;
        } else if (argv[k][0] == '-') {
            static const char *const known[] = {"-o", "--refit", "--help",
                                                "-h", "--handwheel-labels"};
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
        snprintf(json_path, sizeof json_path, "%s-metrics.json", stem);
    } else {
        /* Redrawn in place: the folder's set is rebuilt aside, its files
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
        snprintf(json_path, sizeof json_path, "%s/metrics.json", od.aside);
    }
    if ((rc = mmd_analysis_read(dir, &d, &a, &json, err, sizeof err)) !=
        MMD_EXIT_OK) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_outdir_abort(&od);
        return rc;
    }
    int had = json != NULL;
    rc = MMD_EXIT_IO;
    int parent = make_parent(pic, err, sizeof err) == 0;
    if (!parent)
        cJSON_Delete(json);
    if (parent &&
        write_metrics(&d, &a, json, !stem, refit, json_path, err,
                      sizeof err) == 0 &&
        mmd_plot_diagram_opts(&d, &a, &po, pic, err, sizeof err) == 0 &&
        (stem || (same_report(&od, dir, err, sizeof err) == 0 &&
                  mmd_outdir_commit(&od, err, sizeof err) == 0))) {
        const char *what = !had ? "the grid's metrics (the folder had no "
                                  "metrics.json)"
                           : refit ? "metrics.json's values, grid_fit added"
                                   : "metrics.json's values";
        if (stem)
            mmd_log(MMD_LOG_INFO, "wrote %s.svg, %s.png, %s: %s", pic, pic,
                    json_path, what);
        else if (had && !refit)
            mmd_log(MMD_LOG_INFO, "wrote %s/mmd.svg, mmd.png: %s (kept as "
                    "it is)", dir, what);
        else
            mmd_log(MMD_LOG_INFO, "wrote %s/mmd.svg, mmd.png, metrics.json: %s",
                    dir, what);
        rc = MMD_EXIT_OK;
    } else {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_outdir_abort(&od);
    }
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
    return rc;
}
