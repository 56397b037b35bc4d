/*
 * get_param_lossy.c -- a known-bad test plugin: the linear bicycle whose
 * get_param() prints with "%g" (six digits), so a value like 1500.123456
 * reads back as 1500.12 and run.json records another vehicle than the one
 * that ran.  `mmd plugin check` must fail param_roundtrip.
 */
#define BICYCLE_ID "org.mmd.test.get-param-lossy"
#define BICYCLE_NAME "get_param_lossy"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (known-bad test plugin): get_param prints %g."
#define BICYCLE_GET_FORMAT "%g"
#include "linear_bicycle.h"
