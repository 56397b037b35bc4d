/*
 * slow_start.c -- a test plugin whose first derivatives() call in each
 * process waits 0.4 s (a model that connects to a tool of its own, or
 * loads a table, on first use) and which aborts where |beta| > 5 deg, so
 * that workers are replaced and each replacement waits again.  The
 * linear bicycle of linear_bicycle.h otherwise.  Its points cost little
 * CPU time but long waits: a point timeout taken from CPU time alone
 * would kill a replacement's first call as hung.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>
#define BICYCLE_ID "org.mmd.test.slow_start"
#define BICYCLE_NAME "slow_start"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (test plugin) whose first call in a process waits "   \
    "0.4 s, and which aborts where |sideslip| > 5 deg."
static pid_t started_in;
static int slow_start(const double *x)
{
    if (started_in != getpid()) {
        struct timespec ts = {0, 400 * 1000 * 1000};
        started_in = getpid();
        nanosleep(&ts, NULL);
    }
    if (fabs(atan2(x[1], x[0])) * 180.0 / 3.14159265358979323846 > 5.0)
        abort();
    return 0;
}
#define BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot) ((void)(s), slow_start(x))
#include "linear_bicycle.h"
