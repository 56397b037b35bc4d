/*
 * plot_maneuver.c -- the maneuver on its MMD, and the margins against time
 * (see plot_maneuver.h), drawn through canvas.h in the style module's
 * colours and words; plot_out.c takes each picture to its files.
 */
#include "maneuver/plot_maneuver.h"
#include "base/log.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <string.h>

#include "picture/canvas.h"
#include "picture/plot_out.h"
#include "picture/style.h"
#include "base/mem.h"


static const struct mmd_page page = {MMD_STYLE_PAGE_W, MMD_STYLE_PAGE_H, NULL};

static void grow(double v, double *lo, double *hi)
{
    if (isfinite(v)) {
        *lo = fmin(*lo, v);
        *hi = fmax(*hi, v);
    }
}

/* A glyph at (x, y), a mark of the place list (place.h). */
static void marker(double x, double y, enum mmd_style_role role,
                   const char *glyph)
{
    if (!isfinite(x) || !isfinite(y))
        return;
    mmd_canvas_role(role);
    mmd_canvas_mark(x, y, glyph, 0.8);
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

    plwidth(1.2);
    mmd_canvas_role(MMD_STYLE_DELTA);
    for (size_t i = 0; i < d->n_steer; i += ks) {
        for (size_t j = 0; j < d->n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            x[j] = p->converged ? p->ay_g : (double)NAN;
            y[j] = p->converged ? p->cn : (double)NAN;
        }
        mmd_page_polyline(d->n_beta, x, y, NULL);
    }
    plwidth(0.7);
    mmd_canvas_role(MMD_STYLE_BETA);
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
        mmd_canvas_role(MMD_STYLE_FRONT);
        for (size_t j = 0; j < a->n_front; j++) {
            const struct mmd_bound *b = &a->front[j].side[s];
            x[j] = b->reached ? b->ay_g : (double)NAN;
            y[j] = b->reached ? b->cn : (double)NAN;
        }
        mmd_page_polyline(a->n_front, x, y, NULL);
        mmd_canvas_role(MMD_STYLE_REAR);
        for (size_t i = 0; i < a->n_rear; i++) {
            const struct mmd_bound *b = &a->rear[i].side[s];
            x[i] = b->reached ? b->ay_g : (double)NAN;
            y[i] = b->reached ? b->cn : (double)NAN;
        }
        mmd_page_polyline(a->n_rear, x, y, NULL);
    }
    /* The trim line proper: principal roots, in delta order. */
    mmd_canvas_role(MMD_STYLE_TRIM);
    plwidth(3.0);
    {
        size_t n = 0;
        for (size_t k = 0; k < a->n_trim && n < a->n_rear; k++)
            if (a->trim[k].principal) {
                x[n] = a->trim[k].ay_g;
                y[n++] = 0.0;
            }
        mmd_page_polyline(n, x, y, NULL);
    }
    plwidth(1.0);
}

/* Title at the top, legend at the bottom, the axes between. */
static void page_frame(const char *title, size_t nk,
                       const struct mmd_canvas_key *keys,
                       struct mmd_canvas_axes *ax, const char *xlabel,
                       const char *ylabel)
{
    const double W = MMD_STYLE_PAGE_W, H = MMD_STYLE_PAGE_H;
    double y, ly;

    mmd_canvas_role(MMD_STYLE_INK);
    y = mmd_canvas_line(10, 0.5 * W, 0.5, 1.05, 10, W - 10, title);
    ly = nk ? mmd_canvas_legend(nk, keys, 20, W - 20, H - 10, 0.72, 0) : H - 10;
    ax->py0 = y + 14;
    ax->py1 = ly - 14 - (8 + 1.4 * mmd_canvas_char_px(ax->scale) + 6 +
                         1.8 * mmd_canvas_char_px(1.1 * ax->scale));
    ax->px1 = W - 28;
    ax->px0 = 10 + mmd_canvas_left_room(ax);
    mmd_canvas_axes(ax, xlabel, ylabel);
    if (nk)
        mmd_canvas_legend(nk, keys, 20, W - 20, H - 10, 0.72, 1);
    mmd_canvas_area(ax);
}

static void draw_mmd(const void *ctx)
{
    const struct mmd_ctx *c = ctx;
    const struct mmd_diagram *d = c->d;
    const struct mmd_trajectory *tr = c->tr;
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    double *x = c->traj, *y = x + tr->n;
    struct mmd_canvas_key keys[10];
    size_t nk = 0;

    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_DELTA_LINES, mmd_style_colour(MMD_STYLE_DELTA), 1, 1.2, ""};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_BETA_LINES, mmd_style_colour(MMD_STYLE_BETA), 1, 0.7, ""};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_FRONT, mmd_style_colour(MMD_STYLE_FRONT), 1, 2.5, ""};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_REAR, mmd_style_colour(MMD_STYLE_REAR), 1, 2.5, ""};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_TRIM, mmd_style_colour(MMD_STYLE_TRIM), 1, 3.0, ""};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_MANEUVER " (○ start, ■ end)", mmd_style_colour(MMD_STYLE_PATH), 1, 3.0, ""};
    if (c->s->stability.found)
        keys[nk++] = (struct mmd_canvas_key){"least stability margin", mmd_style_colour(MMD_STYLE_REAR), 0, 0, "●"};
    if (c->s->control.found)
        keys[nk++] = (struct mmd_canvas_key){"least control margin", mmd_style_colour(MMD_STYLE_FRONT), 0, 0, "●"};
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
    struct mmd_canvas_axes ax = {0, 0, 0, 0,
                                 xlo - 0.05 * (xhi - xlo), xhi + 0.05 * (xhi - xlo),
                                 ylo - 0.05 * (yhi - ylo), yhi + 0.05 * (yhi - ylo),
                                 1, 0.9};
    page_frame(c->title, nk, keys, &ax, MMD_WORD_AY, MMD_WORD_CN);
    draw_lines(c);
    draw_bounds(c);
    mmd_canvas_role(MMD_STYLE_PATH);
    plwidth(3.0);
    mmd_page_polyline(tr->n, x, y, NULL);
    plwidth(1.0);
    if (tr->n) {
        marker(x[0], y[0], MMD_STYLE_PATH, "○");
        marker(x[tr->n - 1], y[tr->n - 1], MMD_STYLE_PATH, "■");
    }
    if (c->s->stability.found)
        marker(x[c->s->stability.index], y[c->s->stability.index],
               MMD_STYLE_REAR, "●");
    if (c->s->control.found)
        marker(x[c->s->control.index], y[c->s->control.index],
               MMD_STYLE_FRONT, "●");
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

/* One panel: a margin (deg) against time, zero dashed; its note (the
 * least value, or why there is none) on a line above it, right. */
static void panel(const struct margin_ctx *c, int which, double top,
                  double bottom, const char *label, enum mmd_style_role role,
                  int last)
{
    const struct mmd_trajectory *tr = c->tr;
    double *t = c->buf, *v = t + tr->n, lo = INFINITY, hi = -INFINITY;
    double t0 = tr->n ? tr->s[0].t : 0.0, t1 = tr->n ? tr->s[tr->n - 1].t : 1.0;
    const struct mmd_margin_min *mm =
        which ? &c->s->control : &c->s->stability;
    double zero[2] = {0.0, 0.0}, tz[2];
    char note[160];

    for (size_t k = 0; k < tr->n; k++) {
        t[k] = tr->s[k].t;
        v[k] = (which ? c->m[k].control : c->m[k].stability) / MMD_RAD_PER_DEG;
        grow(v[k], &lo, &hi);
    }
    grow(0.0, &lo, &hi);
    if (!(hi > lo))
        lo = -1, hi = 1;
    if (!(t1 > t0))
        t1 = t0 + 1.0;
    hi += 0.05 * (hi - lo);
    lo -= 0.05 * (hi - lo);
    if (mm->found)
        snprintf(note, sizeof note, "● least %.2f° at t = %.2f s",
                 mm->value / MMD_RAD_PER_DEG, t[mm->index]);
    else
        snprintf(note, sizeof note,
                 "no value: %zu samples without a boundary, %zu outside the "
                 "diagram", mm->count[MMD_MARGIN_NO_BOUND],
                 mm->count[MMD_MARGIN_OUTSIDE]);
    const double W = MMD_STYLE_PAGE_W;
    mmd_canvas_role(MMD_STYLE_NOTE);
    double y = mmd_canvas_line(top, W - 28, 1.0, 0.8, 10, W - 10, note);
    /* Both panels' frames start at one x whatever their tick labels. */
    struct mmd_canvas_axes ax = {0, y + 8, W - 28,
                                 bottom - (8 + 1.4 * mmd_canvas_char_px(0.9) + 6 +
                                           1.8 * mmd_canvas_char_px(0.99)),
                                 t0, t1, lo, hi, 0, 0.9};
    ax.px0 = fmax(10 + mmd_canvas_left_room(&ax), 120);
    mmd_canvas_axes(&ax, last ? MMD_WORD_TIME : "", label);
    tz[0] = t0;
    tz[1] = t1;
    mmd_canvas_role(MMD_STYLE_AXIS);
    plline(2, tz, zero);
    mmd_canvas_role(role);
    plwidth(2.5);
    mmd_page_polyline(tr->n, t, v, NULL);
    plwidth(1.0);
    if (mm->found) {
        mmd_canvas_role(MMD_STYLE_INK);
        mmd_canvas_mark(t[mm->index], v[mm->index], "●", 0.8);
    }
}

static void draw_margins(const void *ctx)
{
    const struct margin_ctx *c = ctx;
    const double W = MMD_STYLE_PAGE_W, H = MMD_STYLE_PAGE_H;
    double y;

    mmd_canvas_role(MMD_STYLE_INK);
    y = mmd_canvas_line(10, 0.5 * W, 0.5, 1.05, 10, W - 10, c->title);
    panel(c, 0, y + 8, 0.5 * (y + H), "stability margin [° of β]", MMD_STYLE_REAR, 1);
    panel(c, 1, 0.5 * (y + H) + 4, H - 6, "control margin [° of δ]", MMD_STYLE_FRONT, 1);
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

/* ---- the course from above -------------------------------------------- */

struct course_ctx {
    const struct mmd_trajectory *tr;
    const struct mmd_course *c;
    const struct mmd_footprint *fp;
    const struct mmd_gate_result *g;
    const char *title;
    double *buf; /* 2 * tr->n */
};

static void draw_course(const void *ctx)
{
    const struct course_ctx *cc = ctx;
    const struct mmd_trajectory *tr = cc->tr;
    const struct mmd_course *c = cc->c;
    double xlo = 0, xhi = c->x_end, ylo = INFINITY, yhi = -INFINITY;
    double *x = cc->buf, *y = x + tr->n;
    int missed = 0;

    for (size_t k = 0; k < MMD_COURSE_LANES; k++) {
        grow(c->lane[k].y_right, &ylo, &yhi);
        grow(c->lane[k].y_left, &ylo, &yhi);
    }
    for (size_t k = 0; k < tr->n; k++) {
        grow(tr->s[k].x, &xlo, &xhi);
        grow(tr->s[k].y, &ylo, &yhi);
    }
    for (size_t k = 0; k < c->n_gates; k++)
        missed |= !mmd_gate_passed(&cc->g[k]);
    if (!(yhi > ylo))
        ylo = -1, yhi = 1;
    struct mmd_canvas_key keys[] = {
        {"cones", mmd_style_colour(MMD_STYLE_CONE), 0, 0, "▲"},
        {"lane edges (cone lines)", mmd_style_colour(MMD_STYLE_AXIS), 1, 1.0, ""},
        {"vehicle CG track", mmd_style_colour(MMD_STYLE_PATH), 1, 2.5, ""},
        {"vehicle sides (footprint half width either side)",
         mmd_style_colour(MMD_STYLE_PATH), 1, 0.8, ""},
        {"cones of a gate not passed", mmd_style_colour(MMD_STYLE_WARN), 0, 0, "▲"}};
    double hy = 0.12 * (yhi - ylo);
    struct mmd_canvas_axes ax = {0, 0, 0, 0, xlo - 2, xhi + 2, ylo - hy, yhi + hy, 0, 0.9};
    page_frame(cc->title, missed ? 5 : 4, keys, &ax, MMD_WORD_X, MMD_WORD_Y);
    mmd_canvas_role(MMD_STYLE_AXIS);
    plwidth(1.0);
    for (size_t k = 0; k < MMD_COURSE_LANES; k++) {
        double lx[2] = {c->lane[k].x0, c->lane[k].x1};
        double r[2] = {c->lane[k].y_right, c->lane[k].y_right};
        double l[2] = {c->lane[k].y_left, c->lane[k].y_left};
        plline(2, lx, r);
        plline(2, lx, l);
    }
    double hw = cc->fp ? cc->fp->half_width : 0;
    mmd_canvas_role(MMD_STYLE_PATH);
    for (int side = -1; side <= 1 && hw > 0; side += 2) {
        for (size_t k = 0; k < tr->n; k++) {
            x[k] = tr->s[k].x - side * hw * sin(tr->s[k].psi);
            y[k] = tr->s[k].y + side * hw * cos(tr->s[k].psi);
        }
        plwidth(0.8);
        mmd_page_polyline(tr->n, x, y, NULL);
    }
    for (size_t k = 0; k < tr->n; k++) {
        x[k] = tr->s[k].x;
        y[k] = tr->s[k].y;
    }
    plwidth(2.5);
    mmd_page_polyline(tr->n, x, y, NULL);
    plwidth(1.0);
    for (size_t k = 0; k < c->n_gates; k++) {
        mmd_canvas_role(mmd_gate_passed(&cc->g[k]) ? MMD_STYLE_CONE : MMD_STYLE_WARN);
        mmd_canvas_mark(c->gate[k].x, c->gate[k].y_right, "▲", 0.5);
        mmd_canvas_mark(c->gate[k].x, c->gate[k].y_left, "▲", 0.5);
    }
}

int mmd_plot_course(const struct mmd_trajectory *tr,
                    const struct mmd_course *c, const struct mmd_footprint *fp,
                    const struct mmd_gate_result *gates, const char *title,
                    const char *stem, char *err, size_t errlen)
{
    struct course_ctx cc = {tr, c, fp, gates, title, NULL};
    int rc;

    cc.buf = mmd_xcalloc(2 * tr->n + 2, sizeof *cc.buf);
    if (!cc.buf) {
        mmd_nomem_printf(err, errlen, "out of memory for the plot");
        return -1;
    }
    rc = mmd_page_emit(stem, &page, draw_course, &cc, err, errlen);
    free(cc.buf);
    return rc;
}
