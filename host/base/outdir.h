/*
 * outdir.h -- an output folder that always holds one complete run.
 *
 * A run writes its whole set of files into a folder of its own beside the
 * target (".NAME.mmd-new-PID", same parent, so the same filesystem), and
 * the set is switched in by one rename: Linux renameat2(RENAME_EXCHANGE)
 * swaps the new folder with the old one atomically, after which the old
 * one (now at the aside name) is deleted.  A reader that opens the folder
 * once and reads its files relative to that handle (openat) sees one run,
 * never a mix; a signal or a kill at any moment leaves the old set or the
 * new one, complete, at NAME.  Where RENAME_EXCHANGE is not supported the
 * old folder is first renamed away, so NAME is missing for a moment but
 * still never mixed.
 *
 * One run at a time per folder: begin takes an exclusive flock(2) on the
 * lock file ".NAME.mmd-lock" beside it, which the kernel releases when the
 * process ends however it ends; commit and abort delete the file while
 * they hold it (a run killed outright leaves it, and the next run into
 * NAME deletes it).  Under that lock every ".NAME.mmd-new-*"
 * and ".NAME.mmd-old-*" left by a run that died is deleted.  An existing
 * NAME is replaced only if it is empty or an mmd output (run.json, mmd.csv
 * or compare.csv in it), so -o never deletes a folder of someone else's.
 *
 * Nested outputs (a manoeuvre's DIR/mmd/, a multi-model scenario's
 * DIR/<model>/) are written inside the one aside folder and switch in with
 * it.  Inputs that live inside the folder being replaced (mmd plot DIR,
 * maneuver --mmd DIR/mmd, compare DIR/a DIR/b -o DIR) are carried over
 * into the new set with mmd_outdir_keep().
 */
#ifndef MMD_OUTDIR_H
#define MMD_OUTDIR_H

#include <stddef.h>

struct mmd_outdir {
    char path[4096];   /* the folder, as users name it (no trailing '/') */
    char aside[4096];  /* where this run writes: begin() made it        */
    char parent[4096]; /* the folder that holds both                    */
    char base[256];    /* path's last component                         */
    char lock[4400];   /* the lock file beside it                       */
    int lock_fd;       /* -1 when not held                              */
};

/* Lock `path`, clean up after dead runs, make the aside folder.  Returns
 * 0, or -1 with a message: *busy is set when another run holds the folder
 * (both are MMD_EXIT_IO for the commands). */
int mmd_outdir_begin(struct mmd_outdir *o, const char *path, int *busy,
                     char *err, size_t errlen);

/* Carry `input` (a file or folder inside o->path, as the user named it)
 * over into the new set at the same place.  Does nothing and returns 0 if
 * `input` is not inside o->path.  Returns -1 with a message on failure. */
int mmd_outdir_keep(struct mmd_outdir *o, const char *input, char *err,
                    size_t errlen);

/* Switch the aside folder in, delete the old set, release the lock.
 * Returns 0, or -1 with a message (the old set is still in place and the
 * aside folder is gone). */
int mmd_outdir_commit(struct mmd_outdir *o, char *err, size_t errlen);

/* Give up: delete the aside folder, keep the old set, release the lock.
 * Safe to call after commit or on a struct begin() failed on. */
void mmd_outdir_abort(struct mmd_outdir *o);

#endif
