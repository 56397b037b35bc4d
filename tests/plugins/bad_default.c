/*
 * bad_default.c -- a test plugin, broken on purpose: the default of its one
 * parameter, vehicle.mass, is "50000", outside the parameter's own range
 * [100, 10000].  tests/test_loader.c (loader/default_outside_range) checks
 * that the loader refuses it; cli/list_shows_models_and_reports_broken_files
 * that `mmd plugin list` warns about it.
 */
#define RM_ID "org.mmd.test.bad-default"
#define RM_NAME "bad_default"
#define RM_PARAMS                                                          \
    {"vehicle.mass", "kg", "50000", 100, 1e4, NULL, MMD_PARAM_REAL, 0,     \
     "total mass"}
#include "rolling_mass.h"
