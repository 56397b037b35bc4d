/*
 * study_mpi.c -- mmd-mpi: a study's cases farmed out over MPI ranks
 * (Open MPI, or any MPI-3 library), for clusters without job arrays or
 * for one allocation of many nodes:
 *
 *   mpirun -np N mmd-mpi STUDY.ini [-o DIR] [--no-plot] [--resume] [-q]
 *
 * A separate binary (built with mpicc) so the plain build needs no MPI.
 * Rank 0 is the master: it writes the plan, hands case numbers to the
 * ranks that ask for work, one at a time (dynamic: a slow case does not
 * hold up the others), and writes the study's tables once all are done.
 * It also computes on a thread of its own, so that -np 2 keeps two cores
 * busy; only its main thread calls MPI (MPI_THREAD_FUNNELED).  Idle waits
 * poll with a 1 ms sleep instead of blocking in MPI, which in Open MPI
 * spins and takes a core from the ranks still computing.  Every rank
 * reads the study file itself (the cases are a deterministic function of
 * it) and writes its cases' folders; the table is made from those
 * folders exactly as `mmd sweep` and `mmd sweep collect` make it.
 */
#include <mpi.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "base/atomic.h"
#include "base/log.h"
#include "core/args.h"
#include "base/progress.h"
#include "core/status.h"
#include "study/study.h"
#include "base/mem.h"

enum { TAG_ASK = 1, TAG_CASE = 2 };

static void nap(void)
{
    struct timespec ts = {0, 1000000}; /* 1 ms: far below a case's cost */
    nanosleep(&ts, NULL);
}

/* Wait for a request without spinning. */
static void wait_for(MPI_Request *rq)
{
    int done = 0;

    while (MPI_Test(rq, &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && !done)
        nap();
}

struct master {
    const struct mmd_study *s;
    const char *dir;
    size_t *todo, n_todo, next, done;
    pthread_mutex_t mu;
};

/* The next case to hand out, or -1. */
static long take(struct master *m)
{
    long i = -1;

    pthread_mutex_lock(&m->mu);
    if (m->next < m->n_todo)
        i = (long)m->todo[m->next++];
    pthread_mutex_unlock(&m->mu);
    return i;
}

static void *local_worker(void *arg)
{
    struct master *m = arg;
    long i;

    while ((i = take(m)) >= 0) {
        struct mmd_study_result r;
        mmd_study_run_case(m->s, (size_t)i, m->dir, &r);
        pthread_mutex_lock(&m->mu);
        m->done++;
        pthread_mutex_unlock(&m->mu);
    }
    return NULL;
}

static int run_master(const struct mmd_study *s, const char *dir, int ranks,
                      int resume, int progress, int compute)
{
    struct master m = {.s = s, .dir = dir};
    struct mmd_progress pr;
    pthread_t th;
    int stopped = 0, thread_ok;
    size_t done = 0;

    pthread_mutex_init(&m.mu, NULL);
    m.todo = mmd_xmalloc((s->n_cases ? s->n_cases : 1) * sizeof *m.todo);
    if (!m.todo) {
        mmd_nomem_log("out of memory");
        MPI_Abort(MPI_COMM_WORLD, MMD_EXIT_IO);
    }
    for (size_t i = 0; i < s->n_cases; i++)
        if (!(resume && mmd_study_case_done(dir, s->cases[i].id)))
            m.todo[m.n_todo++] = i;
    mmd_progress_start_unit(&pr, "mmd-mpi", "cases", m.n_todo);
    if (!progress)
        pr.enabled = 0;
    thread_ok = compute && pthread_create(&th, NULL, local_worker, &m) == 0;
    /* Serve the other ranks: each asks (with the number of the case it
     * finished, or -1), and gets a case number or -1 to stop. */
    while (stopped < ranks - 1) {
        int flag = 0;
        MPI_Status st;
        long finished, next;
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_ASK, MPI_COMM_WORLD, &flag, &st);
        if (!flag) {
            nap();
            pthread_mutex_lock(&m.mu);
            done = m.done;
            pthread_mutex_unlock(&m.mu);
            mmd_progress_update(&pr, done);
            continue;
        }
        MPI_Recv(&finished, 1, MPI_LONG, st.MPI_SOURCE, TAG_ASK,
                 MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (finished >= 0) {
            pthread_mutex_lock(&m.mu);
            m.done++;
            pthread_mutex_unlock(&m.mu);
        }
        next = take(&m);
        MPI_Send(&next, 1, MPI_LONG, st.MPI_SOURCE, TAG_CASE, MPI_COMM_WORLD);
        if (next < 0)
            stopped++;
    }
    if (thread_ok)
        pthread_join(th, NULL);
    else if (compute || ranks == 1)
        local_worker(&m);
    mmd_progress_end(&pr);
    free(m.todo);
    pthread_mutex_destroy(&m.mu);
    return 0;
}

static void run_worker(const struct mmd_study *s, const char *dir)
{
    long finished = -1, next;

    for (;;) {
        MPI_Request rq;
        MPI_Send(&finished, 1, MPI_LONG, 0, TAG_ASK, MPI_COMM_WORLD);
        MPI_Irecv(&next, 1, MPI_LONG, 0, TAG_CASE, MPI_COMM_WORLD, &rq);
        wait_for(&rq);
        if (next < 0 || (size_t)next >= s->n_cases)
            break;
        {
            struct mmd_study_result r;
            mmd_study_run_case(s, (size_t)next, dir, &r);
        }
        finished = next;
    }
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: mpirun -np N mmd-mpi STUDY.ini [-o DIR] [--no-plot] "
            "[--resume] [-q] [-v]\n\n"
            "The study of `mmd sweep STUDY.ini`, its cases handed out to the\n"
            "MPI ranks one at a time; rank 0 also computes, and writes the\n"
            "tables (the same as mmd sweep's).  Exit codes as mmd sweep's.\n");
}

int main(int argc, char **argv)
{
    const char *file = NULL, *out = NULL;
    int rank = 0, ranks = 1, provided, no_plot = 0, resume = 0, quiet = 0;
    int code = MMD_EXIT_OK, worst;
    struct mmd_study s;
    char err[4400], dir[4096];
    double t0;
    MPI_Request rq;

    if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) !=
        MPI_SUCCESS) {
        mmd_log(MMD_LOG_ERROR, "mmd-mpi: MPI_Init_thread failed");
        return MMD_EXIT_IO;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    t0 = MPI_Wtime();
    /* mmd's grammar: -oDIR, --jobs ... as in mmd sweep (core/args.h); the
     * rewritten argv lives as long as the process */
    {
        static char **args;
        int n_args;

        args = mmd_args_normalise(argc, argv, 1, &n_args, err, sizeof err);
        if (!args) {
            if (rank == 0)
                mmd_log(MMD_LOG_ERROR, "%s", err[0] ? err : "out of memory");
            MPI_Finalize();
            return err[0] ? MMD_EXIT_USAGE : MMD_EXIT_NOMEM;
        }
        argc = n_args;
        argv = args;
    }
    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "-o") == 0 && k + 1 < argc)
            out = argv[++k];
        else if (strcmp(argv[k], "--no-plot") == 0)
            no_plot = 1;
        else if (strcmp(argv[k], "--resume") == 0)
            resume = 1;
        else if (strcmp(argv[k], "-q") == 0)
            quiet = 1;
        else if (strcmp(argv[k], "-v") == 0)
            mmd_log_set_verbosity(MMD_LOG_DEBUG);
        else if (strcmp(argv[k], "-h") == 0 || strcmp(argv[k], "--help") == 0) {
            if (rank == 0)
                usage(stdout);
            MPI_Finalize();
            return MMD_EXIT_OK;
        } else if (argv[k][0] == '-') {
            static const char *const known[] = {"-o", "--no-plot", "--resume",
                                                "-q", "-v", "--help", "-h"};
            if (rank == 0)
                mmd_args_unknown("sweep", argv[k], known,
                                 sizeof known / sizeof known[0]);
            MPI_Finalize();
            return MMD_EXIT_USAGE;
        } else if (!file) {
            file = argv[k];
        } else {
            if (rank == 0)
                mmd_log(MMD_LOG_ERROR, "mmd-mpi: '%s': one study file "
                        "(already given '%s')", argv[k], file);
            MPI_Finalize();
            return MMD_EXIT_USAGE;
        }
    }
    if (!file) {
        if (rank == 0)
            usage(stderr);
        MPI_Finalize();
        return MMD_EXIT_USAGE;
    }
    if (provided < MPI_THREAD_FUNNELED && rank == 0)
        mmd_log(MMD_LOG_WARNING, "the MPI library gives no thread support: "
                "rank 0 only hands out cases");
    if (mmd_study_load(&s, file, &code, err, sizeof err) < 0) {
        if (rank == 0)
            mmd_log(MMD_LOG_ERROR, "%s", err);
    } else {
        code = MMD_EXIT_OK;
    }
    if (code == MMD_EXIT_OK) {
        if (out)
            snprintf(dir, sizeof dir, "%s", out);
        else
            snprintf(dir, sizeof dir, "out/%s", s.name);
        if (rank == 0 && (mmd_make_dirs(dir, err, sizeof err) < 0 ||
                          mmd_study_write_plan(&s, dir, err, sizeof err) < 0)) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            code = MMD_EXIT_IO;
        }
    }
    /* Every rank goes on only if every rank could read the study. */
    MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (worst != MMD_EXIT_OK) {
        if (code == MMD_EXIT_OK)
            mmd_study_free(&s);
        MPI_Finalize();
        return worst;
    }
    if (rank == 0) {
        size_t missing, failed;
        run_master(&s, dir, ranks, resume, !quiet,
                   provided >= MPI_THREAD_FUNNELED || ranks == 1);
        if (mmd_study_finish(&s, dir, !no_plot, &missing, &failed, err,
                             sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            code = MMD_EXIT_IO;
        } else {
            if (!quiet)
                mmd_log(MMD_LOG_INFO, "%s: %zu cases on %d ranks, %zu failed, "
                        "%zu missing, in %.1f s; wrote %s/study.csv", s.name,
                        s.n_cases, ranks, failed, missing, MPI_Wtime() - t0,
                        dir);
            code = missing || failed ? MMD_EXIT_MODEL : MMD_EXIT_OK;
        }
    } else {
        run_worker(&s, dir);
    }
    mmd_study_free(&s);
    /* Wait for rank 0's tables without spinning in a blocking call. */
    MPI_Ibarrier(MPI_COMM_WORLD, &rq);
    wait_for(&rq);
    MPI_Finalize();
    return code;
}
