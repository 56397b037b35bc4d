/*
 * small_struct.c -- a test plugin, broken on purpose: its struct_size
 * (16 bytes) is smaller than an ABI 1.0 descriptor.  tests/test_loader.c
 * (loader/struct_too_small) checks that the loader refuses it.
 */
#define RM_ID "org.mmd.test.small-struct"
#define RM_NAME "small_struct"
#define RM_STRUCT_SIZE 16
#include "rolling_mass.h"
