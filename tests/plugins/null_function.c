/*
 * null_function.c -- a test plugin, broken on purpose: its derivatives
 * function pointer is NULL.  tests/test_loader.c (loader/null_function)
 * checks that the loader refuses it.
 */
#define RM_ID "org.mmd.test.null-function"
#define RM_NAME "null_function"
#define RM_DERIVATIVES NULL
#include "rolling_mass.h"
