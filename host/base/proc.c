/*
 * proc.c -- memory shared with forked workers, forking a worker, and the
 * run's interrupt (see proc.h).
 */
#include "base/proc.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

/* Linux 5.14; glibc 2.36's headers do not name it yet. */
#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23
#endif

void mmd_shared_populate(void *p, size_t size)
{
    mmd_populate(p, size);
}

void mmd_populate(void *p, size_t size)
{
    long page = sysconf(_SC_PAGESIZE);
    uintptr_t a, b;

    if (!p || !size || page <= 0)
        return;
    a = (uintptr_t)p & ~((uintptr_t)page - 1);
    b = ((uintptr_t)p + size + (uintptr_t)page - 1) & ~((uintptr_t)page - 1);
    /* A kernel without it says EINVAL: the pages then fault in one by one,
     * as without the call. */
    madvise((void *)a, b - a, MADV_POPULATE_WRITE);
}

void *mmd_shared_alloc(size_t size)
{
    void *p = mmap(NULL, size ? size : 1, PROT_READ | PROT_WRITE,
                   MAP_SHARED | MAP_ANONYMOUS, -1, 0);

    if (p == MAP_FAILED)
        return NULL;
    mmd_shared_populate(p, size);
    return p;
}

void mmd_shared_free(void *p, size_t size)
{
    if (p)
        munmap(p, size ? size : 1);
}

pid_t mmd_worker_fork(void)
{
    pid_t parent = getpid(), pid;

    fflush(NULL);
    pid = fork();
    if (pid == 0) {
        if (prctl(PR_SET_PDEATHSIG, SIGKILL) < 0 || getppid() != parent)
            _exit(0);   /* orphaned already, or no way to die with it */
    }
    return pid;
}

/* ---- interrupt ---- */

static volatile sig_atomic_t interrupt_sig;
static int interrupt_pipe[2] = {-1, -1};

static void on_interrupt(int sig)
{
    int saved = errno;

    if (!interrupt_sig)
        interrupt_sig = sig;
    if (interrupt_pipe[1] >= 0) {
        ssize_t w = write(interrupt_pipe[1], "!", 1);
        (void)w;
    }
    errno = saved;
}

void mmd_interrupt_install(void)
{
    struct sigaction sa;

    if (interrupt_pipe[0] >= 0)
        return;
    if (pipe(interrupt_pipe) < 0) {
        interrupt_pipe[0] = interrupt_pipe[1] = -1;
    } else {
        for (int k = 0; k < 2; k++) {
            fcntl(interrupt_pipe[k], F_SETFL,
                  fcntl(interrupt_pipe[k], F_GETFL) | O_NONBLOCK);
            fcntl(interrupt_pipe[k], F_SETFD, FD_CLOEXEC);
        }
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    /* SA_RESTART: the interrupted run still waits for its workers and
     * writes what it has, through calls an EINTR would cut short.  No
     * restarted call keeps the run from ending: base/infile opens a
     * user's file without blocking and refuses what is not a regular
     * file, and the model's setup in this process, where a model reads
     * its own files, ends on the signal itself (model/isolate.h). */
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

int mmd_interrupted(void)
{
    return interrupt_sig;
}

int mmd_interrupt_fd(void)
{
    return interrupt_pipe[0];
}

int mmd_interrupt_exit_code(void)
{
    return 128 + interrupt_sig;
}
