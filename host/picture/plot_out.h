/*
 * plot_out.h -- how every picture reaches its files: STEM.svg and STEM.png
 * from one PLplot pass, each written atomically (a temporary, renamed when
 * complete).  PLplot keeps global state: one picture at a time, and the
 * warm-up on the thread that draws (pango caches fonts per thread).
 */
#ifndef MMD_PLOT_OUT_H
#define MMD_PLOT_OUT_H

#include <stddef.h>

/* Draws the picture with PLplot calls, between plinit() and plend(). */
typedef void (*mmd_draw_fn)(const void *ctx);

/* A page: width x height in pixels (PNG) or points (SVG), and, when not
 * NULL, a colour map set before plinit() (cmap0 has 16 entries, 0 white;
 * canvas.h's pen is entry 15).  The place list (place.h) of the drawing
 * goes into the PNG. */
struct mmd_page {
    int width, height;
    void (*colours)(void);
};

/* STEM.svg and STEM.png of draw(ctx) on page.  Returns 0, or -1 with a
 * message (no file is left half written). */
int mmd_page_emit(const char *stem, const struct mmd_page *page,
                  mmd_draw_fn draw, const void *ctx, char *err,
                  size_t errlen);

/* One pass of draw(ctx) onto a page nobody keeps: loads PLplot's cairo
 * driver and the fonts (tens of ms the first time).  Does nothing if the
 * driver is missing (the picture will say so). */
void mmd_page_warm_up(const struct mmd_page *page, mmd_draw_fn draw,
                      const void *ctx);

/* The polyline x[0..n), y[0..n) in the current pen, broken wherever a
 * point is not finite; a finite point alone between two breaks is drawn
 * as the symbol `lone` (a UTF-8 string), or left out when it is NULL. */
void mmd_page_polyline(size_t n, const double *x, const double *y,
                       const char *lone);

#endif
