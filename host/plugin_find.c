/*
 * plugin_find.c -- the plugin search path and model counting (see
 * plugin_find.h).
 */
#include "plugin_find.h"

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "plugin-api.h"

#define DIR_MAX 4096

/* The directory holding the running executable, or "" if unknown. */
static void exe_dir(char *buf, size_t buflen)
{
    ssize_t n = readlink("/proc/self/exe", buf, buflen - 1);
    char *slash;

    if (n <= 0 || (size_t)n >= buflen - 1) {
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

int mmd_plugin_dirs_each(int (*fn)(const char *dir, void *ctx), void *ctx)
{
    const char *env = getenv("MMD_PLUGIN_PATH");
    char dir[DIR_MAX], exe[DIR_MAX];
    int rc;

    for (const char *p = env; p && *p;) {
        const char *colon = strchr(p, ':');
        size_t len = colon ? (size_t)(colon - p) : strlen(p);

        /* An entry too long to hold a file name under it cannot match. */
        if (len > 0 && len < sizeof dir) {
            memcpy(dir, p, len);
            dir[len] = '\0';
            if ((rc = fn(dir, ctx)) != 0)
                return rc;
        }
        p = colon ? colon + 1 : p + len;
    }

    exe_dir(exe, sizeof exe);
    if (exe[0] == '\0')
        return 0;
    /* A directory whose name does not fit is skipped like a missing one. */
    if (snprintf(dir, sizeof dir, "%s/plugins", exe) < (int)sizeof dir &&
        (rc = fn(dir, ctx)) != 0)
        return rc;
    if (snprintf(dir, sizeof dir, "%s/../plugins", exe) < (int)sizeof dir &&
        (rc = fn(dir, ctx)) != 0)
        return rc;
    return 0;
}

uint32_t mmd_plugin_model_count(void *handle)
{
    mmd_model_get_fn get;
    uint32_t n = 0;

    *(void **)(&get) = dlsym(handle, MMD_ENTRY_SYMBOL);
    if (!get)
        return 0;
    while (n < MMD_PLUGIN_MAX_MODELS && get(n))
        n++;
    return n;
}
