/*
 * loader.h -- find, dlopen and validate vehicle-model plugins.
 *
 * A model is named either by a path (anything containing '/' or ending in
 * ".so") or by a plain name, looked up as NAME.so in each directory of
 * MMD_PLUGIN_PATH (colon-separated, like LADSPA_PATH), then in the shipped
 * plugins folder (<dir of the mmd executable>/plugins, then
 * <that dir>/../plugins, so test binaries in build/tests find build/plugins).
 *
 * "NAME:K" or "PATH:K" picks model number K of a multi-model .so (default 0).
 *
 * A path ending in ".fmu" (an FMI 2.0 Model Exchange FMU) or ".ini" (a
 * mapping file naming one) goes through the FMU bridge (fmu.h).
 */
#ifndef MMD_LOADER_H
#define MMD_LOADER_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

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

/* The checks mmd_plugin_open applies to a descriptor: struct_size large
 * enough for ABI 1.0, non-empty id/name, n_states > 0, names valid and
 * unique within states, params and outputs (and outputs not clashing with
 * the standard output names), nominal > 0 and finite, every function
 * pointer present, every default accepted by the parameter's own range or
 * choices.  Returns 0 or -1 with a message. */
int mmd_model_validate(const struct mmd_model *m, char *err, size_t errlen);

/* A field added by a later minor ABI version, or NULL when the plugin's
 * descriptor is too old to have it (struct_size does not cover it). */
#define MMD_MODEL_FIELD(m, field)                                          \
    ((m)->struct_size >= offsetof(struct mmd_model, field) +              \
                             sizeof((m)->field)                            \
         ? (m)->field                                                      \
         : NULL)

/* Names of the standard outputs (enum mmd_output order) and their units,
 * for CSV headers and descriptor checks. */
extern const char *const mmd_std_output_names[MMD_NUM_STD_OUTPUTS];
extern const char *const mmd_std_output_units[MMD_NUM_STD_OUTPUTS];

/* Print the descriptor for `mmd plugin info`: identity, ABI version,
 * file, states (name, unit, nominal, description), parameters (name,
 * unit, default, range or choices, flags, doc), standard and extra
 * outputs. */
void mmd_plugin_print_info(const struct mmd_plugin *pl, FILE *out);

#endif
