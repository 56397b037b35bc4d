/*
 * progress.c -- terminal progress line (see progress.h).
 */
#include "base/progress.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>

double mmd_now(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double mmd_thread_cpu(void)
{
    struct timespec ts;

    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void mmd_progress_start(struct mmd_progress *p, const char *what,
                        size_t total)
{
    p->enabled = isatty(STDERR_FILENO);
    p->total = total;
    p->t0 = p->last = mmd_now();
    p->what = what;
    p->unit = NULL;
}

void mmd_progress_start_unit(struct mmd_progress *p, const char *what,
                             const char *unit, size_t total)
{
    mmd_progress_start(p, what, total);
    p->unit = unit;
}

void mmd_progress_update(struct mmd_progress *p, size_t done)
{
    double now = mmd_now(), rate, left;

    if (!p->enabled || now - p->last < 0.2)
        return;
    p->last = now;
    rate = (double)done / (now - p->t0 + 1e-9);
    left = rate > 0 ? (double)(p->total - done) / rate : 0.0;
    if (p->unit)
        fprintf(stderr, "\r%s: %zu/%zu %s (%.0f%%), %.2f %s/s, %.0f s left   ",
                p->what, done, p->total, p->unit,
                100.0 * (double)done / (double)(p->total ? p->total : 1), rate, p->unit, left);
    else
        fprintf(stderr, "\r%s: %zu/%zu points (%.0f%%), %.0f pt/s, %.1f s left   ",
                p->what, done, p->total, 100.0 * (double)done / (double)(p->total ? p->total : 1),
                rate, left);
    fflush(stderr);
}

void mmd_progress_end(struct mmd_progress *p)
{
    if (p->enabled)
        fprintf(stderr, "\r%79s\r", "");
}
