/*
 * fuzz.h -- what the libFuzzer harnesses of tests/fuzz/ share: a private
 * scratch folder per process (removed at exit), writing the fuzzer's bytes
 * into a file there, and removing a tree.
 *
 * Every surface mmd reads from a file is fuzzed through the file, as the
 * command reads it (base/infile.h's bounds included), not through an
 * internal buffer.
 */
#ifndef MMD_FUZZ_H
#define MMD_FUZZ_H

#define _XOPEN_SOURCE 700
#include <fcntl.h>
#include <ftw.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/log.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char fuzz_dir[512];

static inline int fuzz_rm_one(const char *path, const struct stat *st, int flag,
                       struct FTW *ftw)
{
    (void)st;
    (void)ftw;
    if (flag == FTW_DP)
        return rmdir(path), 0;
    return unlink(path), 0;
}

/* Remove path and everything below it (never following a link); a tree
 * nftw() cannot walk (paths beyond PATH_MAX, which a hostile archive may
 * leave) goes to rm -rf. */
static inline void fuzz_rm_tree(const char *path)
{
    pid_t pid;

    nftw(path, fuzz_rm_one, 32, FTW_DEPTH | FTW_PHYS);
    if (access(path, F_OK) != 0)
        return;
    if ((pid = fork()) == 0) {
        execlp("rm", "rm", "-rf", "--", path, (char *)NULL);
        _exit(127);
    }
    if (pid > 0)
        waitpid(pid, NULL, 0);
}

static inline void fuzz_cleanup(void)
{
    if (fuzz_dir[0])
        fuzz_rm_tree(fuzz_dir);
}

/* The scratch folder, made on first use; messages below errors are off
 * (the fuzzer's own output stays readable). */
static inline const char *fuzz_scratch(void)
{
    const char *tmp = getenv("TMPDIR");

    if (fuzz_dir[0])
        return fuzz_dir;
    snprintf(fuzz_dir, sizeof fuzz_dir, "%s/mmd-fuzz-XXXXXX",
             tmp && tmp[0] == '/' ? tmp : "/tmp");
    if (!mkdtemp(fuzz_dir)) {
        perror("mkdtemp");
        abort();
    }
    atexit(fuzz_cleanup);
    mmd_log_set_verbosity(MMD_LOG_ERROR);
    return fuzz_dir;
}

/* scratch/name into buf. */
static inline const char *fuzz_path(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", fuzz_scratch(), name);
    return buf;
}

/* Write data into path (replacing it); aborts if the disk refuses, which
 * is the harness's fault, not the input's. */
static inline void fuzz_write(const char *path, const uint8_t *data, size_t size)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    size_t done = 0;

    if (fd < 0) {
        perror(path);
        abort();
    }
    while (done < size) {
        ssize_t n = write(fd, data + done, size - done);
        if (n <= 0) {
            perror(path);
            abort();
        }
        done += (size_t)n;
    }
    close(fd);
}

/* Split data at the first occurrence of sep: the part before into *a, the
 * rest into *b (empty if there is no sep). */
static inline void fuzz_split(const uint8_t *data, size_t size, const char *sep,
                       size_t *alen, const uint8_t **b, size_t *blen)
{
    size_t n = strlen(sep);

    for (size_t i = 0; i + n <= size; i++)
        if (memcmp(data + i, sep, n) == 0) {
            *alen = i;
            *b = data + i + n;
            *blen = size - i - n;
            return;
        }
    *alen = size;
    *b = data + size;
    *blen = 0;
}

#endif
