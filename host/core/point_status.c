/*
 * point_status.c -- the words of enum mmd_point_status (see
 * point_status.h).
 */
#include "core/point_status.h"

#include <string.h>

static const char *const names[MMD_POINT_NUM_STATUSES] = {
    [MMD_POINT_NONE] = "none",
    [MMD_POINT_OK] = "ok",
    [MMD_POINT_TIMEOUT] = "timeout",
    [MMD_POINT_TOO_MUCH_WORK] = "too_much_work",
    [MMD_POINT_MODEL_ERROR] = "model_error",
    [MMD_POINT_MODEL_NAN] = "model_nan",
    [MMD_POINT_INTEGRATOR_FAILURE] = "integrator_failure",
    [MMD_POINT_SOLVER_FAILURE] = "solver_failure",
    [MMD_POINT_NO_CONVERGENCE] = "no_convergence",
    [MMD_POINT_RESIDUAL] = "residual",
    [MMD_POINT_CRASHED_SIGSEGV] = "crashed:SIGSEGV",
    [MMD_POINT_CRASHED_SIGBUS] = "crashed:SIGBUS",
    [MMD_POINT_CRASHED_SIGFPE] = "crashed:SIGFPE",
    [MMD_POINT_CRASHED_SIGILL] = "crashed:SIGILL",
    [MMD_POINT_CRASHED_SIGABRT] = "crashed:SIGABRT",
    [MMD_POINT_CRASHED_SIGKILL] = "crashed:SIGKILL",
    [MMD_POINT_CRASHED_OTHER] = "crashed:OTHER",
    [MMD_POINT_EXITED_0] = "exited:0",
    [MMD_POINT_EXITED_1] = "exited:1",
    [MMD_POINT_EXITED_OTHER] = "exited:OTHER",
    [MMD_POINT_HUNG] = "hung",
    [MMD_POINT_MODEL_RETRIES] = "model_retries",
    [MMD_POINT_OVERWROTE_OUTPUTS] = "overwrote_outputs",
    [MMD_POINT_ABANDONED] = "abandoned",
    [MMD_POINT_INTERRUPTED] = "interrupted",
};

int mmd_point_status_misconduct(int status)
{
    return (status >= MMD_POINT_CRASHED_SIGSEGV &&
            status <= MMD_POINT_HUNG) ||
           status == MMD_POINT_OVERWROTE_OUTPUTS;
}

const char *mmd_point_status_name(int status)
{
    if (status < 0 || status >= MMD_POINT_NUM_STATUSES || !names[status])
        return "unknown";
    return names[status];
}

int mmd_point_status_parse(const char *word, enum mmd_point_status *status)
{
    for (int k = 0; k < MMD_POINT_NUM_STATUSES; k++)
        if (names[k] && strcmp(word, names[k]) == 0) {
            *status = (enum mmd_point_status)k;
            return 0;
        }
    return -1;
}
