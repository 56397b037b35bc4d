/*
 * good.c -- a valid test plugin: the linear bicycle of linear_bicycle.h.
 * Other tests load it as a known-good model.
 */
#define BICYCLE_ID "org.mmd.test.good"
#define BICYCLE_NAME "good"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (test plugin): two axles with constant cornering "     \
    "stiffness, small angles, no roll or load transfer."
#include "linear_bicycle.h"
