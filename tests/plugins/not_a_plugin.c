/*
 * not_a_plugin.c -- a test plugin, broken on purpose: a well-formed shared
 * object that exports a function, but not mmd_model_get.
 * tests/test_loader.c checks that the loader says so.
 */
#include "plugin-api.h"

MMD_EXPORT int not_an_mmd_model(int x);

MMD_EXPORT int not_an_mmd_model(int x)
{
    return 2 * x;
}
