/*
 * zero_states.c -- a test plugin, broken on purpose: n_states is 0.
 * tests/test_loader.c (loader/zero_states) checks that the loader refuses
 * it.
 */
#define RM_ID "org.mmd.test.zero-states"
#define RM_NAME "zero_states"
#define RM_N_STATES 0
#include "rolling_mass.h"
