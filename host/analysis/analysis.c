/*
 * analysis.c -- the trim line, axle saturation boundaries and Table 1
 * metrics of an MMD (see analysis.h); metrics.json is metrics_json.c.
 *
 * Only converged points with finite AY and CN are used, and interpolation
 * never bridges a point that is missing: a root or an extremum needs its
 * grid neighbours.
 */
#include "analysis/analysis.h"
#include "base/log.h"

#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/dedicated.h"
#include "base/mem.h"

/* The quadratic through (x[k], f[k]), k = 0..2, and its slope, at t. */
static double quad_value(const double x[3], const double f[3], double t)
{
    return f[0] * (t - x[1]) * (t - x[2]) / ((x[0] - x[1]) * (x[0] - x[2])) +
           f[1] * (t - x[0]) * (t - x[2]) / ((x[1] - x[0]) * (x[1] - x[2])) +
           f[2] * (t - x[0]) * (t - x[1]) / ((x[2] - x[0]) * (x[2] - x[1]));
}

static double quad_slope(const double x[3], const double f[3], double t)
{
    return f[0] * (2 * t - x[1] - x[2]) / ((x[0] - x[1]) * (x[0] - x[2])) +
           f[1] * (2 * t - x[0] - x[2]) / ((x[1] - x[0]) * (x[1] - x[2])) +
           f[2] * (2 * t - x[0] - x[1]) / ((x[2] - x[0]) * (x[2] - x[1]));
}

/* df/dx at t from 2 samples (secant) or 3 (quadratic); NaN from fewer. */
static double slope_of(const double *x, const double *f, size_t n, double t)
{
    if (n == 3)
        return quad_slope(x, f, t);
    if (n == 2)
        return (f[1] - f[0]) / (x[1] - x[0]);
    return NAN;
}

/* ---- trim line ------------------------------------------------------ */

static int push_trim(struct mmd_analysis *a, size_t *cap,
                     const struct mmd_trim_point *tp)
{
    if (a->n_trim == *cap) {
        size_t nc = *cap ? 2 * *cap : 64;
        struct mmd_trim_point *t = mmd_xrealloc(a->trim, nc * sizeof *t);
        if (!t)
            return -1;
        a->trim = t;
        *cap = nc;
    }
    a->trim[a->n_trim++] = *tp;
    return 0;
}

/* dCN/dAY along delta-line i at beta bt, in the bracket of usable points
 * j, j + 1: the quadratic through the bracket and the nearer usable outer
 * neighbour, or the secant when there is none. */
static double stability_at(const struct mmd_diagram *d, size_t i, size_t j,
                           double bt)
{
    double x[3], ay[3], cn[3];
    size_t idx[3], n = 0;
    int lo = j > 0 && mmd_point_usable(mmd_diagram_at(d, i, j - 1));
    int hi = j + 2 < d->n_beta && mmd_point_usable(mmd_diagram_at(d, i, j + 2));

    if (lo && hi) {
        if (bt - d->beta[j - 1] < d->beta[j + 2] - bt)
            hi = 0;
        else
            lo = 0;
    }
    if (lo)
        idx[n++] = j - 1;
    idx[n++] = j;
    idx[n++] = j + 1;
    if (hi)
        idx[n++] = j + 2;
    for (size_t k = 0; k < n; k++) {
        const struct mmd_point *p = mmd_diagram_at(d, i, idx[k]);
        x[k] = d->beta[idx[k]];
        ay[k] = p->ay_g;
        cn[k] = p->cn;
    }
    double day = slope_of(x, ay, n, bt);
    return day != 0 ? slope_of(x, cn, n, bt) / day : (double)NAN;
}

/* The side of CN = 0 a point is on; a zero counts as positive, so that a
 * zero at a grid point makes exactly one root. */
static int above(const struct mmd_point *p)
{
    return p->cn >= 0;
}

/* All roots of CN(beta) on every delta-line. */
static int find_roots(const struct mmd_diagram *d, struct mmd_analysis *a)
{
    size_t cap = 0;

    for (size_t i = 0; i < d->n_steer; i++) {
        for (size_t j = 0; j + 1 < d->n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            const struct mmd_point *q = mmd_diagram_at(d, i, j + 1);
            if (!mmd_point_usable(p) || !mmd_point_usable(q) || above(p) == above(q))
                continue;
            double t = p->cn / (p->cn - q->cn);
            struct mmd_trim_point tp = {
                .i_steer = i, .j_beta = j, .delta = d->steer[i],
                .beta = d->beta[j] + t * (d->beta[j + 1] - d->beta[j]),
                .ay_g = p->ay_g + t * (q->ay_g - p->ay_g),
                .steer_gradient_deg_per_g = NAN,
                .understeer_gradient_deg_per_g = NAN,
                .control_per_deg = NAN};
            tp.stability_index_per_g = stability_at(d, i, j, tp.beta);
            if (push_trim(a, &cap, &tp) < 0)
                return -1;
        }
    }
    return 0;
}

/* Cell edges, seen from the strip between delta-lines s (left) and s + 1:
 * LEFT/RIGHT lie on those delta-lines, BOTTOM/TOP on beta-lines j, j + 1. */
enum edge { E_LEFT, E_RIGHT, E_BOTTOM, E_TOP };

#define CROSS_LEAVES ((size_t)-1)  /* the contour leaves the grid */
#define CROSS_BLOCKED ((size_t)-2) /* it meets a failed point      */

/* Follow the CN = 0 contour (marching squares) through the strip of cells
 * between delta-lines s and s + 1, entering cell j by edge `in`, to the
 * next root on either delta-line.  seg[i (n_beta - 1) + j] is the root on
 * delta-line i between beta-lines j and j + 1.  Returns its trim index or
 * a CROSS_ code. */
static size_t cross_strip(const struct mmd_diagram *d, const size_t *seg,
                          size_t s, size_t j, int in)
{
    /* A saddle (all four edges cut) pairs the edges round the two corners
     * whose class differs from the cell centre's: L0 and R1, or L1 and R0. */
    static const int cut_l0_r1[4] = {E_BOTTOM, E_TOP, E_LEFT, E_RIGHT};
    static const int cut_l1_r0[4] = {E_TOP, E_BOTTOM, E_RIGHT, E_LEFT};
    size_t nb = d->n_beta;

    for (size_t steps = 0; steps < nb; steps++) {
        const struct mmd_point *c[4] = {
            mmd_diagram_at(d, s, j), mmd_diagram_at(d, s, j + 1),
            mmd_diagram_at(d, s + 1, j), mmd_diagram_at(d, s + 1, j + 1)};
        for (int k = 0; k < 4; k++)
            if (!mmd_point_usable(c[k]))
                return CROSS_BLOCKED;
        int l0 = above(c[0]), l1 = above(c[1]), r0 = above(c[2]), r1 = above(c[3]);
        int cut[4] = {l0 != l1, r0 != r1, l0 != r0, l1 != r1};
        int out = -1;
        if (cut[0] && cut[1] && cut[2] && cut[3]) {
            double mid = (c[0]->cn + c[1]->cn + c[2]->cn + c[3]->cn) / 4;
            out = (mid >= 0) != l0 ? cut_l0_r1[in] : cut_l1_r0[in];
        } else {
            for (int e = 0; e < 4; e++)
                if (e != in && cut[e])
                    out = e;
        }
        switch (out) {
        case E_LEFT:
            return seg[s * (nb - 1) + j];
        case E_RIGHT:
            return seg[(s + 1) * (nb - 1) + j];
        case E_BOTTOM:
            if (j == 0)
                return CROSS_LEAVES;
            j--;
            in = E_TOP;
            break;
        case E_TOP:
            if (j + 2 >= nb)
                return CROSS_LEAVES;
            j++;
            in = E_BOTTOM;
            break;
        default:
            return CROSS_LEAVES;
        }
    }
    return CROSS_LEAVES;
}

/* The unvisited root nearest beta bt on the first delta-line past i (in
 * direction dir) that has one, or SIZE_MAX. */
static size_t resume_root(const struct mmd_diagram *d,
                          const struct mmd_analysis *a, size_t i, int dir,
                          double bt)
{
    for (size_t l = i + (size_t)dir; l < d->n_steer; l += (size_t)dir) {
        size_t pick = SIZE_MAX;
        for (size_t k = 0; k < a->n_trim; k++)
            if (a->trim[k].i_steer == l && !a->trim[k].principal &&
                (pick == SIZE_MAX ||
                 fabs(a->trim[k].beta - bt) < fabs(a->trim[pick].beta - bt)))
                pick = k;
        if (pick != SIZE_MAX)
            return pick;
    }
    return SIZE_MAX;
}

/* Trace the curve from root k into the strip on side dir (+1: towards
 * higher delta), marking and listing the roots met in out[] and whether
 * each was reached across a gap in gap[]. */
static size_t trace(const struct mmd_diagram *d, struct mmd_analysis *a,
                    const size_t *seg, size_t k, int dir, size_t *out,
                    int *gap)
{
    size_t n = 0;

    for (;;) {
        size_t i = a->trim[k].i_steer, next;
        int jumped = 0;
        if (dir > 0 ? i + 1 >= d->n_steer : i == 0)
            break;
        next = cross_strip(d, seg, dir > 0 ? i : i - 1, a->trim[k].j_beta,
                           dir > 0 ? E_LEFT : E_RIGHT);
        if (next == CROSS_BLOCKED) {
            next = resume_root(d, a, i, dir, a->trim[k].beta);
            jumped = 1;
        }
        if (next >= a->n_trim || a->trim[next].principal)
            break;
        a->trim[next].principal = 1;
        out[n] = next;
        gap[n++] = jumped;
        /* Back onto the same delta-line: a fold; carry on the other way. */
        if (a->trim[next].i_steer == i)
            dir = -dir;
        k = next;
    }
    return n;
}

/* The trim line proper (see mmd_analysis.curve). */
static int trace_curve(const struct mmd_diagram *d, struct mmd_analysis *a)
{
    size_t best = SIZE_MAX, nb = d->n_beta, nf, nr;
    size_t *seg = NULL, *fw = NULL, *bw = NULL;
    int *gf = NULL, *gb = NULL, rc = -1;

    for (size_t k = 0; k < a->n_trim; k++) {
        const struct mmd_trim_point *t = &a->trim[k];
        if (best == SIZE_MAX || fabs(t->delta) < fabs(a->trim[best].delta) ||
            (t->i_steer == a->trim[best].i_steer &&
             fabs(t->beta) < fabs(a->trim[best].beta)))
            best = k;
    }
    if (best == SIZE_MAX)
        return 0;
    seg = mmd_xmalloc(d->n_steer * (nb - 1) * sizeof *seg);
    fw = mmd_xmalloc(2 * a->n_trim * sizeof *fw);
    gf = mmd_xmalloc(2 * a->n_trim * sizeof *gf);
    a->curve = mmd_xmalloc(a->n_trim * sizeof *a->curve);
    if (!seg || !fw || !gf || !a->curve)
        goto done;
    bw = fw + a->n_trim;
    gb = gf + a->n_trim;
    for (size_t k = 0; k < d->n_steer * (nb - 1); k++)
        seg[k] = CROSS_LEAVES;
    for (size_t k = 0; k < a->n_trim; k++)
        seg[a->trim[k].i_steer * (nb - 1) + a->trim[k].j_beta] = k;

    a->trim[best].principal = 1;
    nf = trace(d, a, seg, best, +1, fw, gf);
    nr = trace(d, a, seg, best, -1, bw, gb);
    /* Backward roots reversed, the start, forward roots; a gap flag always
     * refers to the link with the previous point in this order. */
    for (size_t m = 0; m < nr; m++) {
        size_t k = bw[nr - 1 - m];
        a->curve[a->n_curve++] = k;
        a->trim[k].after_gap = m > 0 && gb[nr - m];
    }
    a->curve_start = a->n_curve;
    a->curve[a->n_curve++] = best;
    a->trim[best].after_gap = nr > 0 && gb[0];
    for (size_t m = 0; m < nf; m++) {
        a->curve[a->n_curve++] = fw[m];
        a->trim[fw[m]].after_gap = gf[m];
    }
    rc = 0;
done:
    free(seg);
    free(fw);
    free(gf);
    return rc;
}

/* CN on delta-line i at beta bt, linear between usable neighbours. */
static int cn_on_line(const struct mmd_diagram *d, size_t i, double bt,
                      double *cn)
{
    for (size_t j = 0; j + 1 < d->n_beta; j++) {
        if (bt < d->beta[j] || bt > d->beta[j + 1])
            continue;
        const struct mmd_point *p = mmd_diagram_at(d, i, j);
        const struct mmd_point *q = mmd_diagram_at(d, i, j + 1);
        if (!mmd_point_usable(p) || !mmd_point_usable(q))
            return -1;
        double t = (bt - d->beta[j]) / (d->beta[j + 1] - d->beta[j]);
        *cn = p->cn + t * (q->cn - p->cn);
        return 0;
    }
    return -1;
}

/* Steer gradient (secant over the curve neighbours, which stays defined
 * through a fold) and control (across the neighbouring delta-lines at the
 * point's beta) at each curve point. */
static void trim_metrics(const struct mmd_diagram *d, struct mmd_analysis *a)
{
    for (size_t m = 0; m < a->n_curve; m++) {
        struct mmd_trim_point *t = &a->trim[a->curve[m]];
        const struct mmd_trim_point *lo = &a->trim[a->curve[m > 0 ? m - 1 : m]];
        const struct mmd_trim_point *hi =
            &a->trim[a->curve[m + 1 < a->n_curve ? m + 1 : m]];
        double x[3], f[3], c;
        size_t n = 0, i = t->i_steer;

        if (hi->ay_g != lo->ay_g) {
            t->steer_gradient_deg_per_g =
                MMD_DEG_PER_RAD * (hi->delta - lo->delta) / (hi->ay_g - lo->ay_g);
            t->understeer_gradient_deg_per_g =
                t->steer_gradient_deg_per_g - a->ackermann_deg_per_g;
        }
        /* CN is 0 at the point itself by construction. */
        if (i > 0 && cn_on_line(d, i - 1, t->beta, &c) == 0) {
            x[n] = d->steer[i - 1];
            f[n++] = c;
        }
        x[n] = d->steer[i];
        f[n++] = 0;
        if (i + 1 < d->n_steer && cn_on_line(d, i + 1, t->beta, &c) == 0) {
            x[n] = d->steer[i + 1];
            f[n++] = c;
        }
        t->control_per_deg = slope_of(x, f, n, t->delta) / MMD_DEG_PER_RAD;
    }
}

/* ---- saturation boundaries ------------------------------------------ */

/* The extremum of s*f (s = +1 for POS, -1 for NEG) along one grid line of
 * n samples at x[] (ok[] marks usable ones).  Reached only if the largest
 * s*f is positive and both grid neighbours are usable: then the force rose
 * to it and fell after it, and the parabola through the three places it. */
static void line_extremum(size_t n, const double *x, const double *f,
                          const double *ay, const double *cn, const int *ok,
                          int side, struct mmd_bound *b)
{
    double s = side == MMD_SIDE_POS ? 1.0 : -1.0;
    size_t k = SIZE_MAX;

    b->reached = 0;
    b->at = b->ay_g = b->cn = b->force = NAN;
    for (size_t m = 0; m < n; m++)
        if (ok[m] && (k == SIZE_MAX || s * f[m] > s * f[k]))
            k = m;
    if (k == SIZE_MAX || k == 0 || k + 1 == n || !ok[k - 1] || !ok[k + 1] ||
        !(s * f[k] > 0))
        return;

    const double *X = x + k - 1, *F = f + k - 1;
    double g0 = s * F[0], g1 = s * F[1], g2 = s * F[2];
    double num = (X[1] - X[0]) * (X[1] - X[0]) * (g1 - g2) -
                 (X[1] - X[2]) * (X[1] - X[2]) * (g1 - g0);
    double den = (X[1] - X[0]) * (g1 - g2) - (X[1] - X[2]) * (g1 - g0);
    double xv = den != 0 ? X[1] - 0.5 * num / den : X[1];

    b->reached = 1;
    b->at = xv;
    b->force = quad_value(X, F, xv);
    b->ay_g = quad_value(X, ay + k - 1, xv);
    b->cn = quad_value(X, cn + k - 1, xv);
}

/* Front boundary along each beta-line (over delta), rear boundary along
 * each delta-line (over beta). */
static int find_bounds(const struct mmd_diagram *d, struct mmd_analysis *a,
                       int i_front, int i_rear)
{
    size_t nmax = d->n_steer > d->n_beta ? d->n_steer : d->n_beta;
    double *x = mmd_xmalloc(4 * nmax * sizeof *x);
    int *ok = mmd_xmalloc(nmax * sizeof *ok);

    a->front = mmd_xcalloc(d->n_beta ? d->n_beta : 1, sizeof *a->front);
    a->rear = mmd_xcalloc(d->n_steer ? d->n_steer : 1, sizeof *a->rear);
    if (!x || !ok || !a->front || !a->rear) {
        free(x);
        free(ok);
        return -1;
    }
    double *f = x + nmax, *ay = f + nmax, *cn = ay + nmax;

    a->n_front = d->n_beta;
    for (size_t j = 0; j < d->n_beta; j++) {
        for (size_t i = 0; i < d->n_steer; i++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            x[i] = d->steer[i];
            f[i] = p->y[i_front];
            ay[i] = p->ay_g;
            cn[i] = p->cn;
            ok[i] = mmd_point_usable(p) && isfinite(f[i]);
        }
        a->front[j].line = d->beta[j];
        for (int s = 0; s < 2; s++)
            line_extremum(d->n_steer, x, f, ay, cn, ok, s,
                          &a->front[j].side[s]);
    }
    a->n_rear = d->n_steer;
    for (size_t i = 0; i < d->n_steer; i++) {
        for (size_t j = 0; j < d->n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            x[j] = d->beta[j];
            f[j] = p->y[i_rear];
            ay[j] = p->ay_g;
            cn[j] = p->cn;
            ok[j] = mmd_point_usable(p) && isfinite(f[j]);
        }
        a->rear[i].line = d->steer[i];
        for (int s = 0; s < 2; s++)
            line_extremum(d->n_beta, x, f, ay, cn, ok, s, &a->rear[i].side[s]);
    }
    free(x);
    free(ok);
    return 0;
}

static int bound_lookup(const struct mmd_bound_line *l, size_t n, double v,
                        int side, struct mmd_bound *out)
{
    out->reached = 0;
    out->at = out->ay_g = out->cn = out->force = NAN;
    if (side != MMD_SIDE_POS && side != MMD_SIDE_NEG)
        return -1;
    if (n == 0 || !(v >= l[0].line && v <= l[n - 1].line))
        return -1;
    size_t k = 0;
    while (k + 1 < n && v >= l[k + 1].line)
        k++;
    /* On a line: that line alone, whatever its neighbours. */
    const struct mmd_bound *b0 = &l[k].side[side];
    if (v == l[k].line || k + 1 == n) {
        if (!b0->reached)
            return 1;
        *out = *b0;
        return 0;
    }
    const struct mmd_bound *b1 = &l[k + 1].side[side];
    if (!b0->reached || !b1->reached)
        return 1;
    double t = (v - l[k].line) / (l[k + 1].line - l[k].line);
    out->reached = 1;
    out->at = b0->at + t * (b1->at - b0->at);
    out->ay_g = b0->ay_g + t * (b1->ay_g - b0->ay_g);
    out->cn = b0->cn + t * (b1->cn - b0->cn);
    out->force = b0->force + t * (b1->force - b0->force);
    return 0;
}

int mmd_analysis_front_bound(const struct mmd_analysis *a, double beta,
                             int side, struct mmd_bound *out)
{
    return bound_lookup(a->front, a->n_front, beta, side, out);
}

int mmd_analysis_rear_bound(const struct mmd_analysis *a, double delta,
                            int side, struct mmd_bound *out)
{
    return bound_lookup(a->rear, a->n_rear, delta, side, out);
}

/* ---- Table 1 metrics ------------------------------------------------ */

/* Distance from 0 to the second-nearest of n values. */
static double second_nearest(const double *v, size_t n)
{
    double m1 = INFINITY, m2 = INFINITY;

    for (size_t k = 0; k < n; k++) {
        double av = fabs(v[k]);
        if (av < m1) {
            m2 = m1;
            m1 = av;
        } else if (av < m2) {
            m2 = av;
        }
    }
    return n > 1 ? m2 : m1;
}

/* Least-squares planes AY and CN in (beta, delta) over the fit window's
 * usable points with AY of sign `sign` (0: all), and the AY -> 0 metrics
 * they give.  On the linear MMD the planes are exact. */
static void fit_origin(const struct mmd_diagram *d,
                       const struct mmd_analysis *a, int sign,
                       struct mmd_metrics *m)
{
    double sb = 0, sd = 0, n = 0;
    double sbb = 0, sbd = 0, sdd = 0, sba = 0, sda = 0, sbc = 0, sdc = 0;
    double sa = 0, sc = 0;
    double wb = a->fit_beta * (1 + 1e-9), wd = a->fit_delta * (1 + 1e-9);

    m->steer_gradient_deg_per_g = m->understeer_gradient_deg_per_g = NAN;
    m->stability_index_per_g = m->control_per_deg = NAN;
    m->fit_points = 0;
    /* Two passes: means first, so the normal equations are centred. */
    for (int pass = 0; pass < 2; pass++) {
        double mb = n > 0 ? sb / n : 0, md = n > 0 ? sd / n : 0;
        double ma = n > 0 ? sa / n : 0, mc = n > 0 ? sc / n : 0;
        for (size_t i = 0; i < d->n_steer; i++) {
            if (fabs(d->steer[i]) > wd)
                continue;
            for (size_t j = 0; j < d->n_beta; j++) {
                const struct mmd_point *p = mmd_diagram_at(d, i, j);
                if (fabs(d->beta[j]) > wb || !mmd_point_usable(p))
                    continue;
                if ((sign > 0 && p->ay_g < -MMD_AY_ZERO_G) ||
                    (sign < 0 && p->ay_g > MMD_AY_ZERO_G))
                    continue;
                if (pass == 0) {
                    n++;
                    sb += d->beta[j];
                    sd += d->steer[i];
                    sa += p->ay_g;
                    sc += p->cn;
                    continue;
                }
                double b = d->beta[j] - mb, dl = d->steer[i] - md;
                double ay = p->ay_g - ma, cn = p->cn - mc;
                sbb += b * b;
                sbd += b * dl;
                sdd += dl * dl;
                sba += b * ay;
                sda += dl * ay;
                sbc += b * cn;
                sdc += dl * cn;
            }
        }
    }
    m->fit_points = (size_t)n;
    double det = sbb * sdd - sbd * sbd;
    if (n < 3 || !(det > 1e-12 * sbb * sdd))
        return;
    /* Per rad: AY = .. + Ab beta + Ad delta, CN = .. + Cb beta + Cd delta. */
    double Ab = (sba * sdd - sbd * sda) / det, Ad = (sbb * sda - sbd * sba) / det;
    double Cb = (sbc * sdd - sbd * sdc) / det, Cd = (sbb * sdc - sbd * sbc) / det;
    if (Ab != 0)
        m->stability_index_per_g = Cb / Ab;
    m->control_per_deg = Cd / MMD_DEG_PER_RAD;
    /* On CN = 0: d(beta) = -Cd/Cb d(delta), so dAY = (Ad - Ab Cd/Cb) d(delta). */
    double den = Ad * Cb - Ab * Cd;
    if (den != 0) {
        m->steer_gradient_deg_per_g = MMD_DEG_PER_RAD * Cb / den;
        m->understeer_gradient_deg_per_g =
            m->steer_gradient_deg_per_g - a->ackermann_deg_per_g;
    }
}

static void side_limits(const struct mmd_diagram *d,
                        const struct mmd_analysis *a, int side,
                        struct mmd_metrics *m)
{
    double s = side == MMD_SIDE_POS ? 1.0 : -1.0;
    const struct mmd_point *best = NULL;

    m->max_ay_trim_g = NAN;
    for (size_t k = 0; k < a->n_trim; k++) {
        const struct mmd_trim_point *t = &a->trim[k];
        if (t->principal && s * t->ay_g > MMD_AY_ZERO_G &&
            (isnan(m->max_ay_trim_g) || s * t->ay_g > s * m->max_ay_trim_g))
            m->max_ay_trim_g = t->ay_g;
    }
    for (size_t k = 0; k < d->n_steer * d->n_beta; k++) {
        const struct mmd_point *p = &d->pt[k];
        if (mmd_point_usable(p) && s * p->ay_g > 0 &&
            (!best || s * p->ay_g > s * best->ay_g))
            best = p;
    }
    m->max_ay_g = best ? best->ay_g : (double)NAN;
    m->cn_at_max_ay = best ? best->cn : (double)NAN;
    m->understeer = best ? s * best->cn < 0 : -1;
}

int mmd_analyze(const struct mmd_diagram *d, struct mmd_analysis *a,
                char *err, size_t errlen)
{
    int i_front = mmd_diagram_output(d, "fy_front");
    int i_rear = mmd_diagram_output(d, "fy_rear");

    memset(a, 0, sizeof *a);
    if (i_front < 0 || i_rear < 0) {
        snprintf(err, errlen, "diagram has no fy_front/fy_rear output");
        return -1;
    }
    a->n_points = d->n_steer * d->n_beta;
    for (size_t k = 0; k < a->n_points; k++)
        a->n_converged += mmd_point_usable(&d->pt[k]) != 0;
    if (a->n_converged == 0) {
        snprintf(err, errlen, "no converged point in the diagram (%zu points)",
                 a->n_points);
        return -1;
    }
    a->ackermann_deg_per_g = d->speed > 0
        ? MMD_DEG_PER_RAD * d->k.wheelbase * MMD_GRAVITY / (d->speed * d->speed) : (double)NAN;
    if (find_roots(d, a) < 0 || trace_curve(d, a) < 0)
        goto oom;
    trim_metrics(d, a);
    if (find_bounds(d, a, i_front, i_rear) < 0)
        goto oom;

    a->fit_beta = second_nearest(d->beta, d->n_beta);
    a->fit_delta = second_nearest(d->steer, d->n_steer);
    fit_origin(d, a, 0, &a->headline);
    for (int s = 0; s < 2; s++) {
        fit_origin(d, a, s == MMD_SIDE_POS ? 1 : -1, &a->side[s]);
        side_limits(d, a, s, &a->side[s]);
    }
    /* The headline limits are the diagram's odd part. */
    const struct mmd_metrics *p = &a->side[MMD_SIDE_POS], *n = &a->side[MMD_SIDE_NEG];
    a->headline.max_ay_trim_g = (p->max_ay_trim_g - n->max_ay_trim_g) / 2;
    a->headline.max_ay_g = (p->max_ay_g - n->max_ay_g) / 2;
    a->headline.cn_at_max_ay = (p->cn_at_max_ay - n->cn_at_max_ay) / 2;
    a->headline.understeer = isfinite(a->headline.cn_at_max_ay)
        ? a->headline.cn_at_max_ay < 0 : -1;
    return 0;
oom:
    mmd_analysis_free(a);
    mmd_nomem_printf(err, errlen, "out of memory analysing the diagram");
    return -1;
}

void mmd_analysis_init_empty(const struct mmd_diagram *d,
                             struct mmd_analysis *a)
{
    memset(a, 0, sizeof *a);
    a->ackermann_deg_per_g = d->speed > 0
        ? MMD_DEG_PER_RAD * d->k.wheelbase * MMD_GRAVITY / (d->speed * d->speed) : (double)NAN;
    a->fit_beta = a->fit_delta = NAN;
    for (int k = 0; k < 3; k++) {
        struct mmd_metrics *m = k == 2 ? &a->headline : &a->side[k];
        m->steer_gradient_deg_per_g = m->understeer_gradient_deg_per_g =
            m->stability_index_per_g = m->control_per_deg = NAN;
        m->max_ay_trim_g = m->max_ay_g = m->cn_at_max_ay = NAN;
        m->understeer = -1;
    }
}

void mmd_analysis_free(struct mmd_analysis *a)
{
    free(a->trim);
    free(a->curve);
    free(a->front);
    free(a->rear);
    mmd_dedicated_free(a->dedicated);
    memset(a, 0, sizeof *a);
}
