/*
 * integrator.c -- CVODE over model + law (see integrator.h).
 */
#include "integrator.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "log.h"

struct mmd_integrator {
    struct mmd_instance *mi;
    struct mmd_law law;
    size_t nx, n;
    SUNContext ctx;
    void *cv;
    N_Vector X, atol, dky;
    SUNMatrix A;
    SUNLinearSolver LS;
    double *y, *u, zero_u[MMD_NUM_INPUTS];
    const char *failure;
    long rhs_evals, steps;
    int nan_logged;
};

static int rhs(sunrealtype t, N_Vector Xv, N_Vector Xdotv, void *data)
{
    struct mmd_integrator *in = data;
    const double *X = N_VGetArrayPointer(Xv);
    double *Xdot = N_VGetArrayPointer(Xdotv);
    const struct mmd_model *m = in->mi->m;
    int rc;

    in->rhs_evals++;
    rc = m->outputs(in->mi->inst, t, X, in->zero_u, in->y);
    if (rc != 0)
        goto model_code;
    in->law.inputs(in->law.ctx, t, X + in->nx, in->y, in->u);
    rc = m->derivatives(in->mi->inst, t, X, in->u, Xdot);
    if (rc != 0)
        goto model_code;
    in->law.derivs(in->law.ctx, t, X + in->nx, in->y, in->u, Xdot + in->nx);
    for (size_t i = 0; i < in->n; i++)
        if (!isfinite(Xdot[i])) {
            if (!in->nan_logged)
                mmd_log(MMD_LOG_WARNING,
                        "%s: non-finite derivative of %s at t=%g s",
                        m->name, i < in->nx ? m->states[i].name : "host state",
                        t);
            in->nan_logged = 1;
            in->failure = "model_nan";
            return 1; /* let CVODE cut the step; repeated, it gives up */
        }
    return 0;
model_code:
    in->failure = rc < 0 ? "model_error" : in->failure;
    return rc;
}

/* CVODE reports through our return codes; keep its own printing quiet. */
static void silent(int code, const char *module, const char *function,
                   char *msg, void *data)
{
    (void)code; (void)module; (void)function; (void)msg; (void)data;
}

struct mmd_integrator *mmd_integrator_create(struct mmd_instance *mi,
                                             const struct mmd_law *law,
                                             double rtol, char *err,
                                             size_t errlen)
{
    struct mmd_integrator *in = calloc(1, sizeof *in);
    double *atol;

    if (!in)
        goto oom;
    in->mi = mi;
    in->law = *law;
    in->nx = mi->nx;
    in->n = mi->nx + law->n;
    in->y = calloc(mi->ny, sizeof *in->y);
    in->u = calloc(MMD_NUM_INPUTS, sizeof *in->u);
    if (!in->y || !in->u)
        goto oom;
    if (SUNContext_Create(NULL, &in->ctx) != 0)
        goto fail;
    in->X = N_VNew_Serial((sunindextype)in->n, in->ctx);
    in->atol = N_VNew_Serial((sunindextype)in->n, in->ctx);
    in->dky = N_VNew_Serial((sunindextype)in->n, in->ctx);
    if (!in->X || !in->atol || !in->dky)
        goto oom;
    atol = N_VGetArrayPointer(in->atol);
    for (size_t i = 0; i < in->nx; i++)
        atol[i] = rtol * mi->m->states[i].nominal;
    for (size_t i = 0; i < law->n; i++)
        atol[in->nx + i] = rtol * law->nominal[i];
    N_VConst(0.0, in->X);
    in->cv = CVodeCreate(CV_BDF, in->ctx);
    if (!in->cv)
        goto fail;
    if (CVodeInit(in->cv, rhs, 0.0, in->X) != CV_SUCCESS)
        goto fail;
    if (CVodeSVtolerances(in->cv, rtol, in->atol) != CV_SUCCESS)
        goto fail;
    CVodeSetUserData(in->cv, in);
    CVodeSetErrHandlerFn(in->cv, silent, NULL);
    CVodeSetMaxNumSteps(in->cv, 20000);
    in->A = SUNDenseMatrix((sunindextype)in->n, (sunindextype)in->n, in->ctx);
    in->LS = SUNLinSol_Dense(in->X, in->A, in->ctx);
    if (!in->A || !in->LS)
        goto oom;
    if (CVodeSetLinearSolver(in->cv, in->LS, in->A) != CV_SUCCESS)
        goto fail;
    return in;
oom:
    snprintf(err, errlen, "out of memory creating the integrator");
    mmd_integrator_free(in);
    return NULL;
fail:
    snprintf(err, errlen, "cannot set up CVODE");
    mmd_integrator_free(in);
    return NULL;
}

void mmd_integrator_free(struct mmd_integrator *in)
{
    if (!in)
        return;
    if (in->cv)
        CVodeFree(&in->cv);
    if (in->LS)
        SUNLinSolFree(in->LS);
    if (in->A)
        SUNMatDestroy(in->A);
    if (in->X)
        N_VDestroy(in->X);
    if (in->atol)
        N_VDestroy(in->atol);
    if (in->dky)
        N_VDestroy(in->dky);
    if (in->ctx)
        SUNContext_Free(&in->ctx);
    free(in->y);
    free(in->u);
    free(in);
}

size_t mmd_integrator_size(const struct mmd_integrator *in)
{
    return in->n;
}

int mmd_integrator_reset(struct mmd_integrator *in, double t0,
                         const double *X0)
{
    memcpy(N_VGetArrayPointer(in->X), X0, in->n * sizeof *X0);
    in->failure = NULL;
    in->nan_logged = 0;
    return CVodeReInit(in->cv, t0, in->X) == CV_SUCCESS ? 0 : -1;
}

static int finish(struct mmd_integrator *in, int flag)
{
    if (flag >= 0)
        return 0;
    if (!in->failure || flag != CV_RHSFUNC_FAIL) {
        if (flag == CV_TOO_MUCH_WORK)
            in->failure = "too_much_work";
        else if (flag == CV_RHSFUNC_FAIL || flag == CV_FIRST_RHSFUNC_ERR ||
                 flag == CV_REPTD_RHSFUNC_ERR || flag == CV_UNREC_RHSFUNC_ERR)
            in->failure = in->failure ? in->failure : "model_error";
        else if (!in->failure)
            in->failure = "integrator_failure";
    }
    return -1;
}

int mmd_integrator_step(struct mmd_integrator *in, double tstop, double *t)
{
    sunrealtype tr;
    int flag;

    CVodeSetStopTime(in->cv, tstop);
    flag = CVode(in->cv, tstop, in->X, &tr, CV_ONE_STEP);
    *t = tr;
    in->steps++;
    return finish(in, flag);
}

int mmd_integrator_advance(struct mmd_integrator *in, double tout, double *t)
{
    sunrealtype tr;
    int flag = CVode(in->cv, tout, in->X, &tr, CV_NORMAL);

    *t = tr;
    return finish(in, flag);
}

const double *mmd_integrator_state(const struct mmd_integrator *in)
{
    return N_VGetArrayPointer(in->X);
}

int mmd_integrator_rate(struct mmd_integrator *in, double t, double *Xdot)
{
    if (CVodeGetDky(in->cv, t, 1, in->dky) != CV_SUCCESS)
        return -1;
    memcpy(Xdot, N_VGetArrayPointer(in->dky), in->n * sizeof *Xdot);
    return 0;
}

int mmd_integrator_eval(struct mmd_integrator *in, double t, const double *X,
                        double *u, double *y)
{
    const struct mmd_model *m = in->mi->m;
    int rc = m->outputs(in->mi->inst, t, X, in->zero_u, y);

    if (rc != 0)
        return rc;
    in->law.inputs(in->law.ctx, t, X + in->nx, y, u);
    return m->outputs(in->mi->inst, t, X, u, y);
}

const char *mmd_integrator_failure(const struct mmd_integrator *in)
{
    return in->failure ? in->failure : "none";
}

long mmd_integrator_rhs_evals(const struct mmd_integrator *in)
{
    return in->rhs_evals;
}

long mmd_integrator_steps(const struct mmd_integrator *in)
{
    return in->steps;
}
