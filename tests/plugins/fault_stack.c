/*
 * fault_stack.c -- a test plugin that recurses without end in
 * derivatives() where |beta| > 5 deg (fault.h): a stack overflow.
 */
#include <stddef.h>
#define FAULT_NAME fault_stack
/* The recursion without end is the point. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpragmas"
#pragma GCC diagnostic ignored "-Winfinite-recursion"
static int deeper(volatile double *v, int n)
{
    volatile double frame[64];
    frame[n & 63] = v ? v[0] + n : n;
    return deeper(frame, n + 1) + (int)frame[0];
}
#pragma GCC diagnostic pop
#define FAULT_DERIVATIVES(s, x, xdot) deeper(NULL, 0)
#include "fault.h"
