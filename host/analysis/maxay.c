/*
 * maxay.c -- the largest lateral acceleration of each side from dedicated
 * solves (see maxay.h).
 */
#include "analysis/maxay.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/boundary.h"
#include "base/log.h"
#include "base/mem.h"

#define MAX_ITER 80
/* Trust region radius (rad in (delta, beta)): start, largest, smallest. */
#define RADIUS0 0.02
#define RADIUS_MAX 0.1
#define RADIUS_MIN 1e-9
/* Step of the Hessian's differences of gradients. */
#define H_STEP 1e-4
/* Steps of the march from a grid point to a start (rad). */
#define MARCH_STEP 0.02

/* A solved point: where, what, and what continues from it. */
struct mpt {
    double P[2];            /* delta, beta, rad       */
    double ay, cn;          /* AY (g, signed), CN     */
    struct mmd_slopes S;
    double *z, *dz;         /* n unknowns; 2 n        */
};

static double limit_rad(void)
{
    return MMD_BOUND_LIMIT_DEG * MMD_RAD_PER_DEG;
}

/* Solve at P from start zs and linearise there, into c.  0 or -1. */
static int eval(struct mmd_lin *l, const double P[2], const double *zs,
                struct mpt *c)
{
    struct mmd_slopes S;

    if (mmd_lin_solve(l, P[0], P[1], zs) != 0 || !isfinite(l->pt.ay_g) ||
        !isfinite(l->pt.cn) || mmd_lin_slopes(l, 1, &S) != 0)
        return -1;
    c->P[0] = P[0];
    c->P[1] = P[1];
    c->ay = l->pt.ay_g;
    c->cn = l->pt.cn;
    c->S = S;
    memcpy(c->z, l->z, l->n * sizeof *c->z);
    memcpy(c->dz, l->dz[0], 2 * l->n * sizeof *c->dz);
    return 0;
}

static void predict(const struct mmd_lin *l, const struct mpt *c,
                    const double P[2], double *out)
{
    double d0 = P[0] - c->P[0], d1 = P[1] - c->P[1];

    for (size_t i = 0; i < l->n; i++)
        out[i] = c->z[i] + c->dz[i] * d0 + c->dz[l->n + i] * d1;
}

static void swap(struct mpt *a, struct mpt *b)
{
    struct mpt t = *a;
    *a = *b;
    *b = t;
}

/* From the solved point c to P in steps of at most MARCH_STEP (halved
 * where a solve fails), into c.  0 or -1. */
static int march(struct mmd_lin *l, struct mpt *c, const double P[2],
                 struct mpt *e, double *zs)
{
    double h = MARCH_STEP;

    for (int k = 0; k < 400; k++) {
        double d0 = P[0] - c->P[0], d1 = P[1] - c->P[1], r = hypot(d0, d1);
        if (r == 0)
            return 0;
        double f = r > h ? h / r : 1.0, Q[2] = {c->P[0] + f * d0, c->P[1] + f * d1};
        if (f == 1.0) {
            Q[0] = P[0];
            Q[1] = P[1];
        }
        predict(l, c, Q, zs);
        if (eval(l, Q, zs, e) != 0) {
            if ((h *= 0.5) < 1e-5)
                return -1;
            continue;
        }
        swap(c, e);
    }
    return -1;
}

/* The solved grid point nearest P among the converged ones of side
 * sigma (or any converged one), into c.  0 or -1. */
static int grid_near(struct mmd_lin *l, const struct mmd_diagram *d,
                     const double P[2], struct mpt *c, double *zs)
{
    double best = INFINITY;
    size_t bi = 0, bj = 0;

    for (size_t i = 0; i < d->n_steer; i++)
        for (size_t j = 0; j < d->n_beta; j++) {
            double r = hypot(d->steer[i] - P[0], d->beta[j] - P[1]);
            if (r < best && mmd_point_usable(mmd_diagram_at(d, i, j)) &&
                mmd_lin_grid_start(l, d, i, j, zs) == 0) {
                best = r;
                bi = i;
                bj = j;
            }
        }
    if (!isfinite(best))
        return -1;
    mmd_lin_grid_start(l, d, bi, bj, zs);
    double G[2] = {d->steer[bi], d->beta[bj]};
    return eval(l, G, zs, c);
}

/* A solved point to march to P from: the grid's nearest converged point
 * (grid_near), or, on a diagram without points (mmd metrics), the steady
 * state at the origin solved from the model's own initial state.  0 or
 * -1. */
static int start_near(struct mmd_lin *l, const struct mmd_diagram *d,
                      const double P[2], struct mpt *c, double *zs)
{
    static const double O[2] = {0, 0};

    if (d->n_steer * d->n_beta > 0)
        return grid_near(l, d, P, c, zs);
    return eval(l, O, NULL, c);
}

/* Which coordinates are free: not held at the limit by a gradient
 * pointing outwards. */
static void free_coords(const struct mpt *c, const double g[2], int fr[2])
{
    double lim = limit_rad();

    for (int k = 0; k < 2; k++)
        fr[k] = !(fabs(c->P[k]) >= lim * (1 - 1e-12) && c->P[k] * g[k] > 0);
}

/* The trust-region ascent of sigma AY from c (solved) into side o, if it
 * beats what o holds.  Scratch: e, hk (points), zs. */
static void ascend(struct mmd_lin *l, double sigma, struct mpt *c,
                   struct mpt *e, struct mpt *hk, double *zs,
                   const char *start, struct mmd_maxay_side *o)
{
    double lim = limit_rad(), radius = RADIUS0, g[2], H[2][2];
    int fresh = 0, fr[2] = {1, 1}, it, done = 0, newton = 0;
    const char *how = "not_located: no convergence";

    for (it = 0; it < MAX_ITER && !done; it++) {
        if (!fresh) {
            g[0] = sigma * c->S.ay_g[MMD_P_STEER];
            g[1] = sigma * c->S.ay_g[MMD_P_BETA];
            free_coords(c, g, fr);
            if (!fr[0] && !fr[1]) {
                done = 1;
                how = "at_limit";
                break;
            }
            /* Hessian columns by differences of gradients. */
            int ok = 1;
            for (int k = 0; k < 2 && ok; k++) {
                double h = c->P[k] + H_STEP > lim ? -H_STEP : H_STEP;
                double Q[2] = {c->P[0], c->P[1]};
                Q[k] += h;
                predict(l, c, Q, zs);
                if (eval(l, Q, zs, hk) != 0) {
                    ok = 0;
                    break;
                }
                H[0][k] = sigma * (hk->S.ay_g[MMD_P_STEER] - c->S.ay_g[MMD_P_STEER]) / h;
                H[1][k] = sigma * (hk->S.ay_g[MMD_P_BETA] - c->S.ay_g[MMD_P_BETA]) / h;
            }
            if (!ok) {
                H[0][0] = H[1][1] = 1.0;   /* not negative: steepest ascent */
                H[0][1] = H[1][0] = 0.0;
            }
            double sym = 0.5 * (H[0][1] + H[1][0]);
            H[0][1] = H[1][0] = sym;
            fresh = 1;
        }
        /* The step over the free coordinates. */
        double dstep[2] = {0, 0};
        newton = 0;
        if (fr[0] && fr[1]) {
            double det = H[0][0] * H[1][1] - H[0][1] * H[1][0];
            if (H[0][0] < 0 && det > 0) {
                dstep[0] = -(H[1][1] * g[0] - H[0][1] * g[1]) / det;
                dstep[1] = -(H[0][0] * g[1] - H[1][0] * g[0]) / det;
                newton = 1;
            }
        } else {
            int k = fr[0] ? 0 : 1;
            if (H[k][k] < 0) {
                dstep[k] = -g[k] / H[k][k];
                newton = 1;
            }
        }
        if (!newton) {
            double gn = hypot(fr[0] ? g[0] : 0, fr[1] ? g[1] : 0);
            if (!(gn > 0)) {
                done = 1;
                how = "solved";
                break;
            }
            dstep[0] = fr[0] ? radius * g[0] / gn : 0;
            dstep[1] = fr[1] ? radius * g[1] / gn : 0;
        }
        double len = hypot(dstep[0], dstep[1]);
        if (newton && len < MMD_MAXAY_XTOL_RAD) {
            done = 1;
            how = fr[0] && fr[1] ? "solved" : "at_limit";
            break;
        }
        if (len > radius) {
            dstep[0] *= radius / len;
            dstep[1] *= radius / len;
            len = radius;
        }
        double Q[2] = {c->P[0] + dstep[0], c->P[1] + dstep[1]};
        for (int k = 0; k < 2; k++)
            Q[k] = fmax(-lim, fmin(lim, Q[k]));
        predict(l, c, Q, zs);
        if (eval(l, Q, zs, e) != 0 || sigma * e->ay < sigma * c->ay - 1e-13) {
            radius = 0.25 * len;
            if (radius < RADIUS_MIN) {
                how = "not_located: no step raises AY";
                break;
            }
            continue;
        }
        swap(c, e);
        fresh = 0;
        radius = newton ? fmin(RADIUS_MAX, fmax(radius, 2 * len))
                        : fmin(RADIUS_MAX, 2 * radius);
    }
    if (!done) {
        if (!o->found && !o->how[0])
            snprintf(o->how, sizeof o->how, "%s (from %s)", how, start);
        return;
    }
    if (o->found && !(sigma * c->ay > sigma * o->ay_g + 1e-12))
        return;
    o->found = 1;
    o->at_limit = strcmp(how, "at_limit") == 0;
    snprintf(o->how, sizeof o->how, "%s", how);
    snprintf(o->start, sizeof o->start, "%s", start);
    o->ay_g = c->ay;
    o->cn = c->cn;
    o->delta = c->P[0];
    o->beta = c->P[1];
    o->grad_g_per_rad = hypot(fr[0] ? g[0] : 0, fr[1] ? g[1] : 0);
    o->iterations = it;
}

/* The grid's outermost usable point of side sigma, or -1. */
static int grid_outermost(const struct mmd_diagram *d, double sigma,
                          double P[2])
{
    double best = 0;
    int found = 0;

    for (size_t i = 0; i < d->n_steer; i++)
        for (size_t j = 0; j < d->n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            if (mmd_point_usable(p) && sigma * p->ay_g > best) {
                best = sigma * p->ay_g;
                P[0] = d->steer[i];
                P[1] = d->beta[j];
                found = 1;
            }
        }
    return found ? 0 : -1;
}

void mmd_maxay_solve(struct mmd_lin *l, const struct mmd_diagram *d,
                     const struct mmd_trim *t, struct mmd_maxay *m)
{
    size_t n = l->n;
    double *mem = mmd_xcalloc(3 * 3 * n + n, sizeof *mem);
    struct mpt pts[3];

    memset(m, 0, sizeof *m);
    for (int s = 0; s < 2; s++)
        m->side[s].ay_g = m->side[s].cn = m->side[s].delta =
            m->side[s].beta = m->side[s].grad_g_per_rad = NAN;
    if (!mem) {
        for (int s = 0; s < 2; s++)
            mmd_nomem_printf(m->side[s].how, sizeof m->side[s].how,
                             "out of memory");
        return;
    }
    for (int k = 0; k < 3; k++) {
        pts[k].z = mem + 3 * n * (size_t)k;
        pts[k].dz = pts[k].z + n;
    }
    double *zs = mem + 9 * n;
    for (int s = MMD_SIDE_POS; s >= MMD_SIDE_NEG; s--) {
        double sigma = s == MMD_SIDE_POS ? 1.0 : -1.0, P[2];
        struct mmd_maxay_side *o = &m->side[s];
        const struct mmd_trim_side *ts = &t->side[s];
        /* the trim line's fold, reached from the grid point nearest it
         * (from the origin without a grid) */
        if (ts->max_found) {
            P[0] = ts->max_delta;
            P[1] = ts->max_beta;
            if (start_near(l, d, P, &pts[0], zs) == 0 &&
                march(l, &pts[0], P, &pts[1], zs) == 0)
                ascend(l, sigma, &pts[0], &pts[1], &pts[2], zs, "trim_fold", o);
        }
        /* the grid's outermost point */
        if (grid_outermost(d, sigma, P) == 0 &&
            grid_near(l, d, P, &pts[0], zs) == 0)
            ascend(l, sigma, &pts[0], &pts[1], &pts[2], zs, "grid", o);
        if (!o->found && !o->how[0])
            snprintf(o->how, sizeof o->how, "not_located: no steady state to "
                     "start from");
        mmd_log(MMD_LOG_DEBUG, "max AY %s: %s %.10g g at delta %.4f beta %.4f "
                "deg (from %s, %d iterations)", s == MMD_SIDE_POS ? "positive"
                : "negative", o->how, o->ay_g, o->delta * MMD_DEG_PER_RAD,
                o->beta * MMD_DEG_PER_RAD, o->start, o->iterations);
    }
    free(mem);
}
