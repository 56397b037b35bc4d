/*
 * resume.c -- `mmd diagram --resume DIR`: finish an interrupted diagram.
 *
 * A point's result depends on the earlier points of its walk (the warm
 * starts), so a resumed run can reproduce an uninterrupted one bit for bit
 * only by repeating every walk it does not keep.  It keeps each complete
 * delta-line as DIR/mmd.csv has it (no point "interrupted"), recomputes
 * the two seed columns (82 points of the paper grid's 7,421; the
 * delta-lines start from their full solutions, which the CSV does not
 * hold) and every delta-line that is not complete.  Storing the converged
 * states in a side file would save the recomputed part of an unfinished
 * line, at the price of a second file format to keep consistent with
 * mmd.csv; the lines are short (181 points), so it was not done.
 *
 * The arguments of the interrupted run come from DIR/run.json
 * ("command_line"); the CSV's numbers are printed with enough digits to
 * read back and print the same.
 */
#include "run/run.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/infile.h"
#include "base/log.h"
#include "core/status.h"
#include "base/mem.h"

int mmd_run_resume_args(const char *dir, int *argc, char ***argv)
{
    char path[4200], err[4400], *text;
    cJSON *root, *cl, *it;
    int k = 1;

    snprintf(path, sizeof path, "%s/run.json", dir);
    text = mmd_infile_read(path, MMD_JSON_MAX_BYTES, NULL, err, sizeof err);
    if (!text) {
        mmd_log(MMD_LOG_ERROR, "--resume: %s", err);
        return -1;
    }
    root = cJSON_Parse(text);
    free(text);
    cl = root ? cJSON_GetObjectItem(root, "command_line") : NULL;
    if (!cJSON_IsArray(cl)) {
        mmd_log(MMD_LOG_ERROR, "--resume: %s has no command_line (not written "
                "by mmd diagram of this version)", path);
        cJSON_Delete(root);
        return -1;
    }
    *argv = mmd_xcalloc((size_t)cJSON_GetArraySize(cl) + 4, sizeof **argv);
    if (!*argv) {
        cJSON_Delete(root);
        return -1;
    }
    (*argv)[0] = mmd_xstrdup("diagram");
    cJSON_ArrayForEach(it, cl)
        if (cJSON_IsString(it))
            (*argv)[k++] = mmd_xstrdup(it->valuestring);
    *argc = k;
    cJSON_Delete(root);
    return 0;
}

int mmd_run_resume_keep(const struct mmd_run *run, struct mmd_diagram *d,
                        unsigned char **keep)
{
    struct mmd_diagram old;
    char err[2048];
    size_t kept = 0;

    *keep = NULL;
    if (mmd_diagram_read(&old, run->opt.resume, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "--resume: %s", err);
        return -1;
    }
    if (old.n_steer != d->n_steer || old.n_beta != d->n_beta ||
        old.n_out != d->n_out || strcmp(old.model, d->model) != 0) {
        mmd_log(MMD_LOG_ERROR, "--resume: %s/mmd.csv holds another grid or "
                "model than its run.json asks for", run->opt.resume);
        mmd_diagram_free(&old);
        return -1;
    }
    *keep = mmd_xcalloc(d->n_steer, 1);
    if (!*keep) {
        mmd_diagram_free(&old);
        return -1;
    }
    for (size_t i = 0; i < d->n_steer; i++) {
        int complete = 1;
        for (size_t j = 0; j < d->n_beta && complete; j++)
            complete = mmd_diagram_at(&old, i, j)->status !=
                       MMD_POINT_INTERRUPTED;
        if (!complete)
            continue;
        (*keep)[i] = 1;
        kept++;
        for (size_t j = 0; j < d->n_beta; j++) {
            struct mmd_point *to = mmd_diagram_at(d, i, j);
            const struct mmd_point *from = mmd_diagram_at(&old, i, j);
            double *y = to->y;
            *to = *from;
            to->y = y;
            memcpy(y, from->y, d->n_out * sizeof *y);
        }
    }
    if (!run->opt.quiet)
        mmd_log(MMD_LOG_INFO, "--resume: %zu of %zu delta-lines complete, "
                "computing the other %zu", kept, d->n_steer,
                d->n_steer - kept);
    mmd_diagram_free(&old);
    return 0;
}
