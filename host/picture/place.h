/*
 * place.h -- where every text and mark of a picture sits, so that none
 * covers another and none leaves the page.
 *
 * A picture registers each text box (as drawn, measured from the font:
 * text.h) and each mark (saturation markers, rings) as it draws them, in
 * page pixels with y down.  Code that places a label asks mmd_place_free()
 * for a spot first and moves, thins or drops the label when none is free.
 * The list is written into the PNG (a tEXt chunk "mmd-boxes",
 * mmd_place_format) so that tests check, from the picture file itself,
 * that no two texts overlap, no text lies on a mark and every text is
 * inside the page (mmd_place_check).
 *
 * One picture at a time (PLplot draws one at a time): the list is the
 * module's.
 */
#ifndef MMD_PLACE_H
#define MMD_PLACE_H

#include <stddef.h>

enum mmd_place_kind {
    MMD_PLACE_TEXT, /* a text: may overlap nothing but lines */
    MMD_PLACE_MARK  /* a marker: texts keep off it, marks may touch */
};

/* A box in page pixels, y down: x0 <= x1, y0 <= y1. */
struct mmd_place_box {
    double x0, y0, x1, y1;
    enum mmd_place_kind kind;
};

/* A new picture of w x h pixels: the list is emptied. */
void mmd_place_begin(int w, int h);

/* 1 if b lies inside `within` (the page when NULL) and overlaps no text
 * (and, for a text, no mark) already placed; else 0. */
int mmd_place_free(const struct mmd_place_box *b,
                   const struct mmd_place_box *within);

/* Add b to the list (what is drawn, whether or not it was free). */
void mmd_place_add(const struct mmd_place_box *b);

/* The list of the current picture. */
size_t mmd_place_count(void);
const struct mmd_place_box *mmd_place_list(void);

/* The list as text: "W H" on the first line, then one box a line,
 * "T|M x0 y0 x1 y1" (pixels, one decimal).  Returns the length, or the
 * length it would need (as snprintf); buf may be NULL when n is 0. */
size_t mmd_place_format(char *buf, size_t n);

/* Parse mmd_place_format() text into at most max boxes (*n of them), the
 * page size into *w, *h.  Returns 0, or -1 if the text is malformed. */
int mmd_place_parse(const char *text, struct mmd_place_box *b, size_t max,
                    size_t *n, double *w, double *h);

/* 0 if no two texts overlap, no text overlaps a mark and every text is
 * inside the w x h page; else -1 and the first offence in msg. */
int mmd_place_check(size_t n, const struct mmd_place_box *b, double w,
                    double h, char *msg, size_t len);

#endif
