/*
 * progress.c -- terminal progress line (see progress.h).
 */
#include "progress.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>

double mmd_now(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void mmd_progress_start(struct mmd_progress *p, const char *what,
                        size_t total)
{
    p->enabled = isatty(STDERR_FILENO);
    p->total = total;
    p->t0 = p->last = mmd_now();
    p->what = what;
}

void mmd_progress_update(struct mmd_progress *p, size_t done)
{
    double now = mmd_now(), rate, left;

    if (!p->enabled || now - p->last < 0.2)
        return;
    p->last = now;
    rate = done / (now - p->t0 + 1e-9);
    left = rate > 0 ? (double)(p->total - done) / rate : 0.0;
    fprintf(stderr, "\r%s: %zu/%zu points (%.0f%%), %.0f pt/s, %.1f s left   ",
            p->what, done, p->total, 100.0 * done / (p->total ? p->total : 1),
            rate, left);
    fflush(stderr);
}

void mmd_progress_end(struct mmd_progress *p)
{
    if (p->enabled)
        fprintf(stderr, "\r%79s\r", "");
}
