/*
 * loader.h -- find, dlopen and validate vehicle-model plugins (the checks
 * are descriptor.h's, `mmd plugin info` is plugin_info.h).
 *
 * A model is named either by a path (anything containing '/' or ending in
 * ".so") or by a plain name, looked up as NAME.so in each directory of
 * MMD_PLUGIN_PATH (colon-separated, like LADSPA_PATH), then in the shipped
 * plugins folder (<dir of the mmd executable>/plugins, then
 * <that dir>/../plugins, so test binaries in build/tests find build/plugins).
 *
 * "NAME:K" or "PATH:K" picks model number K of a multi-model .so (default 0).
 *
 * A path ending in ".fmu" (an FMI 2.0 or 3.0 Model Exchange FMU) or ".ini" (a
 * mapping file naming one) goes through the FMU bridge (fmu.h).
 */
#ifndef MMD_LOADER_H
#define MMD_LOADER_H

#include <stddef.h>
#include <stdint.h>

#include "model/descriptor.h"
#include "plugin-api.h"

struct mmd_plugin {
    void *handle;                  /* from dlopen                      */
    char path[4096];               /* the file actually opened         */
    uint32_t index;                /* model number within the .so      */
    const struct mmd_model *model; /* validated descriptor             */
    struct mmd_fmu *fmu;           /* an FMU through the bridge (fmu.h) */
    int once_per_process;          /* at most one live instance        */
};

/* Resolve, open and validate.  On failure returns -1, leaves *pl closed and
 * writes one distinct, human-readable reason naming the file into err:
 * not found (with the places searched), not a shared object (dlerror),
 * no mmd_model_get symbol, no model at that index, ABI major mismatch
 * (both versions), malformed descriptor (which field, which entry). */
int mmd_plugin_open(struct mmd_plugin *pl, const char *name_or_path,
                    char *err, size_t errlen);
void mmd_plugin_close(struct mmd_plugin *pl);

/* mmd_plugin_open without the descriptor checks beyond the ABI version and
 * struct_size (what reading the rest needs), for `mmd plugin check`, which
 * runs those checks one by one and reports each. */
int mmd_plugin_load(struct mmd_plugin *pl, const char *name_or_path,
                    char *err, size_t errlen);

#endif
