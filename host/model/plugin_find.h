/*
 * plugin_find.h -- where plugin files are looked for, and how many models a
 * loaded file holds.  Shared by the loader (which resolves one name) and
 * `mmd plugin list` (which shows everything on the path), so the two can
 * never disagree about the search order.
 */
#ifndef MMD_PLUGIN_FIND_H
#define MMD_PLUGIN_FIND_H

#include <stddef.h>
#include <stdint.h>

/* Upper bound on the models counted in one file, so an entry point that
 * never returns NULL cannot hang the host. */
#define MMD_PLUGIN_MAX_MODELS 1024u

/* Call fn(dir, ctx) for every directory searched for NAME.so, in order:
 * each non-empty entry of MMD_PLUGIN_PATH (colon-separated), then
 * <dir of /proc/self/exe>/plugins, then <that dir>/../plugins (the build
 * tree: build/mmd, build/tests/...), then <that dir>/../lib/mmd/plugins
 * (an installed PREFIX/bin/mmd).  Stops at
 * the first non-zero return of fn and returns it; returns 0 otherwise. */
int mmd_plugin_dirs_each(int (*fn)(const char *dir, void *ctx), void *ctx);

/* Call fn(file, ctx) for every "*.so" file (not hidden) in every search
 * directory, in search order and alphabetically within a directory.  Stops
 * at the first non-zero return of fn and returns it; returns 0 otherwise. */
int mmd_plugin_files_each(int (*fn)(const char *file, void *ctx), void *ctx);

/* As mmd_plugin_files_each(), for the "*.so" and the "*.fmu" files (not
 * hidden) alike: every model file on the search path. */
int mmd_plugin_model_files_each(int (*fn)(const char *file, void *ctx),
                                void *ctx);

/* Find the model whose descriptor name is `name` in the plugin files on
 * the search path (for `--model NAME` when no NAME.so exists).  Returns 1
 * with its file in path (canonical) and its number in *index; 0 if no model
 * has that name; -1 with a message listing every file:K that does (the
 * same file reached through two directories counts once). */
int mmd_plugin_find_by_model_name(const char *name, char *path,
                                  size_t pathlen, uint32_t *index,
                                  char *err, size_t errlen);

/* The number of models a dlopen()ed plugin serves (its mmd_model_get
 * returns NULL past the last; at most MMD_PLUGIN_MAX_MODELS), or 0 if the
 * handle has no mmd_model_get. */
uint32_t mmd_plugin_model_count(void *handle);

#endif
