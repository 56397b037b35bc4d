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

/* Magic Formula 5.2 / 6.1 (tire_mf.c). */
void mf_prepare(const struct tire_mf *mf, double mu_scale, double pressure,
                struct tire_mf_coef *c);
double mf_fy_pure(const struct tire_mf_coef *c, double fz, double alpha,
                  double gamma);
void mf_forces(const struct tire_mf_coef *c, double fz, double kappa,
               double alpha, double gamma, double *fx, double *fy);
double mf_kya(const struct tire_mf_coef *c, double fz, double gamma);
double mf_muy(const struct tire_mf_coef *c, double fz);

/* Bakker-Nyborg-Pacejka 1987, public passenger-car set (tire_pac89.c). */
double pac89_fy_pure(double mu_scale, double fz, double alpha, double gamma);
void pac89_forces(double mu_scale, double fz, double kappa, double alpha,
                  double gamma, double *fx, double *fy);
double pac89_kya(double fz, double gamma);
double pac89_muy(double mu_scale, double fz);

#endif
