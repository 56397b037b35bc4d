/*
 * test_linsol.c -- the LAPACK dense LU behind CVODE and KINSOL (linsol.c):
 * a solve against a system worked by hand, and the failure paths the
 * integrators rely on (a singular matrix, a solve with no factorisation).
 */
#include <criterion/criterion.h>

#include <math.h>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "solve/linsol.h"
#include "solve/sundials_compat.h"

struct fixture {
    SUNContext ctx;
    SUNMatrix A;
    SUNLinearSolver LS;
    N_Vector x, b;
};

static void make(struct fixture *f, const double a[3][3], const double *b)
{
    char err[128];

    cr_assert_eq(mmd_sun_context(&f->ctx, err, sizeof err), 0, "%s", err);
    f->A = SUNDenseMatrix(3, 3, f->ctx);
    f->LS = mmd_linsol_lapack(3, f->ctx);
    f->x = N_VNew_Serial(3, f->ctx);
    f->b = N_VNew_Serial(3, f->ctx);
    cr_assert(f->A && f->LS && f->x && f->b);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            SM_ELEMENT_D(f->A, i, j) = a[i][j];
        NV_Ith_S(f->b, i) = b[i];
    }
    cr_assert_eq(SUNLinSolInitialize(f->LS), SUNLS_SUCCESS);
}

static void unmake(struct fixture *f)
{
    N_VDestroy(f->x);
    N_VDestroy(f->b);
    SUNLinSolFree(f->LS);
    SUNMatDestroy(f->A);
    SUNContext_Free(&f->ctx);
}

/* 2x + y = 4, x + 3y + z = 10, y + 4z = 14 (no row needs a swap: both
 * triangular solves): x = 1, y = 2, z = 3. */
Test(linsol, solves_a_system_worked_by_hand)
{
    const double a[3][3] = {{2, 1, 0}, {1, 3, 1}, {0, 1, 4}};
    const double b[3] = {4, 10, 14};
    struct fixture f;

    make(&f, a, b);
    cr_assert_eq(SUNLinSolSetup(f.LS, f.A), SUNLS_SUCCESS);
    cr_assert_eq(SUNLinSolSolve(f.LS, f.A, f.x, f.b, 0.0), SUNLS_SUCCESS);
    cr_expect_float_eq(NV_Ith_S(f.x, 0), 1.0, 1e-14);
    cr_expect_float_eq(NV_Ith_S(f.x, 1), 2.0, 1e-14);
    cr_expect_float_eq(NV_Ith_S(f.x, 2), 3.0, 1e-14);
    unmake(&f);
}

/* A first row of zeros forces a row swap: y = 1, x + z = 3, x - z = -1
 * gives x = 1, y = 1, z = 2. */
Test(linsol, pivots_rows)
{
    const double a[3][3] = {{0, 1, 0}, {1, 0, 1}, {1, 0, -1}};
    const double b[3] = {1, 3, -1};
    struct fixture f;

    make(&f, a, b);
    cr_assert_eq(SUNLinSolSetup(f.LS, f.A), SUNLS_SUCCESS);
    cr_assert_eq(SUNLinSolSolve(f.LS, f.A, f.x, f.b, 0.0), SUNLS_SUCCESS);
    cr_expect_float_eq(NV_Ith_S(f.x, 0), 1.0, 1e-14);
    cr_expect_float_eq(NV_Ith_S(f.x, 1), 1.0, 1e-14);
    cr_expect_float_eq(NV_Ith_S(f.x, 2), 2.0, 1e-14);
    unmake(&f);
}

/* KINSOL keeping its Jacobian solves even when no setup succeeded (a model
 * error during the difference quotients): that must be a recoverable
 * failure, never a permutation read from pivots that were never set. */
Test(linsol, solve_without_factorisation_fails_recoverably)
{
    const double a[3][3] = {{2, 1, 0}, {1, 3, 1}, {0, 1, 4}};
    const double b[3] = {5, 10, 11};
    struct fixture f;

    make(&f, a, b);
    cr_expect_gt(SUNLinSolSolve(f.LS, f.A, f.x, f.b, 0.0), 0);
    unmake(&f);
}

Test(linsol, singular_matrix_fails_setup_and_solve)
{
    const double a[3][3] = {{1, 2, 3}, {2, 4, 6}, {0, 1, 1}};
    const double b[3] = {1, 2, 3};
    struct fixture f;

    make(&f, a, b);
    cr_expect_eq(SUNLinSolSetup(f.LS, f.A), SUNLS_LUFACT_FAIL);
    cr_expect_gt(SUNLinSolSolve(f.LS, f.A, f.x, f.b, 0.0), 0);
    unmake(&f);
}
