/*
 * origin.c -- metrics at AY -> 0 from the model at the origin (origin.h).
 */
#include "origin.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG (180.0 / M_PI)

/* The cross-check's step: 2e-4 rad (0.011 deg) keeps the central
 * difference's truncation (~(h / 0.1 rad)^2 / 6, a tire's slip scale)
 * under 1e-6 while the solves' CN (accurate to ~2e-11 at a 1e-8 scaled
 * residual) still resolve the difference to ~1e-7. */
#define ORIGIN_H 2e-4

void mmd_metrics_from_slopes(const struct mmd_slopes *s,
                             double ackermann_deg_per_g,
                             struct mmd_metrics *m)
{
    double Ab = s->ay_g[MMD_P_BETA], Ad = s->ay_g[MMD_P_STEER];
    double Cb = s->cn[MMD_P_BETA], Cd = s->cn[MMD_P_STEER];
    double den = Ad * Cb - Ab * Cd;

    m->stability_index_per_g = Ab != 0 ? Cb / Ab : NAN;
    m->control_per_deg = Cd / DEG;
    m->steer_gradient_deg_per_g = den != 0 ? DEG * Cb / den : NAN;
    m->understeer_gradient_deg_per_g =
        m->steer_gradient_deg_per_g - ackermann_deg_per_g;
}

static double rel(double a, double b)
{
    return fabs(a - b) / fmax(fabs(b), 1e-300);
}

int mmd_origin_solve(struct mmd_lin *l, struct mmd_origin *o)
{
    double *z0 = NULL, *zs = NULL, v[2][2][2];   /* [p][sign][ay, cn] */
    int rc = -1;

    memset(o, 0, sizeof *o);
    o->h = ORIGIN_H;
    z0 = malloc(2 * l->n * sizeof *z0);
    if (!z0) {
        snprintf(o->status, sizeof o->status, "out of memory");
        return -1;
    }
    zs = z0 + l->n;
    if (mmd_lin_solve(l, 0.0, 0.0, NULL) != 0) {
        snprintf(o->status, sizeof o->status, "no steady state at the origin "
                 "(%s)", l->pt.status);
        goto out;
    }
    if (mmd_lin_slopes(l, 1, &o->lin) != 0) {
        snprintf(o->status, sizeof o->status, "singular steady-state "
                 "equations at the origin");
        goto out;
    }
    memcpy(z0, l->z, l->n * sizeof *z0);
    /* The solves round the origin, each from the first-order predictor. */
    double dz[2][2];
    memcpy(dz, (double[2][2]){{1, 0}, {0, 1}}, sizeof dz);
    double *dzs = malloc(2 * l->n * sizeof *dzs);
    if (!dzs) {
        snprintf(o->status, sizeof o->status, "out of memory");
        goto out;
    }
    memcpy(dzs, l->dz[0], 2 * l->n * sizeof *dzs);
    for (int p = 0; p < 2 && rc != -2; p++)
        for (int sg = 0; sg < 2; sg++) {
            double h = sg ? o->h : -o->h;
            double ds = dz[p][0] * h, db = dz[p][1] * h;
            for (size_t i = 0; i < l->n; i++)
                zs[i] = z0[i] + dzs[i] * ds + dzs[l->n + i] * db;
            if (mmd_lin_solve(l, ds, db, zs) != 0) {
                snprintf(o->status, sizeof o->status, "cross-check solve at "
                         "(%g, %g) deg failed (%s)", ds * DEG, db * DEG,
                         l->pt.status);
                rc = -2;
                break;
            }
            v[p][sg][0] = l->pt.ay_g;
            v[p][sg][1] = l->pt.cn;
        }
    free(dzs);
    if (rc == -2) {
        rc = -1;
        goto out;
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
            Ab != 0 ? (Cd - Cb * Ad / Ab) / DEG : NAN;
    }
    o->ok = 1;
    snprintf(o->status, sizeof o->status, "ok");
    rc = 0;
out:
    free(z0);
    return rc;
}
