/*
 * steady.c -- the direct point solver: the steady state of the model at
 * (steer, beta, speed) solved with SUNDIALS KINSOL, Newton with a line
 * search and a dense finite-difference Jacobian.
 *
 * Unknowns: every model state, the tether moment and the drive torque.
 * Equations: every state derivative = 0, sideslip = beta, path speed = V
 * (the same constraints the dynamic method's loops enforce, so the two
 * methods solve for the same point).  It needs nothing beyond the v1 ABI.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <kinsol/kinsol.h>
#include <kinsol/kinsol_ls.h>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "model/call.h"
#include "solve/linsol.h"
#include "core/scales.h"
#include "base/log.h"
#include "solve/solver.h"
#include "solve/sundials_compat.h"
#include "base/mem.h"

/* Recoverable failures (a return > 0 or a non-finite residual) a point
 * may have before it is given up; KINSOL's line search answers each by a
 * shorter step (see integrator.c for the same bound). */
#define MAX_RECOVERABLE 20

struct steady {
    struct mmd_instance *mi;
    size_t nx, n;
    struct mmd_op op;          /* the point being solved           */
    double wl;                 /* W l: scale of the tether moment  */
    double wr;                 /* W R: scale of the drive torque   */
    double tol;                /* max scaled residual at a solution */
    SUNContext ctx;
    struct mmd_sun_source source; /* KINSOL's messages: from this model */
    void *kin;
    N_Vector z, uscale, fscale, F;
    SUNMatrix J;
    SUNLinearSolver LS;
    double *y;
    long evals;
    int model_failed;          /* 1 error, 2 non-finite, 3 retries, 4 overrun */
    int recoverable;
    int fresh;          /* the next solve forms its own Jacobian        */
    int has_velocities; /* the model provides velocities() (ABI 1.1) */
};

/* F(z): state derivatives and the two constraints, all scaled to O(1) by
 * KINSOL's fscale. */
static int residual_of(struct steady *s, const double *z, double *F)
{
    double u[MMD_NUM_INPUTS] = {s->op.steer, z[s->nx], z[s->nx + 1]};
    int rc;

    s->evals++;
    if (s->has_velocities) {
        rc = mmd_model_velocities(s->mi, z, s->y);
    } else {
        rc = mmd_model_outputs(s->mi, 0.0, z, u, s->y);
        if (rc == MMD_MODEL_OVERWROTE) {
            s->model_failed = 4;
            return -1;
        }
    }
    if (rc == 0)
        rc = mmd_model_derivatives(s->mi, 0.0, z, u, F);
    if (rc < 0) {
        s->model_failed = 1;
        return -1;
    }
    if (rc == 0) {
        F[s->nx] = atan2(s->y[MMD_OUT_VY], s->y[MMD_OUT_VX]) - s->op.beta;
        F[s->nx + 1] = hypot(s->y[MMD_OUT_VX], s->y[MMD_OUT_VY]) - s->op.speed;
        for (size_t i = 0; i < s->n && rc == 0; i++)
            if (!isfinite(F[i]))
                rc = 2;
    }
    if (rc == 0)
        return 0;
    if (++s->recoverable > MAX_RECOVERABLE) {
        s->model_failed = rc == 2 ? 2 : 3;
        return -1;
    }
    return 1;
}

static enum mmd_point_status model_failure(int code)
{
    switch (code) {
    case 2: return MMD_POINT_MODEL_NAN;
    case 3: return MMD_POINT_MODEL_RETRIES;
    case 4: return MMD_POINT_OVERWROTE_OUTPUTS;
    default: return MMD_POINT_MODEL_ERROR;
    }
}

static int residual(N_Vector zv, N_Vector Fv, void *data)
{
    return residual_of(data, N_VGetArrayPointer(zv), N_VGetArrayPointer(Fv));
}

int mmd_steady_residual(void *ctx, double steer, double beta, const double *z,
                        double *F)
{
    struct steady *s = ctx;

    s->op.steer = steer;
    s->op.beta = beta;
    return residual_of(s, z, F);
}

int mmd_steady_set_jacobian(void *ctx, const double *J)
{
    struct steady *s = ctx;

    memcpy(SUNDenseMatrix_Data(s->J), J, s->n * s->n * sizeof *J);
    if (SUNLinSolSetup(s->LS, s->J) != 0)
        return -1;
    s->fresh = 0;   /* the next solve starts with this one */
    return 0;
}

const double *mmd_steady_unit_scale(void *ctx)
{
    struct steady *s = ctx;

    return N_VGetArrayPointer(s->uscale);
}

static int st_guess(void *ctx, const struct mmd_op *op,
                    const struct mmd_point *near, double *X)
{
    struct steady *s = ctx;
    struct mmd_op at = *op;
    int rc;

    at.yaw_rate = near ? near->y[MMD_OUT_R] : 0.0;

    X[s->nx] = near ? near->mz_ext : 0.0;
    X[s->nx + 1] = near ? near->drive : 0.0;
    s->fresh = 1;
    rc = mmd_model_initial_state(s->mi, &at, X);
    return rc;
}

/* A KINSOL call that failed: its name and flag, for the debug log or an
 * error message. */
#define KIN_CALL(call, ...)                                           \
    if ((flag = call(__VA_ARGS__)) != KIN_SUCCESS) {                  \
        if (flag == KIN_MEM_FAIL)                                     \
            mmd_nomem_printf(err, errlen, #call ": out of memory");   \
        else                                                          \
            mmd_kinsol_error(err, errlen, #call, flag);               \
        goto fail;                                                    \
    }

/* A KINSOL object with our settings.  A line starts with a new one: KINSOL
 * keeps state across calls that decides when it forms a new Jacobian, and
 * with the old object a 3-DOF line's results depended on the lines its
 * thread had solved before (-j 1 and -j 2 differed in the last digits).
 * Returns 0, or -1 with a message. */
static int kin_start(struct steady *s, char *err, size_t errlen)
{
    int flag;

    if (s->kin)
        KINFree(&s->kin);
    s->kin = KINCreate(s->ctx);
    if (!s->kin) {
        mmd_nomem_printf(err, errlen, "KINCreate: out of memory");
        return -1;
    }
    if (mmd_sun_kinsol_messages(s->kin, s->ctx, &s->source, s->mi->m->name,
                                err, errlen) < 0)
        goto fail;
    KIN_CALL(KINInit, s->kin, residual, s->z);
    KIN_CALL(KINSetUserData, s->kin, s);
    /* a KINLS_* flag, named by KINGetLinReturnFlagName */
    if ((flag = KINSetLinearSolver(s->kin, s->LS, s->J)) != KINLS_SUCCESS) {
        if (flag == KINLS_MEM_FAIL)
            mmd_nomem_printf(err, errlen, "KINSetLinearSolver: out of memory");
        else
            mmd_kinsol_ls_error(err, errlen, "KINSetLinearSolver", flag);
        goto fail;
    }
    /* scaled L2 norm: its max is then well inside the 1e-8 acceptance */
    KIN_CALL(KINSetFuncNormTol, s->kin, 1e-9);
    KIN_CALL(KINSetScaledStepTol, s->kin, 1e-14);
    KIN_CALL(KINSetNumMaxIters, s->kin, 100);
    return 0;
fail:
    KINFree(&s->kin);
    return -1;
}

static void st_forget(void *ctx)
{
    struct steady *s = ctx;
    char err[256];

    s->fresh = 1;
    /* On failure s->kin is NULL and st_solve says so for every point. */
    if (kin_start(s, err, sizeof err) < 0)
        mmd_log(MMD_LOG_ERROR, "%s: cannot set up KINSOL: %s", s->mi->m->name,
                err);
}

/* A KINSOL call between solves that failed: the point's status says so,
 * the debug log names the call and its flag (only on failure). */
static int kin_failed(struct steady *s, const char *call, int flag)
{
    char why[256];

    mmd_kinsol_error(why, sizeof why, call, flag);
    mmd_log(MMD_LOG_DEBUG, "%s: %s", s->mi->m->name, why);
    return -1;
}

static int setup_failed(struct steady *s, struct mmd_point *pt,
                        const char *call, int flag)
{
    pt->status = MMD_POINT_SOLVER_FAILURE;
    return kin_failed(s, call, flag);
}

/* Modified Newton (keep the Jacobian, a new one every max_setups
 * iterations) or full Newton from a fresh one. */
static int newton_mode(struct steady *s, struct mmd_point *pt, int keep,
                       long max_setups)
{
    int flag;

    if ((flag = KINSetNoInitSetup(s->kin, keep)) != KIN_SUCCESS)
        return setup_failed(s, pt, "KINSetNoInitSetup", flag);
    if ((flag = KINSetMaxSetupCalls(s->kin, max_setups)) != KIN_SUCCESS)
        return setup_failed(s, pt, "KINSetMaxSetupCalls", flag);
    return 0;
}

static int st_solve(void *ctx, const struct mmd_op *op, double *X,
                    struct mmd_point *pt)
{
    struct steady *s = ctx;
    double *z = N_VGetArrayPointer(s->z);
    const double *fs = N_VGetArrayPointer(s->fscale);
    const double *F = N_VGetArrayPointer(s->F);
    double worst = 0.0;
    long e0 = s->evals;
    int flag, iflag;

    if (!s->kin) {
        pt->status = MMD_POINT_SOLVER_FAILURE;
        return -1;
    }
    s->op = *op;
    s->model_failed = 0;
    s->recoverable = 0;
    memcpy(z, X, s->n * sizeof *z);
    /* A warm start keeps its neighbour's Jacobian (modified Newton, a new
     * one every 10 iterations or when progress stalls); the first point
     * of a line, or a retry, forms its own, so a line does not depend on
     * the lines solved before it on this thread.  Those do full Newton: a
     * Jacobian kept from a cold start's first guess made every later
     * point of the line converge linearly (rate ~0.05, 7 iterations). */
    if (newton_mode(s, pt, !s->fresh, s->fresh ? 1 : 10) < 0)
        return -1;
    flag = KINSol(s->kin, s->z, KIN_LINESEARCH, s->uscale, s->fscale);
    if ((iflag = KINGetNumNonlinSolvIters(s->kin, &pt->steps)) != KIN_SUCCESS)
        return setup_failed(s, pt, "KINGetNumNonlinSolvIters", iflag);
    if (flag < 0 && !s->fresh && !s->model_failed) {
        long retry = 0;
        kin_failed(s, "KINSol", flag);
        memcpy(z, X, s->n * sizeof *z);
        if (newton_mode(s, pt, SUNFALSE, 1) < 0)
            return -1;
        flag = KINSol(s->kin, s->z, KIN_LINESEARCH, s->uscale, s->fscale);
        if ((iflag = KINGetNumNonlinSolvIters(s->kin, &retry)) != KIN_SUCCESS)
            return setup_failed(s, pt, "KINGetNumNonlinSolvIters", iflag);
        pt->steps += retry;
    }
    if (flag < 0)
        kin_failed(s, "KINSol", flag);
    s->fresh = 0;
    memcpy(X, z, s->n * sizeof *X);
    pt->sim_time = 0.0;
    if (s->model_failed || flag < 0) {
        pt->rhs_evals = s->evals - e0;
        pt->status = s->model_failed ? model_failure(s->model_failed)
                                     : MMD_POINT_NO_CONVERGENCE;
        return -1;
    }
    /* Judge by the residual itself: KINSOL's positive returns include a
     * stalled step (KIN_STEP_LT_STPTOL) that need not be a root. */
    if (residual(s->z, s->F, s) != 0) {
        pt->rhs_evals = s->evals - e0;
        pt->status = model_failure(s->model_failed);
        return -1;
    }
    pt->rhs_evals = s->evals - e0;
    for (size_t i = 0; i < s->n; i++)
        if (!(fabs(F[i] * fs[i]) <= worst))
            worst = fabs(F[i] * fs[i]);
    if (worst > s->tol) {
        pt->status = MMD_POINT_RESIDUAL;
        return -1;
    }
    {
        /* Into our own guarded buffer: pt->y may be shared with the
         * parent process. */
        double u[MMD_NUM_INPUTS] = {op->steer, z[s->nx], z[s->nx + 1]};
        int rc;
        rc = mmd_model_outputs(s->mi, 0.0, z, u, s->y);
        if (rc != 0) {
            pt->status = rc == MMD_MODEL_OVERWROTE
                             ? MMD_POINT_OVERWROTE_OUTPUTS
                             : MMD_POINT_MODEL_ERROR;
            return -1;
        }
        memcpy(pt->y, s->y, s->mi->ny * sizeof *pt->y);
    }
    mmd_point_accept(pt, z[s->nx], z[s->nx + 1], s->wl);
    return 0;
}

static void st_destroy(void *ctx)
{
    struct steady *s = ctx;

    if (!s)
        return;
    if (s->kin)
        KINFree(&s->kin);
    if (s->LS)
        SUNLinSolFree(s->LS);
    if (s->J)
        SUNMatDestroy(s->J);
    if (s->z)
        N_VDestroy(s->z);
    if (s->uscale)
        N_VDestroy(s->uscale);
    if (s->fscale)
        N_VDestroy(s->fscale);
    if (s->F)
        N_VDestroy(s->F);
    if (s->ctx)
        SUNContext_Free(&s->ctx);
    free(s->y);
    free(s);
}

int mmd_steady_solver(struct mmd_instance *mi,
                      const struct mmd_solver_config *cfg,
                      struct mmd_point_solver *ps, char *err, size_t errlen)
{
    struct steady *s = mmd_xcalloc(1, sizeof *s);
    double *us, *fs;

    if (!s)
        goto oom;
    s->mi = mi;
    s->nx = mi->nx;
    s->n = mi->nx + 2;
    s->op.speed = cfg->speed;
    s->has_velocities = mmd_model_has_velocities(mi->m);
    s->fresh = 1;
    s->wl = mmd_moment_scale(&mi->k);
    s->wr = mmd_torque_scale(&mi->k);
    s->tol = 1e-8;
    s->y = mmd_outputs_alloc(mi->ny);
    if (!s->y)
        goto oom;
    if (mmd_sun_context(&s->ctx, err, errlen) < 0)
        goto oom;
    s->z = N_VNew_Serial((sunindextype)s->n, s->ctx);
    s->uscale = N_VNew_Serial((sunindextype)s->n, s->ctx);
    s->fscale = N_VNew_Serial((sunindextype)s->n, s->ctx);
    s->F = N_VNew_Serial((sunindextype)s->n, s->ctx);
    if (!s->z || !s->uscale || !s->fscale || !s->F)
        goto oom;
    us = N_VGetArrayPointer(s->uscale);
    fs = N_VGetArrayPointer(s->fscale);
    /* Unknowns in units of their nominal; a state's rate in nominals per
     * second; the constraints in rad and m/s. */
    for (size_t i = 0; i < s->nx; i++) {
        us[i] = 1.0 / mi->m->states[i].nominal;
        fs[i] = 1.0 / mi->m->states[i].nominal;
    }
    us[s->nx] = 1.0 / (0.1 * s->wl);
    us[s->nx + 1] = 1.0 / (0.05 * s->wr);
    fs[s->nx] = 1.0 / 0.01;
    fs[s->nx + 1] = 1.0 / 1.0;
    N_VConst(0.0, s->z);
    s->J = SUNDenseMatrix((sunindextype)s->n, (sunindextype)s->n, s->ctx);
    s->LS = mmd_linsol_lapack(s->n, s->ctx);
    if (!s->J || !s->LS)
        goto oom;
    if (kin_start(s, err, errlen) != 0)
        goto fail;
    ps->n = s->n;
    /* Solutions are exact to the residual tolerance: interpolate, quintic
     * (3 Newton iterations a point on the 3-DOF, 4 with a cubic). */
    ps->history = 6;
    ps->degree = 5;
    ps->ctx = s;
    ps->guess = st_guess;
    ps->forget = st_forget;
    ps->solve = st_solve;
    ps->destroy = st_destroy;
    (void)cfg;
    return 0;
oom:
    mmd_nomem_printf(err, errlen, "out of memory");
    st_destroy(s);
    return -1;
fail:
    {
        char why[512];
        snprintf(why, sizeof why, "%s", err);
        snprintf(err, errlen, "cannot set up KINSOL for %s: %s", mi->m->name,
                 why);
    }
    st_destroy(s);
    return -1;
}
