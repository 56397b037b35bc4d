/*
 * fault_overflow.c -- a test plugin whose outputs() writes four values
 * past the end of its output buffer where |beta| > 5 deg (fault.h): an
 * output added to the code but not to the descriptor.
 */
#define FAULT_NAME fault_overflow
static int overrun(double *y)
{
    for (int k = 0; k < 4; k++)
        y[9 + 2 + k] = 1.0; /* past the 9 standard and 2 extra outputs */
    return 0;
}
#define FAULT_OUTPUTS(s, x, y) overrun(y)
#include "fault.h"
