/*
 * linsol.h -- the dense linear solver CVODE and KINSOL use: LU with partial
 * pivoting by LAPACK (dgetrf/dgetrs) behind SUNDIALS' linear-solver
 * interface, on SUNDIALS' dense matrices.
 */
#ifndef MMD_LINSOL_H
#define MMD_LINSOL_H

#include <stddef.h>

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

/* A direct solver for n x n dense systems; NULL when out of memory.  Free
 * with SUNLinSolFree. */
SUNLinearSolver mmd_linsol_lapack(size_t n, SUNContext ctx);

#endif
