/*
 * slow_wait.c -- a test plugin that waits 0.6 s once in each process, in
 * its first derivatives() call beyond 3 deg of sideslip (a model that
 * talks to a tool of its own, or reads a file, now and then), long after
 * the first points set the adaptive point timeout to its 0.2 s floor.
 * The wait burns no CPU: it is not a hang, and the points converge.  The
 * linear bicycle of linear_bicycle.h otherwise.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <time.h>
#include <unistd.h>

#define BICYCLE_ID "org.mmd.test.slow_wait"
#define BICYCLE_NAME "slow_wait"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (test plugin) that waits 0.6 s once a process, in "   \
    "its first call beyond 3 deg of sideslip."

static pid_t waited_in;

static int slow_wait(const double *x)
{
    if (waited_in != getpid() &&
        fabs(atan2(x[1], x[0])) * 180.0 / 3.14159265358979323846 > 3.0) {
        struct timespec ts = {0, 600 * 1000 * 1000};
        waited_in = getpid();
        nanosleep(&ts, NULL);
    }
    return 0;
}

#define BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot) ((void)(s), slow_wait(x))
#include "linear_bicycle.h"
