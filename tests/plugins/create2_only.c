/*
 * create2_only.c -- a test plugin of ABI 1.2 that fills create2 and leaves
 * create NULL.  Its create2 refuses any `self` but its own descriptor, so
 * tests/test_loader.c sees the host pass the descriptor it called through.
 */
#include <stdio.h>
#include <stdlib.h>

#include "plugin-api.h"

static void *create2(const struct mmd_model *self,
                     const struct mmd_host *host, char *err, size_t errlen)
{
    void *s;

    (void)host;
    if (self != mmd_model_get(0)) {
        snprintf(err, errlen, "create2 called with another descriptor");
        return NULL;
    }
    s = calloc(1, 1);
    if (!s)
        snprintf(err, errlen, "out of memory");
    return s;
}

#define RM_ID "org.mmd.test.create2-only"
#define RM_NAME "create2_only"
#define RM_CREATE NULL
#define RM_CREATE2 create2
#include "rolling_mass.h"
