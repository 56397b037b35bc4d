/*
 * fault_slopes_null.c -- a test plugin that dereferences NULL in
 * outputs() where the slopes of the dedicated solves call it
 * (slopes_fault.h): the worker dies of SIGSEGV.
 */
#include <stddef.h>
#define FAULT_NAME fault_slopes_null
/* Not instrumented (make san): the fault must reach the host as the
 * signal it is. */
__attribute__((no_sanitize("undefined")))
static int null_deref(void)
{
    volatile int *p = NULL;
    return *p;
}
#define FAULT_SLOPES() null_deref()
#include "slopes_fault.h"
