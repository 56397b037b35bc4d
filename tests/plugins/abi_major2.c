/*
 * abi_major2.c -- a test plugin, broken on purpose: it declares ABI major
 * version 2 (this host implements 1).  tests/test_loader.c
 * (loader/abi_major_mismatch_states_both_versions) checks that the loader
 * refuses it, naming both versions.
 */
#define RM_ID "org.mmd.test.abi-major2"
#define RM_NAME "abi_major2"
#define RM_ABI_MAJOR 2
#include "rolling_mass.h"
