/*
 * integrator.c -- CVODE over model + law (see integrator.h).
 */
#include "solve/integrator.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "model/call.h"
#include "solve/linsol.h"
#include "base/log.h"
#include "solve/sundials_compat.h"
#include "base/mem.h"

/* Recoverable failures (a return > 0 or a non-finite value) a run may
 * have before it is given up: CVODE answers each by cutting the step and
 * trying again, and a model that returns NaN past some state would
 * otherwise be followed along that edge in ever smaller steps (20,000
 * steps a point).  A converging point of the shipped models has none;
 * CVODE's own limit of 10 failures per step stays in force below this. */
#define MAX_RECOVERABLE 20

struct mmd_integrator {
    struct mmd_instance *mi;
    struct mmd_law law;
    size_t nx, n;
    SUNContext ctx;
    struct mmd_sun_source source; /* CVODE's messages: from this model */
    void *cv;
    N_Vector X, dky;
    SUNMatrix A;
    SUNLinearSolver LS;
    double *y, *u, zero_u[MMD_NUM_INPUTS];
    int has_velocities;    /* the model provides velocities() (ABI 1.1) */
    double *nominal;       /* per state, for difference increments      */
    SUNMatrix J_saved;     /* the last Jacobian this integrator formed  */
    int have_jac, reuse_jac;
    double h_reused;
    enum mmd_point_status failure; /* MMD_POINT_NONE: none yet */
    long rhs_evals, steps;
    int recoverable;       /* failures > 0 since the last reset            */
    double rtol;           /* the tolerance the weights use now         */
};

/* Error weights as CVODE's own for rtol and atol_i = rtol * nominal_i, with
 * an rtol the caller may change between steps (mmd_integrator_tolerance). */
static int weights(N_Vector Xv, N_Vector wv, void *data)
{
    struct mmd_integrator *in = data;
    const double *X = N_VGetArrayPointer(Xv);
    double *w = N_VGetArrayPointer(wv);

    for (size_t i = 0; i < in->n; i++)
        w[i] = 1.0 / (in->rtol * (fabs(X[i]) + in->nominal[i]));
    return 0;
}

void mmd_integrator_tolerance(struct mmd_integrator *in, double rtol)
{
    in->rtol = rtol;
}

/* The model's velocities (or outputs with zero inputs) into y, a
 * guarded buffer (mmd_outputs_alloc). */
static int model_velocities(struct mmd_integrator *in, double t,
                            const double *X, double *y)
{
    if (in->has_velocities)
        return mmd_model_velocities(in->mi, X, y);
    return mmd_model_outputs(in->mi, t, X, in->zero_u, y);
}

static int rhs(sunrealtype t, N_Vector Xv, N_Vector Xdotv, void *data)
{
    struct mmd_integrator *in = data;
    const double *X = N_VGetArrayPointer(Xv);
    double *Xdot = N_VGetArrayPointer(Xdotv);
    int rc;

    in->rhs_evals++;
    rc = model_velocities(in, t, X, in->y);
    if (rc != 0)
        goto model_code;
    in->law.inputs(in->law.ctx, t, X + in->nx, in->y, in->u);
    rc = mmd_model_derivatives(in->mi, t, X, in->u, Xdot);
    if (rc != 0)
        goto model_code;
    in->law.derivs(in->law.ctx, t, X + in->nx, in->y, in->u, Xdot + in->nx);
    for (size_t i = 0; i < in->n; i++)
        if (!isfinite(Xdot[i])) {
            in->failure = MMD_POINT_MODEL_NAN;
            /* let CVODE cut the step, a bounded number of times */
            return ++in->recoverable > MAX_RECOVERABLE ? -1 : 1;
        }
    return 0;
model_code:
    if (rc == MMD_MODEL_OVERWROTE)
        in->failure = MMD_POINT_OVERWROTE_OUTPUTS;
    else if (rc < 0)
        in->failure = MMD_POINT_MODEL_ERROR;
    else if (++in->recoverable > MAX_RECOVERABLE) {
        in->failure = MMD_POINT_MODEL_RETRIES;
        return -1;
    }
    return rc;
}

/* Forward-difference Jacobian, as CVODE's own but with increments from
 * the state nominals, kept so that a warm-started point begins with its
 * neighbour's (mmd_integrator_reset, keep = 1).  CVODE asks for a new one
 * at every attempt of the first step; the neighbour's serves again after a
 * failed error test (a new, smaller step), and is replaced only when Newton
 * failed with it (asked again at the same step) or once a step is taken. */
static int jacobian(sunrealtype t, N_Vector Xv, N_Vector fX, SUNMatrix J,
                    void *data, N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
    struct mmd_integrator *in = data;
    double *X = N_VGetArrayPointer(Xv), *f0 = N_VGetArrayPointer(fX);
    double *f1 = N_VGetArrayPointer(tmp1);
    int rc;

    (void)tmp2;
    (void)tmp3;
    if (in->reuse_jac && in->have_jac) {
        long nst = 1;
        double h = 0.0;
        /* Should either fail, the Jacobian is formed afresh below. */
        if (CVodeGetNumSteps(in->cv, &nst) == CV_SUCCESS &&
            CVodeGetCurrentStep(in->cv, &h) == CV_SUCCESS && nst == 0 &&
            h != in->h_reused) {
            in->h_reused = h;
            return SUNMatCopy(in->J_saved, J) == 0 ? 0 : -1;
        }
    }
    in->reuse_jac = 0;
    for (size_t j = 0; j < in->n; j++) {
        double xj = X[j];
        double h = 1.5e-8 * fmax(fabs(xj), in->nominal[j]);
        double *col = SUNDenseMatrix_Column(J, (sunindextype)j);
        X[j] = xj + h;
        h = X[j] - xj;
        rc = rhs(t, Xv, tmp1, in);
        X[j] = xj;
        if (rc != 0)
            return rc;
        for (size_t i = 0; i < in->n; i++)
            col[i] = (f1[i] - f0[i]) / h;
    }
    in->have_jac = SUNMatCopy(J, in->J_saved) == 0;
    return 0;
}

struct mmd_integrator *mmd_integrator_create(struct mmd_instance *mi,
                                             const struct mmd_law *law,
                                             double rtol, char *err,
                                             size_t errlen)
{
    struct mmd_integrator *in = mmd_xcalloc(1, sizeof *in);
    int flag;

    if (!in) {
        mmd_nomem_printf(err, errlen, "out of memory creating the integrator");
        return NULL;
    }
    in->mi = mi;
    in->law = *law;
    in->nx = mi->nx;
    in->n = mi->nx + law->n;
    in->has_velocities = mmd_model_has_velocities(mi->m);
    in->y = mmd_outputs_alloc(mi->ny);
    in->u = mmd_xcalloc(MMD_NUM_INPUTS, sizeof *in->u);
    if (!in->y || !in->u)
        goto oom;
    if (mmd_sun_context(&in->ctx, err, errlen) < 0)
        goto oom;
    in->X = N_VNew_Serial((sunindextype)in->n, in->ctx);
    in->dky = N_VNew_Serial((sunindextype)in->n, in->ctx);
    if (!in->X || !in->dky)
        goto oom;
    in->nominal = mmd_xcalloc(in->n, sizeof *in->nominal);
    if (!in->nominal)
        goto oom;
    for (size_t i = 0; i < in->nx; i++)
        in->nominal[i] = mi->m->states[i].nominal;
    for (size_t i = 0; i < law->n; i++)
        in->nominal[in->nx + i] = law->nominal[i];
    N_VConst(0.0, in->X);
    in->cv = CVodeCreate(CV_BDF, in->ctx);
    if (!in->cv)
        goto oom; /* CVodeCreate fails only for memory */
    in->rtol = rtol;
    if (mmd_sun_cvode_messages(in->cv, in->ctx, &in->source, mi->m->name, err,
                               errlen) < 0)
        goto fail;
    in->A = SUNDenseMatrix((sunindextype)in->n, (sunindextype)in->n, in->ctx);
    in->LS = mmd_linsol_lapack(in->n, in->ctx);
    in->J_saved = SUNDenseMatrix((sunindextype)in->n, (sunindextype)in->n,
                                 in->ctx);
    if (!in->A || !in->LS || !in->J_saved)
        goto oom;
#define CV_CALL(call, ...)                                    \
    if ((flag = call(__VA_ARGS__)) != CV_SUCCESS) {           \
        if (flag == CV_MEM_FAIL)                              \
            goto oom;                                         \
        mmd_cvode_error(err, errlen, #call, flag);            \
        goto fail;                                            \
    }
    /* The linear-solver interface's calls return CVLS_* flags, which
     * share numbers with the CV_* ones (CVLS_MEM_FAIL is CV_CONV_FAILURE's
     * -4): their names come from CVodeGetLinReturnFlagName. */
#define CVLS_CALL(call, ...)                                  \
    if ((flag = call(__VA_ARGS__)) != CVLS_SUCCESS) {         \
        if (flag == CVLS_MEM_FAIL)                            \
            goto oom;                                         \
        mmd_cvode_ls_error(err, errlen, #call, flag);         \
        goto fail;                                            \
    }
    CV_CALL(CVodeInit, in->cv, rhs, 0.0, in->X);
    CV_CALL(CVodeSetUserData, in->cv, in);
    CV_CALL(CVodeWFtolerances, in->cv, weights);
    CV_CALL(CVodeSetMaxNumSteps, in->cv, 20000);
    /* Convergence is judged after every step; at a loose tolerance (the
     * dynamic method's transient) steps of seconds ran past t_max between
     * two checks. */
    CV_CALL(CVodeSetMaxStep, in->cv, 0.5);
    /* Near the limits the controlled car has lightly damped modes at tens
     * of rad/s; with long steps BDF of order 3-5 is not stable there and
     * kept a CN oscillation of 3e-6 alive for 30 s.  CVODE's stability
     * limit detection lowers the order when that happens. */
    CV_CALL(CVodeSetStabLimDet, in->cv, SUNTRUE);
    CVLS_CALL(CVodeSetLinearSolver, in->cv, in->LS, in->A);
    CVLS_CALL(CVodeSetJacFn, in->cv, jacobian);
#undef CV_CALL
#undef CVLS_CALL
    return in;
oom:
    mmd_nomem_printf(err, errlen, "out of memory creating the integrator");
    mmd_integrator_free(in);
    return NULL;
fail:
    {
        char why[512];
        snprintf(why, sizeof why, "%s", err);
        snprintf(err, errlen, "cannot set up CVODE for %s: %s", mi->m->name,
                 why);
    }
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
    if (in->J_saved)
        SUNMatDestroy(in->J_saved);
    if (in->X)
        N_VDestroy(in->X);
    if (in->dky)
        N_VDestroy(in->dky);
    if (in->ctx)
        SUNContext_Free(&in->ctx);
    free(in->y);
    free(in->u);
    free(in->nominal);
    free(in);
}

size_t mmd_integrator_size(const struct mmd_integrator *in)
{
    return in->n;
}

/* A CVODE call that failed between steps: said in the debug log with the
 * model, the call and its flag (off the hot path: only on failure). */
static int call_failed(struct mmd_integrator *in, const char *call, int flag)
{
    char why[256];

    mmd_cvode_error(why, sizeof why, call, flag);
    mmd_log(MMD_LOG_DEBUG, "%s: %s", in->mi->m->name, why);
    in->failure = MMD_POINT_INTEGRATOR_FAILURE;
    return -1;
}

int mmd_integrator_reset(struct mmd_integrator *in, double t0,
                         const double *X0, int keep_jacobian, double h0)
{
    int flag;

    memcpy(N_VGetArrayPointer(in->X), X0, in->n * sizeof *X0);
    in->reuse_jac = keep_jacobian;
    in->h_reused = 0.0;
    in->failure = MMD_POINT_NONE;
    in->recoverable = 0;
    if ((flag = CVodeReInit(in->cv, t0, in->X)) != CV_SUCCESS)
        return call_failed(in, "CVodeReInit", flag);
    if ((flag = CVodeSetInitStep(in->cv, h0)) != CV_SUCCESS)
        return call_failed(in, "CVodeSetInitStep", flag);
    return 0;
}

/* CVode's flag into a status word for the point (and the debug log). */
static int finish(struct mmd_integrator *in, int flag)
{
    char why[256];

    if (flag >= 0)
        return 0;
    mmd_cvode_error(why, sizeof why, "CVode", flag);
    mmd_log(MMD_LOG_DEBUG, "%s: %s", in->mi->m->name, why);
    if (in->failure == MMD_POINT_NONE || flag != CV_RHSFUNC_FAIL) {
        if (flag == CV_TOO_MUCH_WORK)
            in->failure = MMD_POINT_TOO_MUCH_WORK;
        else if (flag == CV_RHSFUNC_FAIL || flag == CV_FIRST_RHSFUNC_ERR ||
                 flag == CV_REPTD_RHSFUNC_ERR || flag == CV_UNREC_RHSFUNC_ERR)
            in->failure = in->failure != MMD_POINT_NONE ? in->failure
                                                        : MMD_POINT_MODEL_ERROR;
        else if (in->failure == MMD_POINT_NONE)
            in->failure = MMD_POINT_INTEGRATOR_FAILURE;
    }
    return -1;
}

int mmd_integrator_step(struct mmd_integrator *in, double tstop, double *t)
{
    sunrealtype tr;
    int flag;

    if ((flag = CVodeSetStopTime(in->cv, tstop)) != CV_SUCCESS)
        return call_failed(in, "CVodeSetStopTime", flag);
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
    int flag = CVodeGetDky(in->cv, t, 1, in->dky);

    if (flag != CV_SUCCESS)
        return call_failed(in, "CVodeGetDky", flag);
    memcpy(Xdot, N_VGetArrayPointer(in->dky), in->n * sizeof *Xdot);
    return 0;
}

int mmd_integrator_eval(struct mmd_integrator *in, double t, const double *X,
                        double *u, double *y)
{
    int rc = model_velocities(in, t, X, in->y);

    if (rc != 0)
        return rc;
    in->law.inputs(in->law.ctx, t, X + in->nx, in->y, u);
    /* Into our own guarded buffer: the caller's may be shared with the
     * parent process. */
    rc = mmd_model_outputs(in->mi, t, X, u, in->y);
    if (rc == 0)
        memcpy(y, in->y, in->mi->ny * sizeof *y);
    return rc;
}

enum mmd_point_status mmd_integrator_failure(const struct mmd_integrator *in)
{
    return in->failure;
}

long mmd_integrator_rhs_evals(const struct mmd_integrator *in)
{
    return in->rhs_evals;
}

long mmd_integrator_steps(const struct mmd_integrator *in)
{
    return in->steps;
}
