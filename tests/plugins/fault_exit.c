/*
 * fault_exit.c -- a test plugin that calls exit(0) in derivatives() where
 * |beta| > 5 deg (fault.h): never a success for the host.
 */
#define FAULT_NAME fault_exit
#define FAULT_DERIVATIVES(s, x, xdot) (exit(0), 0)
#include "fault.h"
