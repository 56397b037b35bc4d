/*
 * canvas.c -- measured text, marks, axes and legends on the PLplot page
 * (see canvas.h).
 */
#include "picture/canvas.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <string.h>

#include "picture/cairo_lazy.h"

/* PLplot's cairo driver draws its text at this many times the character
 * height (measured: docs/architecture.md, Pictures). */
#define FONT_PER_CHAR 1.34
/* Room kept around every text box, pixels. */
#define PAD 1.5
/* And between a placed label and the texts beside it. */
#define TRY_GAP 5.0
/* cmap0 entries: 0 the page, 1 ink, 15 the pen of mmd_canvas_pen. */
#define PEN 15

static double page_w = 1, page_h = 1;
static const struct mmd_cairo *cx;
static cairo_t *measure; /* a tiny image surface's context, kept */

void mmd_canvas_begin(int w, int h)
{
    char err[256];

    page_w = w;
    page_h = h;
    mmd_place_begin(w, h);
    if (!cx)
        cx = mmd_cairo_load(err, sizeof err);
    if (cx && !measure) {
        cairo_surface_t *s = cx->image_surface_create(CAIRO_FORMAT_A8, 8, 8);
        measure = cx->create(s);
        cx->surface_destroy(s); /* the context holds it */
        cx->select_font_face(measure, "sans", CAIRO_FONT_SLANT_NORMAL,
                             CAIRO_FONT_WEIGHT_NORMAL);
    }
    plscmap0n(16);
    plscol0(0, 255, 255, 255);
    mmd_canvas_role(MMD_STYLE_INK);
}

double mmd_canvas_w(void) { return page_w; }
double mmd_canvas_h(void) { return page_h; }

void mmd_canvas_pen(struct mmd_style_rgb c)
{
    plscol0(PEN, c.r, c.g, c.b);
    plcol0(PEN);
}

void mmd_canvas_role(enum mmd_style_role r)
{
    mmd_canvas_pen(mmd_style_colour(r));
}

double mmd_canvas_char_px(double scale)
{
    PLFLT def, ht, sx0, sx1, sy0, sy1;

    plgchr(&def, &ht);
    plgspa(&sx0, &sx1, &sy0, &sy1);
    return def * scale * page_w / (sx1 - sx0);
}

/* Ink extents of s, pixels, at scale; a rough guess without cairo. */
static cairo_text_extents_t extents(const char *s, double scale)
{
    cairo_text_extents_t e;
    double ht = mmd_canvas_char_px(scale);

    if (measure) {
        cx->set_font_size(measure, FONT_PER_CHAR * ht);
        cx->text_extents(measure, s, &e);
        return e;
    }
    size_t n = 0;
    for (const char *c = s; *c; c++)
        n += ((unsigned char)*c & 0xC0) != 0x80;
    e.x_bearing = 0;
    e.y_bearing = -1.4 * ht;
    e.width = e.x_advance = 1.0 * ht * (double)n;
    e.height = 1.9 * ht;
    e.y_advance = 0;
    return e;
}

struct mmd_place_box mmd_canvas_text_box(double x, double y, double just,
                                         int vertical, double scale,
                                         const char *s)
{
    cairo_text_extents_t e = extents(s, scale);
    double ht = mmd_canvas_char_px(scale);
    double u0 = -just * e.x_advance + e.x_bearing; /* along the text */
    double v0 = 0.5 * ht + e.y_bearing;            /* across, down */
    struct mmd_place_box b;

    if (!vertical)
        b = (struct mmd_place_box){x + u0, y + v0, x + u0 + e.width,
                                   y + v0 + e.height, MMD_PLACE_TEXT};
    else
        b = (struct mmd_place_box){x + v0, y - u0 - e.width, x + v0 + e.height,
                                   y - u0, MMD_PLACE_TEXT};
    b.x0 -= PAD;
    b.y0 -= PAD;
    b.x1 += PAD;
    b.y1 += PAD;
    return b;
}

/* PLplot's viewport and window, saved and set to the whole page in
 * pixels (y up, as PLplot's world). */
struct saved {
    PLFLT d[4], w[4];
};

static void to_page_window(struct saved *s)
{
    plgvpd(&s->d[0], &s->d[1], &s->d[2], &s->d[3]);
    plgvpw(&s->w[0], &s->w[1], &s->w[2], &s->w[3]);
    plvpor(0, 1, 0, 1);
    plwind(0, page_w, 0, page_h);
}

static void restore(const struct saved *s)
{
    if (!(s->w[1] != s->w[0] && s->w[3] != s->w[2]))
        return; /* no window was set yet */
    plvpor(s->d[0], s->d[1], s->d[2], s->d[3]);
    plwind(s->w[0], s->w[1], s->w[2], s->w[3]);
}

void mmd_canvas_text(double x, double y, double just, int vertical,
                     double scale, const char *s)
{
    struct mmd_place_box b = mmd_canvas_text_box(x, y, just, vertical, scale, s);
    struct saved sv;

    if (!*s)
        return;
    to_page_window(&sv);
    plschr(0, scale);
    plptex(x, page_h - y, vertical ? 0.0 : 1.0, vertical ? 1.0 : 0.0, just, s);
    plschr(0, 1.0);
    restore(&sv);
    mmd_place_add(&b);
}

int mmd_canvas_text_try(double x, double y, double just, double scale,
                        const char *s, const struct mmd_place_box *within)
{
    struct mmd_place_box b = mmd_canvas_text_box(x, y, just, 0, scale, s);
    /* A label placed among others keeps a gap, so that two never read
     * as one. */
    struct mmd_place_box room = {b.x0 - TRY_GAP, b.y0, b.x1 + TRY_GAP, b.y1,
                                 MMD_PLACE_TEXT};

    if (!mmd_place_free(&b, within) || !mmd_place_free(&room, NULL))
        return 0;
    mmd_canvas_text(x, y, just, 0, scale, s);
    return 1;
}

double mmd_canvas_line(double y_top, double x, double just, double scale,
                       double x_lo, double x_hi, const char *s)
{
    struct mmd_place_box b;

    if (!*s)
        return y_top;
    for (;; scale *= 0.93) {
        b = mmd_canvas_text_box(x, 0, just, 0, scale, s);
        if ((b.x0 >= x_lo && b.x1 <= x_hi) || scale < 0.3)
            break;
    }
    /* Still too wide: set it flush with the side it runs over. */
    if (b.x0 < x_lo) {
        x += x_lo - b.x0;
    } else if (b.x1 > x_hi) {
        x -= b.x1 - x_hi;
    }
    /* Every line as tall as its font's capitals and descenders. */
    struct mmd_place_box f = mmd_canvas_text_box(x, 0, just, 0, scale, "ÅHgy(");
    mmd_canvas_text(x, y_top - f.y0, just, 0, scale, s);
    return y_top + (f.y1 - f.y0);
}

void mmd_canvas_to_page(double wx, double wy, double *px, double *py)
{
    PLFLT d[4], w[4];

    plgvpd(&d[0], &d[1], &d[2], &d[3]);
    plgvpw(&w[0], &w[1], &w[2], &w[3]);
    *px = (d[0] + (wx - w[0]) / (w[1] - w[0]) * (d[1] - d[0])) * page_w;
    *py = (1 - (d[2] + (wy - w[2]) / (w[3] - w[2]) * (d[3] - d[2]))) * page_h;
}

struct mmd_place_box mmd_canvas_mark(double wx, double wy, const char *glyph,
                                     double scale)
{
    double px, py;
    struct mmd_place_box b;

    mmd_canvas_to_page(wx, wy, &px, &py);
    b = mmd_canvas_text_box(px, py, 0.5, 0, scale, glyph);
    b.kind = MMD_PLACE_MARK;
    plschr(0, scale);
    plstring(1, &wx, &wy, glyph);
    plschr(0, 1.0);
    mmd_place_add(&b);
    return b;
}

void mmd_canvas_arrowhead(double px, double py, double dx, double dy,
                          double size)
{
    double len = hypot(dx, dy), ux, uy;
    struct saved sv;

    if (!(len > 0))
        return;
    ux = dx / len;
    uy = dy / len;
    /* Two barbs at +-30 degrees behind the tip. */
    double bx = px - size * ux, by = py - size * uy, s = 0.58 * size;
    double x[3] = {bx - s * uy, px, bx + s * uy};
    double y[3] = {page_h - (by + s * ux), page_h - py, page_h - (by - s * ux)};
    to_page_window(&sv);
    plwidth(1.6);
    plline(3, x, y);
    plwidth(1.0);
    restore(&sv);
    struct mmd_place_box b = {fmin(fmin(x[0], x[1]), x[2]) - 1,
                              page_h - fmax(fmax(y[0], y[1]), y[2]) - 1,
                              fmax(fmax(x[0], x[1]), x[2]) + 1,
                              page_h - fmin(fmin(y[0], y[1]), y[2]) + 1,
                              MMD_PLACE_MARK};
    mmd_place_add(&b);
}

/* ---- axes ------------------------------------------------------------ */

/* A round step (1, 2, 2.5 or 5 times a power of ten) giving about n
 * intervals over span. */
static double nice_step(double span, double n)
{
    double raw = span / n, p = pow(10, floor(log10(raw))), f = raw / p;
    return p * (f < 1.5 ? 1 : f < 2.25 ? 2 : f < 3.5 ? 2.5 : f < 7.5 ? 5 : 10);
}

/* The decimals step needs. */
static int decimals(double step)
{
    for (int d = 0; d < 8; d++) {
        double q = step * pow(10, d);
        if (fabs(q - round(q)) < 1e-6 * fmax(1, q))
            return d;
    }
    return 8;
}

static void fmt_tick(char *buf, size_t n, double v, double step)
{
    if (fabs(v) < 1e-9 * step)
        v = 0;
    snprintf(buf, n, "%.*f", decimals(step), v);
}

/* Steps of the x and y ticks: about 8 and 7, fewer until the x labels
 * stand apart. */
static void steps(const struct mmd_canvas_axes *a, double *xs, double *ys)
{
    char t[64];
    double target = 8;

    *ys = nice_step(a->y1 - a->y0, 7 * (a->py1 - a->py0) / 600 + 1);
    for (;; target *= 0.75) {
        double widest = 0, px_per = (a->px1 - a->px0) / (a->x1 - a->x0);
        *xs = nice_step(a->x1 - a->x0, target * (a->px1 - a->px0) / 1000 + 1);
        for (double v = ceil(a->x0 / *xs) * *xs; v <= a->x1 + 1e-9 * *xs; v += *xs) {
            struct mmd_place_box b;
            fmt_tick(t, sizeof t, v, *xs);
            b = mmd_canvas_text_box(0, 0, 0.5, 0, a->scale, t);
            widest = fmax(widest, b.x1 - b.x0);
        }
        if (widest + 12 < *xs * px_per || target < 2)
            return;
    }
}

double mmd_canvas_left_room(const struct mmd_canvas_axes *a)
{
    double xs, ys, widest = 0;
    char t[64];

    steps(a, &xs, &ys);
    for (double v = ceil(a->y0 / ys) * ys; v <= a->y1 + 1e-9 * ys; v += ys) {
        struct mmd_place_box b;
        fmt_tick(t, sizeof t, v, ys);
        b = mmd_canvas_text_box(0, 0, 1, 0, a->scale, t);
        widest = fmax(widest, b.x1 - b.x0);
    }
    return 8 + widest + 8 +
           1.6 * mmd_canvas_char_px(a->title_scale > 0 ? a->title_scale : 1.1 * a->scale);
}

void mmd_canvas_area(const struct mmd_canvas_axes *a)
{
    plvpor(a->px0 / page_w, a->px1 / page_w, 1 - a->py1 / page_h,
           1 - a->py0 / page_h);
    plwind(a->x0, a->x1, a->y0, a->y1);
}

void mmd_canvas_axes(const struct mmd_canvas_axes *a, const char *xlabel,
                     const char *ylabel)
{
    double xs, ys, widest = 0, ht = mmd_canvas_char_px(a->scale);
    char t[64];
    struct mmd_place_box b = {0};

    steps(a, &xs, &ys);
    mmd_canvas_area(a);
    mmd_canvas_role(MMD_STYLE_GRID);
    plwidth(0.8);
    plbox("g", xs, 0, a->no_y ? "" : "g", ys, 0);
    if (a->zero) {
        mmd_canvas_role(MMD_STYLE_AXIS);
        plwidth(1.2);
        plbox("a", xs, 0, "a", ys, 0);
    }
    mmd_canvas_role(MMD_STYLE_INK);
    plwidth(1.0);
    plbox("bcst", xs, 0, a->no_y ? "bc" : "bcst", ys, 0);
    double low = a->py1;
    for (double v = ceil(a->x0 / xs) * xs; v <= a->x1 + 1e-9 * xs; v += xs) {
        double px, py;
        mmd_canvas_to_page(v, a->y0, &px, &py);
        fmt_tick(t, sizeof t, v, xs);
        mmd_canvas_text(px, a->py1 + 8 + 0.5 * ht, 0.5, 0, a->scale, t);
        b = mmd_place_list()[mmd_place_count() ? mmd_place_count() - 1 : 0];
        low = fmax(low, b.y1);
    }
    for (double v = ceil(a->y0 / ys) * ys; !a->no_y && v <= a->y1 + 1e-9 * ys;
         v += ys) {
        double px, py;
        mmd_canvas_to_page(a->x0, v, &px, &py);
        fmt_tick(t, sizeof t, v, ys);
        b = mmd_canvas_text_box(a->px0 - 8, py, 1, 0, a->scale, t);
        widest = fmax(widest, b.x1 - b.x0);
        mmd_canvas_text(a->px0 - 8, py, 1, 0, a->scale, t);
    }
    double ts = a->title_scale > 0 ? a->title_scale : 1.1 * a->scale;
    double tht = mmd_canvas_char_px(ts);
    if (xlabel && *xlabel)
        mmd_canvas_text(0.5 * (a->px0 + a->px1), low + 6 + 0.8 * tht, 0.5, 0,
                        ts, xlabel);
    if (ylabel && *ylabel) {
        /* Shrunk to the frame's height if need be. */
        double s = ts;
        for (; s > 0.3; s *= 0.93) {
            b = mmd_canvas_text_box(0, 0.5 * (a->py0 + a->py1), 0.5, 1, s, ylabel);
            if (b.y1 - b.y0 <= a->py1 - a->py0)
                break;
        }
        mmd_canvas_text(a->px0 - 8 - widest - 6 - 0.8 * tht,
                        0.5 * (a->py0 + a->py1), 0.5, 1, s, ylabel);
    }
    mmd_canvas_area(a);
}

/* ---- legends --------------------------------------------------------- */

#define SAMPLE 34.0 /* a line sample's length, pixels */

double mmd_canvas_legend(size_t n, const struct mmd_canvas_key *k,
                         double x_lo, double x_hi, double y_bottom,
                         double scale, int draw)
{
    double ht = mmd_canvas_char_px(scale), row = 2.1 * ht, gap = 0.6 * ht,
           space = 2.2 * ht;
    double w[64];
    size_t rows = 1, m = n < 64 ? n : 64;
    double x = x_lo;

    for (size_t i = 0; i < m; i++) {
        struct mmd_place_box b = mmd_canvas_text_box(0, 0, 0, 0, scale, k[i].text);
        w[i] = SAMPLE + gap + (b.x1 - b.x0);
        if (x > x_lo && x + w[i] > x_hi) {
            rows++;
            x = x_lo;
        }
        x += w[i] + space;
    }
    double top = y_bottom - (double)rows * row;
    if (!draw)
        return top;
    struct saved sv;
    to_page_window(&sv);
    x = x_lo;
    double y = top + 0.5 * row;
    for (size_t i = 0; i < m; i++) {
        if (x > x_lo && x + w[i] > x_hi) {
            y += row;
            x = x_lo;
        }
        double lx[2] = {x, x + SAMPLE}, ly[2] = {page_h - y, page_h - y};
        mmd_canvas_pen(k[i].c);
        if (k[i].width > 0) {
            plwidth(k[i].width);
            pllsty(k[i].lsty > 0 ? k[i].lsty : 1);
            plline(2, lx, ly);
            pllsty(1);
            plwidth(1.0);
        }
        if (k[i].glyph && *k[i].glyph) {
            double mx = x + 0.5 * SAMPLE, my = page_h - y;
            struct mmd_place_box b = mmd_canvas_text_box(mx, y, 0.5, 0, 0.5, k[i].glyph);
            b.kind = MMD_PLACE_MARK;
            plschr(0, 0.5);
            plstring(1, &mx, &my, k[i].glyph);
            plschr(0, 1.0);
            mmd_place_add(&b);
        }
        if (k[i].arrow)
            mmd_canvas_arrowhead(x + SAMPLE, y, 1, 0, 10);
        mmd_canvas_role(MMD_STYLE_INK);
        restore(&sv);
        mmd_canvas_text(x + SAMPLE + gap, y, 0, 0, scale, k[i].text);
        to_page_window(&sv);
        x += w[i] + space;
    }
    restore(&sv);
    return top;
}
