/*
 * empty_name.c -- a test plugin, broken on purpose: its only state has an
 * empty name.  tests/test_loader.c (loader/empty_state_name) checks that
 * the loader refuses it.
 */
#define RM_ID "org.mmd.test.empty-name"
#define RM_NAME "empty_name"
#define RM_STATE_NAME ""
#include "rolling_mass.h"
