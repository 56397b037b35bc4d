/*
 * outdir.c -- whole-folder output: written aside, switched in by one
 * rename, one run at a time (see outdir.h).
 */
#define _GNU_SOURCE /* renameat2, RENAME_EXCHANGE (glibc >= 2.28) */
#include "base/outdir.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/atomic.h"
#include "base/num.h"

#define NEW_TAG ".mmd-new-"
#define OLD_TAG ".mmd-old-"
#define LOCK_TAG ".mmd-lock"

static int remove_entry(const char *path, const struct stat *st, int flag,
                        struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path) == 0 || errno == ENOENT ? 0 : -1;
}

/* rm -rf, without following links; quiet: what it leaves, the next run
 * under the lock removes. */
static void remove_tree(const char *path)
{
    nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

/* Split path into parent and base; refuse what cannot be replaced whole. */
static int split_path(struct mmd_outdir *o, const char *path, char *err,
                      size_t errlen)
{
    size_t n = strlen(path);
    const char *slash;

    while (n > 1 && path[n - 1] == '/')
        n--;
    if (n == 0 || n >= sizeof o->path) {
        snprintf(err, errlen, "output folder '%s': bad name", path);
        return -1;
    }
    memcpy(o->path, path, n);
    o->path[n] = '\0';
    slash = strrchr(o->path, '/');
    if (strlen(slash ? slash + 1 : o->path) > 200) {
        snprintf(err, errlen, "output folder '%s': name longer than 200 "
                 "characters", path);
        return -1;
    }
    memcpy(o->base, slash ? slash + 1 : o->path,
           strlen(slash ? slash + 1 : o->path) + 1);
    if (slash == o->path)
        snprintf(o->parent, sizeof o->parent, "/");
    else if (slash)
        snprintf(o->parent, sizeof o->parent, "%.*s", (int)(slash - o->path),
                 o->path);
    else
        snprintf(o->parent, sizeof o->parent, ".");
    if (!o->base[0] || strcmp(o->base, ".") == 0 ||
        strcmp(o->base, "..") == 0) {
        snprintf(err, errlen, "output folder '%s': name a folder of its own "
                 "(the whole folder is replaced by each run)", path);
        return -1;
    }
    return 0;
}

/* The other run's pid, as it wrote it into the lock file, or 0. */
static long lock_owner(int fd)
{
    char buf[32] = "";
    ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
    long pid;

    if (n <= 0)
        return 0;
    buf[n] = '\0';
    buf[strcspn(buf, "\n")] = '\0'; /* "%ld\n" as the lock's owner wrote it */
    return mmd_num_parse_long(buf, 1, LONG_MAX, &pid) == 0 ? pid : 0;
}

/* An existing output folder may be replaced if it is empty or holds what
 * an mmd command writes. */
static int replaceable(const char *path)
{
    DIR *d = opendir(path);
    struct dirent *e;
    int empty = 1, ours = 0;

    if (!d)
        return 0;
    while ((e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        empty = 0;
        ours |= strcmp(e->d_name, "run.json") == 0 ||
                strcmp(e->d_name, "mmd.csv") == 0 ||
                strcmp(e->d_name, "compare.csv") == 0 ||
                strcmp(e->d_name, "optimum.json") == 0;
    }
    closedir(d);
    return empty || ours;
}

/* Delete the aside folders of runs that died: under the lock, every
 * ".BASE.mmd-new-*" and ".BASE.mmd-old-*" is one. */
static void clean_stale(const struct mmd_outdir *o)
{
    char prefix[300], path[4400];
    DIR *d = opendir(o->parent);
    struct dirent *e;
    size_t np;

    if (!d)
        return;
    np = (size_t)snprintf(prefix, sizeof prefix, ".%s", o->base);
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, prefix, np) != 0 ||
            (strncmp(e->d_name + np, NEW_TAG, strlen(NEW_TAG)) != 0 &&
             strncmp(e->d_name + np, OLD_TAG, strlen(OLD_TAG)) != 0))
            continue;
        snprintf(path, sizeof path, "%s/%s", o->parent, e->d_name);
        remove_tree(path);
    }
    closedir(d);
}

int mmd_outdir_begin(struct mmd_outdir *o, const char *path, int *busy,
                     char *err, size_t errlen)
{
    char lock[4400], pid[32];
    struct stat st;
    int n;

    memset(o, 0, sizeof *o);
    o->lock_fd = -1;
    *busy = 0;
    if (split_path(o, path, err, errlen) < 0)
        return -1;
    if (strcmp(o->parent, ".") != 0 && strcmp(o->parent, "/") != 0 &&
        mmd_make_dirs(o->parent, err, errlen) < 0)
        return -1;
    if ((size_t)snprintf(o->lock, sizeof o->lock, "%s/.%s" LOCK_TAG,
                         o->parent, o->base) >= sizeof o->lock) {
        snprintf(err, errlen, "%s: path too long", o->path);
        return -1;
    }
    /* The lock file is removed when the run ends (abort), while it is
     * held: a run that opened it before that and gets the lock after
     * finds that the path no longer names the file it holds, and opens
     * the path again. */
    for (int tries = 0;; tries++) {
        struct stat held, named;

        o->lock_fd = open(o->lock, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (o->lock_fd < 0) {
            snprintf(err, errlen, "cannot create the lock file %s: %s",
                     o->lock, strerror(errno));
            return -1;
        }
        if (flock(o->lock_fd, LOCK_EX | LOCK_NB) != 0) {
            int e = errno;
            long other = e == EWOULDBLOCK ? lock_owner(o->lock_fd) : 0;
            if (e == EWOULDBLOCK) {
                *busy = 1;
                snprintf(err, errlen, "%s is being written by another mmd "
                         "run (pid %ld): not writing into it at the same time",
                         o->path, other);
            } else {
                snprintf(err, errlen, "flock %s: %s", o->lock, strerror(e));
            }
            close(o->lock_fd);
            o->lock_fd = -1;
            return -1;
        }
        if (fstat(o->lock_fd, &held) == 0 && stat(o->lock, &named) == 0 &&
            held.st_dev == named.st_dev && held.st_ino == named.st_ino)
            break;
        close(o->lock_fd);
        o->lock_fd = -1;
        if (tries >= 100) {
            snprintf(err, errlen, "the lock file %s keeps being replaced",
                     o->lock);
            return -1;
        }
    }
    n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(o->lock_fd, 0) != 0 || pwrite(o->lock_fd, pid, (size_t)n, 0) != n) {
        snprintf(err, errlen, "cannot write the lock file %s: %s", o->lock,
                 strerror(errno));
        mmd_outdir_abort(o);
        return -1;
    }
    if (lstat(o->path, &st) == 0) {
        if (!S_ISDIR(st.st_mode)) {
            snprintf(err, errlen, "%s exists and is not a folder", o->path);
            mmd_outdir_abort(o);
            return -1;
        }
        if (!replaceable(o->path)) {
            snprintf(err, errlen, "%s is a folder with files that no mmd run "
                     "wrote (no run.json, mmd.csv, compare.csv or optimum.json): not "
                     "replacing it; choose another -o", o->path);
            mmd_outdir_abort(o);
            return -1;
        }
    }
    clean_stale(o);
    if ((size_t)snprintf(lock, sizeof lock, "%s/.%s" NEW_TAG "%ld", o->parent,
                         o->base, (long)getpid()) >= sizeof o->aside - 64) {
        snprintf(err, errlen, "%s: path too long", o->path);
        mmd_outdir_abort(o);
        return -1;
    }
    memcpy(o->aside, lock, strlen(lock) + 1);
    if (mkdir(o->aside, 0755) != 0) {
        snprintf(err, errlen, "cannot create %s: %s", o->aside,
                 strerror(errno));
        o->aside[0] = '\0';
        mmd_outdir_abort(o);
        return -1;
    }
    mmd_atomic_defer_sync(o->aside);
    return 0;
}

/* Copy a file whose hard link the filesystem refused. */
static int copy_file(const char *src, const char *dst, char *err,
                     size_t errlen)
{
    char buf[65536];
    int in = open(src, O_RDONLY | O_CLOEXEC), out = -1, bad = 0;
    ssize_t n;

    if (in >= 0)
        out = open(dst, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (in < 0 || out < 0) {
        snprintf(err, errlen, "cannot copy %s to %s: %s", src, dst,
                 strerror(errno));
        if (in >= 0)
            close(in);
        return -1;
    }
    while ((n = read(in, buf, sizeof buf)) > 0)
        if (write(out, buf, (size_t)n) != n) {
            bad = 1;
            break;
        }
    bad |= n < 0;
    bad |= close(out) != 0; /* on disk with the folder (sync_tree) */
    close(in);
    if (bad) {
        snprintf(err, errlen, "cannot copy %s to %s: %s", src, dst,
                 strerror(errno));
        return -1;
    }
    return 0;
}

/* Hard-link the tree at src to dst (files are never written in place,
 * only replaced by rename, so the old set keeps its own). */
static int link_tree(const char *src, const char *dst, char *err,
                     size_t errlen)
{
    struct stat st;
    DIR *d;
    struct dirent *e;
    int rc = 0;

    if (lstat(src, &st) != 0) {
        snprintf(err, errlen, "%s: %s", src, strerror(errno));
        return -1;
    }
    if (S_ISREG(st.st_mode)) {
        if (link(src, dst) == 0)
            return 0;
        if (errno == EEXIST)
            return 0;
        return copy_file(src, dst, err, errlen);
    }
    if (!S_ISDIR(st.st_mode))
        return 0; /* no output of ours is anything else */
    if (mkdir(dst, 0755) != 0 && errno != EEXIST) {
        snprintf(err, errlen, "cannot create %s: %s", dst, strerror(errno));
        return -1;
    }
    if (!(d = opendir(src))) {
        snprintf(err, errlen, "%s: %s", src, strerror(errno));
        return -1;
    }
    while (rc == 0 && (e = readdir(d))) {
        char s[PATH_MAX], t[PATH_MAX + 300];
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        snprintf(s, sizeof s, "%s/%s", src, e->d_name);
        snprintf(t, sizeof t, "%s/%s", dst, e->d_name);
        rc = link_tree(s, t, err, errlen);
    }
    closedir(d);
    return rc;
}

int mmd_outdir_keep(struct mmd_outdir *o, const char *input, char *err,
                    size_t errlen)
{
    char in[PATH_MAX], out[PATH_MAX], dst[PATH_MAX + 4300];
    size_t n;

    if (!realpath(input, in) || !realpath(o->path, out))
        return 0; /* not there: nothing to carry over */
    n = strlen(out);
    if (strcmp(in, out) == 0)
        return link_tree(in, o->aside, err, errlen);
    if (strncmp(in, out, n) != 0 || in[n] != '/')
        return 0;
    snprintf(dst, sizeof dst, "%s%s", o->aside, in + n);
    /* The folders between: inputs sit at most a few levels down. */
    for (char *p = dst + strlen(o->aside) + 1; (p = strchr(p, '/')); p++) {
        *p = '\0';
        if (mkdir(dst, 0755) != 0 && errno != EEXIST) {
            snprintf(err, errlen, "cannot create %s: %s", dst, strerror(errno));
            return -1;
        }
        *p = '/';
    }
    return link_tree(in, dst, err, errlen);
}

int mmd_outdir_commit(struct mmd_outdir *o, char *err, size_t errlen)
{
    struct stat st;
    char old[4400];

    /* On disk before it is switched in: after a system crash NAME holds
     * the old set or the new one, complete.  The switch itself need not
     * reach the disk: without it NAME holds the old set. */
    if (mmd_atomic_sync_tree(o->aside, err, errlen) < 0) {
        mmd_outdir_abort(o);
        return -1;
    }
    if (lstat(o->path, &st) != 0) {
        if (rename(o->aside, o->path) != 0) {
            snprintf(err, errlen, "cannot rename %s to %s: %s", o->aside,
                     o->path, strerror(errno));
            mmd_outdir_abort(o);
            return -1;
        }
    } else if (renameat2(AT_FDCWD, o->aside, AT_FDCWD, o->path,
                         RENAME_EXCHANGE) != 0) {
        if (errno != EINVAL && errno != ENOSYS) {
            snprintf(err, errlen, "cannot switch %s in for %s: %s", o->aside,
                     o->path, strerror(errno));
            mmd_outdir_abort(o);
            return -1;
        }
        /* No atomic exchange on this filesystem: the old set out of the
         * way first, so the folder is briefly absent but never mixed. */
        snprintf(old, sizeof old, "%s/.%s" OLD_TAG "%ld", o->parent, o->base,
                 (long)getpid());
        if (rename(o->path, old) != 0) {
            snprintf(err, errlen, "cannot rename %s to %s: %s", o->path, old,
                     strerror(errno));
            mmd_outdir_abort(o);
            return -1;
        }
        if (rename(o->aside, o->path) != 0) {
            snprintf(err, errlen, "cannot rename %s to %s: %s", o->aside,
                     o->path, strerror(errno));
            rename(old, o->path);
            mmd_outdir_abort(o);
            return -1;
        }
        memcpy(o->aside, old, strlen(old) + 1); /* as long as the new */
    }
    /* The old set, now at the aside name (or the old name). */
    mmd_outdir_abort(o);
    return 0;
}

void mmd_outdir_abort(struct mmd_outdir *o)
{
    struct stat st;

    if (o->aside[0] && lstat(o->aside, &st) == 0)
        remove_tree(o->aside);
    o->aside[0] = '\0';
    mmd_atomic_defer_sync(NULL);
    if (o->lock_fd >= 0) {
        unlink(o->lock); /* still held: nobody else has it */
        close(o->lock_fd);
    }
    o->lock_fd = -1;
}
