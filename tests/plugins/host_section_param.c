/*
 * host_section_param.c -- a known-bad test plugin: the linear bicycle with
 * a parameter in the host's [controller] section, "controller.bandwidth",
 * which a scenario can never give to the model (the host takes that
 * section).  The loader must refuse it and `mmd plugin check` fail
 * param_names.
 */
#define BICYCLE_ID "org.mmd.test.host-section-param"
#define BICYCLE_NAME "host_section_param"
#define BICYCLE_DESCRIPTION                                                \
    "Linear bicycle (known-bad test plugin): a parameter in [controller]."
#define LB_ROLL_PARAM "controller.bandwidth"
#include "linear_bicycle.h"
