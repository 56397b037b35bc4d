/*
 * call.c -- the call record's names, the heartbeat and the output guard
 * (see call.h).
 */
#include "model/call.h"
#include "base/mem.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const mmd_call_names[MMD_CALL_COUNT] = {
    "host", "load", "create", "set_param", "get_param", "setup",
    "get_constants", "initial_state", "velocities", "derivatives", "outputs",
    "destroy", "param_inert", "step_start", "step", "step_keep"};

_Thread_local struct mmd_call_rec *mmd_call_now;
atomic_ulong *mmd_heartbeat;

void mmd_call_where(const struct mmd_call_rec *r, char *buf, size_t len)
{
    int c = atomic_load(&r->call);

    if (c <= MMD_CALL_HOST || c >= MMD_CALL_COUNT)
        snprintf(buf, len, "in the host, before any model call");
    else
        snprintf(buf, len, "%s %s", atomic_load(&r->inside) ? "in" : "after",
                 mmd_call_names[c]);
}

/* 32 doubles (256 bytes) of guard: an overrun by a few outputs, the common
 * mistake (an extra output added to outputs() but not to the descriptor),
 * lands in it.  The pattern is a NaN payload no computation produces. */
#define GUARD_N 32
#define GUARD_BITS 0x7ff4dead5afe0bad

double *mmd_outputs_alloc(size_t n)
{
    double *y = mmd_xcalloc(n + GUARD_N, sizeof *y);
    uint64_t g = GUARD_BITS;

    if (y)
        for (size_t k = 0; k < GUARD_N; k++)
            memcpy(&y[n + k], &g, sizeof g);
    return y;
}

int mmd_outputs_intact(double *y, size_t n)
{
    uint64_t g = GUARD_BITS;
    int intact = 1;

    for (size_t k = 0; k < GUARD_N; k++)
        if (memcmp(&y[n + k], &g, sizeof g) != 0) {
            memcpy(&y[n + k], &g, sizeof g);   /* armed for the next call */
            intact = 0;
        }
    return intact;
}

