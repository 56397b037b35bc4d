/*
 * fault_null.c -- a test plugin that dereferences NULL in derivatives()
 * where |beta| > 5 deg (fault.h): the worker dies of SIGSEGV.
 */
#include <stddef.h>
#define FAULT_NAME fault_null
static int null_deref(void)
{
    volatile int *p = NULL;
    return *p;
}
#define FAULT_DERIVATIVES(s, x, xdot) null_deref()
#include "fault.h"
