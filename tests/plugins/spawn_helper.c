/*
 * spawn_helper.c -- a test plugin that starts a helper program of its own
 * (as a model may start a tool it talks to): the first derivatives() call
 * in each process forks and execs `sleep 6`, its standard streams on
 * /dev/null, and leaves it running.  The linear bicycle of
 * linear_bicycle.h otherwise.  A helper that kept a worker's pipe open
 * would make mmd wait for it.
 */
#define _POSIX_C_SOURCE 200809L
#include <fcntl.h>
#include <unistd.h>
#define BICYCLE_ID "org.mmd.test.spawn_helper"
#define BICYCLE_NAME "spawn_helper"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (test plugin) that starts a helper program (sleep 6) " \
    "in each process that calls it."
static pid_t spawned_in;
static int spawn(void)
{
    if (spawned_in != getpid()) {
        spawned_in = getpid();
        if (fork() == 0) {
            int null = open("/dev/null", O_RDWR);
            dup2(null, 0);
            dup2(null, 1);
            dup2(null, 2);
            execl("/bin/sleep", "sleep", "6", (char *)NULL);
            _exit(127);
        }
    }
    return 0;
}
#define BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot) ((void)(s), spawn())
#include "linear_bicycle.h"
