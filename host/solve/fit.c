/*
 * fit.c -- least-squares polynomial extrapolation weights (see fit.h).
 *
 * c = V (V^T V)^-1 e0, with V the Vandermonde matrix in (xs[p] - x) / scale:
 * the fitted polynomial's value at x is its constant term.  V^T V is small
 * and positive definite, so elimination without pivoting is enough; the
 * scale (the distance to the nearest point) keeps it well conditioned.
 */
#include "solve/fit.h"

#include <math.h>

void mmd_fit_weights(const double *xs, int k, int degree, double x, double *c)
{
    double a[MMD_FIT_MAX][MMD_FIT_MAX + 1], g[MMD_FIT_MAX];
    double scale = fabs(xs[0] - x);
    int m = degree + 1;

    double moment[2 * MMD_FIT_MAX - 1] = {0.0};   /* sum over p of s^e */

    for (int p = 0; p < k; p++) {
        double s = (xs[p] - x) / scale, se = 1.0;
        for (int e = 0; e < 2 * m - 1; e++, se *= s)
            moment[e] += se;
    }
    for (int r = 0; r < m; r++) {
        for (int q = 0; q < m; q++)
            a[r][q] = moment[r + q];
        a[r][m] = r == 0 ? 1.0 : 0.0;
    }
    for (int r = 0; r < m; r++)
        for (int q = r + 1; q < m; q++) {
            double f = a[q][r] / a[r][r];
            for (int col = r; col <= m; col++)
                a[q][col] -= f * a[r][col];
        }
    for (int r = m - 1; r >= 0; r--) {
        double sum = a[r][m];
        for (int col = r + 1; col < m; col++)
            sum -= a[r][col] * g[col];
        g[r] = sum / a[r][r];
    }
    for (int p = 0; p < k; p++) {
        double s = (xs[p] - x) / scale, v = 0.0;
        for (int r = m - 1; r >= 0; r--)
            v = v * s + g[r];
        c[p] = v;
    }
}
