/*
 * reserved_outputs.c -- a known-bad test plugin: the linear bicycle with
 * extra outputs named "beta" (in rad: mmd.csv column beta_deg, the host's
 * own) and "status" (the host's status column).  The loader must refuse it
 * and `mmd plugin check` fail output_names.
 */
#define BICYCLE_ID "org.mmd.test.reserved-outputs"
#define BICYCLE_NAME "reserved_outputs"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (known-bad test plugin): outputs named beta, status."
#define BICYCLE_OUT_FRONT "beta"
#define BICYCLE_OUT_REAR "status"
#define BICYCLE_OUT_REAR_UNIT ""
#include "linear_bicycle.h"
