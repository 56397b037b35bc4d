/*
 * tire.c -- the tire.h interface: parameter checks, loading the .tir file,
 * model dispatch and left/right mirroring.  The linear model is one line
 * here; the others live in tire_pac89.c and tire_mf.c.
 */
#include "tire.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "params.h"
#include "tire_models.h"

typedef void (*warn_fn)(void *ctx, const char *msg);

static void warnf(warn_fn warn, void *ctx, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void warnf(warn_fn warn, void *ctx, const char *fmt, ...)
{
    char msg[1400];
    va_list ap;

    if (!warn)
        return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    warn(ctx, msg);
}

/* value must be finite and > min (strict) or >= min. */
static int need(double value, double min, int strict, const char *what,
                char *err, size_t errlen)
{
    if (isfinite(value) && (strict ? value > min : value >= min))
        return 0;
    param_errf(err, errlen, "%s must be %s %g, got %g", what,
               strict ? ">" : ">=", min, value);
    return -1;
}

static int check_common(const struct tire_params *t, char *err,
                        size_t errlen)
{
    if (t->model != TIRE_LINEAR && t->model != TIRE_PACEJKA89 &&
        t->model != TIRE_MF) {
        param_errf(err, errlen, "unknown tire model %d", t->model);
        return -1;
    }
    if (need(t->mu_scale, 0.0, 1, "mu_scale", err, errlen) < 0 ||
        need(t->vertical_stiffness, 0.0, 1, "vertical_stiffness (N/m)", err,
             errlen) < 0 ||
        need(t->vertical_damping, 0.0, 0, "vertical_damping (N.s/m)", err,
             errlen) < 0 ||
        need(t->rolling_resistance, 0.0, 0, "rolling_resistance", err,
             errlen) < 0 ||
        need(t->pressure, 0.0, 0, "pressure (Pa)", err, errlen) < 0)
        return -1;
    if (t->model == TIRE_LINEAR &&
        (need(t->cornering_stiffness, 0.0, 1,
              "cornering_stiffness (N/rad)", err, errlen) < 0 ||
         need(t->longitudinal_stiffness, 0.0, 1,
              "longitudinal_stiffness (N)", err, errlen) < 0))
        return -1;
    return 0;
}

/* The coefficients without which the formulas give nonsense or the wrong
 * sign (a file in another axis system has PKY1 > 0). */
static int check_mf(const struct tire_params *t, char *err, size_t errlen)
{
    const struct tire_mf *m = &t->mf;
    struct {
        double v;
        int positive;
        const char *name;
    } req[] = {
        { m->fnomin, 1, "FNOMIN" }, { m->lfzo, 1, "LFZO" },
        { m->pcy1, 1, "PCY1" },     { m->pdy1, 1, "PDY1" },
        { m->pky1, 0, "PKY1" },     { m->pky2, 1, "PKY2" },
        { m->pcx1, 1, "PCX1" },     { m->pdx1, 1, "PDX1" },
        { m->pkx1, 1, "PKX1" },
    };

    for (size_t i = 0; i < sizeof req / sizeof req[0]; i++) {
        if (req[i].positive ? req[i].v > 0.0 : req[i].v < 0.0)
            continue;
        param_errf(err, errlen, "%s: %s = %g, must be %s%s", t->file,
                   req[i].name, req[i].v, req[i].positive ? "> 0" : "< 0",
                   req[i].positive ? "" : " (ISO-W axes)");
        return -1;
    }
    if (m->fittyp >= 61 && !(m->nompres > 0.0)) {
        param_errf(err, errlen, "%s: MF 6.1 file without NOMPRES > 0",
                   t->file);
        return -1;
    }
    return 0;
}

int tire_setup(struct tire_params *t, char *err, size_t errlen,
               void (*warn)(void *ctx, const char *msg), void *warn_ctx)
{
    memset(&t->mf, 0, sizeof t->mf);
    memset(&t->coef, 0, sizeof t->coef);
    if (check_common(t, err, errlen) < 0)
        return -1;
    if (t->model != TIRE_MF)
        return 0;

    if (!t->file[0]) {
        param_errf(err, errlen, "tire model mf needs a .tir file (file = "
                   "PATH or builtin:NAME.tir)");
        return -1;
    }
    if (tire_mf_load(&t->mf, t->file, err, errlen) < 0 ||
        check_mf(t, err, errlen) < 0)
        return -1;
    t->mf.lky *= t->scale.lky;
    t->mf.lmuy *= t->scale.lmuy;
    t->mf.lcy *= t->scale.lcy;
    t->mf.ley *= t->scale.ley;
    t->mf.lhy *= t->scale.lhy;
    t->mf.lvy *= t->scale.lvy;
    t->mf.lkx *= t->scale.lkx;
    t->mf.lmux *= t->scale.lmux;
    t->mf.lcx *= t->scale.lcx;
    /* A shipped file's gaps are documented (docs/models.md §5), not
     * warned about at every run. */
    if (!t->pure_slip_only && !t->mf.shipped &&
        (!t->mf.has_combined_x || !t->mf.has_combined_y)) {
        int nx = !t->mf.has_combined_x, ny = !t->mf.has_combined_y;
        warnf(warn, warn_ctx, "your tire file %s has no combined-slip "
              "coefficients for %s (%s): where this tire slips both ways "
              "at once, its forces are combined by a friction ellipse "
              "instead (docs/models.md §5)",
              t->file, nx && ny ? "Fx and Fy" : nx ? "Fx" : "Fy",
              nx && ny ? "RBX1, RBY1" : nx ? "RBX1" : "RBY1");
    }
    if (t->pressure > 0.0 && t->mf.fittyp < 61)
        warnf(warn, warn_ctx, "%s is MF 5.2, which has no pressure terms: "
              "pressure = %g Pa is ignored", t->file, t->pressure);
    mf_prepare(&t->mf, t->mu_scale, t->pressure, &t->coef);
    return 0;
}

/* -1 when an MF tire is mounted on the side opposite its file's. */
static double mirror(const struct tire_params *t, int side)
{
    return t->model == TIRE_MF && side != t->mf.side ? -1.0 : 1.0;
}

void tire_slip_prepare(const struct tire_params *t, int side, double alpha,
                       double tan_alpha, double gamma, struct tire_slip *s)
{
    s->sign = mirror(t, side);
    if (t->model == TIRE_MF) {
        s->alpha = s->sign * tan_alpha; /* tan is odd */
        s->gamma = mf_camber(&t->coef, s->sign * gamma);
    } else {
        s->alpha = alpha;
        s->gamma = gamma;
    }
}

double tire_fy_slip(const struct tire_params *t, const struct tire_slip *s,
                    double fz, double *slope)
{
    double fy;

    switch (t->model) {
    case TIRE_LINEAR:
        if (slope)
            *slope = 0.0;
        return fz > 0.0 ? -t->cornering_stiffness * s->alpha : 0.0;
    case TIRE_PACEJKA89:
        return pac89_fy_pure(t->mu_scale, fz, s->alpha, s->gamma, slope);
    default:
        fy = s->sign * mf_fy_slip(&t->coef, fz, s->alpha, s->gamma, slope);
        if (slope)
            *slope *= s->sign;
        return fy;
    }
}

double tire_fy_pure(const struct tire_params *t, int side, double fz,
                    double alpha, double gamma)
{
    struct tire_slip s;

    tire_slip_prepare(t, side, alpha, tan(alpha), gamma, &s);
    return tire_fy_slip(t, &s, fz, NULL);
}

void tire_forces(const struct tire_params *t, int side, double fz,
                 double kappa, double alpha, double gamma, double *fx,
                 double *fy)
{
    double s;

    switch (t->model) {
    case TIRE_LINEAR:
        *fx = fz > 0.0 ? t->longitudinal_stiffness * kappa : 0.0;
        *fy = fz > 0.0 ? -t->cornering_stiffness * alpha : 0.0;
        return;
    case TIRE_PACEJKA89:
        pac89_forces(t->mu_scale, fz, kappa, alpha, gamma, fx, fy);
        return;
    default:
        s = mirror(t, side);
        mf_forces(&t->coef, fz, kappa, s * alpha, s * gamma, fx, fy);
        *fy *= s;
        return;
    }
}

double tire_cornering_stiffness_camber(const struct tire_params *t,
                                       double fz, double gamma)
{
    switch (t->model) {
    case TIRE_LINEAR:
        return fz > 0.0 ? t->cornering_stiffness : 0.0;
    case TIRE_PACEJKA89:
        return pac89_kya(fz, gamma);
    default:
        return mf_kya(&t->coef, fz, gamma);
    }
}

double tire_cornering_stiffness(const struct tire_params *t, double fz)
{
    return tire_cornering_stiffness_camber(t, fz, 0.0);
}

double tire_mu_y(const struct tire_params *t, double fz)
{
    switch (t->model) {
    case TIRE_LINEAR:
        return INFINITY;
    case TIRE_PACEJKA89:
        return pac89_muy(t->mu_scale, fz);
    default:
        return mf_muy(&t->coef, fz);
    }
}
