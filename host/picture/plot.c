/*
 * plot.c -- MMD pictures with PLplot (see plot.h), drawn through canvas.h
 * in the style module's colours and words; plot_out.c takes them to their
 * files.
 *
 * Every label is placed where its measured box is free (place.h): tip
 * labels try both ends of their line at growing distances and are left
 * out when no spot is free; saturation markers are thinned to one per
 * marker width; boundaries are drawn inside the frame and end in an
 * arrowhead where they run on beyond it.
 */
#include "picture/plot.h"
#include "base/log.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <plplot.h>

#include "picture/canvas.h"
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

static const struct mmd_page page = {PAGE_W, PAGE_H, NULL};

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
 * (2 n), kept for the positions of the markers of one family (4 n). */
struct scratch {
    double *x, *y, *kept;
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

/* The plot area of the axes, as a box labels must stay inside. */
static struct mmd_place_box area_box(const struct mmd_canvas_axes *ax)
{
    return (struct mmd_place_box){ax->px0 + 2, ax->py0 + 2, ax->px1 - 2,
                                  ax->py1 - 2, MMD_PLACE_TEXT};
}

/* Label the lines marked in l at one of their ends: first the end farther
 * from the same end of the other labelled lines (lines bunch where an axle
 * saturates), then the other, each at growing distances outward from the
 * diagram, the first spot whose box is free (place.h); a label with no
 * free spot is left out. */
static void label_lines(const struct mmd_diagram *d, const struct lines *l,
                        int delta_line, int handwheel, const struct view *v,
                        const struct mmd_canvas_axes *ax, struct end *e)
{
    static const double dist[] = {7, 14, 24, 36, 50};
    double w = v->x1 - v->x0, h = v->y1 - v->y0;
    struct mmd_place_box within = area_box(ax);
    char txt[48], num[24];

    for (size_t k = 0; k < l->n; k++)
        if (l->label[k])
            line_ends(d, delta_line, k, v, e + 2 * k);
    for (size_t k = 0; k < l->n; k++) {
        double sep[2] = {INFINITY, INFINITY};
        int done = 0;
        if (!l->label[k] || !e[2 * k].ok)
            continue;
        for (size_t o = 0; o < l->n; o++)
            for (int s = 0; s < 2 && o != k && l->label[o] && e[2 * o].ok; s++)
                sep[s] = fmin(sep[s],
                              hypot((e[2 * k + (size_t)s].x - e[2 * o + (size_t)s].x) / w,
                                    (e[2 * k + (size_t)s].y - e[2 * o + (size_t)s].y) / h));
        double ratio = delta_line && handwheel ? d->k.steering_ratio : 1.0;
        fmt_deg(num, sizeof num,
                (delta_line ? d->steer[k] : d->beta[k]) * ratio * MMD_DEG_PER_RAD);
        snprintf(txt, sizeof txt, "%s%s°",
                 !delta_line ? "β " : handwheel ? "SW " : "δ ", num);
        int first = sep[1] >= sep[0];
        for (int pass = 0; pass < 2 && !done; pass++) {
            const struct end *t = &e[2 * k + (size_t)(pass ? !first : first)];
            double px, py, ux = t->ux * (ax->px1 - ax->px0),
                           uy = -t->uy * (ax->py1 - ax->py0), len = hypot(ux, uy);
            mmd_canvas_to_page(t->x, t->y, &px, &py);
            ux = len > 0 ? ux / len : 0;
            uy = len > 0 ? uy / len : -1;
            double just = ux > 0.35 ? 0.0 : ux < -0.35 ? 1.0 : 0.5;
            for (size_t q = 0; q < sizeof dist / sizeof dist[0] && !done; q++)
                done = mmd_canvas_text_try(px + dist[q] * ux, py + dist[q] * uy,
                                           just, 0.62, txt, &within);
        }
    }
}

struct style {
    struct mmd_style_rgb delta, beta;
    double width;
    int labels;
    int handwheel; /* delta-line labels in steering-wheel degrees */
};

static void draw_grid(const struct mmd_diagram *d, const struct lines *ld,
                      const struct lines *lb, const struct style *st,
                      const struct scratch *sc, const struct view *v)
{
    /* PLplot dashes in software (a path per dash): the families differ
     * in colour and weight instead, which grey-scale keeps. */
    plwidth(0.7 * st->width);
    mmd_canvas_pen(st->beta);
    for (size_t j = 0; j < d->n_beta; j++)
        if (lb->draw[j])
            draw_line(d, 0, j, sc->x, sc->y);
    plwidth(1.2 * st->width);
    mmd_canvas_pen(st->delta);
    for (size_t i = 0; i < d->n_steer; i++)
        if (ld->draw[i])
            draw_line(d, 1, i, sc->x, sc->y);
    (void)v;
}

/* The tip labels, after every mark is down: delta-lines first, so that
 * where labels compete theirs are kept. */
static void draw_labels(const struct mmd_diagram *d, const struct lines *ld,
                        const struct lines *lb, const struct style *st,
                        const struct scratch *sc, const struct view *v,
                        const struct mmd_canvas_axes *ax)
{
    mmd_canvas_pen(st->delta);
    label_lines(d, ld, 1, st->handwheel, v, ax, sc->ends);
    mmd_canvas_pen(st->beta);
    label_lines(d, lb, 0, 0, v, ax, sc->ends);
}

/* The trim line lies on CN = 0; drawn through the curve's points, broken
 * where the curve crossed failed points. */
static void draw_trim(const struct mmd_analysis *a, struct mmd_style_rgb c,
                      double width, double dy, double *x, double *y)
{
    size_t m = 0;

    mmd_canvas_pen(c);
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
            y[m++] = dy;
        }
    }
    plwidth(1.0);
}

static int in_view(const struct view *v, double x, double y)
{
    return x >= v->x0 && x <= v->x1 && y >= v->y0 && y <= v->y1;
}

/* Markers of one family at least this far apart, pixels. */
#define MARK_SEP 10.0

/* One side of one boundary: a line joining neighbouring lines that both
 * reached it (PLplot clips it to the frame), an arrowhead where it runs
 * on beyond the frame, and a marker on the reached lines inside the
 * frame, thinned so that no two of one family (kept[], *nk pairs) lie
 * closer than MARK_SEP. */
static void draw_bound(const struct mmd_bound_line *l, size_t n, int side,
                       const char *glyph, int lsty, const struct view *v,
                       const struct scratch *sc, size_t *nk)
{
    size_t m = 0;
    double *x = sc->x, *y = sc->y;

    pllsty(lsty);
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
    for (size_t k = 0; k + 1 < n; k++) {
        const struct mmd_bound *a = &l[k].side[side], *b = &l[k + 1].side[side];
        if (!a->reached || !b->reached)
            continue;
        int ia = in_view(v, a->ay_g, a->cn), ib = in_view(v, b->ay_g, b->cn);
        if (ia == ib)
            continue;
        const struct mmd_bound *in = ia ? a : b, *out = ia ? b : a;
        double px, py, qx, qy;
        mmd_canvas_to_page(in->ay_g, in->cn, &px, &py);
        mmd_canvas_to_page(out->ay_g, out->cn, &qx, &qy);
        mmd_canvas_arrowhead(px, py, qx - px, qy - py, 10);
    }
    for (size_t k = 0; k < n; k++) {
        const struct mmd_bound *b = &l[k].side[side];
        double px, py;
        int near = 0;
        if (!b->reached || !in_view(v, b->ay_g, b->cn))
            continue;
        mmd_canvas_to_page(b->ay_g, b->cn, &px, &py);
        for (size_t q = 0; q < *nk && !near; q++)
            near = hypot(px - sc->kept[2 * q], py - sc->kept[2 * q + 1]) < MARK_SEP;
        if (near)
            continue;
        sc->kept[2 * *nk] = px;
        sc->kept[2 * (*nk)++ + 1] = py;
        mmd_canvas_mark(b->ay_g, b->cn, glyph, 0.45);
    }
}

#define LSTY_FRONT 3
#define LSTY_REAR 4

static void draw_bounds(const struct mmd_analysis *a, struct mmd_style_rgb front,
                        struct mmd_style_rgb rear, const struct view *v,
                        const struct scratch *sc)
{
    size_t nk = 0;

    plwidth(1.5);
    mmd_canvas_pen(front);
    for (int s = 0; s < 2; s++)
        draw_bound(a->front, a->n_front, s, "▲", LSTY_FRONT, v, sc, &nk);
    nk = 0;
    mmd_canvas_pen(rear);
    for (int s = 0; s < 2; s++)
        draw_bound(a->rear, a->n_rear, s, "■", LSTY_REAR, v, sc, &nk);
    plwidth(1.0);
}

/* Whether any line reached a side of this boundary. */
static int any_reached(const struct mmd_bound_line *l, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (l[k].side[0].reached || l[k].side[1].reached)
            return 1;
    return 0;
}

/* Whether a boundary runs on beyond the view (an arrowhead is drawn). */
static int leaves_view(const struct mmd_analysis *a, const struct view *v)
{
    for (int s = 0; s < 2; s++) {
        for (size_t k = 0; k < a->n_front; k++)
            if (a->front[k].side[s].reached &&
                !in_view(v, a->front[k].side[s].ay_g, a->front[k].side[s].cn))
                return 1;
        for (size_t k = 0; k < a->n_rear; k++)
            if (a->rear[k].side[s].reached &&
                !in_view(v, a->rear[k].side[s].ay_g, a->rear[k].side[s].cn))
                return 1;
    }
    return 0;
}

/* The page: title and note lines at the top, the legend at the bottom,
 * the axes between them (left room for the tick labels as measured). */
static void layout(const struct view *v, const char *title, const char *note,
                   const char *note2, size_t nk,
                   const struct mmd_canvas_key *keys, struct mmd_canvas_axes *ax)
{
    const double W = PAGE_W, H = PAGE_H;
    double y;

    mmd_canvas_role(MMD_STYLE_INK);
    y = mmd_canvas_line(10, 0.5 * W, 0.5, 1.15, 10, W - 10, title);
    mmd_canvas_role(MMD_STYLE_NOTE);
    y = mmd_canvas_line(y + 4, 0.5 * W, 0.5, 0.75, 10, W - 10, note);
    if (note2[0]) {
        mmd_canvas_role(MMD_STYLE_WARN);
        y = mmd_canvas_line(y + 3, 0.5 * W, 0.5, 0.75, 10, W - 10, note2);
    }
    double ly = mmd_canvas_legend(nk, keys, 20, W - 20, H - 10, 0.72, 0);
    *ax = (struct mmd_canvas_axes){0, y + 14, W - 28, 0, v->x0, v->x1,
                                   v->y0, v->y1, 1, 0.9};
    ax->py1 = ly - 14 - (8 + 1.4 * mmd_canvas_char_px(0.9) + 6 +
                         1.8 * mmd_canvas_char_px(0.99));
    ax->px0 = 10 + mmd_canvas_left_room(ax);
    mmd_canvas_axes(ax, MMD_WORD_AY, MMD_WORD_CN);
    mmd_canvas_legend(nk, keys, 20, W - 20, H - 10, 0.72, 1);
    mmd_canvas_area(ax);
}

/* Text at every size the pictures use, with the characters they use:
 * shaping and glyph outlines are cached per font size. */
static void warm_text(const void *ctx)
{
    static const double size[] = {0.45, 0.5, 0.62, 0.72, 0.75, 0.9, 0.99, 1.0, 1.15, 1.4};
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
    int handwheel;
    struct lines ld, lb;
    struct scratch sc;
};

static void render_single(const void *ctx)
{
    const struct single *s = ctx;
    const struct mmd_diagram *d = s->d;
    struct view v;
    struct mmd_canvas_axes ax;
    char title[512], note[512], dl[32], bl[32], ds[24], bs[24], fails[128] = "";
    struct style st = {mmd_style_colour(MMD_STYLE_DELTA),
                       mmd_style_colour(MMD_STYLE_BETA), 1.0, 1, s->handwheel};
    size_t nf = s->a->n_points - s->a->n_converged;

    full_view(&d, 1, &v);
    snprintf(title, sizeof title, "MMD of %s at %.0f km/h (%s) — %s", d->model,
             d->speed * MMD_KPH_PER_MPS, d->method, d->vehicle);
    fmt_deg(ds, sizeof ds, s->ld.draw_step);
    fmt_deg(bs, sizeof bs, s->lb.draw_step);
    snprintf(dl, sizeof dl, "every %s°", ds);
    snprintf(bl, sizeof bl, "every %s°", bs);
    if (nf)
        snprintf(fails, sizeof fails, "%zu of %zu points did not converge "
                 "and are left out", nf, d->n_steer * d->n_beta);
    snprintf(note, sizeof note, "δ-lines: constant road-wheel steer (steering "
             "ratio %.3g) %s%s; β-lines: constant sideslip %s", d->k.steering_ratio,
             s->ld.draw_step > 0 ? dl : "(a selection)",
             s->handwheel ? ", labelled SW: steering-wheel angle" : "",
             s->lb.draw_step > 0 ? bl : "(a selection)");
    /* The legend names what the picture shows, and only that. */
    struct mmd_canvas_key keys[6];
    size_t nk = 0;
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_DELTA_LINES, st.delta, 1, 1.2, ""};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_BETA_LINES, st.beta, 1, 0.7, ""};
    if (s->a->n_curve > 1)
        keys[nk++] = (struct mmd_canvas_key){MMD_WORD_TRIM,
                                             mmd_style_colour(MMD_STYLE_TRIM), 1, 3.5, ""};
    if (any_reached(s->a->front, s->a->n_front))
        keys[nk++] = (struct mmd_canvas_key){MMD_WORD_FRONT, mmd_style_colour(MMD_STYLE_FRONT),
                                             LSTY_FRONT, 1.5, "▲"};
    if (any_reached(s->a->rear, s->a->n_rear))
        keys[nk++] = (struct mmd_canvas_key){MMD_WORD_REAR, mmd_style_colour(MMD_STYLE_REAR),
                                             LSTY_REAR, 1.5, "■"};
    if (leaves_view(s->a, &v))
        keys[nk++] = (struct mmd_canvas_key){"boundary runs on beyond the frame",
                                             mmd_style_colour(MMD_STYLE_INK), 1, 1.0, "", 1};
    layout(&v, title, note, fails, nk, keys, &ax);
    draw_grid(d, &s->ld, &s->lb, &st, &s->sc, &v);
    draw_bounds(s->a, mmd_style_colour(MMD_STYLE_FRONT),
                mmd_style_colour(MMD_STYLE_REAR), &v, &s->sc);
    draw_trim(s->a, mmd_style_colour(MMD_STYLE_TRIM), 3.5, 0, s->sc.x, s->sc.y);
    draw_labels(d, &s->ld, &s->lb, &st, &s->sc, &v, &ax);
}

static int alloc_scratch(struct scratch *sc, size_t n)
{
    sc->x = mmd_xmalloc(n * sizeof *sc->x);
    sc->y = mmd_xmalloc(n * sizeof *sc->y);
    sc->kept = mmd_xmalloc(4 * n * sizeof *sc->kept);
    sc->ends = mmd_xmalloc(2 * n * sizeof *sc->ends);
    return sc->x && sc->y && sc->kept && sc->ends ? 0 : -1;
}

static void free_scratch(struct scratch *sc)
{
    free(sc->x);
    free(sc->y);
    free(sc->kept);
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
    return mmd_plot_diagram_opts(d, a, NULL, stem, err, errlen);
}

int mmd_plot_diagram_opts(const struct mmd_diagram *d,
                          const struct mmd_analysis *a,
                          const struct mmd_plot_opts *o, const char *stem,
                          char *err, size_t errlen)
{
    struct single s = {.d = d, .a = a, .handwheel = o && o->handwheel_labels};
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

/* Trim lines all lie on CN = 0: series k's is drawn this many pixels
 * from its neighbour's, so that each stays visible. */
#define TRIM_APART 5.0

static void render_multi(const void *ctx)
{
    const struct multi *m = ctx;
    const struct view *v = m->zoomed ? &m->zoom : &m->full;
    struct mmd_canvas_axes ax;
    char title[512], note[256], fails[1024] = "";
    struct mmd_canvas_key keys[MAX_COMPARE + 4];
    size_t len = 0, nk = 0;
    struct mmd_style_rgb ink = mmd_style_colour(MMD_STYLE_INK);

    int same = 1;
    for (size_t k = 1; k < m->n; k++)
        same &= fabs(m->d[k]->speed - m->d[0]->speed) <= 1e-3 * m->d[0]->speed;
    if (same)
        snprintf(title, sizeof title, "MMD comparison at %.0f km/h%s",
                 m->d[0]->speed * MMD_KPH_PER_MPS, m->zoomed ? " — maximum-AY region" : "");
    else
        snprintf(title, sizeof title, "MMD comparison, different speeds%s",
                 m->zoomed ? " — maximum-AY region" : "");
    snprintf(note, sizeof note, "each diagram in its colour: δ-lines dark, "
             "β-lines light and thin; the trim lines, all at CN = 0, drawn "
             "%.0f px apart", TRIM_APART);
    for (size_t k = 0; k < m->n; k++) {
        size_t nf = m->a[k]->n_points - m->a[k]->n_converged;
        if (nf && len < sizeof fails)
            len += (size_t)snprintf(fails + len, sizeof fails - len,
                                    "%s%s: %zu points did not converge",
                                    len ? "; " : "", m->labels[k], nf);
    }
    for (size_t k = 0; k < m->n; k++)
        keys[nk++] = (struct mmd_canvas_key){m->labels[k], mmd_style_series(k),
                                             1, 3.0, ""};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_FRONT, ink, 0, 0, "▲"};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_REAR, ink, 0, 0, "■"};
    keys[nk++] = (struct mmd_canvas_key){MMD_WORD_MAXAY " (ringed)", ink, 0, 0, "○"};
    int leaves = 0;
    for (size_t k = 0; k < m->n; k++)
        leaves |= leaves_view(m->a[k], v);
    if (leaves)
        keys[nk++] = (struct mmd_canvas_key){"boundary runs on beyond the frame",
                                             ink, 1, 1.0, "", 1};
    layout(v, title, note, fails, nk, keys, &ax);
    for (size_t k = 0; k < m->n; k++) {
        struct mmd_style_rgb strong = mmd_style_series(k);
        struct style st = {strong, mmd_style_light(strong, 0.55),
                           m->zoomed ? 1.4 : 1.0, 0};
        draw_grid(m->d[k], &m->ld[k], &m->lb[k], &st, &m->sc, v);
    }
    for (size_t k = 0; k < m->n; k++) {
        struct mmd_style_rgb strong = mmd_style_series(k);
        draw_bounds(m->a[k], strong, strong, v, &m->sc);
    }
    double per_px = (v->y1 - v->y0) / (ax.py1 - ax.py0);
    for (size_t k = 0; k < m->n; k++)
        draw_trim(m->a[k], mmd_style_series(k), 3.0,
                  ((double)k - 0.5 * (double)(m->n - 1)) * TRIM_APART * per_px,
                  m->sc.x, m->sc.y);
    /* The outermost points, ringed. */
    for (size_t k = 0; k < m->n; k++) {
        const struct mmd_metrics *p = &m->a[k]->side[MMD_SIDE_POS];
        if (!isfinite(p->max_ay_g) || !in_view(v, p->max_ay_g, p->cn_at_max_ay))
            continue;
        mmd_canvas_pen(mmd_style_series(k));
        mmd_canvas_mark(p->max_ay_g, p->cn_at_max_ay, "○", 1.4);
    }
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
