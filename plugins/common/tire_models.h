/*
 * tire_models.h -- the force equations behind tire.h, one file per model
 * (tire_mf.c, tire_pac89.c); tire.c dispatches, mirrors and validates.
 * Internal to the tire module: vehicle models use tire.h only.
 *
 * Every function here takes the tire on its own (file) side, fz > 0.
 */
#ifndef MMD_TIRE_MODELS_H
#define MMD_TIRE_MODELS_H

#include <math.h>

#include "tire.h"

/* The combined-slip fallback of tire.h: one factor for both pure forces,
 * g = 1/sqrt(1 + (Fx0/Dx)^2 (Fy0/Dy)^2). */
static inline double tire_ellipse_factor(double fx0, double fy0, double dx,
                                         double dy)
{
    double den = dx * dy;
    double r = den != 0.0 ? fx0 * fy0 / den : 0.0;
    return 1.0 / sqrt(1.0 + r * r);
}

/* The Magic Formula curve y = D sin(C atan(Bx - E(Bx - atan Bx))).  Each
 * model's D, B, E and x depend on the load; a load-transfer loop wants
 * dy/dFz with y, and the chain rule through the curve reuses its atan and
 * sin, which a second evaluation for a finite difference would not. */
struct mf_curve {
    double d, b, c, e, x;
};

/* y; and if dy is not NULL, its derivative along a parameter of which the
 * pieces of k have the derivatives in dk (C constant, dk->c unused). */
static inline double mf_curve_eval(const struct mf_curve *k,
                                   const struct mf_curve *dk, double *dy)
{
    double bx = k->b * k->x, at = atan(bx);
    double phi = bx - k->e * (bx - at);
    double angle = k->c * atan(phi);
    double s = sin(angle);

    if (dy) {
        double dbx = dk->b * k->x + k->b * dk->x;
        /* d(phi) = (1 - E) dbx + E dbx / (1 + bx^2) - dE (bx - atan bx) */
        double dphi = dbx * (1.0 - k->e * bx * bx / (1.0 + bx * bx)) -
                      dk->e * (bx - at);
        *dy = dk->d * s +
              k->d * cos(angle) * k->c * dphi / (1.0 + phi * phi);
    }
    return k->d * s;
}

/* Magic Formula 5.2 / 6.1 (tire_mf.c). */
void mf_prepare(const struct tire_mf *mf, double mu_scale, double pressure,
                struct tire_mf_coef *c);
/* The MF's camber measure gamma* = sin gamma (times the MF 5.2 camber
 * scale); its slip measure is alpha* = tan alpha. */
double mf_camber(const struct tire_mf_coef *c, double gamma);
/* Pure Fy0 at ta = alpha*, gy = gamma*; if slope is not NULL, dFy0/dFz
 * into it. */
double mf_fy_slip(const struct tire_mf_coef *c, double fz, double ta,
                  double gy, double *slope);
void mf_forces(const struct tire_mf_coef *c, double fz, double kappa,
               double alpha, double gamma, double *fx, double *fy);
double mf_kya(const struct tire_mf_coef *c, double fz, double gamma);
double mf_muy(const struct tire_mf_coef *c, double fz);

/* Bakker-Nyborg-Pacejka 1987, public passenger-car set (tire_pac89.c). */
/* Pure Fy, and if slope is not NULL dFy/dFz into it. */
double pac89_fy_pure(double mu_scale, double fz, double alpha, double gamma,
                     double *slope);
void pac89_forces(double mu_scale, double fz, double kappa, double alpha,
                  double gamma, double *fx, double *fy);
double pac89_kya(double fz, double gamma);
double pac89_muy(double mu_scale, double fz);

#endif
