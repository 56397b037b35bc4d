/*
 * fault_nan.c -- a test plugin whose derivatives() returns NaN (and 0,
 * success) where |beta| > 5 deg (fault.h).
 */
#define FAULT_NAME fault_nan
#define FAULT_DERIVATIVES(s, x, xdot) ((xdot)[1] = NAN, 0)
#include "fault.h"
