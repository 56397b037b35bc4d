/*
 * fault_load.c -- a test plugin whose entry point dereferences NULL: it
 * crashes while being loaded (mmd plugin list must report and skip it).
 */
#include <stddef.h>

#include "plugin-api.h"

/* Not instrumented (make san): see fault_null.c. */
__attribute__((no_sanitize("undefined")))
MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    const struct mmd_model *const volatile *p = NULL;
    (void)index;
    return *p;
}
