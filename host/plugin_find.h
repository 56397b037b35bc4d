/*
 * plugin_find.h -- where plugin files are looked for, and how many models a
 * loaded file holds.  Shared by the loader (which resolves one name) and
 * `mmd plugin list` (which shows everything on the path), so the two can
 * never disagree about the search order.
 */
#ifndef MMD_PLUGIN_FIND_H
#define MMD_PLUGIN_FIND_H

#include <stdint.h>

/* Upper bound on the models counted in one file, so an entry point that
 * never returns NULL cannot hang the host. */
#define MMD_PLUGIN_MAX_MODELS 1024u

/* Call fn(dir, ctx) for every directory searched for NAME.so, in order:
 * each non-empty entry of MMD_PLUGIN_PATH (colon-separated), then
 * <dir of /proc/self/exe>/plugins, then <that dir>/../plugins.  Stops at
 * the first non-zero return of fn and returns it; returns 0 otherwise. */
int mmd_plugin_dirs_each(int (*fn)(const char *dir, void *ctx), void *ctx);

/* The number of models a dlopen()ed plugin serves (its mmd_model_get
 * returns NULL past the last; at most MMD_PLUGIN_MAX_MODELS), or 0 if the
 * handle has no mmd_model_get. */
uint32_t mmd_plugin_model_count(void *handle);

#endif
