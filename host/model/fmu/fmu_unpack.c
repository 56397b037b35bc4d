/*
 * fmu_unpack.c -- unpack an untrusted FMU archive into the cache (see
 * fmu_unpack.h).
 *
 * The archive is read into memory once: the bytes hashed are the bytes
 * unpacked, whatever happens to the file meanwhile.  libzip reads it
 * (opened without ZIP_CHECKCONS, which refuses valid archives of common
 * tools); base/sha256 hashes it.  Names are checked by hand because no library
 * states the rules an FMU's names must follow here.
 */
/* nftw() and its FTW_* flags are X/Open. */
#define _XOPEN_SOURCE 700
#include "model/fmu/fmu_unpack.h"
#include "base/log.h"
#include "base/infile.h"
#include "base/sha256.h"

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zip.h>

/* The whole file, at most MMD_FMU_MAX_BYTES (an archive is never larger
 * than what it unpacks to, give or take its directory). */
static int read_all(const char *path, unsigned char **buf, size_t *len,
                    char *err, size_t errlen)
{
    char *text = mmd_infile_readat(AT_FDCWD, path, "the archive",
                                   (size_t)MMD_FMU_MAX_BYTES, len, err,
                                   errlen);

    *buf = (unsigned char *)text;
    return text ? 0 : -1;
}

/* mkdir that accepts an existing directory. */
static int make_dir(const char *path, char *err, size_t errlen)
{
    struct stat st;

    if (mkdir(path, 0700) == 0)
        return 0;
    if (errno == EEXIST && stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return 0;
    mmd_errf(err, errlen, "cannot create the cache folder %s: %s", path,
         strerror(errno));
    return -1;
}

int mmd_fmu_cache_dir(char *dir, size_t dirlen, char *err, size_t errlen)
{
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    char base[PATH_MAX];
    struct stat st;

    /* The XDG base-directory rules ignore a relative XDG_CACHE_HOME. */
    if (xdg && xdg[0] == '/')
        snprintf(base, sizeof base, "%s", xdg);
    else if (home && home[0] == '/')
        snprintf(base, sizeof base, "%s/.cache", home);
    else {
        mmd_errf(err, errlen, "no cache folder: neither XDG_CACHE_HOME nor HOME "
                          "is an absolute path");
        return -1;
    }
    if (make_dir(base, err, errlen) < 0)
        return -1;
    if ((size_t)snprintf(dir, dirlen, "%s/mmd", base) >= dirlen) {
        mmd_errf(err, errlen, "cache folder name too long");
        return -1;
    }
    if (make_dir(dir, err, errlen) < 0)
        return -1;
    strncat(dir, "/fmu", dirlen - strlen(dir) - 1);
    if (make_dir(dir, err, errlen) < 0)
        return -1;
    /* Only its owner may write where the host later dlopen()s code. */
    if (lstat(dir, &st) != 0 || !S_ISDIR(st.st_mode) ||
        st.st_uid != getuid() || (st.st_mode & 022)) {
        mmd_errf(err, errlen,
             "the cache folder %s is not a directory of this user, writable "
             "by nobody else: refused",
             dir);
        return -1;
    }
    return 0;
}

/* An entry name that stays inside the folder: relative, '/'-separated,
 * no empty, "." or ".." component, no backslash, no control character,
 * no drive letter.  Directories end in '/'. */
static const char *bad_name(const char *name)
{
    size_t n = strlen(name);

    if (n == 0)
        return "an empty name";
    if (name[0] == '/')
        return "an absolute path";
    if (strchr(name, '\\'))
        return "a backslash";
    if (((name[0] >= 'A' && name[0] <= 'Z') ||
         (name[0] >= 'a' && name[0] <= 'z')) && name[1] == ':')
        return "a drive letter";
    for (const char *p = name; *p; p++)
        if ((unsigned char)*p < 0x20 || *p == 0x7f)
            return "a control character";
    for (const char *p = name; *p;) {
        size_t len = strcspn(p, "/");
        if (len == 0 || (len == 1 && p[0] == '.'))
            return "an empty or '.' path component";
        if (len == 2 && p[0] == '.' && p[1] == '.')
            return "a '..' path component";
        p += len;
        if (*p == '/')
            p++;
    }
    return NULL;
}

/* Descend into (creating) directory `name` below dirfd; returns an fd or
 * -1.  O_NOFOLLOW: a component that is a symlink fails. */
static int enter_dir(int dirfd, const char *name)
{
    if (mkdirat(dirfd, name, 0700) != 0 && errno != EEXIST)
        return -1;
    return openat(dirfd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW |
                                   O_CLOEXEC);
}

/* Create the parent folders of `name` below root; returns the fd of the
 * innermost and points *leaf at the last component ("" for a folder). */
static int parent_dir(int root, char *name, char **leaf)
{
    int fd = dup(root);
    char *p = name;

    for (char *slash; fd >= 0 && (slash = strchr(p, '/'));) {
        int next;
        *slash = '\0';
        next = enter_dir(fd, p);
        *slash = '/';
        close(fd);
        fd = next;
        p = slash + 1;
    }
    *leaf = p;
    return fd;
}

static int write_all(int fd, const char *buf, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, buf, n);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        buf += w;
        n -= (size_t)w;
    }
    return 0;
}

/* One regular file entry: declared size `size`. */
static int extract_file(zip_t *za, zip_uint64_t i, const char *name,
                        zip_uint64_t size, int dirfd, const char *leaf,
                        char *err, size_t errlen)
{
    char buf[1 << 14];
    zip_file_t *zf = zip_fopen_index(za, i, 0);
    zip_uint64_t total = 0;
    int fd, rc = -1;

    if (!zf) {
        mmd_errf(err, errlen, "entry '%s': zip_fopen_index: %s", name,
             zip_strerror(za));
        return -1;
    }
    fd = openat(dirfd, leaf,
                O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd < 0) {
        if (errno == EEXIST)
            mmd_errf(err, errlen, "entry '%s' appears twice in the archive: "
                              "refused",
                 name);
        else
            mmd_errf(err, errlen, "entry '%s': openat: %s", name,
                 strerror(errno));
        zip_fclose(zf);
        return -1;
    }
    for (;;) {
        zip_int64_t n = zip_fread(zf, buf, sizeof buf);
        if (n < 0) {
            mmd_errf(err, errlen, "entry '%s': zip_fread: %s", name,
                 zip_file_strerror(zf));
            goto out;
        }
        if (n == 0)
            break;
        total += (zip_uint64_t)n;
        if (total > size) {
            mmd_errf(err, errlen,
                 "entry '%s' inflates beyond its declared size of %llu "
                 "bytes: refused",
                 name, (unsigned long long)size);
            goto out;
        }
        if (write_all(fd, buf, (size_t)n) < 0) {
            mmd_errf(err, errlen, "entry '%s': write: %s", name,
                 strerror(errno));
            goto out;
        }
    }
    rc = 0;
out:
    if (close(fd) != 0 && rc == 0) {
        mmd_errf(err, errlen, "entry '%s': close: %s", name, strerror(errno));
        rc = -1;
    }
    zip_fclose(zf);
    return rc;
}

/* Check every entry (names, kinds, count, sizes) before writing any. */
static int check_entries(zip_t *za, zip_int64_t n, char *err, size_t errlen)
{
    zip_uint64_t total = 0;

    if (n > MMD_FMU_MAX_ENTRIES) {
        mmd_errf(err, errlen, "%lld entries, more than the limit of %d: refused",
             (long long)n, MMD_FMU_MAX_ENTRIES);
        return -1;
    }
    for (zip_int64_t i = 0; i < n; i++) {
        const char *name = zip_get_name(za, (zip_uint64_t)i, ZIP_FL_ENC_RAW);
        const char *why;
        zip_uint8_t os;
        zip_uint32_t attr;
        zip_stat_t st;

        if (!name) {
            mmd_errf(err, errlen, "entry %lld: zip_get_name: %s", (long long)i,
                 zip_strerror(za));
            return -1;
        }
        if ((why = bad_name(name))) {
            mmd_errf(err, errlen, "entry '%s' has %s: refused", name, why);
            return -1;
        }
        if (zip_file_get_external_attributes(za, (zip_uint64_t)i, 0, &os,
                                              &attr) != 0) {
            mmd_errf(err, errlen, "entry '%s': zip_file_get_external_attributes: "
                              "%s",
                 name, zip_strerror(za));
            return -1;
        }
        if (os == ZIP_OPSYS_UNIX) {
            unsigned type = (attr >> 16) & S_IFMT;
            if (type == S_IFLNK) {
                mmd_errf(err, errlen, "entry '%s' is a symbolic link: refused",
                     name);
                return -1;
            }
            if (type != 0 && type != S_IFREG && type != S_IFDIR) {
                mmd_errf(err, errlen, "entry '%s' is a special file: refused",
                     name);
                return -1;
            }
        }
        if (zip_stat_index(za, (zip_uint64_t)i, 0, &st) != 0 ||
            !(st.valid & ZIP_STAT_SIZE)) {
            mmd_errf(err, errlen, "entry '%s': zip_stat_index: %s", name,
                 zip_strerror(za));
            return -1;
        }
        total += st.size;
        if (st.size > MMD_FMU_MAX_BYTES || total > MMD_FMU_MAX_BYTES) {
            mmd_errf(err, errlen,
                 "the archive unpacks to more than %llu bytes (a zip bomb?): "
                 "refused",
                 (unsigned long long)MMD_FMU_MAX_BYTES);
            return -1;
        }
    }
    return 0;
}

static int extract_all(zip_t *za, int root, char *err, size_t errlen)
{
    zip_int64_t n = zip_get_num_entries(za, 0);

    if (n < 0) {
        mmd_errf(err, errlen, "zip_get_num_entries: %s", zip_strerror(za));
        return -1;
    }
    if (check_entries(za, n, err, errlen) < 0)
        return -1;
    for (zip_int64_t i = 0; i < n; i++) {
        char name[PATH_MAX], *leaf;
        zip_stat_t st;
        int dirfd, rc = 0;

        zip_stat_index(za, (zip_uint64_t)i, 0, &st); /* checked above */
        if (snprintf(name, sizeof name, "%s",
                     zip_get_name(za, (zip_uint64_t)i, ZIP_FL_ENC_RAW)) >=
            (int)sizeof name) {
            mmd_errf(err, errlen, "entry %lld: name too long", (long long)i);
            return -1;
        }
        dirfd = parent_dir(root, name, &leaf);
        if (dirfd < 0) {
            mmd_errf(err, errlen, "entry '%s': cannot create its folder: %s",
                 name, strerror(errno));
            return -1;
        }
        if (*leaf)
            rc = extract_file(za, (zip_uint64_t)i, name, st.size, dirfd, leaf,
                              err, errlen);
        close(dirfd);
        if (rc < 0)
            return -1;
    }
    return 0;
}

static int remove_one(const char *path, const struct stat *st, int flag,
                      struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    remove(path);
    return 0;
}

/* A temporary folder that is given up: remove it and everything in it
 * (nftw with FTW_PHYS never follows a link). */
static void remove_tree(const char *dir)
{
    nftw(dir, remove_one, 16, FTW_DEPTH | FTW_PHYS);
}

int mmd_fmu_unpack(const char *fmu, char *dir, size_t dirlen, char *err,
                   size_t errlen)
{
    char cache[PATH_MAX], hex[MMD_SHA256_HEX], tmp[PATH_MAX];
    unsigned char *buf;
    size_t len;
    zip_error_t ze;
    zip_source_t *src;
    zip_t *za;
    struct stat st;
    int root, rc;

    if (read_all(fmu, &buf, &len, err, errlen) < 0)
        return -1;
    mmd_sha256_hex(buf, len, hex);
    if (mmd_fmu_cache_dir(cache, sizeof cache, err, errlen) < 0) {
        free(buf);
        return -1;
    }
    if ((size_t)snprintf(dir, dirlen, "%s/%s", cache, hex) >= dirlen ||
        (size_t)snprintf(tmp, sizeof tmp, "%s/.unpack-%s-XXXXXX", cache,
                         hex) >= sizeof tmp) {
        free(buf);
        mmd_errf(err, errlen, "cache folder name too long");
        return -1;
    }
    if (lstat(dir, &st) == 0 && S_ISDIR(st.st_mode)) {
        free(buf);
        return 0; /* unpacked before: folders appear only when complete */
    }

    zip_error_init(&ze);
    src = zip_source_buffer_create(buf, len, 0, &ze);
    za = src ? zip_open_from_source(src, ZIP_RDONLY, &ze) : NULL;
    if (!za) {
        if (zip_error_code_zip(&ze) == ZIP_ER_MEMORY)
            mmd_nomem_printf(err, errlen, "out of memory opening the archive");
        else
            mmd_errf(err, errlen, "not a zip archive (%s)",
                     zip_error_strerror(&ze));
        if (src)
            zip_source_free(src);
        zip_error_fini(&ze);
        free(buf);
        return -1;
    }
    zip_error_fini(&ze);
    if (!mkdtemp(tmp)) {
        mmd_errf(err, errlen, "mkdtemp %s: %s", tmp, strerror(errno));
        zip_discard(za);
        free(buf);
        return -1;
    }
    root = open(tmp, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (root < 0) {
        mmd_errf(err, errlen, "open %s: %s", tmp, strerror(errno));
        rc = -1;
    } else {
        rc = extract_all(za, root, err, errlen);
        close(root);
    }
    zip_discard(za);
    free(buf);
    if (rc == 0 && rename(tmp, dir) != 0) {
        /* Another process unpacked the same archive first: use its. */
        if (!((errno == EEXIST || errno == ENOTEMPTY) &&
              lstat(dir, &st) == 0 && S_ISDIR(st.st_mode))) {
            mmd_errf(err, errlen, "rename %s: %s", tmp, strerror(errno));
            rc = -1;
        }
    }
    if (rc < 0 || lstat(tmp, &st) == 0)
        remove_tree(tmp);
    return rc;
}
