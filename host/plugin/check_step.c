/*
 * check_step.c -- the check of a model that steps itself (ABI 1.3 step(),
 * a Co-Simulation FMU): started at the sample's first point from its
 * initial_state(), stepped for 0.2 s at the model's communication step
 * with the inputs at zero, every output stays finite; where it can keep
 * its state, a start from the kept state repeats the same steps bit for
 * bit.
 */
#include "plugin/check.h"

#include <math.h>

#include "base/mem.h"
#include "solve/solver.h"

/* Steps from the current state; 0, or the first failing step's code
 * into *rc with its number in *at. */
static int run_steps(const struct mmd_instance *mi, double h, long n,
                     double *x, double *y, int *rc, long *at)
{
    double u[MMD_NUM_INPUTS] = {0};

    for (long k = 0; k < n; k++) {
        if ((*rc = mmd_model_step(mi, h, u, x, y)) != 0) {
            *at = k;
            return -1;
        }
        for (size_t i = 0; i < mi->ny; i++)
            if (!isfinite(y[i])) {
                *rc = 0;
                *at = k;
                return -2;
            }
    }
    return 0;
}

void mmd_plugin_check_step(struct check_ctx *c, struct mmd_check_result *r)
{
    const struct mmd_instance *mi = &c->mi;
    struct mmd_op op = {SPEED_KPH * MMD_MPS_PER_KPH, 0.0, 0.0, 0.0};
    double h = mmd_stepping_comm_step(c->m, 0.0);
    long n = (long)ceil(0.2 / h), at = 0;
    double *x = mmd_xcalloc(mi->nx + 1, sizeof *x);
    double *x2 = mmd_xcalloc(mi->nx + 1, sizeof *x2);
    double *y = mmd_outputs_alloc(mi->ny), *y2 = mmd_outputs_alloc(mi->ny);
    int rc = 0, got;

    if (!x || !x2 || !y || !y2) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        goto out;
    }
    if ((rc = mmd_model_initial_state(mi, &op, x)) != 0) {
        say(r, MMD_CHECK_FAIL, "initial_state() returned %d straight ahead "
            "at %.0f km/h", rc, SPEED_KPH);
        goto out;
    }
    if ((rc = mmd_model_step_start(mi, 0.0, x, 0, y)) != 0) {
        say(r, MMD_CHECK_FAIL, "step_start() returned %d straight ahead at "
            "%.0f km/h", rc, SPEED_KPH);
        goto out;
    }
    if ((got = run_steps(mi, h, n, x, y, &rc, &at)) != 0) {
        say(r, MMD_CHECK_FAIL, "step %ld of %g s %s straight ahead at "
            "%.0f km/h with zero inputs", at + 1, h,
            got == -1 ? "failed" : "gave a non-finite output", SPEED_KPH);
        (void)rc;
        goto out;
    }
    if (!mmd_model_can_keep(c->m)) {
        say(r, MMD_CHECK_PASS, "%ld steps of %g s straight ahead, every "
            "output finite (no kept state to repeat from)", n, h);
        goto out;
    }
    if (mmd_model_step_keep(mi) != 0) {
        say(r, MMD_CHECK_FAIL, "step_keep() failed after %ld steps", n);
        goto out;
    }
    memcpy(x2, x, mi->nx * sizeof *x);
    if (run_steps(mi, h, 10, x2, y2, &rc, &at) != 0 ||
        mmd_model_step_start(mi, 0.0, x, 1, y) != 0 ||
        run_steps(mi, h, 10, x, y, &rc, &at) != 0) {
        say(r, MMD_CHECK_FAIL, "stepping on from the kept state failed");
        goto out;
    }
    if (memcmp(x, x2, mi->nx * sizeof *x) || memcmp(y, y2, mi->ny * sizeof *y))
        say(r, MMD_CHECK_FAIL, "10 steps from the kept state differ from the "
            "same 10 steps before: step_keep() does not keep the whole state");
    else
        say(r, MMD_CHECK_PASS, "%ld steps of %g s straight ahead, every "
            "output finite; 10 steps from the kept state repeat bit for bit",
            n, h);
out:
    free(x);
    free(x2);
    free(y);
    free(y2);
}
