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
