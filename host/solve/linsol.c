/*
 * linsol.c -- dense LU through LAPACK as a SUNDIALS linear solver (see
 * linsol.h).
 *
 * Debian builds SUNDIALS without its LAPACK solver, and SUNDIALS' own dense
 * LU is an unblocked column loop: for the 24 x 24 Newton matrices of the
 * 14-DOF it took 8 us a factorisation and 1.1 us a solve here, LAPACK's
 * dgetrf 3.8 us and a solve 0.5 us, and the two were a third of a
 * dynamic sweep.  The matrix stays SUNDIALS' dense type (column-major, as LAPACK
 * wants it), so CVODE and KINSOL form and scale it as before.
 */
#include "solve/linsol.h"
#include "base/mem.h"

#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

void dgetrf_(const int *m, const int *n, double *a, const int *lda, int *ipiv,
             int *info);
void dlaswp_(const int *n, double *a, const int *lda, const int *k1,
             const int *k2, const int *ipiv, const int *incx);
void dtrsv_(const char *uplo, const char *trans, const char *diag,
            const int *n, const double *a, const int *lda, double *x,
            const int *incx);

struct lu {
    int n;
    int *pivots;
    int factored;       /* pivots and factors are those of a dgetrf */
    sunindextype last_flag;
};

#define LU(S) ((struct lu *)(S)->content)

static SUNLinearSolver_Type lu_type(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID lu_id(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_CUSTOM;
}

static int lu_initialize(SUNLinearSolver S)
{
    LU(S)->last_flag = 0;
    return SUNLS_SUCCESS;
}

/* A zero pivot is a recoverable failure: the integrators then cut the
 * step or form a fresh Jacobian, as with SUNDIALS' own dense solver. */
static int lu_setup(SUNLinearSolver S, SUNMatrix A)
{
    struct lu *lu = LU(S);
    int info = 0;

    dgetrf_(&lu->n, &lu->n, SUNDenseMatrix_Data(A), &lu->n, lu->pivots, &info);
    lu->last_flag = info;
    lu->factored = info == 0;
    if (info < 0)
        return SUNLS_PACKAGE_FAIL_UNREC;
    return info > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

/* dgetrs is dtrsm for many right-hand sides; for the one CVODE and
 * KINSOL pass, the row swaps and two dtrsv are a third quicker. */
static int lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b,
                    sunrealtype tol)
{
    struct lu *lu = LU(S);
    const double *a = SUNDenseMatrix_Data(A);
    double *xd = N_VGetArrayPointer(x);
    int one = 1;

    (void)tol;
    /* A solve before any successful factorisation (KINSOL told to keep a
     * Jacobian that was never formed: the line's first point failed at
     * its first residual) would apply zero pivots, i.e. read x[-1].  A
     * recoverable failure makes KINSOL and CVODE form the Jacobian. */
    if (!lu->factored) {
        lu->last_flag = -1;
        return SUNLS_PACKAGE_FAIL_REC;
    }
    if (x != b)
        memcpy(xd, N_VGetArrayPointer(b), (size_t)lu->n * sizeof *xd);
    dlaswp_(&one, xd, &lu->n, &one, &lu->n, lu->pivots, &one);
    dtrsv_("L", "N", "U", &lu->n, a, &lu->n, xd, &one);
    dtrsv_("U", "N", "N", &lu->n, a, &lu->n, xd, &one);
    lu->last_flag = 0;
    return SUNLS_SUCCESS;
}

static sunindextype lu_last_flag(SUNLinearSolver S)
{
    return LU(S)->last_flag;
}

static int lu_free(SUNLinearSolver S)
{
    if (!S)
        return SUNLS_SUCCESS;
    if (S->content) {
        free(LU(S)->pivots);
        free(S->content);
        S->content = NULL;
    }
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
}

SUNLinearSolver mmd_linsol_lapack(size_t n, SUNContext ctx)
{
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    struct lu *lu;

    if (!S)
        return NULL;
    S->ops->gettype = lu_type;
    S->ops->getid = lu_id;
    S->ops->initialize = lu_initialize;
    S->ops->setup = lu_setup;
    S->ops->solve = lu_solve;
    S->ops->lastflag = lu_last_flag;
    S->ops->free = lu_free;
    lu = mmd_xcalloc(1, sizeof *lu);
    S->content = lu;
    if (!lu || !(lu->pivots = mmd_xcalloc(n ? n : 1, sizeof *lu->pivots))) {
        lu_free(S);
        return NULL;
    }
    lu->n = (int)n;
    return S;
}
