/*
 * dup_state_names.c -- a test plugin, broken on purpose: its two states are
 * both named "vx".  tests/test_loader.c (loader/duplicate_state_names)
 * checks that the loader refuses it.
 */
#define RM_ID "org.mmd.test.dup-state-names"
#define RM_NAME "dup_state_names"
#define RM_EXTRA_STATES {"vx", "m/s", "the same name again", 20},
#include "rolling_mass.h"
