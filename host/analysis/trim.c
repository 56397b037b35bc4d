/*
 * trim.c -- the trim line from dedicated solves and its largest AY (see
 * trim.h).
 */
#include "base/log.h"
#include "analysis/trim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/boundary.h"
#include "analysis/origin.h"
#include "base/mem.h"

#define MAX_STEPS 400
/* Arclength steps (rad in (delta, beta)) past the last level: start,
 * largest, smallest before giving up. */
#define STEP0 0.005
#define STEP_MAX 0.02
#define STEP_MIN 1e-6
/* Newton: CN to 1e-9 (the solves' CN is good to ~1e-10), AY to a level
 * to 1e-9 g, and a step of at most 0.05 rad in (delta, beta). */
#define TOL_CN 1e-9
#define TOL_AY 1e-9
#define NEWTON_MAX_STEP 0.05

enum { LEVEL, PLANE };

/* A point on the trim line with what continues from it. */
struct cpt {
    double P[2];          /* delta, beta, rad */
    double ay, t[2];      /* AY (g); unit tangent, oriented along the side */
    struct mmd_slopes S;
    double *z, *dz;       /* n unknowns; 2 n derivatives */
};

static double dayds(const struct mmd_slopes *S, const double t[2])
{
    return S->ay_g[MMD_P_STEER] * t[0] + S->ay_g[MMD_P_BETA] * t[1];
}

/* The tangent of CN = const: perpendicular to grad CN = (Cd, Cb), pointed
 * like prev, or (without prev) so that sigma AY grows. */
static void tangent(const struct mmd_slopes *S, const double *prev,
                    double sigma, double t[2])
{
    double a = S->cn[MMD_P_BETA], b = -S->cn[MMD_P_STEER], h = hypot(a, b);

    t[0] = a / h;
    t[1] = b / h;
    if (prev ? t[0] * prev[0] + t[1] * prev[1] < 0 : sigma * dayds(S, t) < 0) {
        t[0] = -t[0];
        t[1] = -t[1];
    }
}

static void take(const struct mmd_lin *l, struct cpt *c, const double P[2],
                 const struct mmd_slopes *S, const double *tprev, double sigma)
{
    c->P[0] = P[0];
    c->P[1] = P[1];
    c->ay = l->pt.ay_g;
    c->S = *S;
    memcpy(c->z, l->z, l->n * sizeof *c->z);
    memcpy(c->dz, l->dz[0], 2 * l->n * sizeof *c->dz);
    tangent(S, tprev, sigma, c->t);
}

static void start_from(const struct mmd_lin *l, const struct cpt *c,
                       const double P[2], double *out)
{
    double d0 = P[0] - c->P[0], d1 = P[1] - c->P[1];

    for (size_t i = 0; i < l->n; i++)
        out[i] = c->z[i] + c->dz[i] * d0 + c->dz[l->n + i] * d1;
}

/* Newton in P on CN = 0 and, as the second equation, AY = target (LEVEL)
 * or t . (P - Q) = 0 (PLANE), from P with start zs (scratch): chord steps
 * with the derivatives S0 of the point it continues from (the 2 x 2
 * system changes by a few % between levels, so the iteration still
 * contracts ~20-fold a step), fresh derivatives after 3 steps without
 * convergence; the derivatives of the converged point into S (the
 * level's metrics and the next tangent).  A solve costs a few residuals,
 * derivatives n + 2 (27 on the 14-DOF).  Returns the iterations (>= 0)
 * with l and S at the solution, or -1. */
static int correct(struct mmd_lin *l, double P[2], double *zs, int mode,
                   double target, const double t[2], const double Q[2],
                   const struct mmd_slopes *S0, struct mmd_slopes *S)
{
    struct mmd_slopes J = *S0;

    for (int it = 0; it < 12; it++) {
        if (mmd_lin_solve(l, P[0], P[1], zs) != 0)
            return -1;
        double r1 = l->pt.cn;
        double r2 = mode == LEVEL ? l->pt.ay_g - target
                                  : t[0] * (P[0] - Q[0]) + t[1] * (P[1] - Q[1]);
        if (fabs(r1) < TOL_CN && fabs(r2) < (mode == LEVEL ? TOL_AY : 1e-12))
            return mmd_lin_slopes(l, 0, S) == 0 ? it : -1;
        if (it > 0 && it % 3 == 0) {
            if (mmd_lin_slopes(l, 0, &J) != 0)
                return -1;
        }
        double a11 = J.cn[MMD_P_STEER], a12 = J.cn[MMD_P_BETA];
        double a21 = mode == LEVEL ? J.ay_g[MMD_P_STEER] : t[0];
        double a22 = mode == LEVEL ? J.ay_g[MMD_P_BETA] : t[1];
        double det = a11 * a22 - a12 * a21;
        double d0 = -(r1 * a22 - a12 * r2) / det;
        double d1 = -(a11 * r2 - a21 * r1) / det;
        if (!isfinite(d0) || !isfinite(d1) || hypot(d0, d1) > NEWTON_MAX_STEP)
            return -1;
        /* the next start along the derivatives last formed */
        mmd_lin_predict(l, l->z, d0, d1, zs);
        P[0] += d0;
        P[1] += d1;
    }
    return -1;
}

static int beyond_limit(const double P[2])
{
    double lim = MMD_BOUND_LIMIT_DEG * MMD_RAD_PER_DEG;
    return fabs(P[0]) > lim || fabs(P[1]) > lim;
}

static int push_level(struct mmd_trim_side *ts, const struct cpt *c,
                      double ack)
{
    if (ts->n == MMD_TRIM_MAX_LEVELS)
        return -1;
    struct mmd_trim_level *lv = &ts->lv[ts->n++];
    memset(lv, 0, sizeof *lv);
    lv->ay_g = c->ay;
    lv->delta = c->P[0];
    lv->beta = c->P[1];
    mmd_metrics_from_slopes(&c->S, ack, &lv->m);
    return 0;
}

/* The point at arclength s from c (PLANE correction), into e; its
 * sigma d(AY)/ds into *g.  Returns 0 or -1. */
static int at_arclength(struct mmd_lin *l, const struct cpt *c, double s,
                        double sigma, double *zs, struct cpt *e, double *g,
                        int *iters)
{
    double Q[2] = {c->P[0] + s * c->t[0], c->P[1] + s * c->t[1]};
    double P[2] = {Q[0], Q[1]};
    struct mmd_slopes S;

    start_from(l, c, P, zs);
    int it = correct(l, P, zs, PLANE, 0.0, c->t, Q, &c->S, &S);
    if (it < 0)
        return -1;
    take(l, e, P, &S, c->t, sigma);
    *g = sigma * dayds(&S, e->t);
    if (iters)
        *iters = it;
    return 0;
}

static void side_solve(struct mmd_lin *l, double ack, int side,
                       struct mmd_trim_side *ts, struct cpt *c, struct cpt *e,
                       struct cpt *best, double *zs)
{
    double sigma = side == MMD_SIDE_POS ? 1.0 : -1.0;
    struct mmd_slopes S;
    const double origin[2] = {0.0, 0.0};
    struct cpt tmp;

    snprintf(ts->status, sizeof ts->status, "ok");
    ts->max_ay_g = ts->max_delta = ts->max_beta = NAN;
    ts->max_slope_g_per_rad = NAN;
    if (mmd_lin_solve(l, 0.0, 0.0, NULL) != 0 || mmd_lin_slopes(l, 0, &S) != 0) {
        snprintf(ts->status, sizeof ts->status, "no steady state at the origin");
        return;
    }
    take(l, c, origin, &S, NULL, sigma);
    /* Levels. */
    for (int k = 1; k <= MMD_TRIM_MAX_LEVELS; k++) {
        double target = sigma * MMD_TRIM_LEVEL_G * k, g = dayds(&c->S, c->t);
        if (!(sigma * g > 0))
            break;
        double s = (target - c->ay) / g;
        double P[2] = {c->P[0] + s * c->t[0], c->P[1] + s * c->t[1]};
        start_from(l, c, P, zs);
        if (correct(l, P, zs, LEVEL, target, NULL, NULL, &c->S, &S) < 0)
            break;
        take(l, e, P, &S, c->t, sigma);
        if (!(sigma * dayds(&S, e->t) > 0))
            break;   /* past the fold: the level lies on the far branch */
        if (beyond_limit(P)) {
            snprintf(ts->status, sizeof ts->status, "AY still grows at %g deg "
                     "of steer or sideslip", MMD_BOUND_LIMIT_DEG);
            return;
        }
        tmp = *c; *c = *e; *e = tmp;
        if (push_level(ts, c, ack) < 0)
            break;
    }
    /* Arclength continuation from the last level to the fold. */
    double h = STEP0, g, gc = sigma * dayds(&c->S, c->t);
    for (int step = 0; step < MAX_STEPS; step++) {
        int iters = 0;
        if (at_arclength(l, c, h, sigma, zs, e, &g, &iters) < 0) {
            h *= 0.5;
            if (h < STEP_MIN) {
                snprintf(ts->status, sizeof ts->status, "no steady state on "
                         "the trim line past %.4f g", c->ay);
                return;
            }
            continue;
        }
        if (beyond_limit(e->P)) {
            snprintf(ts->status, sizeof ts->status, "AY still grows at %g deg "
                     "of steer or sideslip", MMD_BOUND_LIMIT_DEG);
            return;
        }
        if (g > 0) {
            tmp = *c; *c = *e; *e = tmp;
            gc = g;
            if (iters <= 2)
                h = fmin(1.5 * h, STEP_MAX);
            continue;
        }
        /* Bracketed: Illinois on sigma dAY/ds over s in [0, h] from c. */
        double sa = 0, ga = gc, sb = h, gb = g;
        int last = 0;
        tmp = *best; *best = *e; *e = tmp;   /* best so far: the far end */
        if (sigma * c->ay > sigma * best->ay) {
            memcpy(best->P, c->P, sizeof c->P);
            best->ay = c->ay;
        }
        double sbest = sigma * best->ay;
        for (int it = 0; it < 60 && sb - sa > MMD_TRIM_FOLD_TOL_RAD; it++) {
            double s = (sa * gb - sb * ga) / (gb - ga);
            if (!(s > sa && s < sb))
                s = 0.5 * (sa + sb);
            if (at_arclength(l, c, s, sigma, zs, e, &g, NULL) < 0)
                break;
            if (sigma * e->ay > sbest) {
                sbest = sigma * e->ay;
                tmp = *best; *best = *e; *e = tmp;
                ts->max_slope_g_per_rad = g;
            }
            if (g > 0) {
                sa = s;
                ga = g;
                if (last == 1)
                    gb *= 0.5;
                last = 1;
            } else {
                sb = s;
                gb = g;
                if (last == -1)
                    ga *= 0.5;
                last = -1;
            }
        }
        ts->max_found = 1;
        ts->max_ay_g = best->ay;
        ts->max_delta = best->P[0];
        ts->max_beta = best->P[1];
        return;
    }
    snprintf(ts->status, sizeof ts->status, "no fold within %d steps",
             MAX_STEPS);
}

int mmd_trim_solve(struct mmd_lin *l, double ack, struct mmd_trim *t)
{
    struct cpt pts[3];
    double *mem = mmd_xcalloc(3 * 3 * l->n + l->n, sizeof *mem);

    memset(t, 0, sizeof *t);
    for (int s = 0; s < 2; s++) {
        t->side[s].lv = mmd_xcalloc(MMD_TRIM_MAX_LEVELS, sizeof *t->side[s].lv);
        t->side[s].max_ay_g = NAN;
    }
    if (!mem || !t->side[0].lv || !t->side[1].lv) {
        for (int s = 0; s < 2; s++)
            mmd_nomem_printf(t->side[s].status, sizeof t->side[s].status,
                             "out of memory");
        free(mem);
        return 0;
    }
    for (int k = 0; k < 3; k++) {
        pts[k].z = mem + 3 * l->n * (size_t)k;
        pts[k].dz = pts[k].z + l->n;
    }
    for (int s = MMD_SIDE_POS; s >= MMD_SIDE_NEG; s--)
        side_solve(l, ack, s, &t->side[s], &pts[0], &pts[1], &pts[2],
                   mem + 9 * l->n);
    free(mem);
    return 0;
}

void mmd_trim_free(struct mmd_trim *t)
{
    for (int s = 0; s < 2; s++)
        free(t->side[s].lv);
    memset(t, 0, sizeof *t);
}
