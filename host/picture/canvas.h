/*
 * canvas.h -- what every picture draws with on the PLplot page: text whose
 * box is known, marks, axes with their tick labels, legends and header
 * lines, in the style module's colours and words.
 *
 * PLplot cannot measure text (plstrl is not exported by Debian's
 * libplplot17), so texts are measured here with cairo's text extents of
 * the font PLplot's cairo driver draws with (fontconfig "sans" at 1.34
 * times PLplot's character height); docs/architecture.md, Pictures, gives
 * the measurement against the rendered glyphs.  Every text and mark drawn
 * through here is registered with place.h, which is what placement asks
 * and what the PNG reports.
 *
 * Positions are page pixels, y down; "ref" is the point PLplot anchors a
 * text on (horizontally by just, 0 left .. 1 right; vertically the middle
 * of the capitals).  Call between plinit() and plend(), one picture at a
 * time (mmd_page_emit calls mmd_canvas_begin).
 */
#ifndef MMD_CANVAS_H
#define MMD_CANVAS_H

#include <stddef.h>

#include "picture/place.h"
#include "picture/style.h"

/* A new page of w x h pixels: colours 0 (white) and 1 (ink) set, the
 * place list emptied.  Called by mmd_page_emit before the drawing. */
void mmd_canvas_begin(int w, int h);

/* The page's size, pixels. */
double mmd_canvas_w(void);
double mmd_canvas_h(void);

/* Pen colour and line style (1 solid, 2 dashed, ... as pllsty). */
void mmd_canvas_pen(struct mmd_style_rgb c);
void mmd_canvas_role(enum mmd_style_role r);

/* The character height at scale (PLplot's plschr scale), pixels. */
double mmd_canvas_char_px(double scale);

/* The box of text s at ref (x, y), horizontal or (vertical != 0) reading
 * upwards. */
struct mmd_place_box mmd_canvas_text_box(double x, double y, double just,
                                         int vertical, double scale,
                                         const char *s);

/* Draw s at ref (x, y) and register its box. */
void mmd_canvas_text(double x, double y, double just, int vertical,
                     double scale, const char *s);

/* Draw s at ref (x, y) only if its box is free inside `within` (the page
 * when NULL) and 5 px clear of other texts left and right: returns 1 if
 * drawn, else 0 (nothing drawn). */
int mmd_canvas_text_try(double x, double y, double just, double scale,
                        const char *s, const struct mmd_place_box *within);

/* A line of text whose box top is y_top, at x by just, shrunk until it
 * fits between x_lo and x_hi; returns the box's bottom. */
double mmd_canvas_line(double y_top, double x, double just, double scale,
                       double x_lo, double x_hi, const char *s);

/* World (the current plot window) to page pixels and back. */
void mmd_canvas_to_page(double wx, double wy, double *px, double *py);

/* The glyph (a UTF-8 marker such as "▲") centred on world (wx, wy),
 * registered as a mark; returns its box. */
struct mmd_place_box mmd_canvas_mark(double wx, double wy, const char *glyph,
                                     double scale);

/* An arrowhead (a mark) with its tip at page (px, py), pointing along
 * (dx, dy) (page pixels, y down), size pixels long, in the current pen. */
void mmd_canvas_arrowhead(double px, double py, double dx, double dy,
                          double size);

/* Axes on the plot area (page pixels px0 < px1, py0 < py1) for the world
 * range x0..x1, y0..y1: light grid, the zero axes when zero != 0, a box
 * with ticks on round steps, tick labels and the axis titles (xlabel
 * under, ylabel left, reading upwards and shrunk to the frame's height if
 * need be; NULL for none).  Leaves PLplot's
 * viewport and window on the plot area. */
struct mmd_canvas_axes {
    double px0, py0, px1, py1;
    double x0, x1, y0, y1;
    int zero;
    double scale; /* of the tick labels; the titles are 1.1 times */
    int no_y;     /* no y ticks, labels or grid (a bar chart's) */
    double title_scale; /* of the axis titles; 0: 1.1 times scale */
};
void mmd_canvas_axes(const struct mmd_canvas_axes *a, const char *xlabel,
                     const char *ylabel);

/* Set PLplot's viewport and window to the plot area of a (after
 * mmd_canvas_axes, to draw on another area and come back). */
void mmd_canvas_area(const struct mmd_canvas_axes *a);

/* How wide the y tick labels of a are, and the room left of px0 the
 * y title needs with them, pixels (to lay out areas before drawing). */
double mmd_canvas_left_room(const struct mmd_canvas_axes *a);

/* A legend entry: a line sample (width 0: none) in colour c and style
 * lsty, an optional glyph (a marker) or arrowhead on it, then the text. */
struct mmd_canvas_key {
    const char *text;
    struct mmd_style_rgb c;
    int lsty;
    double width;
    const char *glyph;
    int arrow; /* an arrowhead at the sample's right end */
};

/* The legend in rows between x_lo and x_hi, its last row's bottom at
 * y_bottom; draw = 0 only measures.  Returns the top of its first row. */
double mmd_canvas_legend(size_t n, const struct mmd_canvas_key *k,
                         double x_lo, double x_hi, double y_bottom,
                         double scale, int draw);

#endif
