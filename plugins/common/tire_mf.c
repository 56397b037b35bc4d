/*
 * tire_mf.c -- Magic Formula 5.2 (PAC2002) and 6.1 steady-state forces.
 *
 * Equations: Pacejka, Tire and Vehicle Dynamics, 3rd ed., §4.3.2
 * (4.E1-4.E67) as summarised in docs/models.md §1.2; MFeval's
 * choices where the book leaves room (alpha* = tan alpha, gamma* =
 * sin gamma, A_mu = 1, epsilon = 1e-6 in the B denominators).  MF 5.2
 * differs from 6.1 in: no pressure terms, PKY4 = 2, no PKY5/PEY5/RBY4/
 * RBX3, SHy = ... + PHY3 gamma_y instead of the camber-stiffness shift, and
 * camber scaled by LGAY/LGAX instead of LKYC.
 *
 * mf_prepare() folds everything that depends only on the file, mu_scale
 * and pressure into struct tire_mf_coef; per call a pure force then costs
 * 2 atan + 1 sin (plus tan alpha for Fy, which tire_slip_prepare() leaves
 * to the caller, and exp for Kxk): Kya's sin(PKY4 atan q) is 2q/(1+q^2)
 * when PKY4 = 2 (all MF 5.2 files), and cos(atan x) is written
 * 1/sqrt(1+x^2).  The load sensitivity dFy0/dFz comes from the same
 * equations differentiated, for one cos more.
 */
#include <math.h>
#include <string.h>

#include "tire_models.h"

/* The standard's epsilon: keeps By, Bx, SHy finite as D or Kya -> 0. */
#define MF_EPS 1e-6

void mf_prepare(const struct tire_mf *mf, double mu_scale, double pressure,
                struct tire_mf_coef *c)
{
    int v61 = mf->fittyp >= 61;
    double lmux = mf->lmux * mu_scale, lmuy = mf->lmuy * mu_scale;
    double p = pressure > 0.0 ? pressure
               : mf->inflpres > 0.0 ? mf->inflpres : mf->nompres;
    double dpi = v61 ? (p - mf->nompres) / mf->nompres : 0.0;
    double py = 1.0 + mf->ppy3 * dpi + mf->ppy4 * dpi * dpi;
    double px = 1.0 + mf->ppx3 * dpi + mf->ppx4 * dpi * dpi;
    double pk = (1.0 + mf->ppx1 * dpi + mf->ppx2 * dpi * dpi) * mf->lkx;
    double lcam = v61 ? mf->lkyc : 1.0;

    memset(c, 0, sizeof *c);
    c->v61 = v61;
    c->fz0 = mf->fnomin * mf->lfzo;
    c->inv_fz0 = 1.0 / c->fz0;
    c->gam_y = v61 ? 1.0 : mf->lgay;
    c->gam_x = v61 ? 1.0 : mf->lgax;

    c->cy = mf->pcy1 * mf->lcy;
    c->muy1 = mf->pdy1 * py * lmuy;
    c->muy2 = mf->pdy2 * py * lmuy;
    c->pdy3 = mf->pdy3;
    c->ey1 = mf->pey1 * mf->ley;
    c->ey2 = mf->pey2 * mf->ley;
    c->pey3 = mf->pey3;
    c->pey4 = mf->pey4;
    c->pey5 = v61 ? mf->pey5 : 0.0;
    c->kya_c = mf->pky1 * c->fz0 * (1.0 + mf->ppy1 * dpi) * mf->lky;
    c->kya_q = 1.0 / ((1.0 + mf->ppy2 * dpi) * c->fz0);
    c->pky2 = mf->pky2;
    c->pky3 = mf->pky3;
    c->pky4 = v61 ? mf->pky4 : 2.0;
    c->pky4_is_2 = c->pky4 == 2.0;
    c->pky5 = v61 ? mf->pky5 : 0.0;
    if (v61) {
        c->kyg6 = mf->pky6 * (1.0 + mf->ppy5 * dpi) * mf->lkyc;
        c->kyg7 = mf->pky7 * (1.0 + mf->ppy5 * dpi) * mf->lkyc;
    } else {
        c->phy3 = mf->phy3;
    }
    c->shy1 = mf->phy1 * mf->lhy;
    c->shy2 = mf->phy2 * mf->lhy;
    c->svy1 = mf->pvy1 * mf->lvy * lmuy;
    c->svy2 = mf->pvy2 * mf->lvy * lmuy;
    c->svy3 = mf->pvy3 * lcam * lmuy;
    c->svy4 = mf->pvy4 * lcam * lmuy;

    c->comb_y = mf->has_combined_y;
    c->rby1 = mf->rby1 * mf->lyka;
    c->rby2 = mf->rby2;
    c->rby3 = mf->rby3;
    c->rby4 = v61 ? mf->rby4 * mf->lyka : 0.0;
    c->rcy1 = mf->rcy1;
    c->rey1 = mf->rey1;
    c->rey2 = mf->rey2;
    c->rhy1 = mf->rhy1;
    c->rhy2 = mf->rhy2;
    c->rvy1 = mf->rvy1 * mf->lvyka;
    c->rvy2 = mf->rvy2 * mf->lvyka;
    c->rvy3 = mf->rvy3 * mf->lvyka;
    c->rvy4 = mf->rvy4;
    c->rvy5 = mf->rvy5;
    c->rvy6 = mf->rvy6;

    c->cx = mf->pcx1 * mf->lcx;
    c->mux1 = mf->pdx1 * px * lmux;
    c->mux2 = mf->pdx2 * px * lmux;
    c->pdx3 = mf->pdx3;
    c->ex1 = mf->pex1 * mf->lex;
    c->ex2 = mf->pex2 * mf->lex;
    c->ex3 = mf->pex3 * mf->lex;
    c->pex4 = mf->pex4;
    c->kx1 = mf->pkx1 * pk;
    c->kx2 = mf->pkx2 * pk;
    c->pkx3 = mf->pkx3;
    c->shx1 = mf->phx1 * mf->lhx;
    c->shx2 = mf->phx2 * mf->lhx;
    c->svx1 = mf->pvx1 * mf->lvx * lmux;
    c->svx2 = mf->pvx2 * mf->lvx * lmux;

    c->comb_x = mf->has_combined_x;
    c->rbx1 = mf->rbx1 * mf->lxal;
    c->rbx2 = mf->rbx2;
    c->rbx3 = v61 ? mf->rbx3 * mf->lxal : 0.0;
    c->rcx1 = mf->rcx1;
    c->rex1 = mf->rex1;
    c->rex2 = mf->rex2;
    c->rhx1 = mf->rhx1;
}

static double sgn(double x) { return x >= 0.0 ? 1.0 : -1.0; }

/* The Magic Formula's angle C atan(Bx - E(Bx - atan Bx)). */
static double mf_angle(double b, double c, double e, double x)
{
    double bx = b * x;
    return c * atan(bx - e * (bx - atan(bx)));
}

/* Kya (4.E25), negative for ISO files; gy is the camber measure.  If dkya
 * is not NULL, dKya/dFz into it. */
static double kya_at(const struct tire_mf_coef *c, double fz, double gy,
                     double *dkya)
{
    double den = c->pky2 + c->pky5 * gy * gy;
    double q = fz * c->kya_q / den, w = 1.0 + q * q;
    double k = c->kya_c * (1.0 - c->pky3 * fabs(gy));
    double s;

    if (c->pky4_is_2) {
        s = 2.0 * q / w;
        if (dkya)
            *dkya = k * 2.0 * (1.0 - q * q) / (w * w) * (c->kya_q / den);
    } else {
        double angle = c->pky4 * atan(q);
        s = sin(angle);
        if (dkya)
            *dkya = k * c->pky4 * cos(angle) / w * (c->kya_q / den);
    }
    return k * s;
}

/* Pure Fy0 (4.E19-4.E30); also muy and Dy for the combined-slip terms.  If
 * slope is not NULL, dFy0/dFz into it: the same equations differentiated
 * (d(dfz)/dFz = 1/Fz0'; a capped Ey has no slope). */
static double fy0_file(const struct tire_mf_coef *c, double fz, double dfz,
                       double ta, double gy, double *muy, double *dy,
                       double *slope)
{
    double gy2 = gy * gy;
    double d_kya = 0.0;
    double kya = kya_at(c, fz, gy, slope ? &d_kya : NULL);
    double svyg = fz * (c->svy3 + c->svy4 * dfz) * gy;
    double shy = c->shy1 + c->shy2 * dfz;
    double svy = fz * (c->svy1 + c->svy2 * dfz) + svyg;
    double shy_g = 0.0, kya_e = 0.0; /* MF 6.1 camber shift, its divisor */
    double ey, ey_g, by_den, fy;
    int ey_capped;
    struct mf_curve k, dk;

    if (c->v61) {
        if (gy != 0.0) {
            double kyg0 = fz * (c->kyg6 + c->kyg7 * dfz);
            kya_e = kya + MF_EPS * sgn(kya);
            shy_g = (kyg0 * gy - svyg) / kya_e;
            shy += shy_g;
        }
    } else {
        shy += c->phy3 * gy;
    }
    k.x = ta + shy;
    *muy = (c->muy1 + c->muy2 * dfz) * (1.0 - c->pdy3 * gy2);
    *dy = *muy * fz;
    k.d = *dy;
    k.c = c->cy;
    ey_g = 1.0 + c->pey5 * gy2 - (c->pey3 + c->pey4 * gy) * sgn(k.x);
    ey = (c->ey1 + c->ey2 * dfz) * ey_g;
    ey_capped = ey > 1.0;
    k.e = ey_capped ? 1.0 : ey;
    by_den = c->cy * *dy + MF_EPS * sgn(*dy);
    k.b = kya / by_den;
    if (!slope)
        return mf_curve_eval(&k, NULL, NULL) + svy;

    {
        double n = c->inv_fz0;
        double d_svyg = (c->svy3 + c->svy4 * dfz + fz * c->svy4 * n) * gy;
        double d_svy = c->svy1 + c->svy2 * dfz + fz * c->svy2 * n + d_svyg;

        dk.x = c->shy2 * n;
        if (kya_e != 0.0) /* the camber shift was applied */
            dk.x += ((c->kyg6 + c->kyg7 * dfz + fz * c->kyg7 * n) * gy -
                     d_svyg - shy_g * d_kya) / kya_e;
        dk.d = *muy + fz * c->muy2 * n * (1.0 - c->pdy3 * gy2);
        dk.c = 0.0;
        dk.e = ey_capped ? 0.0 : c->ey2 * n * ey_g;
        dk.b = (d_kya - k.b * c->cy * dk.d) / by_den;
        fy = mf_curve_eval(&k, &dk, slope) + svy;
        *slope += d_svy;
    }
    return fy;
}

/* Pure Fx0 (4.E9-4.E18); also Dx.  gamma is the raw inclination. */
static double fx0_file(const struct tire_mf_coef *c, double fz, double dfz,
                       double kappa, double gamma, double *dx)
{
    double gx = gamma * c->gam_x;
    double mux = (c->mux1 + c->mux2 * dfz) * (1.0 - c->pdx3 * gx * gx);
    double kxk = fz * (c->kx1 + c->kx2 * dfz) * exp(c->pkx3 * dfz);
    double kx = kappa + c->shx1 + c->shx2 * dfz;
    double svx = fz * (c->svx1 + c->svx2 * dfz);
    double ex = (c->ex1 + c->ex2 * dfz + c->ex3 * dfz * dfz) *
                (1.0 - c->pex4 * sgn(kx));
    double bx;

    if (ex > 1.0)
        ex = 1.0;
    *dx = mux * fz;
    bx = kxk / (c->cx * *dx + MF_EPS * sgn(*dx));
    return *dx * sin(mf_angle(bx, c->cx, ex, kx)) + svx;
}

/* Combined-slip weight G(s)/G(s0), G = cos(C atan(Bs - E(Bs - atan Bs))). */
static double weight(double b, double cc, double e, double s, double s0)
{
    return cos(mf_angle(b, cc, e, s)) / cos(mf_angle(b, cc, e, s0));
}

double mf_camber(const struct tire_mf_coef *c, double gamma)
{
    /* sin(0) is not free, and most callers have no camber */
    return gamma != 0.0 ? sin(gamma) * c->gam_y : 0.0;
}

double mf_fy_slip(const struct tire_mf_coef *c, double fz, double ta,
                  double gy, double *slope)
{
    double muy, dy;

    if (fz <= 0.0) {
        if (slope)
            *slope = 0.0;
        return 0.0;
    }
    return fy0_file(c, fz, (fz - c->fz0) * c->inv_fz0, ta, gy, &muy, &dy,
                    slope);
}

void mf_forces(const struct tire_mf_coef *c, double fz, double kappa,
               double alpha, double gamma, double *fx, double *fy)
{
    double dfz, ta, gy, muy, dy, dx, fy0, fx0, g;

    if (fz <= 0.0) {
        *fx = *fy = 0.0;
        return;
    }
    dfz = (fz - c->fz0) * c->inv_fz0;
    ta = tan(alpha);
    gy = mf_camber(c, gamma);
    fy0 = fy0_file(c, fz, dfz, ta, gy, &muy, &dy, NULL);
    fx0 = fx0_file(c, fz, dfz, kappa, gamma, &dx);
    g = c->comb_x && c->comb_y ? 1.0 : tire_ellipse_factor(fx0, fy0, dx, dy);

    if (c->comb_x) { /* 4.E50-4.E57 */
        double rb = c->rbx2 * kappa;
        double bxa = (c->rbx1 + c->rbx3 * gy * gy) / sqrt(1.0 + rb * rb);
        double exa = fmin(c->rex1 + c->rex2 * dfz, 1.0);
        *fx = weight(bxa, c->rcx1, exa, ta + c->rhx1, c->rhx1) * fx0;
    } else {
        *fx = g * fx0;
    }
    if (c->comb_y) { /* 4.E58-4.E67 */
        double rb = c->rby2 * (ta - c->rby3), rv = c->rvy4 * ta;
        double byk = (c->rby1 + c->rby4 * gy * gy) / sqrt(1.0 + rb * rb);
        double eyk = fmin(c->rey1 + c->rey2 * dfz, 1.0);
        double shyk = c->rhy1 + c->rhy2 * dfz;
        double dvyk = muy * fz * (c->rvy1 + c->rvy2 * dfz + c->rvy3 * gy) /
                      sqrt(1.0 + rv * rv);
        double svyk = dvyk * sin(c->rvy5 * atan(c->rvy6 * kappa));
        *fy = weight(byk, c->rcy1, eyk, kappa + shyk, shyk) * fy0 + svyk;
    } else {
        *fy = g * fy0;
    }
}

double mf_kya(const struct tire_mf_coef *c, double fz, double gamma)
{
    if (fz <= 0.0)
        return 0.0;
    return fabs(kya_at(c, fz, mf_camber(c, gamma), NULL));
}

double mf_muy(const struct tire_mf_coef *c, double fz)
{
    return c->muy1 + c->muy2 * (fz - c->fz0) * c->inv_fz0;
}
