/*
 * plugin_find.c -- the plugin search path and model counting (see
 * plugin_find.h).
 */
#include "model/plugin_find.h"
#include "base/datadir.h"
#include "base/log.h"

#include <dirent.h>
#include <dlfcn.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "model/isolate.h"
#include "base/log.h"
#include "plugin-api.h"

#define DIR_MAX 4096

/* The directory holding the running executable, or "" if unknown. */
static void exe_dir(char *buf, size_t buflen)
{
    mmd_datadir_exe_dir(buf, buflen);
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
    /* installed: PREFIX/bin/mmd, PREFIX/lib/mmd/plugins (make install) */
    if (snprintf(dir, sizeof dir, "%s/../lib/mmd/plugins", exe) <
            (int)sizeof dir &&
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

struct files_ctx {
    int (*fn)(const char *file, void *ctx);
    void *ctx;
    int (*filter)(const struct dirent *d);
};

static int is_so(const struct dirent *d)
{
    size_t n = strlen(d->d_name);

    return d->d_name[0] != '.' && n > 3 &&
           strcmp(d->d_name + n - 3, ".so") == 0;
}

static int is_so_or_fmu(const struct dirent *d)
{
    size_t n = strlen(d->d_name);

    return is_so(d) || (d->d_name[0] != '.' && n > 4 &&
                        strcmp(d->d_name + n - 4, ".fmu") == 0);
}

static int files_in_dir(const char *dir, void *ctx)
{
    struct files_ctx *fc = ctx;
    struct dirent **names;
    char file[DIR_MAX];
    int n = scandir(dir, &names, fc->filter, alphasort), rc = 0;

    /* A directory on the path that does not exist just holds nothing. */
    for (int i = 0; i < n; i++) {
        if (rc == 0 && snprintf(file, sizeof file, "%s/%s", dir,
                                names[i]->d_name) < (int)sizeof file)
            rc = fc->fn(file, fc->ctx);
        free(names[i]);
    }
    if (n >= 0)
        free(names);
    return rc;
}

int mmd_plugin_files_each(int (*fn)(const char *file, void *ctx), void *ctx)
{
    struct files_ctx fc = {fn, ctx, is_so};

    return mmd_plugin_dirs_each(files_in_dir, &fc);
}

int mmd_plugin_model_files_each(int (*fn)(const char *file, void *ctx),
                                void *ctx)
{
    struct files_ctx fc = {fn, ctx, is_so_or_fmu};

    return mmd_plugin_dirs_each(files_in_dir, &fc);
}

/* Matches of a descriptor-name lookup. */
#define MAX_MATCHES 8

/* Files whose loading killed the scan, skipped in the next one. */
#define MAX_BAD 16

struct by_name {
    const char *name;
    size_t n;                       /* matches, may exceed MAX_MATCHES */
    char file[MAX_MATCHES][PATH_MAX];
    uint32_t index[MAX_MATCHES];
    char current[PATH_MAX];         /* the file being looked at        */
    size_t n_bad;
    char bad[MAX_BAD][PATH_MAX];
};

/* The descriptor's name if the ABI says it may be read, else NULL. */
static const char *model_name(const struct mmd_model *m)
{
    if (m->abi_major != MMD_ABI_VERSION_MAJOR ||
        m->struct_size < offsetof(struct mmd_model, name) + sizeof m->name)
        return NULL;
    return m->name;
}

static int match_file(const char *file, void *ctx)
{
    struct by_name *b = ctx;
    char real[PATH_MAX];
    mmd_model_get_fn get;
    void *h;

    if (!realpath(file, real))
        return 0;
    for (size_t i = 0; i < b->n && i < MAX_MATCHES; i++)
        if (strcmp(b->file[i], real) == 0)
            return 0; /* reached again through another directory */
    for (size_t i = 0; i < b->n_bad; i++)
        if (strcmp(b->bad[i], real) == 0)
            return 0;
    snprintf(b->current, sizeof b->current, "%s", real);
    h = dlopen(real, RTLD_NOW | RTLD_LOCAL);
    if (!h)
        return 0; /* not loadable: `mmd plugin list` says why */
    *(void **)(&get) = dlsym(h, MMD_ENTRY_SYMBOL);
    for (uint32_t k = 0; get && k < MMD_PLUGIN_MAX_MODELS; k++) {
        const struct mmd_model *m = get(k);
        const char *name;
        if (!m)
            break;
        name = model_name(m);
        if (name && strcmp(name, b->name) == 0) {
            if (b->n < MAX_MATCHES) {
                snprintf(b->file[b->n], sizeof b->file[b->n], "%s", real);
                b->index[b->n] = k;
            }
            b->n++;
        }
    }
    dlclose(h);
    b->current[0] = '\0';
    return 0;
}

static int scan(void *ctx)
{
    struct by_name *b = ctx;

    b->n = 0;
    b->current[0] = '\0';
    mmd_plugin_files_each(match_file, b);
    return 0;
}

int mmd_plugin_find_by_model_name(const char *name, char *path,
                                  size_t pathlen, uint32_t *index,
                                  char *err, size_t errlen)
{
    /* shared with the scan's worker process; 24 x PATH_MAX */
    struct by_name *b = mmd_shared_alloc(sizeof *b);
    size_t used;
    int rc = 0;

    if (!b) {
        mmd_nomem_printf(err, errlen, "out of memory looking up model '%s'", name);
        return -1;
    }
    b->name = name;
    /* Every plugin on the path is loaded and asked for its models: in a
     * worker process, so one whose loading crashes or hangs is skipped
     * (with a warning) instead of ending the host. */
    for (;;) {
        struct mmd_call_rec rec = {0};
        char how[64];
        int fn_rc;
        if (mmd_isolated_run(MMD_ISOLATE_PROCESS, MMD_POINT_TIMEOUT_DEFAULT,
                             &rec, scan, b, &fn_rc, how, sizeof how) == 0)
            break;
        if (!b->current[0] || b->n_bad == MAX_BAD) {
            b->n = 0;
            break;
        }
        mmd_log(MMD_LOG_WARNING, "%s: %s while being loaded to look for "
                "model '%s'; skipped", b->current, how, name);
        snprintf(b->bad[b->n_bad++], sizeof b->bad[0], "%s", b->current);
    }
    if (b->n == 1 && strlen(b->file[0]) < pathlen) {
        strcpy(path, b->file[0]);
        *index = b->index[0];
        rc = 1;
    } else if (b->n > 1) {
        used = (size_t)snprintf(err, errlen,
                                "model name '%s' is ambiguous: %zu models on "
                                "the search path have it (",
                                name, b->n);
        for (size_t i = 0; i < b->n && i < MAX_MATCHES && used < errlen; i++)
            used += (size_t)snprintf(err + used, errlen - used, "%s%s:%u",
                                     i ? ", " : "", b->file[i],
                                     (unsigned)b->index[i]);
        if (used < errlen)
            snprintf(err + used, errlen - used, "); name the file instead");
        rc = -1;
    }
    mmd_shared_free(b, sizeof *b);
    return rc;
}
