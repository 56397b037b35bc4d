/*
 * fault_abort.c -- a test plugin that calls abort() in derivatives() where
 * |beta| > 5 deg (fault.h): the worker dies of SIGABRT.
 */
#define FAULT_NAME fault_abort
#define FAULT_DERIVATIVES(s, x, xdot) (abort(), 0)
#include "fault.h"
