/*
 * progress.h -- a one-line progress report on a terminal (points done, rate,
 * time left), silent when stderr is not a terminal.
 */
#ifndef MMD_PROGRESS_H
#define MMD_PROGRESS_H

#include <stddef.h>

struct mmd_progress {
    int enabled;
    size_t total;
    double t0, last;
    const char *what;
    const char *unit;   /* "points" unless mmd_progress_start_unit says */
};

void mmd_progress_start(struct mmd_progress *p, const char *what,
                        size_t total);
/* The same, counting `unit` (e.g. "cases"). */
void mmd_progress_start_unit(struct mmd_progress *p, const char *what,
                             const char *unit, size_t total);
/* Redraw if 0.2 s passed since the last redraw. */
void mmd_progress_update(struct mmd_progress *p, size_t done);
/* Clear the line. */
void mmd_progress_end(struct mmd_progress *p);

/* Monotonic wall clock, s. */
double mmd_now(void);
/* CPU time of the calling thread, s. */
double mmd_thread_cpu(void);

#endif
