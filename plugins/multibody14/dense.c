/*
 * dense.c -- small dense linear solve (see dense.h).
 */
#include "dense.h"

#include <float.h>
#include <math.h>

int dense_solve(int n, double *a, double *b)
{
    double scale = 0.0;

    if (n < 1 || n > DENSE_MAX)
        return -1;
    for (int i = 0; i < n * n; i++)
        scale = fmax(scale, fabs(a[i]));
    for (int col = 0; col < n; col++) {
        int piv = col;

        for (int row = col + 1; row < n; row++)
            if (fabs(a[row * n + col]) > fabs(a[piv * n + col]))
                piv = row;
        /* Relative test: the matrices mix N/m with kg.m2. */
        if (!(fabs(a[piv * n + col]) > 64.0 * DBL_EPSILON * scale))
            return -1;
        if (piv != col) {
            for (int j = 0; j < n; j++) {
                double t = a[col * n + j];
                a[col * n + j] = a[piv * n + j];
                a[piv * n + j] = t;
            }
            double t = b[col];
            b[col] = b[piv];
            b[piv] = t;
        }
        for (int row = col + 1; row < n; row++) {
            double f = a[row * n + col] / a[col * n + col];

            if (f == 0.0)
                continue;
            for (int j = col + 1; j < n; j++)
                a[row * n + j] -= f * a[col * n + j];
            b[row] -= f * b[col];
        }
    }
    for (int row = n - 1; row >= 0; row--) {
        double s = b[row];

        for (int j = row + 1; j < n; j++)
            s -= a[row * n + j] * b[j];
        b[row] = s / a[row * n + row];
    }
    return 0;
}
