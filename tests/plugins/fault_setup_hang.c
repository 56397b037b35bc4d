/*
 * fault_setup_hang.c -- a test plugin whose setup() never returns.
 */
#define FAULT_NAME fault_setup_hang
#define BICYCLE_AT_SETUP(s)                                                \
    do {                                                                   \
        for (volatile int spin = 1; spin;)                                 \
            ;                                                              \
    } while (0)
#include "fault.h"
