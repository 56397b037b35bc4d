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
#include "model/fmu/fmu_unpack.h"
#include "model/fmu/fmu_libs.h"
#include "base/log.h"
#include "base/infile.h"
#include "base/sha256.h"
#include "base/mem.h"

#include <errno.h>
#include <fcntl.h>
#include <dirent.h>
#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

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

#define MMD_STR_(x) #x
#define MMD_STR(x) MMD_STR_(x)

/* An entry name that stays inside the folder: relative, '/'-separated,
 * no empty, "." or ".." component, no backslash, no control character,
 * no drive letter.  Directories end in '/'. */
static const char *bad_name(const char *name)
{
    size_t n = strlen(name);

    size_t depth = 0;

    if (n == 0)
        return "an empty name";
    if (n > MMD_FMU_MAX_NAME)
        return "a name longer than " MMD_STR(MMD_FMU_MAX_NAME) " bytes";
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
        if (++depth > MMD_FMU_MAX_DEPTH)
            return "more than " MMD_STR(MMD_FMU_MAX_DEPTH) " path components";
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
    zip_file_t *zf = mmd_fmu_lib.zip_fopen_index(za, i, 0);
    zip_uint64_t total = 0;
    int fd, rc = -1;

    if (!zf) {
        mmd_errf(err, errlen, "entry '%s': zip_fopen_index: %s", name,
             mmd_fmu_lib.zip_strerror(za));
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
        mmd_fmu_lib.zip_fclose(zf);
        return -1;
    }
    for (;;) {
        zip_int64_t n = mmd_fmu_lib.zip_fread(zf, buf, sizeof buf);
        if (n < 0) {
            mmd_errf(err, errlen, "entry '%s': zip_fread: %s", name,
                 mmd_fmu_lib.zip_file_strerror(zf));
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
    mmd_fmu_lib.zip_fclose(zf);
    return rc;
}

/* The files and folders an archive unpacks to, the folders its names
 * imply counted once each: a set of the folders' names (their FNV-1a
 * hashes; a collision could only undercount by one), kept below
 * MMD_FMU_MAX_ENTRIES members. */
#define TREE_SLOTS 32768 /* a power of two above 2 * MMD_FMU_MAX_ENTRIES */

struct tree_count {
    uint64_t *slot;
    size_t n; /* files and distinct folders so far */
};

/* Count the folder name[0..len) once; 0, or -1 past the cap. */
static int count_dir(struct tree_count *t, const char *name, size_t len)
{
    uint64_t h = 1469598103934665603ull;
    size_t i;

    for (size_t k = 0; k < len; k++)
        h = (h ^ (unsigned char)name[k]) * 1099511628211ull;
    h += !h;
    for (i = (size_t)h & (TREE_SLOTS - 1); t->slot[i] && t->slot[i] != h;
         i = (i + 1) & (TREE_SLOTS - 1))
        ;
    if (t->slot[i])
        return 0;
    t->slot[i] = h;
    return ++t->n > MMD_FMU_MAX_ENTRIES ? -1 : 0;
}

/* Count an entry: its folders (every prefix ending in '/'), and itself
 * if it is a file. */
static int count_entry(struct tree_count *t, const char *name)
{
    size_t len = strlen(name);

    for (size_t k = 0; k < len; k++)
        if (name[k] == '/' && count_dir(t, name, k) < 0)
            return -1;
    if (len && name[len - 1] != '/' && ++t->n > MMD_FMU_MAX_ENTRIES)
        return -1;
    return 0;
}

static int check_each(zip_t *za, zip_int64_t n, struct tree_count *tree,
                      char *err, size_t errlen);

/* Check every entry (names, kinds, count, sizes) before writing any. */
static int check_entries(zip_t *za, zip_int64_t n, char *err, size_t errlen)
{
    struct tree_count tree = {0};
    int rc;

    if (n > MMD_FMU_MAX_ENTRIES) {
        mmd_errf(err, errlen, "%lld entries, more than the limit of %d: refused",
             (long long)n, MMD_FMU_MAX_ENTRIES);
        return -1;
    }
    tree.slot = mmd_xcalloc(TREE_SLOTS, sizeof *tree.slot);
    if (!tree.slot) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    rc = check_each(za, n, &tree, err, errlen);
    free(tree.slot);
    return rc;
}

static int check_each(zip_t *za, zip_int64_t n, struct tree_count *tree,
                      char *err, size_t errlen)
{
    zip_uint64_t total = 0;

    for (zip_int64_t i = 0; i < n; i++) {
        const char *name = mmd_fmu_lib.zip_get_name(za, (zip_uint64_t)i, ZIP_FL_ENC_RAW);
        const char *why;
        zip_uint8_t os;
        zip_uint32_t attr;
        zip_stat_t st;

        if (!name) {
            mmd_errf(err, errlen, "entry %lld: zip_get_name: %s", (long long)i,
                 mmd_fmu_lib.zip_strerror(za));
            return -1;
        }
        if ((why = bad_name(name))) {
            mmd_errf(err, errlen, "entry '%.200s%s' has %s: refused", name,
                     strlen(name) > 200 ? "..." : "", why);
            return -1;
        }
        if (count_entry(tree, name) < 0) {
            mmd_errf(err, errlen, "the archive unpacks to more than %d files "
                                  "and folders (the folders its names imply "
                                  "count): refused",
                     MMD_FMU_MAX_ENTRIES);
            return -1;
        }
        if (mmd_fmu_lib.zip_file_get_external_attributes(za, (zip_uint64_t)i, 0, &os,
                                              &attr) != 0) {
            mmd_errf(err, errlen, "entry '%s': zip_file_get_external_attributes: "
                              "%s",
                 name, mmd_fmu_lib.zip_strerror(za));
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
        if (mmd_fmu_lib.zip_stat_index(za, (zip_uint64_t)i, 0, &st) != 0 ||
            !(st.valid & ZIP_STAT_SIZE)) {
            mmd_errf(err, errlen, "entry '%s': zip_stat_index: %s", name,
                 mmd_fmu_lib.zip_strerror(za));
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
    zip_int64_t n = mmd_fmu_lib.zip_get_num_entries(za, 0);

    if (n < 0) {
        mmd_errf(err, errlen, "zip_get_num_entries: %s",
                 mmd_fmu_lib.zip_strerror(za));
        return -1;
    }
    if (check_entries(za, n, err, errlen) < 0)
        return -1;
    for (zip_int64_t i = 0; i < n; i++) {
        char name[PATH_MAX], *leaf;
        zip_stat_t st;
        int dirfd, rc = 0;

        mmd_fmu_lib.zip_stat_index(za, (zip_uint64_t)i, 0, &st); /* checked above */
        if (snprintf(name, sizeof name, "%s",
                     mmd_fmu_lib.zip_get_name(za, (zip_uint64_t)i, ZIP_FL_ENC_RAW)) >=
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

/* The name in folder `parent` of the folder open as `fd`, into name. */
static int name_in(int parent, int fd, char *name, size_t len)
{
    struct stat want, st;
    struct dirent *e;
    DIR *d;
    int found = -1, pfd = dup(parent);

    if (pfd < 0 || fstat(fd, &want) != 0 || !(d = fdopendir(pfd))) {
        if (pfd >= 0)
            close(pfd);
        return -1;
    }
    rewinddir(d); /* the offset is shared with `parent` */
    while (found < 0 && (e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") &&
            fstatat(parent, e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 &&
            st.st_ino == want.st_ino && st.st_dev == want.st_dev &&
            strlen(e->d_name) < len) {
            strcpy(name, e->d_name);
            found = 0;
        }
    closedir(d);
    return found;
}

/* Remove what folder `fd` holds and, on the way back up, the folders
 * themselves, up to and not including `top`: descending into one folder
 * at a time and back through "..", with two descriptors open whatever the
 * depth and no path ever formed, so no depth or name length stops it
 * (nftw stops at PATH_MAX).  Links are removed, never followed.  Closes
 * fd. */
static void empty_tree(int fd, const struct stat *top)
{
    char name[NAME_MAX + 1];

    while (fd >= 0) {
        struct dirent *e;
        struct stat st;
        int sub = -1, dfd = dup(fd);
        DIR *d = dfd >= 0 ? fdopendir(dfd) : NULL;

        if (!d) {
            if (dfd >= 0)
                close(dfd);
            break;
        }
        rewinddir(d); /* the offset is shared with fd's earlier reads */
        while (sub < 0 && (e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                continue;
            if (fstatat(fd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 &&
                S_ISDIR(st.st_mode)) {
                if (unlinkat(fd, e->d_name, AT_REMOVEDIR) != 0)
                    sub = openat(fd, e->d_name, O_RDONLY | O_DIRECTORY |
                                                    O_NOFOLLOW | O_CLOEXEC);
            } else {
                unlinkat(fd, e->d_name, 0);
            }
        }
        closedir(d);
        if (sub >= 0) { /* down into a folder that is not empty */
            close(fd);
            fd = sub;
            continue;
        }
        /* empty: up, removing it, unless it is the top */
        if (fstat(fd, &st) != 0 ||
            (st.st_ino == top->st_ino && st.st_dev == top->st_dev))
            break;
        sub = openat(fd, "..", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (sub < 0 || name_in(sub, fd, name, sizeof name) < 0 ||
            unlinkat(sub, name, AT_REMOVEDIR) != 0) {
            if (sub >= 0)
                close(sub);
            break;
        }
        close(fd);
        fd = sub;
    }
    if (fd >= 0)
        close(fd);
}

/* Remove folder `name` of folder `at` and everything in it. */
static void remove_tree_at(int at, const char *name)
{
    int fd = openat(at, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW |
                                  O_CLOEXEC);
    struct stat top;

    if (fd < 0)
        return;
    if (fstat(fd, &top) == 0)
        empty_tree(fd, &top);
    else
        close(fd);
    unlinkat(at, name, AT_REMOVEDIR);
}

/* A temporary folder that is given up: remove it and everything in it. */
static void remove_tree(const char *dir)
{
    remove_tree_at(AT_FDCWD, dir);
}

/* The cache's lock: every unpack holds it shared while its temporary
 * folder exists; one that gets it exclusive knows no unpack is under way,
 * so every .unpack-* folder is left by a process that died (killed by a
 * load timeout, say) and is removed.  Returns the lock's descriptor (held
 * shared), or -1 if it cannot be opened (unpacking goes on unlocked, and
 * nothing is swept). */
static int lock_and_sweep(const char *cache)
{
    char path[PATH_MAX];
    int fd, cfd;

    if ((size_t)snprintf(path, sizeof path, "%s/.unpack.lock", cache) >=
        sizeof path)
        return -1;
    fd = open(path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd < 0)
        return -1;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0 &&
        (cfd = open(cache, O_RDONLY | O_DIRECTORY | O_NOFOLLOW |
                               O_CLOEXEC)) >= 0) {
        int dfd = dup(cfd);
        DIR *d = dfd >= 0 ? fdopendir(dfd) : NULL;
        struct dirent *e;
        if (!d && dfd >= 0)
            close(dfd);
        while (d && (e = readdir(d)))
            if (strncmp(e->d_name, ".unpack-", 8) == 0)
                remove_tree_at(cfd, e->d_name);
        if (d)
            closedir(d);
        close(cfd);
    }
    while (flock(fd, LOCK_SH) != 0 && errno == EINTR)
        ;
    return fd;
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
    int root, rc, lock;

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
    if (mmd_fmu_libs_load(err, errlen) < 0) {
        free(buf);
        return -1;
    }
    mmd_fmu_lib.zip_error_init(&ze);
    src = mmd_fmu_lib.zip_source_buffer_create(buf, len, 0, &ze);
    za = src ? mmd_fmu_lib.zip_open_from_source(src, ZIP_RDONLY, &ze) : NULL;
    if (!za) {
        if (mmd_fmu_lib.zip_error_code_zip(&ze) == ZIP_ER_MEMORY)
            mmd_nomem_printf(err, errlen, "out of memory opening the archive");
        else
            mmd_errf(err, errlen, "not a zip archive (%s)",
                     mmd_fmu_lib.zip_error_strerror(&ze));
        if (src)
            mmd_fmu_lib.zip_source_free(src);
        mmd_fmu_lib.zip_error_fini(&ze);
        free(buf);
        return -1;
    }
    mmd_fmu_lib.zip_error_fini(&ze);
    lock = lock_and_sweep(cache);
    if (!mkdtemp(tmp)) {
        mmd_errf(err, errlen, "mkdtemp %s: %s", tmp, strerror(errno));
        mmd_fmu_lib.zip_discard(za);
        free(buf);
        if (lock >= 0)
            close(lock);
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
    mmd_fmu_lib.zip_discard(za);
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
    if (lock >= 0)
        close(lock);
    return rc;
}
