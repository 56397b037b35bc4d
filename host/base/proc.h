/*
 * proc.h -- what the host's worker processes stand on: memory shared with
 * every process forked after it is made, forking a worker that dies with
 * its parent, and the run's interrupt (SIGINT, SIGTERM).  Nothing here
 * knows about models; isolate.h builds the model's isolation on it.
 */
#ifndef MMD_PROC_H
#define MMD_PROC_H

#include <stddef.h>
#include <sys/types.h>

/* Memory shared with every process forked after this call, zeroed and
 * mapped (mmd_shared_populate); NULL (with errno) on failure.
 * mmd_shared_free(p, size). */
void *mmd_shared_alloc(size_t size);
/* Map every page of shared memory into this process now, writable: one
 * system call instead of a page fault per page (what each costs:
 * docs/performance.md).  A forked worker does it too, since fork() leaves shared
 * pages to fault in again. */
void mmd_shared_populate(void *p, size_t size);
/* The same for any memory of this process about to be written all over
 * (the pages around [p, p + size) included): fresh pages, and pages a
 * fork left write-protected, without a fault each. */
void mmd_populate(void *p, size_t size);
void mmd_shared_free(void *p, size_t size);

/* fork() for a worker: stdio flushed first, and the child set to die
 * with the thread that forked it (PR_SET_PDEATHSIG).  A parent that died
 * between the fork and the child's prctl() would leave the child running
 * for ever (a hung model's worker outliving its killed run), so the child
 * checks its parent after the prctl and ends itself if it was already
 * orphaned.  The parent must keep the forking
 * thread alive while the worker runs.  Returns fork()'s value. */
pid_t mmd_worker_fork(void);

/* ---- The run's interrupt ---- */

/* Catch SIGINT and SIGTERM from now on: they set the interrupt, which
 * long work polls and stops on.  Idempotent. */
void mmd_interrupt_install(void);
/* The signal that interrupted the run, or 0. */
int mmd_interrupted(void);
/* A descriptor that becomes readable when the interrupt arrives (for
 * poll), or -1 before mmd_interrupt_install(). */
int mmd_interrupt_fd(void);
/* The exit code of an interrupted run: 128 + signal (130, 143). */
int mmd_interrupt_exit_code(void);

#endif
