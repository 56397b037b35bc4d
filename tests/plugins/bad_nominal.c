/*
 * bad_nominal.c -- a test plugin, broken on purpose: the nominal magnitude
 * of its state is 0.  tests/test_loader.c (loader/bad_nominal) checks that
 * the loader refuses it; cli/info_broken_exits_3 that `mmd plugin info`
 * reports it and exits 3.
 */
#define RM_ID "org.mmd.test.bad-nominal"
#define RM_NAME "bad_nominal"
#define RM_STATE_NOMINAL 0
#include "rolling_mass.h"
