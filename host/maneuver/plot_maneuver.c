/*
 * plot_maneuver.c -- the manoeuvre on its MMD, and the margins against time
 * (see plot_maneuver.h).
 *
 * PLplot traps: the background is colour 0 of cmap0 and default cmap0 has
 * a black background and white at 15, so the palette is set explicitly.
 * plot_out.c takes each picture to its files.
 */
#include "maneuver/plot_maneuver.h"
#include "base/log.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <string.h>

#include "picture/plot_out.h"
#include "base/mem.h"


enum { C_BG, C_FG, C_GRID_D, C_GRID_B, C_FRONT, C_REAR, C_TRIM, C_TRAJ,
       C_DARK, C_CTRL, N_COLOURS };

static void palette(void)
{
    static const int rgb[N_COLOURS][3] = {
        {255, 255, 255}, {0, 0, 0},     {160, 160, 160}, {150, 180, 230},
        {205, 30, 30},   {30, 70, 200}, {20, 140, 40},   {235, 120, 0},
        {80, 80, 80},    {130, 40, 160}};

    plscmap0n(16);
    for (int k = 0; k < N_COLOURS; k++)
        plscol0(k, rgb[k][0], rgb[k][1], rgb[k][2]);
}

static const struct mmd_page page = {1100, 800, palette};

static void grow(double v, double *lo, double *hi)
{
    if (isfinite(v)) {
        *lo = fmin(*lo, v);
        *hi = fmax(*hi, v);
    }
}

/* A glyph at (x, y); cairo renders UTF-8. */
static void marker(double x, double y, int colour, const char *glyph)
{
    if (!isfinite(x) || !isfinite(y))
        return;
    plcol0(colour);
    plstring(1, &x, &y, glyph);
}

struct mmd_ctx {
    const struct mmd_diagram *d;
    const struct mmd_analysis *a;
    const struct mmd_trajectory *tr;
    const struct mmd_ssab_summary *s;
    const char *title;
    double *buf;    /* 2 * max(n_steer, n_beta, n_front, n_rear)         */
    double *traj;   /* 2 * tr->n: the trajectory's AY, CN                */
};

/* Every k-th grid line, k such that at most about 21 are drawn: a paper
 * grid has 181 beta-lines, too dense to read. */
static size_t stride(size_t n)
{
    return n > 21 ? (n + 19) / 20 : 1;
}

static void draw_lines(const struct mmd_ctx *c)
{
    const struct mmd_diagram *d = c->d;
    double *x = c->buf, *y = x + (d->n_steer > d->n_beta ? d->n_steer : d->n_beta);
    size_t ks = stride(d->n_steer), kb = stride(d->n_beta);

    plwidth(1.0);
    plcol0(C_GRID_D);
    for (size_t i = 0; i < d->n_steer; i += ks) {
        for (size_t j = 0; j < d->n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            x[j] = p->converged ? p->ay_g : (double)NAN;
            y[j] = p->converged ? p->cn : (double)NAN;
        }
        mmd_page_polyline(d->n_beta, x, y, NULL);
    }
    plcol0(C_GRID_B);
    for (size_t j = 0; j < d->n_beta; j += kb) {
        for (size_t i = 0; i < d->n_steer; i++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            x[i] = p->converged ? p->ay_g : (double)NAN;
            y[i] = p->converged ? p->cn : (double)NAN;
        }
        mmd_page_polyline(d->n_steer, x, y, NULL);
    }
}

static void draw_bounds(const struct mmd_ctx *c)
{
    const struct mmd_analysis *a = c->a;
    double *x = c->buf, *y = x + (a->n_front > a->n_rear ? a->n_front : a->n_rear);

    plwidth(2.5);
    for (int s = 0; s < 2; s++) {
        plcol0(C_FRONT);
        for (size_t j = 0; j < a->n_front; j++) {
            const struct mmd_bound *b = &a->front[j].side[s];
            x[j] = b->reached ? b->ay_g : (double)NAN;
            y[j] = b->reached ? b->cn : (double)NAN;
        }
        mmd_page_polyline(a->n_front, x, y, NULL);
        plcol0(C_REAR);
        for (size_t i = 0; i < a->n_rear; i++) {
            const struct mmd_bound *b = &a->rear[i].side[s];
            x[i] = b->reached ? b->ay_g : (double)NAN;
            y[i] = b->reached ? b->cn : (double)NAN;
        }
        mmd_page_polyline(a->n_rear, x, y, NULL);
    }
    /* The trim line proper: principal roots, in delta order. */
    plcol0(C_TRIM);
    pllsty(2);
    {
        size_t n = 0;
        for (size_t k = 0; k < a->n_trim && n < a->n_rear; k++)
            if (a->trim[k].principal) {
                x[n] = a->trim[k].ay_g;
                y[n++] = 0.0;
            }
        mmd_page_polyline(n, x, y, NULL);
    }
    pllsty(1);
}

static void legend(const char *const *text, const int *colour,
                   const double *width, const PLINT *style, int n,
                   const PLINT *symbol)
{
    PLINT opt[8], lcol[8], tcol[8], lsty[8], scol[8], snum[8];
    PLFLT lw[8], sscale[8];
    const char *sym[8];
    PLFLT w, h;

    for (int k = 0; k < n; k++) {
        opt[k] = symbol && symbol[k] >= 0 ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE;
        lcol[k] = colour[k];
        tcol[k] = C_FG;
        lsty[k] = style[k];
        lw[k] = width[k];
        scol[k] = colour[k];
        snum[k] = 1;
        sscale[k] = 1.2;
        sym[k] = "\u25cf";
    }
    /* Below the frame, in two rows: inside it would hide the diagram. */
    pllegend(&w, &h, PL_LEGEND_ROW_MAJOR,
             PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE, 0.0, 0.17, 0.04, C_BG,
             C_FG, 1, (n + 2) / 3, 3, n, opt, 0.8, 0.65, 1.6, 0.0,
             tcol, text, NULL, NULL, NULL, NULL, lcol, lsty, lw, scol, sscale,
             snum, sym);
}

static void draw_mmd(const void *ctx)
{
    const struct mmd_ctx *c = ctx;
    const struct mmd_diagram *d = c->d;
    const struct mmd_trajectory *tr = c->tr;
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    double *x = c->traj, *y = x + tr->n;
    char dl[64], bl[64];
    const char *text[] = {dl, bl,
                                       "front saturation", "rear saturation",
                                       "trim line (CN = 0)", "manoeuvre",
                                       "least stability margin",
                                       "least control margin"};
    static const int colour[] = {C_GRID_D, C_GRID_B, C_FRONT, C_REAR,
                                 C_TRIM, C_TRAJ, C_REAR, C_FRONT};
    static const double width[] = {1, 1, 2.5, 2.5, 2, 3, 1, 1};
    static const PLINT style[] = {1, 1, 1, 1, 2, 1, 1, 1};
    static const PLINT symbol[] = {-1, -1, -1, -1, -1, -1, 1, 1};

    snprintf(dl, sizeof dl, "delta-lines (every %.3g deg)",
             d->n_steer > 1 ? (d->steer[1] - d->steer[0]) / MMD_RAD_PER_DEG *
                                  (double)stride(d->n_steer) : 0.0);
    snprintf(bl, sizeof bl, "beta-lines (every %.3g deg)",
             d->n_beta > 1 ? (d->beta[1] - d->beta[0]) / MMD_RAD_PER_DEG *
                                 (double)stride(d->n_beta) : 0.0);
    for (size_t p = 0; p < d->n_steer * d->n_beta; p++)
        if (d->pt[p].converged) {
            grow(d->pt[p].ay_g, &xlo, &xhi);
            grow(d->pt[p].cn, &ylo, &yhi);
        }
    for (size_t k = 0; k < tr->n; k++) {
        x[k] = tr->s[k].ay / MMD_GRAVITY;
        y[k] = tr->s[k].cn;
        grow(x[k], &xlo, &xhi);
        grow(y[k], &ylo, &yhi);
    }
    if (!(xhi > xlo))
        xlo = -1, xhi = 1;
    if (!(yhi > ylo))
        ylo = -0.1, yhi = 0.1;
    plcol0(C_FG);
    pladv(0);
    plvpor(0.1, 0.95, 0.28, 0.92);
    plwind(xlo - 0.05 * (xhi - xlo), xhi + 0.05 * (xhi - xlo),
           ylo - 0.05 * (yhi - ylo), yhi + 0.05 * (yhi - ylo));
    plbox("bcgnst", 0.0, 0, "bcgnstv", 0.0, 0);
    pllab("AY (g)", "CN = N / (W l)", c->title);
    draw_lines(c);
    draw_bounds(c);
    plcol0(C_TRAJ);
    plwidth(3.0);
    mmd_page_polyline(tr->n, x, y, NULL);
    plwidth(1.0);
    if (tr->n) {
        marker(x[0], y[0], C_DARK, "\u25cb");
        marker(x[tr->n - 1], y[tr->n - 1], C_DARK, "\u25a0");
    }
    if (c->s->stability.found)
        marker(x[c->s->stability.index], y[c->s->stability.index], C_REAR,
               "\u25cf");
    if (c->s->control.found)
        marker(x[c->s->control.index], y[c->s->control.index], C_FRONT,
               "\u25cf");
    legend(text, colour, width, style, 8, symbol);
}

int mmd_plot_maneuver_mmd(const struct mmd_diagram *d,
                          const struct mmd_analysis *a,
                          const struct mmd_trajectory *tr,
                          const struct mmd_ssab_summary *s, const char *title,
                          const char *stem, char *err, size_t errlen)
{
    size_t n = d->n_steer > d->n_beta ? d->n_steer : d->n_beta;
    struct mmd_ctx c = {d, a, tr, s, title, NULL, NULL};
    int rc;

    if (a->n_front > n)
        n = a->n_front;
    if (a->n_rear > n)
        n = a->n_rear;
    c.buf = mmd_xcalloc(2 * n + 2 * tr->n + 2, sizeof *c.buf);
    c.traj = c.buf + 2 * n;
    if (!c.buf) {
        mmd_nomem_printf(err, errlen, "out of memory for the plot");
        return -1;
    }
    rc = mmd_page_emit(stem, &page, draw_mmd, &c, err, errlen);
    free(c.buf);
    return rc;
}

struct margin_ctx {
    const struct mmd_trajectory *tr;
    const struct mmd_margins *m;
    const struct mmd_ssab_summary *s;
    const char *title;
    double *buf;   /* 2 * tr->n */
};

/* One panel: a margin (deg) against time, zero dashed. */
static void panel(const struct margin_ctx *c, int which, double ybot,
                  double ytop, const char *label, int colour, int last)
{
    const struct mmd_trajectory *tr = c->tr;
    double *t = c->buf, *v = t + tr->n, lo = 0.0, hi = 1.0;
    double t0 = tr->n ? tr->s[0].t : 0.0, t1 = tr->n ? tr->s[tr->n - 1].t : 1.0;
    const struct mmd_margin_min *mm =
        which ? &c->s->control : &c->s->stability;
    double zero[2] = {0.0, 0.0}, tz[2];
    char note[128];

    for (size_t k = 0; k < tr->n; k++) {
        t[k] = tr->s[k].t;
        v[k] = (which ? c->m[k].control : c->m[k].stability) / MMD_RAD_PER_DEG;
        grow(v[k], &lo, &hi);
    }
    if (!(t1 > t0))
        t1 = t0 + 1.0;
    hi += 0.05 * (hi - lo);
    lo -= 0.05 * (hi - lo);
    plvpor(0.1, 0.95, ybot, ytop);
    plwind(t0, t1, lo, hi);
    plcol0(C_FG);
    plwidth(1.0);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab(last ? "t (s)" : "", label, "");
    if (!which)
        plmtex("t", 2.2, 0.5, 0.5, c->title);
    tz[0] = t0;
    tz[1] = t1;
    plcol0(C_DARK);
    pllsty(2);
    plline(2, tz, zero);
    pllsty(1);
    plcol0(colour);
    plwidth(2.5);
    mmd_page_polyline(tr->n, t, v, NULL);
    plwidth(1.0);
    if (mm->found) {
        marker(t[mm->index], v[mm->index], C_FG, "\u25cf");
        snprintf(note, sizeof note, "least %.2f deg at t = %.2f s",
                 mm->value / MMD_RAD_PER_DEG, t[mm->index]);
    } else {
        snprintf(note, sizeof note,
                 "no value: %zu samples without a boundary, %zu outside the "
                 "diagram", mm->count[MMD_MARGIN_NO_BOUND],
                 mm->count[MMD_MARGIN_OUTSIDE]);
    }
    plcol0(C_FG);
    plmtex("t", 0.9, 1.0, 1.0, note);
}

static void draw_margins(const void *ctx)
{
    const struct margin_ctx *c = ctx;

    pladv(0);
    plschr(0.0, 0.9);
    panel(c, 0, 0.56, 0.92, "stability margin (deg beta)", C_REAR, 0);
    panel(c, 1, 0.10, 0.46, "control margin (deg delta)", C_FRONT, 1);
}

int mmd_plot_margins(const struct mmd_trajectory *tr,
                     const struct mmd_margins *m,
                     const struct mmd_ssab_summary *s, const char *title,
                     const char *stem, char *err, size_t errlen)
{
    struct margin_ctx c = {tr, m, s, title, NULL};
    int rc;

    c.buf = mmd_xcalloc(2 * tr->n + 2, sizeof *c.buf);
    if (!c.buf) {
        mmd_nomem_printf(err, errlen, "out of memory for the plot");
        return -1;
    }
    rc = mmd_page_emit(stem, &page, draw_margins, &c, err, errlen);
    free(c.buf);
    return rc;
}
