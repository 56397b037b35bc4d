/*
 * fault_setup_abort.c -- a test plugin that calls abort() in setup().
 */
#define FAULT_NAME fault_setup_abort
#define BICYCLE_AT_SETUP(s) abort()
#include "fault.h"
