/*
 * descriptor.h -- what a model descriptor (plugin-api.h) must satisfy
 * before the host uses it, and the names of the standard outputs.
 */
#ifndef MMD_DESCRIPTOR_H
#define MMD_DESCRIPTOR_H

#include <stddef.h>

#include "core/reserved.h"
#include "plugin-api.h"

/* The checks mmd_plugin_open applies to a descriptor: the layout checks
 * below, then the reserved names of reserved.h (extra outputs that collide
 * with the standard outputs or the host's CSV columns, parameters in a
 * host INI section).  Returns 0 or -1 with a message. */
int mmd_model_validate(const struct mmd_model *m, char *err, size_t errlen);

/* The layout checks: ABI major, struct_size large enough for ABI 1.0,
 * non-empty id/name, n_states > 0, names valid and unique within states,
 * params and outputs, nominal > 0 and finite, every function pointer
 * present (create or create2), every default accepted by the parameter's
 * own range or choices.  Returns 0 or -1 with a message. */
int mmd_model_validate_layout(const struct mmd_model *m, char *err,
                              size_t errlen);

/* The ABI major version and struct_size: what must hold before any other
 * field of the descriptor may be read.  Returns 0 or -1 with a message. */
int mmd_model_check_abi(const struct mmd_model *m, char *err, size_t errlen);

/* A field added by a later minor ABI version, or NULL when the plugin's
 * descriptor is too old to have it (struct_size does not cover it). */
#define MMD_MODEL_FIELD(m, field)                                          \
    (MMD_STRUCT_HAS(m, struct mmd_model, field) ? (m)->field : NULL)

#endif
