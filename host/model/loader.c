/*
 * loader.c -- find, dlopen and validate vehicle-model plugins (see loader.h).
 *
 * Every failure names the file and gives one reason, so whoever dropped a
 * broken .so on the path learns which file to fix and what is wrong with
 * it.  A descriptor is checked in full (descriptor.c) before the host
 * touches anything behind it: later code may then trust names, counts and
 * pointers.
 */
#include "model/loader.h"

#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "model/fmu/fmu.h"
#include "base/log.h"
#include "base/num.h"
#include "model/plugin_find.h"

/* Resolving a name to a file. */

/* Split "NAME:K" into NAME and K; a spec without a numeric suffix is all
 * name, model 0. */
static int split_index(const char *spec, char *name, size_t namelen,
                       uint32_t *index, char *err, size_t errlen)
{
    const char *colon = strrchr(spec, ':');
    size_t len = strlen(spec);

    *index = 0;
    if (colon && colon[1] && strspn(colon + 1, "0123456789") ==
                                 strlen(colon + 1)) {
        long k;
        if (mmd_num_parse_long(colon + 1, 0,
                               UINT32_MAX <= LONG_MAX ? (long)UINT32_MAX
                                                      : LONG_MAX,
                               &k) < 0) {
            mmd_errf(err, errlen, "plugin '%s': model index %s is too large", spec,
                 colon + 1);
            return -1;
        }
        *index = (uint32_t)k;
        len = (size_t)(colon - spec);
    }
    if (len == 0) {
        mmd_errf(err, errlen, "plugin '%s': empty name", spec);
        return -1;
    }
    if (len >= namelen) {
        mmd_errf(err, errlen, "plugin '%.64s...': name too long", spec);
        return -1;
    }
    memcpy(name, spec, len);
    name[len] = '\0';
    return 0;
}

static int is_path(const char *name)
{
    size_t n = strlen(name);

    return strchr(name, '/') || (n >= 3 && strcmp(name + n - 3, ".so") == 0);
}

/* Store the canonical form of an existing file name in out. */
static int set_path(const char *file, char *out, size_t outlen, char *err,
                    size_t errlen)
{
    char real[PATH_MAX];

    if (!realpath(file, real)) {
        mmd_errf(err, errlen, "%s: cannot resolve: %s", file, strerror(errno));
        return -1;
    }
    if (strlen(real) >= outlen) {
        mmd_errf(err, errlen, "%s: path longer than %zu characters", real,
             outlen - 1);
        return -1;
    }
    strcpy(out, real);
    return 0;
}

struct search {
    const char *name;
    char found[PATH_MAX];
    char searched[8192]; /* "dir/NAME.so, dir/NAME.so, ..." for the error */
    size_t len;
};

static int search_dir(const char *dir, void *ctx)
{
    struct search *s = ctx;
    char file[PATH_MAX];
    struct stat st;
    int n;

    if (snprintf(file, sizeof file, "%s/%s.so", dir, s->name) >=
        (int)sizeof file)
        return 0;
    n = snprintf(s->searched + s->len, sizeof s->searched - s->len, "%s%s",
                 s->len ? ", " : "", file);
    if (n > 0)
        s->len += (size_t)n < sizeof s->searched - s->len
                      ? (size_t)n
                      : sizeof s->searched - s->len - 1;
    if (stat(file, &st) == 0 && S_ISREG(st.st_mode)) {
        strcpy(s->found, file);
        return 1;
    }
    return 0;
}

/* A path names the file itself; a bare "x.so" means the one in the working
 * directory, not whatever dlopen's own library search would find. */
static int resolve_path(const char *name, char *out, size_t outlen,
                        char *err, size_t errlen)
{
    char file[PATH_MAX];
    struct stat st;

    if (snprintf(file, sizeof file, "%s%s", strchr(name, '/') ? "" : "./",
                 name) >= (int)sizeof file) {
        mmd_errf(err, errlen, "plugin '%.64s...': path too long", name);
        return -1;
    }
    if (stat(file, &st) != 0) {
        mmd_errf(err, errlen, "plugin %s not found (searched: %s: %s)", name, file,
             strerror(errno));
        return -1;
    }
    return set_path(file, out, outlen, err, errlen);
}

/* A plain name is NAME.so in the first search directory that has one,
 * else (when no ":K" was given) the one model whose descriptor is named so. */
static int resolve_name(const char *name, int explicit_index, char *out,
                        size_t outlen, uint32_t *index, char *err,
                        size_t errlen)
{
    struct search s = {name, "", "", 0};
    char found[PATH_MAX];
    int rc;

    if (mmd_plugin_dirs_each(search_dir, &s))
        return set_path(s.found, out, outlen, err, errlen);
    if (!explicit_index) {
        rc = mmd_plugin_find_by_model_name(name, found, sizeof found, index,
                                           err, errlen);
        if (rc < 0)
            return -1;
        if (rc > 0)
            return set_path(found, out, outlen, err, errlen);
    }
    mmd_errf(err, errlen,
         "plugin '%s' not found: no %s.so in MMD_PLUGIN_PATH or the shipped "
         "plugins, and no model of that name in them (searched: %s)",
         name, name, s.len ? s.searched : "no directories");
    return -1;
}

/* ------------------------------------------------------------------ */

/* mmd_fmu_open and the loader's descriptor checks, into a struct
 * mmd_plugin (its path is the FMU file; mmd_plugin_close closes it). */
static int fmu_plugin_open(struct mmd_plugin *pl, const char *path,
                           char *err, size_t errlen)
{
    struct mmd_fmu *f;
    const struct mmd_model *m;
    char why[1024];

    memset(pl, 0, sizeof *pl);
    if (mmd_fmu_open(&f, path, &m, err, errlen) < 0)
        return -1;
    if (mmd_model_validate(m, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: %s", mmd_fmu_source(f), why);
        mmd_fmu_close(f);
        return -1;
    }
    pl->handle = mmd_fmu_handle(f);
    pl->fmu = f;
    pl->model = m;
    pl->once_per_process = mmd_fmu_once_per_process(f);
    snprintf(pl->path, sizeof pl->path, "%s", mmd_fmu_path(f));
    return 0;
}

int mmd_plugin_load(struct mmd_plugin *pl, const char *name_or_path,
                    char *err, size_t errlen)
{
    char name[PATH_MAX], why[1024];
    mmd_model_get_fn get;
    const struct mmd_model *m;
    void *h;

    memset(pl, 0, sizeof *pl);
    if (!name_or_path || !*name_or_path) {
        mmd_errf(err, errlen, "no plugin named (give a path or a model name)");
        return -1;
    }
    if (mmd_fmu_is_fmu_name(name_or_path))
        return fmu_plugin_open(pl, name_or_path, err, errlen);
    if (split_index(name_or_path, name, sizeof name, &pl->index, err,
                    errlen) < 0 ||
        (is_path(name) ? resolve_path(name, pl->path, sizeof pl->path, err,
                                      errlen)
                       : resolve_name(name,
                                      strlen(name) != strlen(name_or_path),
                                      pl->path, sizeof pl->path, &pl->index,
                                      err, errlen)) < 0)
        goto fail;

    errno = 0;
    h = dlopen(pl->path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *d = dlerror();
        if (errno == ENOMEM) /* the loader's own allocations failed */
            mmd_nomem_mark();
        mmd_errf(err, errlen, "%s: not a shared object that can be loaded: %s",
             pl->path, d ? d : "dlopen failed");
        goto fail;
    }
    *(void **)(&get) = dlsym(h, MMD_ENTRY_SYMBOL);
    if (!get) {
        mmd_errf(err, errlen,
             "%s: no %s symbol: a shared object, but not an mmd model plugin",
             pl->path, MMD_ENTRY_SYMBOL);
        goto fail_close;
    }
    m = get(pl->index);
    if (!m) {
        uint32_t n = mmd_plugin_model_count(h);
        if (n == 0)
            mmd_errf(err, errlen, "%s: no model at index %u: the file holds no "
                              "models",
                 pl->path, (unsigned)pl->index);
        else
            mmd_errf(err, errlen,
                 "%s: no model at index %u: the file holds %u (0..%u)",
                 pl->path, (unsigned)pl->index, (unsigned)n,
                 (unsigned)(n - 1));
        goto fail_close;
    }
    if (mmd_model_check_abi(m, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: model %u: %s", pl->path, (unsigned)pl->index,
             why);
        goto fail_close;
    }
    pl->handle = h;
    pl->model = m;
    return 0;

fail_close:
    dlclose(h);
fail:
    memset(pl, 0, sizeof *pl);
    return -1;
}

int mmd_plugin_open(struct mmd_plugin *pl, const char *name_or_path,
                    char *err, size_t errlen)
{
    char why[1024];

    if (mmd_plugin_load(pl, name_or_path, err, errlen) < 0)
        return -1;
    if (mmd_model_validate(pl->model, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: model %u: %s", pl->path, (unsigned)pl->index,
             why);
        mmd_plugin_close(pl);
        return -1;
    }
    return 0;
}

void mmd_plugin_close(struct mmd_plugin *pl)
{
    if (pl->fmu)
        mmd_fmu_close(pl->fmu);
    else if (pl->handle)
        dlclose(pl->handle);
    memset(pl, 0, sizeof *pl);
}
