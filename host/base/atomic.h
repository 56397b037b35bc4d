/*
 * atomic.h -- write a file whole or not at all.
 *
 * Output goes to a temporary file beside the target, which is renamed over
 * the target only once it was written and flushed without error; on any
 * failure the temporary is removed and the old target (if any) is kept.
 */
#ifndef MMD_ATOMIC_H
#define MMD_ATOMIC_H

#include <stddef.h>
#include <stdio.h>

struct mmd_atomic_file {
    FILE *fp;
    char *buf;        /* fp's buffer, allocated at open (stdio's own lazy
                         one, failing, would make fp unbuffered silently) */
    int failed;       /* errno of a failed mmd_atomic_printf, or 0 */
    char tmp[4200];
    char path[4096];
};

/* Open a temporary for `path`.  Returns 0, or -1 with a message. */
int mmd_atomic_open(struct mmd_atomic_file *af, const char *path, char *err,
                size_t errlen);
/* fprintf into the file.  printf may allocate, and a failure it reports
 * only in its return value (out of memory, a format it cannot convert):
 * that is kept, and the commit then fails (ENOMEM: out of memory). */
void mmd_atomic_printf(struct mmd_atomic_file *af, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* Flush, fsync, close and rename into place.  Returns 0, or -1 with a
 * message (the temporary is removed).  A file inside the folder named by
 * mmd_atomic_defer_sync() is not fsynced here: its writeback is started,
 * and mmd_atomic_sync_tree() waits for it before the folder is switched
 * in. */
int mmd_atomic_commit(struct mmd_atomic_file *af, char *err, size_t errlen);

/* Files committed inside `dir` (an output folder being written aside,
 * outdir.h) from now on are made durable all at once by
 * mmd_atomic_sync_tree(dir), not one by one; NULL: none.  Set before the
 * threads that write there start. */
void mmd_atomic_defer_sync(const char *dir);

/* Every file and folder under `dir` on disk (fdatasync, fsync).  Returns
 * 0, or -1 with a message. */
int mmd_atomic_sync_tree(const char *dir, char *err, size_t errlen);
/* Give up: close and remove the temporary. */
void mmd_atomic_abort(struct mmd_atomic_file *af);

/* Write a whole string to `path` atomically. */
int mmd_atomic_write_string(const char *path, const char *text, char *err,
                        size_t errlen);

/* mkdir -p.  Returns 0, or -1 with a message. */
int mmd_make_dirs(const char *dir, char *err, size_t errlen);

#endif
