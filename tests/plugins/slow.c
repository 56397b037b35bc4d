/*
 * slow.c -- a test plugin that is slow but well behaved: every
 * derivatives() call takes 2 ms (the linear bicycle of linear_bicycle.h
 * otherwise).  Each call returns, so however long a point takes in all, it
 * is never a hang.
 */
#define _POSIX_C_SOURCE 199309L
#include <time.h>
#define BICYCLE_ID "org.mmd.test.slow"
#define BICYCLE_NAME "slow"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (test plugin) whose every derivatives() call takes "   \
    "2 ms."
static int nap(void)
{
    struct timespec ts = {0, 2 * 1000 * 1000};
    nanosleep(&ts, NULL);
    return 0;
}
#define BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot) ((void)(s), nap())
#include "linear_bicycle.h"
