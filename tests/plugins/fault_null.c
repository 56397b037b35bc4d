/*
 * fault_null.c -- a test plugin that dereferences NULL in derivatives()
 * where |beta| > 5 deg (fault.h): the worker dies of SIGSEGV.
 */
#include <stddef.h>
#define FAULT_NAME fault_null
/* Not instrumented (make san): the fault must reach the host as the
 * signal it is, not as the sanitizer's report and exit. */
__attribute__((no_sanitize("undefined")))
static int null_deref(void)
{
    volatile int *p = NULL;
    return *p;
}
#define FAULT_DERIVATIVES(s, x, xdot) null_deref()
#include "fault.h"
