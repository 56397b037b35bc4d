/*
 * boundary.c -- axle saturation boundaries from dedicated solves (see
 * boundary.h).
 */
#include "analysis/boundary.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "solve/fit.h"
#include "base/log.h"
#include "plugin-api.h"
#include "base/mem.h"

#define MAX_SOLVED 96   /* points kept per line: a walk of 25/0.5 + steps */
#define WALK_MAX 64     /* stations of a walk remembered for the next line */

const char *mmd_bound_how_name(int how)
{
    static const char *const names[] = {
        "grid", "solved", "force_grows_to_limit", "no_steady_state",
        "no_force_of_this_sign", "peak_not_located"};

    return how >= 0 && how <= MMD_BOUND_NOT_LOCATED ? names[how] : "unknown";
}

/* The solves along one line, for one side. */
struct line {
    struct mmd_lin *l;
    int rear;          /* 1: along beta on a delta-line; 0: along delta */
    double fixed;      /* the line's delta (rear) or beta (front), rad  */
    double sign;       /* +1 POS, -1 NEG                                */
    size_t n;
    double x[MAX_SOLVED], f[MAX_SOLVED], ay[MAX_SOLVED], cn[MAX_SOLVED];
    double *z;         /* MAX_SOLVED x l->n                             */
    double *start;     /* l->n                                          */
    unsigned char hz[MAX_SOLVED];   /* the point has a state in z       */
    int newton_ok;     /* Newton found this line's peak: the next line
                          starts from it (else from its own grid)      */
};

/* A start for x from the kept points with a state: the polynomial
 * through the three nearest (fit.h), or through as many as there are.
 * Returns 0, or -1 when no point has a state. */
static int start_for(struct line *ln, double x)
{
    size_t n = ln->l->n, near[3];
    int m = 0;
    double xs[3], c[3];

    for (size_t k = 0; k < ln->n; k++) {
        if (!ln->hz[k])
            continue;
        int at = m < 3 ? m++ : 3;
        while (at > 0 && fabs(ln->x[k] - x) < fabs(ln->x[near[at - 1]] - x)) {
            if (at < 3)
                near[at] = near[at - 1];
            at--;
        }
        if (at < 3)
            near[at] = k;
    }
    if (m == 0)
        return -1;
    for (int p = 0; p < m; p++)
        xs[p] = ln->x[near[p]];
    /* the same abscissa twice would make the polynomial singular */
    while (m > 1 && (xs[m - 1] == xs[0] || (m == 3 && xs[2] == xs[1])))
        m--;
    if (m == 1 || xs[0] == x) {
        memcpy(ln->start, ln->z + near[0] * n, n * sizeof *ln->start);
        return 0;
    }
    mmd_fit_weights(xs, m, m - 1, x, c);
    for (size_t i = 0; i < n; i++) {
        double v = 0.0;
        for (int p = 0; p < m; p++)
            v += c[p] * ln->z[near[p] * n + i];
        ln->start[i] = v;
    }
    return 0;
}

/* Solve at x (from start, or from the kept points when start is NULL,
 * or from the model's own guess when none has a state) and keep the
 * point.  Returns its index, or -1. */
static int eval(struct line *ln, double x, const double *start)
{
    struct mmd_lin *l = ln->l;
    double steer = ln->rear ? ln->fixed : x, beta = ln->rear ? x : ln->fixed;

    if (ln->n == MAX_SOLVED)
        return -1;
    if (!start)
        start = start_for(ln, x) == 0 ? ln->start : NULL;
    if (mmd_lin_solve(l, steer, beta, start) != 0)
        return -1;
    size_t k = ln->n++;
    ln->x[k] = x;
    ln->f[k] = ln->sign * l->pt.y[ln->rear ? MMD_OUT_FY_REAR : MMD_OUT_FY_FRONT];
    ln->ay[k] = l->pt.ay_g;
    ln->cn[k] = l->pt.cn;
    ln->hz[k] = 1;
    memcpy(ln->z + k * l->n, l->z, l->n * sizeof *l->z);
    return (int)k;
}

/* Keep a grid point as it is (value from the grid, and its state when
 * the diagram kept one): only its value shapes a first parabola, and
 * a bracket's ends are bounds, never results. */
static int keep_grid(struct line *ln, const struct mmd_diagram *d, size_t i,
                     size_t j, double x, double f, int *have_state)
{
    if (ln->n == MAX_SOLVED)
        return -1;
    size_t k = ln->n++;
    *have_state = mmd_lin_grid_start(ln->l, d, i, j, ln->z + k * ln->l->n) == 0;
    ln->hz[k] = (unsigned char)*have_state;
    ln->x[k] = x;
    ln->f[k] = f;
    ln->ay[k] = ln->cn[k] = NAN;
    return (int)k;
}

/* The vertex of the parabola through three points. */
static double vertex(const double x[3], const double f[3])
{
    double num = (x[1] - x[0]) * (x[1] - x[0]) * (f[1] - f[2]) -
                 (x[1] - x[2]) * (x[1] - x[2]) * (f[1] - f[0]);
    double den = (x[1] - x[0]) * (f[1] - f[2]) - (x[1] - x[2]) * (f[1] - f[0]);
    return x[1] - 0.5 * num / den;
}

/* The maximum of f inside the bracket lo < mid < hi (f(mid) above both
 * ends) by successive parabolic interpolation through the three best
 * points, safeguarded by bisection of the larger part whenever a vertex
 * falls outside the bracket (Brent 1973, ch. 5, without the golden
 * steps: a tire's force is smooth near its peak, where the parabola
 * through the grid's neighbours is already close).  Written out since it
 * is 30 lines and its evaluations are our solves.  Stops when the next
 * vertex of a parabola through points within 50 MMD_BOUND_XTOL_RAD lies
 * within MMD_BOUND_XTOL_RAD of the best solved point.
 * Returns the index of that point, or -1 if a solve failed. */
static int peak_in(struct line *ln, int lo, int mid, int hi)
{
    const double tol = MMD_BOUND_XTOL_RAD;
    double a = fmin(ln->x[lo], ln->x[hi]), b = fmax(ln->x[lo], ln->x[hi]);
    int p1 = lo, p2 = hi;   /* the next-best points after mid */

    for (int it = 0; it < 40; it++) {
        double x[3] = {ln->x[p1], ln->x[mid], ln->x[p2]};
        double f[3] = {ln->f[p1], ln->f[mid], ln->f[p2]};
        double v = vertex(x, f);
        if (!(v > a && v < b) || !isfinite(v))
            v = ln->x[mid] - a > b - ln->x[mid] ? 0.5 * (a + ln->x[mid])
                                                : 0.5 * (ln->x[mid] + b);
        if (b - a < 2 * tol)
            return mid;
        if (fabs(v - ln->x[mid]) < tol) {
            /* Converged only on a local parabola: one through far points
             * can put its vertex near mid by chance. */
            if (fabs(ln->x[p1] - ln->x[mid]) <= 50 * tol)
                return mid;
            v = ln->x[mid] + copysign(10 * tol, ln->x[p1] - ln->x[mid]);
        }
        int kv = eval(ln, v, NULL);
        if (kv < 0)
            return -1;
        if (ln->f[kv] > ln->f[mid]) {
            if (v > ln->x[mid])
                a = ln->x[mid];
            else
                b = ln->x[mid];
            p2 = p1;
            p1 = mid;
            mid = kv;
        } else {
            if (v > ln->x[mid])
                b = v;
            else
                a = v;
            if (ln->f[kv] > ln->f[p1]) {
                p2 = p1;
                p1 = kv;
            } else if (ln->f[kv] > ln->f[p2]) {
                p2 = kv;
            }
        }
    }
    return mid;
}

/* The second derivative of the parabola through three points. */
static double curvature(const double x[3], const double f[3])
{
    double d01 = (f[1] - f[0]) / (x[1] - x[0]), d12 = (f[2] - f[1]) / (x[2] - x[1]);
    return 2.0 * (d12 - d01) / (x[2] - x[0]);
}

/* The last peak found on this kind of line and side, to start the next
 * line from (neighbouring lines' peaks are close). */
struct prev {
    int ok, ok2;       /* the last line's peak; and the one before     */
    double fixed, x, fixed2, x2;
    double *z, *z2;    /* the states solved next to them, n each       */
    double c2;         /* the last curvature s d2F/dx2 from three solves */
    int c2_age;        /* lines since then                             */
    /* The walks of the last two lines past the grid: station abscissae
     * and states ([0] the last line), so a walk starts each station from
     * the same station of the lines before (the stations of lines that
     * leave the grid at the same edge coincide). */
    int wn[2];
    double wfixed[2], wx[2][WALK_MAX];
    double *wz[2];     /* WALK_MAX x n each */
    int ws[WALK_MAX];  /* the current walk's kept-point indices      */
};

/* Newton's slope and curvature of F come from three solves eps apart:
 * 1e-4 rad keeps the differences' truncation (~eps^2 |d3F/dx3| / 6) and
 * the solves' noise (~1e-6 N / eps) each below ~1e-7 rad of the peak. */
#define NEWTON_EPS 1e-4
/* Newton stops when its step is below 2.5 MMD_BOUND_XTOL_RAD: that step
 * is then exact to the curvature's error (under 1%), well inside
 * MMD_BOUND_XTOL_RAD. */
#define NEWTON_STOP (2.5 * MMD_BOUND_XTOL_RAD)

static double quad_at(const double x[3], const double f[3], double t)
{
    return f[0] * (t - x[1]) * (t - x[2]) / ((x[0] - x[1]) * (x[0] - x[2])) +
           f[1] * (t - x[0]) * (t - x[2]) / ((x[1] - x[0]) * (x[1] - x[2])) +
           f[2] * (t - x[0]) * (t - x[1]) / ((x[2] - x[0]) * (x[2] - x[1]));
}

/* Lines a curvature from three solves serves the next ones: it changes
 * by under 1% a line on the paper grid, and enters only the last step
 * (below NEWTON_STOP) and a slope correction of eps c2 / 2. */
#define C2_LINES 8

static void keep_peak(struct line *ln, struct prev *pv, double xs, int k0)
{
    double *t = pv->z2;

    ln->newton_ok = 1;
    pv->z2 = pv->z;
    pv->z = t;
    pv->ok2 = pv->ok;
    pv->fixed2 = pv->fixed;
    pv->x2 = pv->x;
    pv->ok = 1;
    pv->fixed = ln->fixed;
    pv->x = xs;
    memcpy(pv->z, ln->z + (size_t)k0 * ln->l->n, ln->l->n * sizeof *pv->z);
}

/* With the start predicted from the last lines and their curvature c2:
 * solves at x0 and x0 + NEWTON_EPS give the slope (the forward
 * difference less eps c2 / 2, good to eps^2 |d3F/dx3| / 6).  Returns 0
 * with *b filled when the Newton step is below NEWTON_STOP, else -1 (and
 * *x0 moved by that step, for the full iteration). */
static int newton_two(struct line *ln, double a, double bb, double *x0,
                      const double *z0, struct mmd_bound *b, struct prev *pv)
{
    const double eps = NEWTON_EPS, c2 = pv->c2;
    int k0 = eval(ln, *x0, z0), k1 = k0 < 0 ? -1 : eval(ln, *x0 + eps, NULL);

    if (k1 < 0)
        return -1;
    double g = (ln->f[k1] - ln->f[k0]) / eps - 0.5 * eps * c2;
    double dx = -g / c2, xs = *x0 + dx;
    if (!(fabs(dx) < NEWTON_STOP)) {
        if (xs > a && xs < bb)
            *x0 = xs;
        return -1;
    }
    double t = dx / eps;
    b->reached = 1;
    b->at = xs;
    b->ay_g = ln->ay[k0] + t * (ln->ay[k1] - ln->ay[k0]);
    b->cn = ln->cn[k0] + t * (ln->cn[k1] - ln->cn[k0]);
    b->force = ln->sign * (ln->f[k0] + g * dx + 0.5 * c2 * dx * dx);
    pv->c2_age++;
    keep_peak(ln, pv, xs, k0);
    return 0;
}

/* Newton on dF/dx = 0 from x0 inside (a, b): slope and curvature from
 * solves at x0 and x0 +- NEWTON_EPS (each started from the points kept
 * on the line, the first from z0 when given), or, when the start was
 * predicted from the last lines (z0 given) and their curvature is recent,
 * from two solves (newton_two).  When a step is below NEWTON_STOP the
 * peak is the step's end, its values the parabola through the three
 * solves there.  Returns 0 with *b filled, -1 when it leaves the bracket,
 * the force is not concave or a solve fails. */
static int newton_peak(struct line *ln, double a, double bb, double x0,
                       const double *z0, struct mmd_bound *b, struct prev *pv)
{
    const double eps = NEWTON_EPS;

    if (z0 && pv->c2_age < C2_LINES && pv->c2 < 0) {
        if (newton_two(ln, a, bb, &x0, z0, b, pv) == 0)
            return 0;
        z0 = NULL;
    }
    for (int it = 0; it < 6; it++) {
        int k0 = eval(ln, x0, z0);
        z0 = NULL;
        if (k0 < 0)
            return -1;
        int km = eval(ln, x0 - eps, NULL);
        int kp = km < 0 ? -1 : eval(ln, x0 + eps, NULL);
        if (kp < 0)
            return -1;
        double x3[3] = {x0 - eps, x0, x0 + eps};
        double f3[3] = {ln->f[km], ln->f[k0], ln->f[kp]};
        double g = (f3[2] - f3[0]) / (2 * eps);
        double c2 = (f3[2] - 2 * f3[1] + f3[0]) / (eps * eps);
        if (!(c2 < 0))
            return -1;
        double dx = -g / c2;
        if (fabs(dx) < NEWTON_STOP) {
            double xs = x0 + dx;
            double ay3[3] = {ln->ay[km], ln->ay[k0], ln->ay[kp]};
            double cn3[3] = {ln->cn[km], ln->cn[k0], ln->cn[kp]};
            b->reached = 1;
            b->at = xs;
            b->ay_g = quad_at(x3, ay3, xs);
            b->cn = quad_at(x3, cn3, xs);
            b->force = ln->sign * quad_at(x3, f3, xs);
            pv->c2 = c2;
            pv->c2_age = 0;
            keep_peak(ln, pv, xs, k0);
            return 0;
        }
        double xn = x0 + dx;
        if (!(xn > a && xn < bb))
            return -1;
        x0 = xn;
    }
    return -1;
}

/* Where to start Newton in the bracket (a, b): the previous lines'
 * peaks extrapolated to this line, from their states extrapolated alike,
 * when that lies inside; else *x0 as it is (the vertex) with the kept
 * points' states (NULL). */
static const double *newton_start(struct line *ln, const struct prev *pv,
                                  double a, double b, double *x0)
{
    struct mmd_lin *l = ln->l;
    double x = pv->x, t = 0.0;

    if (!pv->ok)
        return NULL;
    if (pv->ok2 && pv->fixed != pv->fixed2) {
        t = (ln->fixed - pv->fixed) / (pv->fixed - pv->fixed2);
        x += (pv->x - pv->x2) * t;
    }
    if (!(x > a && x < b))
        return NULL;
    *x0 = x;
    for (size_t i = 0; i < l->n; i++)
        ln->start[i] = pv->z[i] + (pv->z[i] - pv->z2[i]) * t;
    return ln->start;
}

/* The start of a walk's station x from the same station of the last two
 * lines' walks (extrapolated in the line's fixed value), or NULL. */
static const double *walk_start(struct line *ln, const struct prev *pv,
                                double x)
{
    size_t n = ln->l->n;
    int m[2] = {-1, -1};

    for (int w = 0; w < 2; w++)
        for (int q = 0; q < pv->wn[w]; q++)
            if (fabs(pv->wx[w][q] - x) < 1e-12)
                m[w] = q;
    if (m[0] < 0)
        return NULL;
    const double *z1 = pv->wz[0] + (size_t)m[0] * n;
    double t = 0.0;
    if (m[1] >= 0 && pv->wfixed[0] != pv->wfixed[1])
        t = (ln->fixed - pv->wfixed[0]) / (pv->wfixed[0] - pv->wfixed[1]);
    const double *z2 = m[1] >= 0 ? pv->wz[1] + (size_t)m[1] * n : z1;
    for (size_t i = 0; i < n; i++)
        ln->start[i] = z1[i] + (z1[i] - z2[i]) * t;
    return ln->start;
}

/* Keep this line's walk stations (the points ws[0..st) solved on it) for
 * the next line. */
static void walk_remember(struct line *ln, struct prev *pv, int st)
{
    size_t n = ln->l->n;
    double *t = pv->wz[1];

    pv->wz[1] = pv->wz[0];
    pv->wz[0] = t;
    pv->wn[1] = pv->wn[0];
    pv->wfixed[1] = pv->wfixed[0];
    memcpy(pv->wx[1], pv->wx[0], sizeof pv->wx[0]);
    pv->wn[0] = st;
    pv->wfixed[0] = ln->fixed;
    for (int q = 0; q < st; q++) {
        int k = pv->ws[q];
        pv->wx[0][q] = ln->x[k];
        memcpy(pv->wz[0] + (size_t)q * n, ln->z + (size_t)k * n,
               n * sizeof *ln->z);
    }
}

/* The grid's largest force lies at its edge (or a neighbour failed): from
 * that point (the last solved, index 0) follow the line towards the open
 * side while the force grows, in steps of MMD_BOUND_STEP_DEG doubling to
 * 8 times that (4 deg: a tire's force peak is wider), each started from the polynomial through the nearest
 * solved points (starts along the derivatives cost as many Newton
 * iterations and the slopes on top).  The peak is bracketed where the
 * force falls, then located by newton_peak from the parabola through the
 * bracket, or by parabolic steps when Newton fails.  lo, hi: the grid's
 * lower neighbours kept, or -1. */
static int walk(struct line *ln, int lo, int hi, int at_low_edge,
                struct mmd_bound *b, struct prev *pv)
{
    const double limit = MMD_BOUND_LIMIT_DEG * MMD_RAD_PER_DEG, step = MMD_BOUND_STEP_DEG * MMD_RAD_PER_DEG;
    double dir = lo < 0 && hi >= 0 ? -1.0 : hi < 0 && lo >= 0 ? 1.0
               : (at_low_edge ? -1.0 : 1.0);
    int *outer = dir < 0 ? &lo : &hi, *inner = dir < 0 ? &hi : &lo, mid = 0;
    double h = step;
    int st = 0;

    for (;;) {
        double x = ln->x[mid] + dir * h;
        if (fabs(x) > limit)
            x = copysign(limit, x);
        if (fabs(x - ln->x[mid]) < 1e-9) {
            walk_remember(ln, pv, st);
            return MMD_BOUND_AT_LIMIT;
        }
        int kk = eval(ln, x, walk_start(ln, pv, x));
        if (kk < 0)
            return MMD_BOUND_NO_STEADY;
        if (st < WALK_MAX)
            pv->ws[st++] = kk;
        if (ln->f[kk] < ln->f[mid]) {
            *outer = kk;
            break;
        }
        *inner = mid;
        mid = kk;
        h = fmin(2.0 * h, 8.0 * step);
    }
    walk_remember(ln, pv, st);
    if (*inner < 0) {
        /* fell at once, and the grid gave no lower point inside */
        double x = ln->x[mid] - dir * step;
        int kk = fabs(x) <= limit ? eval(ln, x, NULL) : -1;
        if (kk < 0 || ln->f[kk] >= ln->f[mid])
            return MMD_BOUND_NO_STEADY;
        *inner = kk;
    }
    double x3[3] = {ln->x[lo], ln->x[mid], ln->x[hi]};
    double f3[3] = {ln->f[lo], ln->f[mid], ln->f[hi]};
    double a = fmin(x3[0], x3[2]), bb = fmax(x3[0], x3[2]);
    if (curvature(x3, f3) < 0 &&
        newton_peak(ln, a, bb, vertex(x3, f3), NULL, b, pv) == 0)
        return MMD_BOUND_SOLVED;
    int best = peak_in(ln, lo, mid, hi);
    if (best < 0)
        return MMD_BOUND_NOT_LOCATED;
    b->reached = 1;
    b->at = ln->x[best];
    b->ay_g = ln->ay[best];
    b->cn = ln->cn[best];
    b->force = ln->sign * ln->f[best];
    return MMD_BOUND_SOLVED;
}

/* One side of one line.  gx[], gok[] are the grid line's abscissae and
 * usable points, gf[] the grid's s*F; d/(i, j) address the states. */
static int one_bound(struct line *ln, const struct mmd_diagram *d,
                     const double *gx, const double *gf, const int *gok,
                     size_t ng, int line_index, struct prev *pv,
                     struct mmd_bound *b)
{
    struct mmd_lin *l = ln->l;
    size_t k = SIZE_MAX;
    int have;

    ln->newton_ok = 0;
    b->reached = 0;
    b->at = b->ay_g = b->cn = b->force = NAN;
    for (size_t m = 0; m < ng; m++)
        if (gok[m] && (k == SIZE_MAX || gf[m] > gf[k]))
            k = m;
    if (k == SIZE_MAX)
        return MMD_BOUND_GRID;
    if (!(gf[k] > 0))
        return MMD_BOUND_NO_FORCE;
    ln->n = 0;
    size_t gi = ln->rear ? (size_t)line_index : k;
    size_t gj = ln->rear ? k : (size_t)line_index;
#define GRID_AT(m) (ln->rear ? gi : (m)), (ln->rear ? (m) : gj)
    /* The grid's peak and its neighbours bracket the peak: Newton from
     * there, no solve needed to bracket it. */
    if (k > 0 && k + 1 < ng && gok[k - 1] && gok[k + 1] &&
        gf[k - 1] < gf[k] && gf[k + 1] < gf[k]) {
        double x3[3] = {gx[k - 1], gx[k], gx[k + 1]};
        double f3[3] = {gf[k - 1], gf[k], gf[k + 1]};
        double x0 = vertex(x3, f3);
        for (int m = -1; m <= 1; m++)
            keep_grid(ln, d, GRID_AT((size_t)((ptrdiff_t)k + m)), gx[(size_t)((ptrdiff_t)k + m)], gf[(size_t)((ptrdiff_t)k + m)], &have);
        const double *z0 = newton_start(ln, pv, x3[0], x3[2], &x0);
        if (curvature(x3, f3) < 0 &&
            newton_peak(ln, x3[0], x3[2], x0, z0, b, pv) == 0)
            return MMD_BOUND_SOLVED;
        ln->n = 0;   /* Newton failed: solve the bracket the slow way */
    }
    /* The grid's best point, solved again from its state. */
    have = mmd_lin_grid_start(l, d, gi, gj, ln->start) == 0;
    if (eval(ln, gx[k], have ? ln->start : NULL) < 0)
        return MMD_BOUND_GRID;
    /* Bracket: the grid neighbours where they converged, else a walk
     * outwards from the best point. */
    int lo = -1, hi = -1, mid = 0;
    if (k > 0 && gok[k - 1] && gf[k - 1] < ln->f[mid])
        lo = keep_grid(ln, d, GRID_AT(k - 1), gx[k - 1], gf[k - 1], &have);
    if (k + 1 < ng && gok[k + 1] && gf[k + 1] < ln->f[mid])
        hi = keep_grid(ln, d, GRID_AT(k + 1), gx[k + 1], gf[k + 1], &have);
#undef GRID_AT
    if (lo < 0 || hi < 0)
        return walk(ln, lo, hi, k == 0, b, pv);
    /* Newton failed from the grid's bracket: parabolic steps in it */
    int best = peak_in(ln, lo, mid, hi);
    if (best < 0)
        return MMD_BOUND_NOT_LOCATED;
    b->reached = 1;
    b->at = ln->x[best];
    b->ay_g = ln->ay[best];
    b->cn = ln->cn[best];
    b->force = ln->sign * ln->f[best];
    return MMD_BOUND_SOLVED;
}

/* One side of one axle: every delta-line along beta for the rear
 * (rear = 1; out and how have n_steer entries), every beta-line along
 * steer for the front (n_beta entries).  gx, gf, gok: room for the longer
 * of the two. */
static void axle_lines(struct line *ln, struct prev *pv,
                       const struct mmd_diagram *d, int rear, int side,
                       int i_out, double *gx, double *gf, int *gok,
                       struct mmd_bound_line *out, unsigned char (*how)[2])
{
    size_t n_lines = rear ? d->n_steer : d->n_beta;
    size_t ng = rear ? d->n_beta : d->n_steer;

    ln->rear = rear;
    pv->ok = 0;
    pv->c2_age = C2_LINES;
    pv->wn[0] = pv->wn[1] = 0;
    for (size_t k = 0; k < n_lines; k++) {
        struct mmd_bound b;
        int h;
        for (size_t g = 0; g < ng; g++) {
            const struct mmd_point *p =
                rear ? mmd_diagram_at(d, k, g) : mmd_diagram_at(d, g, k);
            gx[g] = rear ? d->beta[g] : d->steer[g];
            gf[g] = ln->sign * p->y[i_out];
            gok[g] = mmd_point_usable(p) && isfinite(gf[g]);
        }
        ln->fixed = rear ? d->steer[k] : d->beta[k];
        h = one_bound(ln, d, gx, gf, gok, ng, (int)k, pv, &b);
        if (!ln->newton_ok)
            pv->ok = pv->ok2 = 0;
        how[k][side] = (unsigned char)h;
        if (h != MMD_BOUND_GRID)
            out[k].side[side] = b;
    }
}

void mmd_boundary_solve(struct mmd_lin *l, const struct mmd_diagram *d,
                        struct mmd_analysis *a, unsigned char (*how_front)[2],
                        unsigned char (*how_rear)[2])
{
    size_t nmax = d->n_steer > d->n_beta ? d->n_steer : d->n_beta;
    int i_front = mmd_diagram_output(d, "fy_front");
    int i_rear = mmd_diagram_output(d, "fy_rear");
    struct line ln = {.l = l};
    double *gx = mmd_xmalloc(2 * nmax * sizeof *gx), *gf = gx ? gx + nmax : NULL;
    int *gok = mmd_xmalloc(nmax * sizeof *gok);

    struct prev pv = {0};

    ln.z = mmd_xmalloc(MAX_SOLVED * l->n * sizeof *ln.z);
    ln.start = mmd_xmalloc(l->n * sizeof *ln.start);
    pv.z = mmd_xcalloc((2 + 2 * WALK_MAX) * l->n, sizeof *pv.z);
    pv.z2 = pv.z ? pv.z + l->n : NULL;
    pv.wz[0] = pv.z ? pv.z2 + l->n : NULL;
    pv.wz[1] = pv.z ? pv.wz[0] + WALK_MAX * l->n : NULL;
    double *pv_mem = pv.z;
    if (!gx || !gok || !ln.z || !ln.start || !pv.z || i_front < 0 ||
        i_rear < 0) {
        /* keep the grid's boundaries; out of memory is said (exit 7), not
         * passed off as boundaries from the grid */
        if (i_front >= 0 && i_rear >= 0)
            mmd_nomem_log("out of memory for the saturation-boundary solves");
        memset(how_front, MMD_BOUND_GRID, a->n_front * sizeof *how_front);
        memset(how_rear, MMD_BOUND_GRID, a->n_rear * sizeof *how_rear);
        goto out;
    }
    /* a KINSOL of its own, whatever solved before */
    l->ps.forget(l->ps.ctx);
    for (int s = 0; s < 2; s++) {
        ln.sign = s == MMD_SIDE_POS ? 1.0 : -1.0;
        axle_lines(&ln, &pv, d, 1, s, i_rear, gx, gf, gok, a->rear, how_rear);
        axle_lines(&ln, &pv, d, 0, s, i_front, gx, gf, gok, a->front,
                   how_front);
    }
out:
    free(gx);
    free(gok);
    free(ln.z);
    free(ln.start);
    free(pv_mem);
}
