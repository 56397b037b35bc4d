/*
 * boundary.c -- axle saturation boundaries from dedicated solves (see
 * boundary.h).
 */
#include "boundary.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"

#define RAD (M_PI / 180.0)
#define MAX_SOLVED 96   /* points kept per line: a walk of 25/0.5 + Brent */

const char *mmd_bound_how_name(int how)
{
    static const char *const names[] = {
        "grid", "solved", "force_grows_to_limit", "no_steady_state",
        "no_force_of_this_sign"};

    return how >= 0 && how <= MMD_BOUND_NO_FORCE ? names[how] : "unknown";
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
};

/* A start for x from the solved points: linear through the two nearest,
 * or the nearest alone. */
static void start_for(struct line *ln, double x)
{
    size_t n = ln->l->n, k0 = SIZE_MAX, k1 = SIZE_MAX;

    for (size_t k = 0; k < ln->n; k++) {
        double dk = fabs(ln->x[k] - x);
        if (k0 == SIZE_MAX || dk < fabs(ln->x[k0] - x)) {
            k1 = k0;
            k0 = k;
        } else if (k1 == SIZE_MAX || dk < fabs(ln->x[k1] - x)) {
            k1 = k;
        }
    }
    const double *z0 = ln->z + k0 * n;
    if (k1 == SIZE_MAX || ln->x[k1] == ln->x[k0]) {
        memcpy(ln->start, z0, n * sizeof *z0);
        return;
    }
    const double *z1 = ln->z + k1 * n;
    double t = (x - ln->x[k0]) / (ln->x[k1] - ln->x[k0]);
    for (size_t i = 0; i < n; i++)
        ln->start[i] = z0[i] + t * (z1[i] - z0[i]);
}

/* Solve at x (from start, or from the solved points when start is NULL)
 * and keep the point.  Returns its index, or -1. */
static int eval(struct line *ln, double x, const double *start)
{
    struct mmd_lin *l = ln->l;
    double steer = ln->rear ? ln->fixed : x, beta = ln->rear ? x : ln->fixed;

    if (ln->n == MAX_SOLVED)
        return -1;
    if (!start) {
        start_for(ln, x);
        start = ln->start;
    }
    if (mmd_lin_solve(l, steer, beta, start) != 0)
        return -1;
    size_t k = ln->n++;
    ln->x[k] = x;
    ln->f[k] = ln->sign * l->pt.y[ln->rear ? MMD_OUT_FY_REAR : MMD_OUT_FY_FRONT];
    ln->ay[k] = l->pt.ay_g;
    ln->cn[k] = l->pt.cn;
    memcpy(ln->z + k * l->n, l->z, l->n * sizeof *l->z);
    return (int)k;
}

/* Keep a grid point as it is (value from the grid, start from its state
 * when the diagram kept it): Brent needs only its value to shape its
 * first parabola, and the bracket's ends are bounds, never re-used as
 * results. */
static int keep_grid(struct line *ln, const struct mmd_diagram *d, size_t i,
                     size_t j, double x, double f, int *have_state)
{
    if (ln->n == MAX_SOLVED)
        return -1;
    size_t k = ln->n;
    *have_state = mmd_lin_grid_start(ln->l, d, i, j, ln->z + k * ln->l->n) == 0;
    if (!*have_state)
        return -1;
    ln->n++;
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

/* One side of one line.  gx[], gok[] are the grid line's abscissae and
 * usable points, gf[] the grid's s*F; d/(i, j) address the states. */
static int one_bound(struct line *ln, const struct mmd_diagram *d,
                     const double *gx, const double *gf, const int *gok,
                     size_t ng, int rear_line_index, struct mmd_bound *b)
{
    struct mmd_lin *l = ln->l;
    const double limit = MMD_BOUND_LIMIT_DEG * RAD, step = MMD_BOUND_STEP_DEG * RAD;
    size_t k = SIZE_MAX;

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
    l->ps.forget(l->ps.ctx);   /* a fresh Jacobian per line: 6% fewer
                                  evaluations than one kept across lines */
    /* The grid's best point, solved again from its state. */
    size_t gi = ln->rear ? (size_t)rear_line_index : k;
    size_t gj = ln->rear ? k : (size_t)rear_line_index;
    int have = mmd_lin_grid_start(l, d, gi, gj, ln->start) == 0;
    if (eval(ln, gx[k], have ? ln->start : NULL) < 0)
        return MMD_BOUND_GRID;
    /* Bracket: the grid neighbours where they converged, else a walk
     * outwards from the best point. */
    int lo = -1, hi = -1, mid = 0;
    if (k > 0 && gok[k - 1] && gf[k - 1] < ln->f[mid])
        lo = keep_grid(ln, d, ln->rear ? gi : k - 1, ln->rear ? k - 1 : gj,
                       gx[k - 1], gf[k - 1], &have);
    if (k + 1 < ng && gok[k + 1] && gf[k + 1] < ln->f[mid])
        hi = keep_grid(ln, d, ln->rear ? gi : k + 1, ln->rear ? k + 1 : gj,
                       gx[k + 1], gf[k + 1], &have);
    if (lo < 0 || hi < 0) {
        /* Walk towards the open side while the force grows; the point
         * left behind bounds the peak on the inner side. */
        double dir = lo < 0 && hi >= 0 ? -1.0 : hi < 0 && lo >= 0 ? 1.0
                   : (k == 0 ? -1.0 : 1.0);
        int *outer = dir < 0 ? &lo : &hi, *inner = dir < 0 ? &hi : &lo;
        double h = step;
        for (;;) {
            double x = ln->x[mid] + dir * h;
            if (fabs(x) > limit)
                x = copysign(limit, x);
            if (fabs(x - ln->x[mid]) < 1e-9)
                return MMD_BOUND_AT_LIMIT;
            int kk = eval(ln, x, NULL);
            if (kk < 0)
                return MMD_BOUND_NO_STEADY;
            if (ln->f[kk] < ln->f[mid]) {
                *outer = kk;
                break;
            }
            *inner = mid;
            mid = kk;
            h = fmin(2.0 * h, 4.0 * step);
        }
        if (*inner < 0) {
            /* fell at once, and the grid gave no lower point inside */
            double x = ln->x[mid] - dir * step;
            int kk = fabs(x) <= limit ? eval(ln, x, NULL) : -1;
            if (kk < 0 || ln->f[kk] >= ln->f[mid])
                return MMD_BOUND_NO_STEADY;
            *inner = kk;
        }
    }
    int best = peak_in(ln, lo, mid, hi);
    if (best < 0)
        return MMD_BOUND_NO_STEADY;
    b->reached = 1;
    b->at = ln->x[best];
    b->ay_g = ln->ay[best];
    b->cn = ln->cn[best];
    b->force = ln->sign * ln->f[best];
    return MMD_BOUND_SOLVED;
}

void mmd_boundary_solve(struct mmd_lin *l, const struct mmd_diagram *d,
                        struct mmd_analysis *a, unsigned char (*how_front)[2],
                        unsigned char (*how_rear)[2])
{
    size_t nmax = d->n_steer > d->n_beta ? d->n_steer : d->n_beta;
    int i_front = mmd_diagram_output(d, "fy_front");
    int i_rear = mmd_diagram_output(d, "fy_rear");
    struct line ln = {.l = l};
    double *gx = malloc(2 * nmax * sizeof *gx), *gf = gx ? gx + nmax : NULL;
    int *gok = malloc(nmax * sizeof *gok);

    ln.z = malloc(MAX_SOLVED * l->n * sizeof *ln.z);
    ln.start = malloc(l->n * sizeof *ln.start);
    if (!gx || !gok || !ln.z || !ln.start || i_front < 0 || i_rear < 0) {
        /* keep the grid's boundaries */
        memset(how_front, MMD_BOUND_GRID, a->n_front * sizeof *how_front);
        memset(how_rear, MMD_BOUND_GRID, a->n_rear * sizeof *how_rear);
        goto out;
    }
    for (int s = 0; s < 2; s++) {
        ln.sign = s == MMD_SIDE_POS ? 1.0 : -1.0;
        ln.rear = 1;
        for (size_t i = 0; i < a->n_rear; i++) {
            for (size_t j = 0; j < d->n_beta; j++) {
                const struct mmd_point *p = mmd_diagram_at(d, i, j);
                gx[j] = d->beta[j];
                gf[j] = ln.sign * p->y[i_rear];
                gok[j] = mmd_point_usable(p) && isfinite(gf[j]);
            }
            ln.fixed = d->steer[i];
            struct mmd_bound b;
            int how = one_bound(&ln, d, gx, gf, gok, d->n_beta, (int)i, &b);
            how_rear[i][s] = (unsigned char)how;
            if (how != MMD_BOUND_GRID)
                a->rear[i].side[s] = b;
        }
        ln.rear = 0;
        for (size_t j = 0; j < a->n_front; j++) {
            for (size_t i = 0; i < d->n_steer; i++) {
                const struct mmd_point *p = mmd_diagram_at(d, i, j);
                gx[i] = d->steer[i];
                gf[i] = ln.sign * p->y[i_front];
                gok[i] = mmd_point_usable(p) && isfinite(gf[i]);
            }
            ln.fixed = d->beta[j];
            struct mmd_bound b;
            int how = one_bound(&ln, d, gx, gf, gok, d->n_steer, (int)j, &b);
            how_front[j][s] = (unsigned char)how;
            if (how != MMD_BOUND_GRID)
                a->front[j].side[s] = b;
        }
    }
out:
    free(gx);
    free(gok);
    free(ln.z);
    free(ln.start);
}
