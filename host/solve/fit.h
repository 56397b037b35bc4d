/*
 * fit.h -- the warm-start predictor of the sweep: weights that evaluate a
 * least-squares polynomial through a few points at another abscissa.
 */
#ifndef MMD_FIT_H
#define MMD_FIT_H

#define MMD_FIT_MAX 12   /* most points */

/* c[0..k-1] such that sum c[p] y[p] is the value at x of the least-squares
 * polynomial of degree `degree` through (xs[p], y[p]), p < k; degree
 * k - 1 interpolates (Lagrange).  Needs 1 <= k <= MMD_FIT_MAX,
 * 0 <= degree < k, distinct xs, and x distinct from xs[0]. */
void mmd_fit_weights(const double *xs, int k, int degree, double x,
                     double *c);

#endif
