/*
 * fault_slopes_hang.c -- a test plugin whose outputs() never returns
 * where the slopes of the dedicated solves call it (slopes_fault.h).
 */
#define FAULT_NAME fault_slopes_hang
static int spin(void)
{
    volatile unsigned long n = 0;
    for (;;)
        n++;
    return 0;
}
#define FAULT_SLOPES() spin()
#include "slopes_fault.h"
