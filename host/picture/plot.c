/*
 * plot.c -- MMD pictures with PLplot (see plot.h); plot_out.c takes them
 * to their files.
 *
 * cmap0 is redefined whole (entry 15 is white by default, which hides text
 * on a white page).
 */
#include "picture/plot.h"
#include "base/log.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <plplot.h>

#include "picture/plot_out.h"
#include "picture/style.h"
#include "base/mem.h"


/* At most this many delta- or beta-lines are drawn (fewer per diagram
 * when several share a plot), and labelled. */
#define MAX_DRAWN 41
#define MAX_DRAWN_COMPARE 21
#define MAX_LABELS 11
#define MAX_COMPARE 8

#define PAGE_W MMD_STYLE_PAGE_W
#define PAGE_H MMD_STYLE_PAGE_H

enum colour {
    C_WHITE, C_BLACK, C_DELTA, C_BETA, C_GRID, C_FRONT, C_REAR, C_NOTE,
    C_AXIS, C_WARN, C_SERIES /* MAX_COMPARE strong colours, then as many light ones */
};

static void set_role(int idx, enum mmd_style_role role)
{
    struct mmd_style_rgb c = mmd_style_colour(role);
    plscol0(idx, c.r, c.g, c.b);
}

static void set_colours(void)
{
    plscmap0n(C_SERIES + 2 * MAX_COMPARE);
    plscol0(C_WHITE, 255, 255, 255);
    set_role(C_BLACK, MMD_STYLE_INK);
    set_role(C_DELTA, MMD_STYLE_DELTA);
    set_role(C_BETA, MMD_STYLE_BETA);
    set_role(C_GRID, MMD_STYLE_GRID);
    set_role(C_FRONT, MMD_STYLE_FRONT);
    set_role(C_REAR, MMD_STYLE_REAR);
    set_role(C_NOTE, MMD_STYLE_NOTE);
    set_role(C_AXIS, MMD_STYLE_AXIS);
    set_role(C_WARN, MMD_STYLE_WARN);
    for (int k = 0; k < MAX_COMPARE; k++) {
        struct mmd_style_rgb c = mmd_style_series((size_t)k);
        struct mmd_style_rgb l = mmd_style_light(c, 0.55);
        plscol0(C_SERIES + k, c.r, c.g, c.b);
        plscol0(C_SERIES + MAX_COMPARE + k, l.r, l.g, l.b);
    }
}

static const struct mmd_page page = {PAGE_W, PAGE_H, set_colours};

/* ---- which lines to draw and label ----------------------------------- */

/* Which grid lines of one family (values in rad) are drawn and labelled. */
struct lines {
    size_t n;
    unsigned char *draw, *label;
    double draw_step, label_step; /* deg; 0 when chosen by index */
};

static int on_step(double v_deg, double step)
{
    double q = v_deg / step;
    return fabs(q - round(q)) < 1e-6;
}

static size_t count_on(const double *v, size_t n, double step)
{
    size_t c = 0;
    for (size_t k = 0; k < n; k++)
        c += (size_t)on_step(v[k] * MMD_DEG_PER_RAD, step);
    return c;
}

/* The smallest spacing of neighbouring lines, deg. */
static double spacing(const double *v, size_t n)
{
    double s = INFINITY;
    for (size_t k = 1; k < n; k++)
        s = fmin(s, (v[k] - v[k - 1]) * MMD_DEG_PER_RAD);
    return s;
}

/* The smallest round step (deg), a multiple of `base`, that leaves between
 * 2 and `max` of the lines on it; 0 if none does. */
static double round_step(const double *v, size_t n, double base, size_t max)
{
    static const double nice[] = {0.05, 0.1, 0.2, 0.25, 0.5, 1, 2, 2.5, 4, 5,
                                  10, 20, 25, 50, 100};
    for (size_t k = 0; k < sizeof nice / sizeof nice[0]; k++) {
        size_t c;
        if (nice[k] < base * (1 - 1e-6) || !on_step(nice[k], base))
            continue;
        c = count_on(v, n, nice[k]);
        if (c >= 2 && c <= max)
            return nice[k];
    }
    return 0;
}

/* Draw the lines on a round step with at most max_drawn of them, label
 * those on a coarser round step (MAX_LABELS); a grid off every round
 * value falls back to every k-th line. */
static int pick_lines(struct lines *l, const double *v, size_t n,
                      size_t max_drawn)
{
    l->n = n;
    l->draw = mmd_xcalloc(n ? n : 1, 1);
    l->label = mmd_xcalloc(n ? n : 1, 1);
    if (!l->draw || !l->label)
        return -1;
    l->draw_step = n > 1 ? round_step(v, n, spacing(v, n), max_drawn) : 0;
    l->label_step = l->draw_step > 0 ? round_step(v, n, l->draw_step, MAX_LABELS) : 0;
    size_t kd = (n + max_drawn - 1) / max_drawn, kl = (n + MAX_LABELS - 1) / MAX_LABELS;
    for (size_t k = 0; k < n; k++) {
        double deg = v[k] * MMD_DEG_PER_RAD;
        l->draw[k] = (unsigned char)(l->draw_step > 0 ? on_step(deg, l->draw_step)
                                                       : k % kd == 0);
        l->label[k] = (unsigned char)(l->label_step > 0
                                          ? on_step(deg, l->label_step)
                                          : l->draw[k] && k % kl == 0);
    }
    return 0;
}

static void free_lines(struct lines *l)
{
    free(l->draw);
    free(l->label);
}

/* "2.5" for 2.5, "-4" for -4.0: up to two decimals, no trailing zeros. */
static void fmt_deg(char *buf, size_t len, double deg)
{
    char *p;

    snprintf(buf, len, "%.2f", fabs(deg) < 5e-3 ? 0.0 : deg);
    p = buf + strlen(buf) - 1;
    while (*p == '0')
        *p-- = '\0';
    if (*p == '.')
        *p = '\0';
}

/* ---- the drawing ----------------------------------------------------- */

struct view {
    double x0, x1, y0, y1;
};

static void grow(struct view *v, double x, double y)
{
    if (x < v->x0) v->x0 = x;
    if (x > v->x1) v->x1 = x;
    if (y < v->y0) v->y0 = y;
    if (y > v->y1) v->y1 = y;
}

/* Every usable point, the origin included, with a margin. */
static void full_view(const struct mmd_diagram *const *d, size_t n,
                      struct view *v)
{
    v->x0 = v->x1 = v->y0 = v->y1 = 0;
    for (size_t k = 0; k < n; k++)
        for (size_t m = 0; m < d[k]->n_steer * d[k]->n_beta; m++)
            if (mmd_point_usable(&d[k]->pt[m]))
                grow(v, d[k]->pt[m].ay_g, d[k]->pt[m].cn);
    double mx = 0.04 * (v->x1 - v->x0), my = 0.04 * (v->y1 - v->y0);
    if (mx == 0)
        mx = 0.1;
    if (my == 0)
        my = 0.01;
    v->x0 -= mx;
    v->x1 += mx;
    v->y0 -= my;
    v->y1 += my;
}

/* Point k along delta-line idx (delta_line) or beta-line idx. */
static const struct mmd_point *line_pt(const struct mmd_diagram *d,
                                       int delta_line, size_t idx, size_t k)
{
    return delta_line ? mmd_diagram_at(d, idx, k) : mmd_diagram_at(d, k, idx);
}

/* One polyline through the usable points of a line, broken at failures:
 * along beta (a delta-line, fixed i) or along delta (a beta-line). */
static void draw_line(const struct mmd_diagram *d, int delta_line, size_t idx,
                      double *x, double *y)
{
    size_t n = delta_line ? d->n_beta : d->n_steer, m = 0;

    for (size_t k = 0; k <= n; k++) {
        const struct mmd_point *p = k < n ? line_pt(d, delta_line, idx, k) : NULL;
        if (p && mmd_point_usable(p)) {
            x[m] = p->ay_g;
            y[m++] = p->cn;
            continue;
        }
        if (m > 1)
            plline((PLINT)m, x, y);
        m = 0;
    }
}

/* One end of a line: its last usable point going one way, and the unit
 * direction (in frame fractions) from the frame's centre to it, which
 * points away from the diagram. */
struct end {
    int ok;
    double x, y, ux, uy;
};

/* Work arrays, allocated once per picture so that drawing cannot fail:
 * x, y for polylines (n each), ends for the line ends of one family
 * (2 n), placed for label anchors of both families (4 n). */
struct scratch {
    double *x, *y, *placed;
    struct end *ends;
};

/* e[0] at the line's start (lowest beta or delta), e[1] at its end. */
static void line_ends(const struct mmd_diagram *d, int delta_line, size_t idx,
                      const struct view *v, struct end e[2])
{
    size_t n = delta_line ? d->n_beta : d->n_steer;

    for (int s = 0; s < 2; s++) {
        const struct mmd_point *p = NULL;
        e[s].ok = 0;
        for (size_t m = 0; m < n && !p; m++) {
            const struct mmd_point *t = line_pt(d, delta_line, idx, s ? n - 1 - m : m);
            if (mmd_point_usable(t))
                p = t;
        }
        if (!p)
            continue;
        double dx = (p->ay_g - 0.5 * (v->x0 + v->x1)) / (v->x1 - v->x0);
        double dy = (p->cn - 0.5 * (v->y0 + v->y1)) / (v->y1 - v->y0);
        double len = hypot(dx, dy);
        e[s] = (struct end){1, p->ay_g, p->cn, len > 0 ? dx / len : 0,
                            len > 0 ? dy / len : 1};
    }
}

/* Label the lines marked in l at one of their ends each: the end farther
 * from the same end of the other labelled lines, since lines bunch at the
 * end where an axle saturates; the text sits outward from the diagram.
 * placed[] holds the *np anchors (x, y pairs) of labels already drawn; a
 * label too close to one is left out. */
static void label_lines(const struct mmd_diagram *d, const struct lines *l,
                        int delta_line, const struct view *v, struct end *e,
                        double *placed, size_t *np)
{
    double w = v->x1 - v->x0, h = v->y1 - v->y0;
    char txt[48], num[24];

    for (size_t k = 0; k < l->n; k++)
        if (l->label[k])
            line_ends(d, delta_line, k, v, e + 2 * k);
    for (size_t k = 0; k < l->n; k++) {
        double sep[2] = {INFINITY, INFINITY};
        if (!l->label[k] || !e[2 * k].ok)
            continue;
        for (size_t o = 0; o < l->n; o++)
            for (int s = 0; s < 2 && o != k && l->label[o] && e[2 * o].ok; s++)
                sep[s] = fmin(sep[s],
                              hypot((e[2 * k + (size_t)s].x - e[2 * o + (size_t)s].x) / w,
                                    (e[2 * k + (size_t)s].y - e[2 * o + (size_t)s].y) / h));
        const struct end *t = &e[2 * k + (sep[1] >= sep[0])];
        double px = t->x + 0.025 * t->ux * w;
        double py = t->y + 0.025 * t->uy * h - (t->uy < -0.35 ? 0.012 * h : 0);
        double just = t->ux > 0.35 ? 0.0 : t->ux < -0.35 ? 1.0 : 0.5;
        px = fmin(fmax(px, v->x0 + 0.01 * w), v->x1 - 0.01 * w);
        py = fmin(fmax(py, v->y0 + 0.02 * h), v->y1 - 0.03 * h);
        if (px > v->x1 - 0.06 * w)
            just = 1.0;
        else if (px < v->x0 + 0.06 * w)
            just = 0.0;
        /* Where lines bunch, one label stands for its neighbours. */
        int crowded = 0;
        for (size_t q = 0; q < *np && !crowded; q++)
            crowded = fabs(px - placed[2 * q]) < 0.05 * w &&
                      fabs(py - placed[2 * q + 1]) < 0.025 * h;
        if (crowded)
            continue;
        placed[2 * *np] = px;
        placed[2 * (*np)++ + 1] = py;
        fmt_deg(num, sizeof num, (delta_line ? d->steer[k] : d->beta[k]) * MMD_DEG_PER_RAD);
        snprintf(txt, sizeof txt, "%s%s°", delta_line ? "δ " : "β ", num);
        plptex(px, py, 1.0, 0.0, just, txt);
    }
}

struct style {
    int col_delta, col_beta, col_label_delta, col_label_beta;
    double width;
    int labels;
};

static void draw_grid(const struct mmd_diagram *d, const struct lines *ld,
                      const struct lines *lb, const struct style *st,
                      const struct scratch *sc, const struct view *v)
{
    plwidth(st->width);
    plcol0(st->col_beta);
    for (size_t j = 0; j < d->n_beta; j++)
        if (lb->draw[j])
            draw_line(d, 0, j, sc->x, sc->y);
    plcol0(st->col_delta);
    for (size_t i = 0; i < d->n_steer; i++)
        if (ld->draw[i])
            draw_line(d, 1, i, sc->x, sc->y);
    if (!st->labels)
        return;
    size_t np = 0;
    plschr(0, 0.62);
    /* delta-lines first: where labels collide theirs are kept. */
    plcol0(st->col_label_delta);
    label_lines(d, ld, 1, v, sc->ends, sc->placed, &np);
    plcol0(st->col_label_beta);
    label_lines(d, lb, 0, v, sc->ends, sc->placed, &np);
    plschr(0, 1.0);
}

/* The trim line lies on CN = 0; drawn through the curve's points, broken
 * where the curve crossed failed points. */
static void draw_trim(const struct mmd_analysis *a, int col, double width,
                      double *x, double *y)
{
    size_t m = 0;

    plcol0(col);
    plwidth(width);
    for (size_t k = 0; k <= a->n_curve; k++) {
        const struct mmd_trim_point *t = k < a->n_curve ? &a->trim[a->curve[k]] : NULL;
        if (!t || t->after_gap) {
            if (m > 1)
                plline((PLINT)m, x, y);
            m = 0;
        }
        if (t) {
            x[m] = t->ay_g;
            y[m++] = 0;
        }
    }
}

/* One side of one boundary: a dashed line joining neighbouring lines that
 * both reached it, and a marker on every reached line (on every k-th when
 * there are more than MAX_DRAWN lines, so the markers stay apart). */
static void draw_bound(const struct mmd_bound_line *l, size_t n, int side,
                       const char *glyph, double *x, double *y)
{
    size_t m = 0, stride = (n + MAX_DRAWN - 1) / MAX_DRAWN;

    pllsty(2);
    for (size_t k = 0; k <= n; k++) {
        const struct mmd_bound *b = k < n ? &l[k].side[side] : NULL;
        if (b && b->reached) {
            x[m] = b->ay_g;
            y[m++] = b->cn;
            continue;
        }
        if (m > 1)
            plline((PLINT)m, x, y);
        m = 0;
    }
    pllsty(1);
    for (size_t k = 0; k < n; k += stride) {
        const struct mmd_bound *b = &l[k].side[side];
        if (b->reached)
            plstring(1, &b->ay_g, &b->cn, glyph);
    }
}

static void draw_bounds(const struct mmd_analysis *a, int col_front,
                        int col_rear, double *x, double *y)
{
    plwidth(1.5);
    plschr(0, 0.45);
    plcol0(col_front);
    for (int s = 0; s < 2; s++)
        draw_bound(a->front, a->n_front, s, "▲", x, y);
    plcol0(col_rear);
    for (int s = 0; s < 2; s++)
        draw_bound(a->rear, a->n_rear, s, "■", x, y);
    plschr(0, 1.0);
}

/* Axes, grid, title and up to two note lines (note2 may be ""). */
static void frame(const struct view *v, const char *title, const char *note,
                  const char *note2)
{
    plvpor(0.085, 0.975, 0.14, 0.875);
    plwind(v->x0, v->x1, v->y0, v->y1);
    plcol0(C_GRID);
    plwidth(0.8);
    plbox("g", 0, 0, "g", 0, 0);
    plcol0(C_AXIS);
    plwidth(1.2);
    plbox("a", 0, 0, "a", 0, 0);
    plcol0(C_BLACK);
    plwidth(1.0);
    plschr(0, 0.9);
    plbox("bcfnst", 0, 0, "bcfnstv", 0, 0);
    plschr(0, 1.0);
    plmtex("b", 2.6, 0.5, 0.5, MMD_WORD_AY);
    plmtex("l", 4.2, 0.5, 0.5, MMD_WORD_CN);
    plschr(0, 1.15);
    plmtex("t", 3.3, 0.5, 0.5, title);
    plschr(0, 0.75);
    plcol0(C_NOTE);
    plmtex("t", 2.0, 0.5, 0.5, note);
    plcol0(C_WARN);
    plmtex("t", 0.8, 0.5, 0.5, note2);
    plcol0(C_BLACK);
    plschr(0, 1.0);
}

/* A legend strip under the frame: n entries side by side, each a line
 * sample (style lsty, width lw) with an optional glyph, then its text.
 * PLplot cannot measure text, so widths are estimated from the character
 * count (DejaVu Sans averages about 0.6 of the character height) and the
 * text shrinks until the strip holds every entry. */
static void legend(int n, const char *const *text, const int *col,
                   const int *lsty, const double *lw, const char *const *glyph)
{
    PLFLT sx0, sx1, sy0, sy1, vx0, vx1, vy0, vy1, def, ht;
    double chars[MAX_COMPARE], total = 0, scale = 0.75, strip, sample = 12, gap;

    plvpor(0.085, 0.975, 0.015, 0.055);
    plwind(0, 1, 0, 1);
    plgspa(&sx0, &sx1, &sy0, &sy1);
    plgvpd(&vx0, &vx1, &vy0, &vy1);
    strip = (vx1 - vx0) * (sx1 - sx0); /* mm */
    for (int k = 0; k < n; k++) {
        chars[k] = 0;
        for (const char *c = text[k]; *c; c++)
            chars[k] += ((unsigned char)*c & 0xC0) != 0x80;
        total += chars[k];
    }
    for (;; scale *= 0.9) {
        plschr(0, scale);
        plgchr(&def, &ht);
        gap = 2.5 * ht;
        if (n * (sample + gap) + 0.6 * ht * total <= strip || scale < 0.3)
            break;
    }
    /* Spread what is left over evenly between the entries. */
    double spare = (strip - n * (sample + gap) - 0.6 * ht * total) / n, x0 = 0;
    for (int k = 0; k < n; k++) {
        double x[2] = {x0, x0 + sample / strip}, y[2] = {0.5, 0.5};
        double xm = 0.5 * (x[0] + x[1]);
        plcol0(col[k]);
        plwidth(lw[k]);
        pllsty(lsty[k]);
        plline(2, x, y);
        pllsty(1);
        if (glyph[k][0]) {
            plschr(0, 0.5);
            plstring(1, &xm, &y[0], glyph[k]);
            plschr(0, scale);
        }
        plcol0(C_BLACK);
        plptex(x[1] + 0.4 * gap / strip, 0.5, 1.0, 0.0, 0.0, text[k]);
        x0 += (sample + gap + 0.6 * ht * chars[k] + (spare > 0 ? spare : 0)) / strip;
    }
    plschr(0, 1.0);
    plwidth(1.0);
}

/* Text at every size the pictures use, with the characters they use:
 * shaping and glyph outlines are cached per font size. */
static void warm_text(const void *ctx)
{
    static const double size[] = {0.45, 0.5, 0.62, 0.75, 0.9, 1.0, 1.15, 1.4};
    (void)ctx;
    plvpor(0.0, 1.0, 0.0, 1.0);
    plwind(0, 1, 0, 1);
    for (size_t k = 0; k < sizeof size / sizeof size[0]; k++) {
        plschr(0, size[k]);
        plptex(0.5, 0.1 * (double)k + 0.05, 1.0, 0.0, 0.5,
               "0123456789.,;:-+=%()[]° δβ▲■○— ABCDEFGHIJKLMNOPQRSTUVWXYZ "
               "abcdefghijklmnopqrstuvwxyz");
    }
}

void mmd_plot_warm_up(void)
{
    mmd_page_warm_up(&page, warm_text, NULL);
}

/* ---- one diagram ------------------------------------------------------ */

struct single {
    const struct mmd_diagram *d;
    const struct mmd_analysis *a;
    struct lines ld, lb;
    struct scratch sc;
};

static void render_single(const void *ctx)
{
    const struct single *s = ctx;
    const struct mmd_diagram *d = s->d;
    struct view v;
    char title[512], note[512], dl[32], bl[32], ds[24], bs[24], fails[128] = "";
    struct style st = {C_DELTA, C_BETA, C_DELTA, C_BETA, 1.0, 1};
    size_t nf = s->a->n_points - s->a->n_converged;

    full_view(&d, 1, &v);
    snprintf(title, sizeof title, "MMD — %s, model %s, %.0f km/h (%s)",
             d->vehicle, d->model, d->speed * MMD_KPH_PER_MPS, d->method);
    fmt_deg(ds, sizeof ds, s->ld.draw_step);
    fmt_deg(bs, sizeof bs, s->lb.draw_step);
    snprintf(dl, sizeof dl, "every %s°", ds);
    snprintf(bl, sizeof bl, "every %s°", bs);
    if (nf)
        snprintf(fails, sizeof fails, "%zu of %zu points did not converge "
                 "and are left out", nf, d->n_steer * d->n_beta);
    snprintf(note, sizeof note, "δ-lines: constant road-wheel steer (steering "
             "ratio %.3g) %s; β-lines: constant sideslip %s", d->k.steering_ratio,
             s->ld.draw_step > 0 ? dl : "(a selection)",
             s->lb.draw_step > 0 ? bl : "(a selection)");
    frame(&v, title, note, fails);
    draw_grid(d, &s->ld, &s->lb, &st, &s->sc, &v);
    draw_bounds(s->a, C_FRONT, C_REAR, s->sc.x, s->sc.y);
    draw_trim(s->a, C_BLACK, 3.5, s->sc.x, s->sc.y);

    const char *text[] = {"δ-lines", "β-lines", "trim line (CN = 0)",
                          "front axle saturation", "rear axle saturation"};
    const int col[] = {C_DELTA, C_BETA, C_BLACK, C_FRONT, C_REAR};
    const int lsty[] = {1, 1, 1, 2, 2};
    const double lw[] = {1.0, 1.0, 3.5, 1.5, 1.5};
    const char *glyph[] = {"", "", "", "▲", "■"};
    legend(5, text, col, lsty, lw, glyph);
}

static int alloc_scratch(struct scratch *sc, size_t n)
{
    sc->x = mmd_xmalloc(n * sizeof *sc->x);
    sc->y = mmd_xmalloc(n * sizeof *sc->y);
    sc->placed = mmd_xmalloc(4 * n * sizeof *sc->placed);
    sc->ends = mmd_xmalloc(2 * n * sizeof *sc->ends);
    return sc->x && sc->y && sc->placed && sc->ends ? 0 : -1;
}

static void free_scratch(struct scratch *sc)
{
    free(sc->x);
    free(sc->y);
    free(sc->placed);
    free(sc->ends);
}

/* Room for the longest polyline, and the most lines of one family, of any
 * of the diagrams. */
static size_t longest(const struct mmd_diagram *const *d,
                      const struct mmd_analysis *const *a, size_t n)
{
    size_t m = 1;
    for (size_t k = 0; k < n; k++) {
        size_t c[4] = {d[k]->n_steer, d[k]->n_beta, a[k]->n_curve + 1,
                       a[k]->n_front > a[k]->n_rear ? a[k]->n_front : a[k]->n_rear};
        for (int q = 0; q < 4; q++)
            if (c[q] > m)
                m = c[q];
    }
    return m;
}

int mmd_plot_diagram(const struct mmd_diagram *d, const struct mmd_analysis *a,
                     const char *stem, char *err, size_t errlen)
{
    struct single s = {.d = d, .a = a};
    int rc = -1;

    if (pick_lines(&s.ld, d->steer, d->n_steer, MAX_DRAWN) < 0 ||
        pick_lines(&s.lb, d->beta, d->n_beta, MAX_DRAWN) < 0 ||
        alloc_scratch(&s.sc, longest(&d, &a, 1)) < 0)
        mmd_nomem_printf(err, errlen, "out of memory for the plot");
    else
        rc = mmd_page_emit(stem, &page, render_single, &s, err, errlen);
    free_lines(&s.ld);
    free_lines(&s.lb);
    free_scratch(&s.sc);
    return rc;
}

/* ---- several diagrams ------------------------------------------------- */

struct multi {
    size_t n;
    const struct mmd_diagram *const *d;
    const struct mmd_analysis *const *a;
    const char *const *labels;
    struct lines ld[MAX_COMPARE], lb[MAX_COMPARE];
    struct view full, zoom;
    int zoomed;
    struct scratch sc;
};

/* The region of the largest AY: every diagram's outermost point and the
 * end of its trim line, framed at no less than a fifth of the full view. */
static void zoom_view(struct multi *m)
{
    struct view b = {INFINITY, -INFINITY, INFINITY, -INFINITY};

    for (size_t k = 0; k < m->n; k++) {
        const struct mmd_metrics *p = &m->a[k]->side[MMD_SIDE_POS];
        if (isfinite(p->max_ay_g))
            grow(&b, p->max_ay_g, p->cn_at_max_ay);
        if (isfinite(p->max_ay_trim_g))
            grow(&b, p->max_ay_trim_g, 0);
    }
    if (!(b.x0 <= b.x1)) {
        m->zoom = m->full;
        return;
    }
    double w = fmax(1.6 * (b.x1 - b.x0), 0.2 * (m->full.x1 - m->full.x0));
    double h = fmax(1.6 * (b.y1 - b.y0), 0.2 * (m->full.y1 - m->full.y0));
    /* Nothing lies beyond the largest AY: keep just a margin there. */
    double x1 = b.x1 + 0.08 * w, cy = 0.5 * (b.y0 + b.y1);
    m->zoom = (struct view){x1 - w, x1, cy - 0.5 * h, cy + 0.5 * h};
}

static void render_multi(const void *ctx)
{
    const struct multi *m = ctx;
    const struct view *v = m->zoomed ? &m->zoom : &m->full;
    char title[512], note[256], fails[1024] = "";
    const char *text[MAX_COMPARE], *glyph[MAX_COMPARE];
    int col[MAX_COMPARE], lsty[MAX_COMPARE];
    double lw[MAX_COMPARE];
    size_t len = 0;

    int same = 1;
    for (size_t k = 1; k < m->n; k++)
        same &= fabs(m->d[k]->speed - m->d[0]->speed) <= 1e-3 * m->d[0]->speed;
    if (same)
        snprintf(title, sizeof title, "MMD comparison at %.0f km/h%s",
                 m->d[0]->speed * MMD_KPH_PER_MPS, m->zoomed ? " — maximum-AY region" : "");
    else
        snprintf(title, sizeof title, "MMD comparison, different speeds%s",
                 m->zoomed ? " — maximum-AY region" : "");
    snprintf(note, sizeof note, "δ-lines dark, β-lines light, trim line thick; "
             "▲ front, ■ rear axle saturation");
    for (size_t k = 0; k < m->n; k++) {
        size_t nf = m->a[k]->n_points - m->a[k]->n_converged;
        if (nf && len < sizeof fails)
            len += (size_t)snprintf(fails + len, sizeof fails - len,
                                    "%s%s: %zu points did not converge",
                                    len ? "; " : "", m->labels[k], nf);
    }
    frame(v, title, note, fails);
    for (size_t k = 0; k < m->n; k++) {
        int strong = C_SERIES + (int)k, light = C_SERIES + MAX_COMPARE + (int)k;
        struct style st = {strong, light, strong, light, m->zoomed ? 1.4 : 1.0, 0};
        draw_grid(m->d[k], &m->ld[k], &m->lb[k], &st, &m->sc, v);
    }
    for (size_t k = 0; k < m->n; k++) {
        int strong = C_SERIES + (int)k;
        draw_bounds(m->a[k], strong, strong, m->sc.x, m->sc.y);
        /* Trim lines share CN = 0: the later ones thinner, on top. */
        draw_trim(m->a[k], strong, 3.0 + 2.5 * (double)(m->n - 1 - k), m->sc.x,
                  m->sc.y);
        text[k] = m->labels[k];
        col[k] = strong;
        lsty[k] = 1;
        lw[k] = 3.0;
        glyph[k] = "";
    }
    if (m->zoomed) {
        /* The outermost points, ringed. */
        plschr(0, 1.4);
        for (size_t k = 0; k < m->n; k++) {
            const struct mmd_metrics *p = &m->a[k]->side[MMD_SIDE_POS];
            double x = p->max_ay_g, y = p->cn_at_max_ay;
            if (!isfinite(x))
                continue;
            plcol0(C_SERIES + (int)k);
            plstring(1, &x, &y, "○");
        }
        plschr(0, 1.0);
    }
    legend((int)m->n, text, col, lsty, lw, glyph);
}

int mmd_plot_compare(size_t n, const struct mmd_diagram *const *d,
                     const struct mmd_analysis *const *a,
                     const char *const *labels, const char *stem,
                     const char *zoom_stem, char *err, size_t errlen)
{
    struct multi m = {.n = n, .d = d, .a = a, .labels = labels};
    int rc = -1;

    if (n < 1 || n > MAX_COMPARE) {
        snprintf(err, errlen, "can compare 1 to %d diagrams, not %zu",
                 MAX_COMPARE, n);
        return -1;
    }
    for (size_t k = 0; k < n; k++)
        if (pick_lines(&m.ld[k], d[k]->steer, d[k]->n_steer, MAX_DRAWN_COMPARE) < 0 ||
            pick_lines(&m.lb[k], d[k]->beta, d[k]->n_beta, MAX_DRAWN_COMPARE) < 0)
            goto oom;
    if (alloc_scratch(&m.sc, longest(d, a, n)) < 0)
        goto oom;
    full_view(d, n, &m.full);
    zoom_view(&m);
    rc = mmd_page_emit(stem, &page, render_multi, &m, err, errlen);
    if (rc == 0) {
        m.zoomed = 1;
        rc = mmd_page_emit(zoom_stem, &page, render_multi, &m, err, errlen);
    }
    goto done;
oom:
    mmd_nomem_printf(err, errlen, "out of memory for the plot");
done:
    for (size_t k = 0; k < n; k++) {
        free_lines(&m.ld[k]);
        free_lines(&m.lb[k]);
    }
    free_scratch(&m.sc);
    return rc;
}
