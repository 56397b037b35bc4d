/*
 * fmu_step.c -- the Co-Simulation side of an FMU's instance (see
 * fmu_inst.h): the FMU steps itself (plugin-api.h, ABI 1.3 step()); the
 * host sets its inputs, steps it by the communication step and reads its
 * outputs there.
 */
#include "model/fmu/fmu_inst.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "base/log.h"

static void tell(struct fmu_inst *I, int level, const char *msg)
{
    if (I->host && I->host->log)
        I->host->log(I->host->host_data, level, msg);
}

/* The shown states and the outputs, read after a step or a start. */
static int cs_read(struct fmu_inst *I, double *x, double *y)
{
    const struct mmd_fmu *f = I->f;
    int rc;

    if (f->nxf && (rc = mmd_fmu_inst_get_real(I, I->svr, f->nxf, I->xf)) != 0)
        return rc;
    for (size_t i = 0; i < f->nx; i++)
        x[i] = I->xf[f->shown[i]];
    rc = mmd_fmu_inst_get_real(I, f->out_refs.vr, f->out_refs.n, I->outv);
    if (rc != 0)
        return rc;
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
        y[k] = mmd_map_expr_eval(&f->out[k], I->outv);
    for (size_t j = 0; j < f->nextra; j++)
        y[MMD_NUM_STD_OUTPUTS + j] = I->outv[f->extra_ref[j]];
    return 0;
}

int mmd_fmu_cs_step_start(void *inst, double t, double *x, int kept,
                          double *y)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    char err[512];
    int rc;

    (void)t;
    if (I->failed == 2)
        return -1;
    I->have_in = 0;
    if (kept && I->kept && I->ready) {
        rc = mmd_fmu_inst_status(I, OPS(I)->set_state(&I->fi),
                       NAME(I, MMD_FMI_SET_STATE));
        if (rc != 0)
            return rc;
        I->tcs = I->tkept;
        return cs_read(I, x, y);
    }
    /* A restart: reset, and the set-up again with the states from x
     * (the ones mmd does not see at their initial values). */
    memcpy(I->xf, I->x0f, f->nxf * sizeof *I->xf);
    for (size_t i = 0; i < f->nx; i++)
        I->xf[f->shown[i]] = x[i];
    I->last_error[0] = '\0';
    if ((rc = mmd_fmu_inst_reset(I)) != 0)
        return rc;
    if (mmd_fmu_inst_setup(I, I->xf, err, sizeof err) != 0) {
        tell(I, MMD_LOG_ERROR, err);
        return -1;
    }
    return cs_read(I, x, y);
}

int mmd_fmu_cs_step(void *inst, double h, const double *u, double *x,
                    double *y)
{
    struct fmu_inst *I = inst;
    int rc;

    if (!I->ready)
        return -1;
    if ((rc = mmd_fmu_inst_push_inputs(I, u)) != 0)
        return rc;
    rc = mmd_fmu_inst_status(I, OPS(I)->do_step(&I->fi, I->tcs, h),
                   NAME(I, MMD_FMI_DO_STEP));
    if (rc != 0)
        return rc;
    I->tcs += h;
    return cs_read(I, x, y);
}

int mmd_fmu_cs_step_keep(void *inst)
{
    struct fmu_inst *I = inst;
    int rc;

    if (!I->ready)
        return -1;
    rc = mmd_fmu_inst_status(I, OPS(I)->get_state(&I->fi), NAME(I, MMD_FMI_GET_STATE));
    I->kept = rc == 0;
    I->tkept = I->tcs;
    return rc == 0 ? 0 : -1;
}

/* What a Co-Simulation FMU cannot do: it has no derivatives to give. */
static int cs_none(struct fmu_inst *I, const char *what)
{
    char msg[200];

    snprintf(msg, sizeof msg, "a Co-Simulation FMU has no %s: it can only "
                              "be stepped (the dynamic method)", what);
    tell(I, MMD_LOG_ERROR, msg);
    return -1;
}

int mmd_fmu_cs_derivatives(void *inst, double t, const double *x,
                           const double *u, double *xdot)
{
    (void)t, (void)x, (void)u, (void)xdot;
    return cs_none(inst, "derivatives");
}

int mmd_fmu_cs_outputs(void *inst, double t, const double *x,
                       const double *u, double *y)
{
    (void)t, (void)x, (void)u, (void)y;
    return cs_none(inst, "outputs at a state of mmd's choosing");
}

