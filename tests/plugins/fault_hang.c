/*
 * fault_hang.c -- a test plugin whose derivatives() never returns where
 * |beta| > 5 deg (fault.h): an endless loop.
 */
#define FAULT_NAME fault_hang
static int spin(void)
{
    volatile unsigned long n = 0;
    for (;;)
        n++;
    return 0;
}
#define FAULT_DERIVATIVES(s, x, xdot) spin()
#include "fault.h"
