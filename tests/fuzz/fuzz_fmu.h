/*
 * fuzz_fmu.h -- what the FMU harnesses share: the FMU cache in the scratch
 * folder (XDG_CACHE_HOME), the process's working folder there too, and an
 * FMU's binary never loaded.
 *
 * The harness is linked with -Wl,--wrap=dlopen (Makefile), so every
 * dlopen() of the host comes here: a file below the scratch folder (an
 * FMU's binary, unpacked into the cache) is refused as a library that
 * does not load, which ends mmd_fmu_open() at its last step with the
 * model otherwise fully read, bound and checked; anything else (the
 * sanitizers' own) is passed on.
 */
#ifndef MMD_FUZZ_FMU_H
#define MMD_FUZZ_FMU_H

#include "fuzz.h"

#include <dirent.h>

void *__real_dlopen(const char *file, int mode);
void *__wrap_dlopen(const char *file, int mode);

void *__wrap_dlopen(const char *file, int mode)
{
    if (file && fuzz_dir[0] && strncmp(file, fuzz_dir, strlen(fuzz_dir)) == 0)
        return NULL;
    return __real_dlopen(file, mode);
}

static char fuzz_cache[600], fuzz_cwd[600];

/* The scratch folder with cache/ as XDG_CACHE_HOME and cwd/ as the working
 * folder (so a name that escaped relative to it would be seen). */
static inline void fuzz_fmu_init(void)
{
    char home[600];

    if (fuzz_cache[0])
        return;
    fuzz_path(fuzz_cache, sizeof fuzz_cache, "cache");
    fuzz_path(fuzz_cwd, sizeof fuzz_cwd, "cwd");
    fuzz_path(home, sizeof home, "home");
    if (mkdir(fuzz_cache, 0700) < 0 || mkdir(fuzz_cwd, 0700) < 0 ||
        mkdir(home, 0700) < 0 || chdir(fuzz_cwd) < 0) {
        perror("fuzz_fmu_init");
        abort();
    }
    setenv("XDG_CACHE_HOME", fuzz_cache, 1);
    setenv("HOME", home, 1);
}

/* The names in dir, except . and .., that are not in keep (NULL-ended);
 * the first such name is printed and the process aborts. */
static inline void fuzz_only(const char *dir, const char *const *keep)
{
    DIR *d = opendir(dir);

    if (!d) {
        fprintf(stderr, "fuzz: %s is gone\n", dir);
        abort();
    }
    for (struct dirent *e; (e = readdir(d));) {
        int ok = strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0;
        for (size_t i = 0; keep[i] && !ok; i++)
            ok = strcmp(e->d_name, keep[i]) == 0;
        if (!ok) {
            fprintf(stderr, "fuzz: %s/%s was written outside the cache\n",
                    dir, e->d_name);
            abort();
        }
    }
    closedir(d);
}

/* The invariants after one open: nothing but the inputs and the cache in
 * the scratch folder, nothing in the working folder or $HOME, nothing in
 * the cache's fmu/ folder but complete unpacked folders (64 hex digits;
 * no temporary .unpack-* folder left behind). */
static inline void fuzz_fmu_check(const char *const *inputs)
{
    static const char *const top[] = {"cache", "cwd", "home", "in", NULL};
    static const char *const none[] = {NULL};
    static const char *const mmd[] = {"mmd", NULL};
    static const char *const fmu[] = {"fmu", NULL};
    char path[700], in[700];
    DIR *d;

    fuzz_only(fuzz_scratch(), top);
    fuzz_only(fuzz_cwd, none);
    fuzz_path(path, sizeof path, "home");
    fuzz_only(path, none);
    fuzz_path(in, sizeof in, "in");
    fuzz_only(in, inputs);
    fuzz_only(fuzz_cache, mmd);
    snprintf(path, sizeof path, "%s/mmd", fuzz_cache);
    if (access(path, F_OK) != 0)
        return;
    fuzz_only(path, fmu);
    snprintf(path, sizeof path, "%s/mmd/fmu", fuzz_cache);
    if (!(d = opendir(path)))
        return;
    for (struct dirent *e; (e = readdir(d));) {
        size_t n = strspn(e->d_name, "0123456789abcdef");
        if (e->d_name[0] == '.' &&
            (!e->d_name[1] || (e->d_name[1] == '.' && !e->d_name[2])))
            continue;
        /* the cache's lock, which every unpack holds while it works */
        if (strcmp(e->d_name, ".unpack.lock") == 0)
            continue;
        if (n != 64 || e->d_name[n]) {
            fprintf(stderr, "fuzz: %s/%s left in the cache\n", path,
                    e->d_name);
            abort();
        }
    }
    closedir(d);
}

/* Empty the cache's fmu/ folder (each input unpacks afresh). */
static inline void fuzz_fmu_clear(void)
{
    char path[700];

    snprintf(path, sizeof path, "%s/mmd", fuzz_cache);
    fuzz_rm_tree(path);
}

#endif
