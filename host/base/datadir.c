/*
 * datadir.c -- the shipped scenarios and vehicle files, found by name
 * (see datadir.h).
 */
#include "base/datadir.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void mmd_datadir_exe_dir(char *buf, size_t len)
{
    ssize_t n = readlink("/proc/self/exe", buf, len - 1);
    char *slash;

    if (n <= 0 || (size_t)n >= len - 1) {
        buf[0] = '\0';
        return;
    }
    buf[n] = '\0';
    slash = strrchr(buf, '/');
    if (slash)
        *slash = '\0';
    else
        buf[0] = '\0';
}

static int is_file(const char *path)
{
    struct stat st;

    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

const char *mmd_datadir_find(const char *kind, const char *arg, char *out,
                             size_t len)
{
    static const char *const roots[] = {"/../share/mmd/", "/../"};
    static const char *const ext[] = {"", ".ini"};
    char exe[4096], path[8400];
    struct stat st;

    snprintf(out, len, "%s", arg);
    if (!arg[0] || strchr(arg, '/') || stat(arg, &st) == 0)
        return out;
    mmd_datadir_exe_dir(exe, sizeof exe);
    if (!exe[0])
        return out;
    for (size_t r = 0; r < sizeof roots / sizeof *roots; r++)
        for (size_t e = 0; e < sizeof ext / sizeof *ext; e++) {
            snprintf(path, sizeof path, "%s%s%s/%s%s", exe, roots[r], kind,
                     arg, ext[e]);
            if (is_file(path)) {
                char real[4096];
                const char *p = realpath(path, real) ? real : path;
                if (strlen(p) < len)
                    snprintf(out, len, "%s", p);
                return out;
            }
        }
    return out;
}
