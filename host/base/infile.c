/*
 * infile.c -- regular, bounded input files (see infile.h).
 */
#include "base/log.h"
#include "base/infile.h"
#include "base/mem.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *kind_of(mode_t m)
{
    return S_ISDIR(m)    ? "a directory"
           : S_ISCHR(m)  ? "a character device"
           : S_ISBLK(m)  ? "a block device"
           : S_ISFIFO(m) ? "a FIFO"
           : S_ISSOCK(m) ? "a socket"
                         : "something other";
}

/* The descriptor is opened without blocking, so a FIFO with no writer
 * (where a plain open() waits for one, and SIGTERM's SA_RESTART would
 * restart the wait) or a device returns at once, and is then refused on
 * what fstat() says of that very descriptor: no window in which the path
 * could be swapped between the check and the read. */
int mmd_infile_fd(int dirfd, const char *name, const char *path,
                  size_t max_bytes, size_t *size, char *err, size_t errlen)
{
    int fd = openat(dirfd, name, O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    struct stat st;

    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (fstat(fd, &st) != 0) {
        snprintf(err, errlen, "%s: fstat: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: is %s, not a regular file", path,
                 kind_of(st.st_mode));
        close(fd);
        return -1;
    }
    if ((unsigned long long)st.st_size > max_bytes) {
        snprintf(err, errlen, "%s: %lld bytes, more than the %zu this kind "
                 "of file may have", path, (long long)st.st_size, max_bytes);
        close(fd);
        return -1;
    }
    /* A regular file never blocks; reads go on as with a plain open(). */
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    if (size)
        *size = (size_t)st.st_size;
    return fd;
}

FILE *mmd_infile_openat(int dirfd, const char *name, const char *path,
                        size_t max_bytes, size_t *size, char *err,
                        size_t errlen)
{
    int fd = mmd_infile_fd(dirfd, name, path, max_bytes, size, err, errlen);
    FILE *fp;

    if (fd < 0)
        return NULL;
    if (!(fp = fdopen(fd, "rb"))) {
        /* fdopen's only failure here is its buffer's allocation */
        if (errno == ENOMEM)
            mmd_nomem_printf(err, errlen, "%s: out of memory opening it",
                             path);
        else
            snprintf(err, errlen, "%s: cannot open: %s", path,
                     strerror(errno));
        close(fd);
    }
    return fp;
}

FILE *mmd_infile_open(const char *path, size_t max_bytes, size_t *size,
                      char *err, size_t errlen)
{
    return mmd_infile_openat(AT_FDCWD, path, path, max_bytes, size, err,
                             errlen);
}

char *mmd_infile_readat(int dirfd, const char *name, const char *path,
                        size_t max_bytes, size_t *len, char *err,
                        size_t errlen)
{
    size_t size, n;
    FILE *fp = mmd_infile_openat(dirfd, name, path, max_bytes, &size, err,
                                 errlen);
    char *buf;

    if (!fp)
        return NULL;
    buf = mmd_xmalloc(size + 2);
    if (!buf) {
        mmd_nomem_printf(err, errlen, "%s: out of memory", path);
        fclose(fp);
        return NULL;
    }
    /* One byte more than the size said: a file that grew is refused. */
    n = fread(buf, 1, size + 1, fp);
    if (ferror(fp) || n > size) {
        snprintf(err, errlen, "%s: %s", path,
                 ferror(fp) ? "read error" : "changed while being read");
        free(buf);
        fclose(fp);
        return NULL;
    }
    fclose(fp);
    buf[n] = '\0';
    if (len)
        *len = n;
    return buf;
}

char *mmd_infile_read(const char *path, size_t max_bytes, size_t *len,
                      char *err, size_t errlen)
{
    return mmd_infile_readat(AT_FDCWD, path, path, max_bytes, len, err,
                             errlen);
}
