/*
 * origin.c -- metrics at AY -> 0 from the model at the origin (origin.h).
 */
#include "base/log.h"
#include "analysis/origin.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/point_status.h"
#include "base/mem.h"


/* The cross-check's step: 5e-5 rad (0.003 deg).  The central
 * difference's truncation error goes as h^2 and is 3e-5 relative at
 * 2e-4 rad on the Big Car (its tires curve within a fraction of a degree
 * of the origin), 2e-6 at 5e-5; the solves' CN (good to ~2e-11 at a 1e-8
 * scaled residual) still resolve the difference to ~1e-6. */
#define ORIGIN_H 5e-5

void mmd_metrics_from_slopes(const struct mmd_slopes *s,
                             double ackermann_deg_per_g,
                             struct mmd_metrics *m)
{
    double Ab = s->ay_g[MMD_P_BETA], Ad = s->ay_g[MMD_P_STEER];
    double Cb = s->cn[MMD_P_BETA], Cd = s->cn[MMD_P_STEER];
    double den = Ad * Cb - Ab * Cd;

    m->stability_index_per_g = Ab != 0 ? Cb / Ab : (double)NAN;
    m->control_per_deg = Cd / MMD_DEG_PER_RAD;
    m->steer_gradient_deg_per_g = den != 0 ? MMD_DEG_PER_RAD * Cb / den : (double)NAN;
    m->understeer_gradient_deg_per_g =
        m->steer_gradient_deg_per_g - ackermann_deg_per_g;
}

static double rel(double a, double b)
{
    return fabs(a - b) / fmax(fabs(b), 1e-300);
}

int mmd_origin_solve(struct mmd_lin *l, struct mmd_origin *o)
{
    double *z0, *zs, *dzs, v[2][2][2];   /* [p][sign][ay, cn] */
    int rc = -1;

    memset(o, 0, sizeof *o);
    o->h = ORIGIN_H;
    z0 = mmd_xmalloc(4 * l->n * sizeof *z0);
    if (!z0) {
        mmd_nomem_printf(o->status, sizeof o->status, "out of memory");
        return -1;
    }
    zs = z0 + l->n;
    dzs = zs + l->n;   /* 2 n */
    if (mmd_lin_solve(l, 0.0, 0.0, NULL) != 0) {
        snprintf(o->status, sizeof o->status, "no steady state at the origin "
                 "(%s)", mmd_point_status_name(l->pt.status));
        goto out;
    }
    if (mmd_lin_slopes(l, 1, &o->lin) != 0) {
        snprintf(o->status, sizeof o->status, "singular steady-state "
                 "equations at the origin");
        goto out;
    }
    memcpy(z0, l->z, l->n * sizeof *z0);
    memcpy(dzs, l->dz[0], 2 * l->n * sizeof *dzs);
    /* The solves round the origin, each from the first-order predictor. */
    for (int p = 0; p < 2; p++)
        for (int sg = 0; sg < 2; sg++) {
            double h = sg ? o->h : -o->h;
            double ds = p == MMD_P_STEER ? h : 0.0, db = p == MMD_P_BETA ? h : 0.0;
            for (size_t i = 0; i < l->n; i++)
                zs[i] = z0[i] + dzs[i] * ds + dzs[l->n + i] * db;
            if (mmd_lin_solve(l, ds, db, zs) != 0) {
                snprintf(o->status, sizeof o->status, "cross-check solve at "
                         "(%g, %g) deg failed (%s)", ds * MMD_DEG_PER_RAD, db * MMD_DEG_PER_RAD,
                         mmd_point_status_name(l->pt.status));
                goto out;
            }
            v[p][sg][0] = l->pt.ay_g;
            v[p][sg][1] = l->pt.cn;
        }
    for (int p = 0; p < 2; p++) {
        o->fd.ay_g[p] = (v[p][1][0] - v[p][0][0]) / (2 * o->h);
        o->fd.cn[p] = (v[p][1][1] - v[p][0][1]) / (2 * o->h);
        o->crosscheck_rel = fmax(o->crosscheck_rel,
                                 fmax(rel(o->fd.ay_g[p], o->lin.ay_g[p]),
                                      rel(o->fd.cn[p], o->lin.cn[p])));
    }
    {
        double Ab = o->lin.ay_g[MMD_P_BETA], Ad = o->lin.ay_g[MMD_P_STEER];
        double Cb = o->lin.cn[MMD_P_BETA], Cd = o->lin.cn[MMD_P_STEER];
        o->control_at_constant_ay_per_deg =
            Ab != 0 ? (Cd - Cb * Ad / Ab) / MMD_DEG_PER_RAD : (double)NAN;
    }
    o->ok = 1;
    snprintf(o->status, sizeof o->status, "ok");
    rc = 0;
out:
    free(z0);
    return rc;
}
