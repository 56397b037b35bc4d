/*
 * abi_1_1.c -- a test plugin built as ABI 1.1 describes it: abi_minor 1
 * and a struct_size that ends after velocities.  The bytes past it hold a
 * create2 that fails, so a host that read past struct_size would be seen
 * by tests/test_loader.c.
 */
#include <stddef.h>
#include <stdio.h>

#include "plugin-api.h"

static void *create2(const struct mmd_model *self,
                     const struct mmd_host *host, char *err, size_t errlen)
{
    (void)self;
    (void)host;
    snprintf(err, errlen, "create2 read past struct_size");
    return NULL;
}

#define RM_ID "org.mmd.test.abi-1-1"
#define RM_NAME "abi_1_1"
#define RM_ABI_MINOR 1
#define RM_STRUCT_SIZE offsetof(struct mmd_model, create2)
#define RM_CREATE2 create2
#include "rolling_mass.h"
