/*
 * study_local.c -- a study's cases on this machine: `jobs` worker threads
 * take the next case from a shared counter, each running the diagram job
 * on one thread of the case's own process (mmd_study_run_case), so N
 * workers keep N cores busy whatever the grid's shape; the main thread
 * draws the progress line.
 *
 * The plugin is opened once here and kept open for the whole run, so each
 * case's process inherits it loaded and its own open is dlopen's
 * reference count, not a reload; each case makes its own instance, since
 * its parameters differ.
 */
#include "study/study.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "model/loader.h"
#include "base/log.h"
#include "base/progress.h"
#include "core/status.h"
#include "base/mem.h"

struct pool {
    const struct mmd_study *s;
    const char *dir;
    size_t *todo, n_todo;
    atomic_size_t next, done;
};

static void *worker(void *arg)
{
    struct pool *p = arg;
    size_t k;

    while ((k = atomic_fetch_add(&p->next, 1)) < p->n_todo) {
        struct mmd_study_result r;

        (void)mmd_study_run_case(p->s, p->todo[k], p->dir, &r);
        atomic_fetch_add(&p->done, 1);
    }
    return NULL;
}

int mmd_study_run_local(const struct mmd_study *s, const char *dir,
                        const struct mmd_study_run_opts *o, size_t *ran,
                        size_t *kept, char *err, size_t errlen)
{
    struct pool p = {.s = s, .dir = dir};
    struct mmd_plugin pl = {0};
    struct mmd_progress pr;
    pthread_t *th;
    int started = 0, jobs = o->jobs < 1 ? 1 : o->jobs;
    char perr[1024];

    *ran = *kept = 0;
    p.todo = mmd_xmalloc((s->n_cases ? s->n_cases : 1) * sizeof *p.todo);
    th = mmd_xcalloc((size_t)jobs, sizeof *th);
    if (!p.todo || !th) {
        free(p.todo);
        free(th);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < s->n_cases; i++) {
        if (o->shards > 1 && (int)(i % (size_t)o->shards) != o->shard)
            continue;
        if (o->resume && mmd_study_case_done(dir, s->cases[i].id)) {
            (*kept)++;
            continue;
        }
        p.todo[p.n_todo++] = i;
    }
    /* Keep the scenario's model loaded across cases (see above). */
    if (!s->model[0] || mmd_plugin_open(&pl, s->model, perr, sizeof perr) < 0)
        pl.handle = NULL; /* a case will report it */
    atomic_init(&p.next, 0);
    atomic_init(&p.done, 0);
    if ((size_t)jobs > p.n_todo)
        jobs = p.n_todo ? (int)p.n_todo : 1;
    mmd_progress_start_unit(&pr, "mmd sweep", "cases", p.n_todo);
    if (!o->progress)
        pr.enabled = 0;
    for (int k = 0; k < jobs; k++)
        if (pthread_create(&th[k], NULL, worker, &p) == 0)
            started++;
    if (started == 0)
        worker(&p);
    while (atomic_load(&p.done) < p.n_todo && started > 0) {
        struct timespec ts = {0, 100000000}; /* 0.1 s */
        nanosleep(&ts, NULL);
        mmd_progress_update(&pr, atomic_load(&p.done));
    }
    for (int k = 0; k < started; k++)
        pthread_join(th[k], NULL);
    mmd_progress_end(&pr);
    *ran = p.n_todo;
    if (pl.handle)
        mmd_plugin_close(&pl);
    free(p.todo);
    free(th);
    return 0;
}
