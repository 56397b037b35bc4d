/*
 * atomic.c -- whole-or-nothing file output (see atomic.h).
 */
#define _GNU_SOURCE /* sync_file_range */
#include "base/atomic.h"

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/log.h"
#include "base/mem.h"

/* Each file's stdio buffer, bytes. */
#define MMD_ATOMIC_BUF (64 * 1024)

/* The folder whose files mmd_atomic_sync_tree() makes durable, "" none. */
static char deferred[4200];

void mmd_atomic_defer_sync(const char *dir)
{
    snprintf(deferred, sizeof deferred, "%s", dir ? dir : "");
}

static int is_deferred(const char *path)
{
    size_t n = strlen(deferred);

    return n > 0 && strncmp(path, deferred, n) == 0 && path[n] == '/';
}

/* The tree walk's error, for mmd_atomic_sync_tree. */
static char sync_err[4400];

static int sync_entry(const char *path, const struct stat *st, int flag,
                      struct FTW *ftw)
{
    int fd, bad;

    (void)st;
    (void)ftw;
    if (flag != FTW_F && flag != FTW_DP)
        return 0;
    fd = open(path, O_RDONLY | O_CLOEXEC | (flag == FTW_DP ? O_DIRECTORY : 0));
    if (fd < 0) {
        snprintf(sync_err, sizeof sync_err, "cannot open %s: %s", path,
                 strerror(errno));
        return -1;
    }
    bad = (flag == FTW_DP ? fsync(fd) : fdatasync(fd)) != 0;
    if (bad)
        snprintf(sync_err, sizeof sync_err, "error writing %s: %s", path,
                 strerror(errno));
    close(fd);
    return bad ? -1 : 0;
}

int mmd_atomic_sync_tree(const char *dir, char *err, size_t errlen)
{
    sync_err[0] = '\0';
    errno = 0;
    if (nftw(dir, sync_entry, 16, FTW_DEPTH | FTW_PHYS) != 0) {
        /* the walk allocates (opendir): out of memory is told as such */
        if (errno == ENOMEM)
            mmd_nomem_printf(err, errlen, "out of memory making %s durable",
                             dir);
        else if (sync_err[0])
            snprintf(err, errlen, "%s", sync_err);
        else
            snprintf(err, errlen, "%s: %s", dir, strerror(errno));
        return -1;
    }
    return 0;
}

int mmd_atomic_open(struct mmd_atomic_file *af, const char *path, char *err,
                size_t errlen)
{
    int fd;

    if (strlen(path) >= sizeof af->path) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    strcpy(af->path, path);
    af->failed = 0;
    snprintf(af->tmp, sizeof af->tmp, "%s.tmp.XXXXXX", path);
    fd = mkstemp(af->tmp);
    if (fd < 0) {
        if (errno == ENOMEM)
            mmd_nomem_mark();
        snprintf(err, errlen, "cannot create %s: %s", af->tmp,
                 strerror(errno));
        return -1;
    }
    fchmod(fd, 0644);
    af->fp = fdopen(fd, "w");
    af->buf = af->fp ? mmd_xmalloc(MMD_ATOMIC_BUF) : NULL;
    if (!af->fp || !af->buf ||
        setvbuf(af->fp, af->buf, _IOFBF, MMD_ATOMIC_BUF) != 0) {
        if (!af->fp || !af->buf) {
            errno = ENOMEM;
            mmd_nomem_mark();
        }
        snprintf(err, errlen, "cannot open %s: %s", af->tmp, strerror(errno));
        if (af->fp)
            fclose(af->fp);
        else
            close(fd);
        af->fp = NULL;
        free(af->buf);
        af->buf = NULL;
        unlink(af->tmp);
        return -1;
    }
    return 0;
}

void mmd_atomic_printf(struct mmd_atomic_file *af, const char *fmt, ...)
{
    va_list ap;
    int n;

    errno = 0;
    va_start(ap, fmt);
    n = vfprintf(af->fp, fmt, ap);
    va_end(ap);
    if (n < 0 && !af->failed)
        af->failed = errno ? errno : EIO;
}

int mmd_atomic_commit(struct mmd_atomic_file *af, char *err, size_t errlen)
{
    int bad = ferror(af->fp);

    bad |= fflush(af->fp) != 0;
    /* inside a folder written aside: the writeback starts now, and the
     * folder waits for it once before it is switched in */
    if (is_deferred(af->path))
        sync_file_range(fileno(af->fp), 0, 0, SYNC_FILE_RANGE_WRITE);
    else
        bad |= fsync(fileno(af->fp)) != 0;
    bad |= fclose(af->fp) != 0;
    af->fp = NULL;
    free(af->buf);
    af->buf = NULL;
    if (af->failed) {
        if (af->failed == ENOMEM)
            mmd_nomem_printf(err, errlen, "out of memory writing %s",
                             af->path);
        else
            snprintf(err, errlen, "error writing %s: %s", af->path,
                     strerror(af->failed));
        unlink(af->tmp);
        return -1;
    }
    if (bad) {
        snprintf(err, errlen, "error writing %s: %s", af->path,
                 strerror(errno));
        unlink(af->tmp);
        return -1;
    }
    if (rename(af->tmp, af->path) != 0) {
        snprintf(err, errlen, "cannot rename %s to %s: %s", af->tmp,
                 af->path, strerror(errno));
        unlink(af->tmp);
        return -1;
    }
    return 0;
}

void mmd_atomic_abort(struct mmd_atomic_file *af)
{
    if (af->fp)
        fclose(af->fp);
    af->fp = NULL;
    free(af->buf);
    af->buf = NULL;
    unlink(af->tmp);
}

int mmd_atomic_write_string(const char *path, const char *text, char *err,
                        size_t errlen)
{
    struct mmd_atomic_file af;

    if (mmd_atomic_open(&af, path, err, errlen) < 0)
        return -1;
    fputs(text, af.fp);
    return mmd_atomic_commit(&af, err, errlen);
}

int mmd_make_dirs(const char *dir, char *err, size_t errlen)
{
    char buf[4096];
    size_t n = strlen(dir);

    if (n == 0 || n >= sizeof buf) {
        snprintf(err, errlen, "bad directory name '%s'", dir);
        return -1;
    }
    strcpy(buf, dir);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char c = buf[i];
            buf[i] = '\0';
            if (mkdir(buf, 0755) != 0 && errno != EEXIST) {
                snprintf(err, errlen, "cannot create directory %s: %s", buf,
                         strerror(errno));
                return -1;
            }
            buf[i] = c;
        }
    }
    return 0;
}
