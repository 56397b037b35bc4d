/*
 * run_outdir.c -- a run's output folder: the names it may have, and the
 * folder through mmd_outdir (see run.h, outdir.h).
 */
#include "base/outdir.h"
#include "run/run.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

#include "base/log.h"
#include "core/status.h"

int mmd_run_name_ok(const char *name)
{
    if (!name[0] || name[0] == '.' || strlen(name) > 200)
        return 0;
    for (const char *p = name; *p; p++)
        if (!isalnum((unsigned char)*p) && !strchr("-_.+ ", *p))
            return 0;
    return 1;
}

void mmd_run_model_folder(const char *model_name, const char *const *taken,
                          int n, char *out, size_t len)
{
    char base[128];
    size_t k = 0;

    for (const char *p = model_name; *p && k + 1 < sizeof base; p++)
        base[k++] = isalnum((unsigned char)*p) || strchr("._-", *p) ? *p : '_';
    base[k] = '\0';
    if (!base[0])
        snprintf(base, sizeof base, "model");
    if (base[0] == '.')
        base[0] = '_';
    snprintf(out, len, "%s", base);
    for (int suffix = 2;; suffix++) {
        int clash = 0;

        for (int i = 0; i < n && !clash; i++)
            clash = strcmp(taken[i], out) == 0;
        if (!clash)
            return;
        snprintf(out, len, "%s-%d", base, suffix);
    }
}

int mmd_run_outdir_begin(struct mmd_run *run, struct mmd_outdir *od)
{
    char err[4400];
    int busy;

    if (mmd_outdir_begin(od, run->out_dir, &busy, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    snprintf(run->write_dir, sizeof run->write_dir, "%s", od->aside);
    return MMD_EXIT_OK;
}

int mmd_run_outdir_end(struct mmd_run *run, struct mmd_outdir *od, int rc,
                       int keep)
{
    char err[4400];

    snprintf(run->write_dir, sizeof run->write_dir, "%s", run->out_dir);
    if (!keep) {
        mmd_outdir_abort(od);
        return rc;
    }
    if (mmd_outdir_commit(od, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    return rc;
}
