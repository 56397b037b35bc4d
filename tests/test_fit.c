/*
 * test_fit.c -- the sweep's warm-start predictor (fit.h): the weights
 * reproduce every polynomial up to the fitted degree exactly (Lagrange when
 * the degree is k - 1, least squares below), they match the closed-form
 * Lagrange weights, and a low-degree fit through many points amplifies
 * independent noise in the points less than interpolation does (the reason
 * the dynamic method uses one).
 */
#include <criterion/criterion.h>

#include <math.h>

#include "solve/fit.h"

static double poly(const double *coef, int deg, double x)
{
    double v = 0.0;
    for (int r = deg; r >= 0; r--)
        v = v * x + coef[r];
    return v;
}

/* Points newest first, walking away from x as the sweep's history does. */
static void history(double x, double h, int k, double *xs)
{
    for (int p = 0; p < k; p++)
        xs[p] = x - h * (p + 1);
}

Test(fit, reproduces_polynomials_up_to_its_degree)
{
    const double coef[6] = {0.3, -1.7, 2.2, 0.9, -4.1, 1.3};
    double xs[MMD_FIT_MAX], c[MMD_FIT_MAX];

    for (int k = 1; k <= 9; k++)
        for (int deg = 0; deg < k && deg <= 5; deg++) {
            double x = 0.21, got = 0.0;
            history(x, 0.0017, k, xs);
            mmd_fit_weights(xs, k, deg, x, c);
            for (int p = 0; p < k; p++)
                got += c[p] * poly(coef, deg, xs[p]);
            cr_expect(fabs(got - poly(coef, deg, x)) < 1e-9,
                      "k %d degree %d: %.12g vs %.12g", k, deg, got,
                      poly(coef, deg, x));
        }
}

Test(fit, interpolation_weights_are_lagrange)
{
    double xs[4] = {1.0, 0.7, 0.1, -0.6}, c[4], x = 1.4;

    mmd_fit_weights(xs, 4, 3, x, c);
    for (int a = 0; a < 4; a++) {
        double l = 1.0;
        for (int b = 0; b < 4; b++)
            if (b != a)
                l *= (x - xs[b]) / (xs[a] - xs[b]);
        cr_expect(fabs(c[a] - l) < 1e-12, "weight %d: %g vs %g", a, c[a], l);
    }
}

Test(fit, smoothing_fit_amplifies_noise_less)
{
    double xs[MMD_FIT_MAX], lagrange[MMD_FIT_MAX], smooth[MMD_FIT_MAX];
    double gain_l = 0.0, gain_s = 0.0;

    history(0.0, 1.0, 4, xs);
    mmd_fit_weights(xs, 4, 3, 0.0, lagrange);
    history(0.0, 1.0, 9, xs);
    mmd_fit_weights(xs, 9, 4, 0.0, smooth);
    for (int p = 0; p < 4; p++)
        gain_l += lagrange[p] * lagrange[p];
    for (int p = 0; p < 9; p++)
        gain_s += smooth[p] * smooth[p];
    /* Cubic Lagrange one step ahead: weights 4, -6, 4, -1 (gain sqrt 69). */
    cr_expect(fabs(gain_l - 69.0) < 1e-9, "Lagrange gain^2 %g", gain_l);
    cr_expect(gain_s < 0.5 * gain_l, "quartic over nine %g vs %g", gain_s,
              gain_l);
}
