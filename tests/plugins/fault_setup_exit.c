/*
 * fault_setup_exit.c -- a test plugin that calls exit(0) in setup(): never
 * a success.
 */
#define FAULT_NAME fault_setup_exit
#define BICYCLE_AT_SETUP(s) exit(0)
#include "fault.h"
