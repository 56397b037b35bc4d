/*
 * tire_pac89.c -- Bakker, Nyborg & Pacejka (SAE 870421, 1987) Magic
 * Formula with the widely reproduced passenger-car coefficient set
 * (docs/models.md §1.1).
 *
 * Native units and signs of the paper: Fz in kN, slip angle and camber in
 * degrees, longitudinal slip in percent, force in N, and a positive slip
 * angle giving a positive force.  The functions below convert from SI/ISO:
 * Fy_ISO(alpha, gamma) = -Y(alpha_deg, -gamma_deg), so alpha > 0 pushes
 * right and a wheel leaning left (ISO gamma > 0) pushes left.
 *
 *   Y = D sin(C atan(B x - E (B x - atan B x))) + Sv,   x = slip + Sh
 *   lateral:      C = 1.30, D = a1 Fz^2 + a2 Fz,
 *                 BCD = a3 sin(a4 atan(a5 Fz)) (1 - a12 |gamma|),
 *                 E = a6 Fz^2 + a7 Fz + a8, Sh = a9 gamma,
 *                 Sv = (a10 Fz^2 + a11 Fz) gamma
 *   longitudinal: C = 1.65, D = b1 Fz^2 + b2 Fz,
 *                 BCD = (b3 Fz^2 + b4 Fz) exp(-b5 Fz),
 *                 E = b6 Fz^2 + b7 Fz + b8, no shifts
 * The set's a13 is 0 and has no role in this form.  mu_scale multiplies D
 * only: B = BCD/(C D) follows, so the slip stiffnesses stay put.
 */
#include <math.h>

#include "plugin-api.h"
#include "tire_models.h"

static const double A1 = -22.1, A2 = 1011.0, A3 = 1078.0, A4 = 1.82,
                    A5 = 0.208, A6 = 0.0, A7 = -0.354, A8 = 0.707,
                    A9 = 0.028, A10 = 0.0, A11 = 14.8, A12 = 0.022;
static const double B1 = -21.3, B2 = 1144.0, B3 = 49.6, B4 = 226.0,
                    B5 = 0.069, B6 = -0.006, B7 = 0.056, B8 = 0.486;
static const double C_Y = 1.30, C_X = 1.65;

/* Y in N for Fz z (kN), slip angle a and SAE-sense camber g (deg).  If
 * dy is not NULL, dY/dz into it (N/kN). */
static double lateral(double mu_scale, double z, double a, double g,
                      double *dy)
{
    double at = atan(A5 * z), cam = 1.0 - A12 * fabs(g);
    double bcd = A3 * sin(A4 * at) * cam;
    double sv = (A10 * z + A11) * z * g;
    struct mf_curve k, dk;
    double dbcd, y;

    k.d = mu_scale * ((A1 * z + A2) * z);
    k.b = bcd / (C_Y * k.d);
    k.c = C_Y;
    k.e = (A6 * z + A7) * z + A8;
    k.x = a + A9 * g;
    if (!dy)
        return mf_curve_eval(&k, NULL, NULL) + sv;
    /* the pieces' derivatives d/dz */
    dbcd = A3 * cos(A4 * at) * A4 * A5 / (1.0 + A5 * z * A5 * z) * cam;
    dk.d = mu_scale * (2.0 * A1 * z + A2);
    dk.b = (dbcd - k.b * C_Y * dk.d) / (C_Y * k.d);
    dk.c = 0.0;
    dk.e = 2.0 * A6 * z + A7;
    dk.x = 0.0;
    y = mf_curve_eval(&k, &dk, dy) + sv;
    *dy += (2.0 * A10 * z + A11) * g;
    return y;
}

static double longitudinal(double mu_scale, double z, double kappa)
{
    struct mf_curve k;

    k.d = mu_scale * ((B1 * z + B2) * z);
    k.b = (B3 * z + B4) * z * exp(-B5 * z) / (C_X * k.d);
    k.c = C_X;
    k.e = (B6 * z + B7) * z + B8;
    k.x = 100.0 * kappa;
    return mf_curve_eval(&k, NULL, NULL);
}

double pac89_fy_pure(double mu_scale, double fz, double alpha, double gamma,
                     double *slope)
{
    double y;

    if (fz <= 0.0) {
        if (slope)
            *slope = 0.0;
        return 0.0;
    }
    y = lateral(mu_scale, fz * 1e-3, alpha * MMD_DEG_PER_RAD,
                -gamma * MMD_DEG_PER_RAD, slope);
    if (slope)
        *slope *= -1e-3;
    return -y;
}

void pac89_forces(double mu_scale, double fz, double kappa, double alpha,
                  double gamma, double *fx, double *fy)
{
    double z = fz * 1e-3, fx0, fy0, g;

    if (fz <= 0.0) {
        *fx = *fy = 0.0;
        return;
    }
    fy0 = -lateral(mu_scale, z, alpha * MMD_DEG_PER_RAD, -gamma * MMD_DEG_PER_RAD,
                   NULL);
    fx0 = longitudinal(mu_scale, z, kappa);
    g = tire_ellipse_factor(fx0, fy0, mu_scale * (B1 * z + B2) * z,
                            mu_scale * (A1 * z + A2) * z);
    *fx = g * fx0;
    *fy = g * fy0;
}

double pac89_kya(double fz, double gamma)
{
    double z = fz * 1e-3;

    if (fz <= 0.0)
        return 0.0;
    return A3 * sin(A4 * atan(A5 * z)) *
           (1.0 - A12 * fabs(gamma * MMD_DEG_PER_RAD)) * MMD_DEG_PER_RAD;
}

double pac89_muy(double mu_scale, double fz)
{
    return mu_scale * (A1 * fz * 1e-3 + A2) * 1e-3;
}
