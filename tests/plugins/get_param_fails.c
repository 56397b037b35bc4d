/*
 * get_param_fails.c -- a known-bad test plugin: the linear bicycle whose
 * get_param() fails for "vehicle.width" (run.json would silently lose it).
 * `mmd plugin check` must fail param_roundtrip, and the host refuse the
 * instance (check "instance").
 */
#define BICYCLE_ID "org.mmd.test.get-param-fails"
#define BICYCLE_NAME "get_param_fails"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (known-bad test plugin): get_param fails for one."
#define BICYCLE_UNREADABLE "vehicle.width"
#include "linear_bicycle.h"
