/*
 * dense.h -- solve a small dense linear system in place (the 5x5 mass
 * matrix of mb14_model.c, the 7x7 static deflection system of mb14_init.c).
 */
#ifndef MMD_MB14_DENSE_H
#define MMD_MB14_DENSE_H

/* Solve A x = b for n <= DENSE_MAX by Gaussian elimination with partial
 * pivoting.  a is row-major n x n and is destroyed; b becomes x.  Returns
 * 0, or -1 if A is singular to working precision. */
#define DENSE_MAX 8
int dense_solve(int n, double *a, double *b);

#endif
