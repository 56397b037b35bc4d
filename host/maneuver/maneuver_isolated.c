/*
 * maneuver_isolated.c -- a manoeuvre in a worker process (see maneuver.h):
 * the samples go straight into memory shared with the parent, so a model
 * that crashes half way costs the rest of the run, not the part done.
 */
#include "maneuver/maneuver.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/isolate.h"
#include "base/mem.h"

struct box {
    struct mmd_trajectory tr;
    int rc;
    char err[1024];
    struct mmd_sample s[];
};

struct job {
    struct box *box;
    struct mmd_instance *mi;
    const struct mmd_maneuver_config *c;
};

static int job_run(void *ctx)
{
    struct job *j = ctx;

    return mmd_maneuver_run(j->mi, j->c, &j->box->tr, j->box->err,
                            sizeof j->box->err);
}

size_t mmd_maneuver_max_samples(const struct mmd_maneuver_config *c)
{
    return (size_t)(c->duration / c->sample) + 2;
}

int mmd_maneuver_run_isolated(int isolate, double timeout,
                              struct mmd_instance *mi,
                              const struct mmd_maneuver_config *c,
                              struct mmd_trajectory *tr, char *err,
                              size_t errlen)
{
    size_t cap = mmd_maneuver_max_samples(c);
    size_t size = sizeof(struct box) + cap * sizeof(struct mmd_sample);
    struct box *box;
    struct mmd_call_rec rec = {0};
    struct job j;
    char how[64], where[64];
    int rc, fn_rc = -1;

    memset(tr, 0, sizeof *tr);
    if (isolate == MMD_ISOLATE_OFF)
        return mmd_maneuver_run(mi, c, tr, err, errlen);
    box = mmd_shared_alloc(size);
    if (!box) {
        snprintf(err, errlen, "out of memory for the trajectory");
        return -1;
    }
    box->tr.s = box->s;
    box->tr.cap = cap;
    box->tr.fixed = 1;
    j.box = box;
    j.mi = mi;
    j.c = c;
    if (mmd_isolated_run(isolate, timeout, &rec, job_run, &j, &fn_rc, how,
                         sizeof how) == 0) {
        rc = fn_rc;
        snprintf(err, errlen, "%s", box->err);
        snprintf(tr->failure, sizeof tr->failure, "%s", box->tr.failure);
    } else {
        /* The worker died: what it recorded stands, the rest is lost. */
        mmd_call_where(&rec, where, sizeof where);
        snprintf(tr->failure, sizeof tr->failure, "%.24s %.20s after t = %.3f s",
                 how, where, box->tr.n ? box->s[box->tr.n - 1].t : -c->settle);
        rc = 1;
    }
    if (rc >= 0 && box->tr.n > 0) {
        tr->s = mmd_xmalloc(box->tr.n * sizeof *tr->s);
        if (!tr->s) {
            snprintf(err, errlen, "out of memory for the trajectory");
            rc = -1;
        } else {
            memcpy(tr->s, box->s, box->tr.n * sizeof *tr->s);
            tr->n = tr->cap = box->tr.n;
        }
    }
    mmd_shared_free(box, size);
    return rc;
}
