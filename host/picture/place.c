/*
 * place.c -- the boxes of the picture being drawn (see place.h).
 */
#include "picture/place.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/mem.h"

static struct mmd_place_box *boxes;
static size_t n_boxes, cap;
static double page_w, page_h;
static int out_of_room; /* a box was not recorded: no list is reported */

void mmd_place_begin(int w, int h)
{
    n_boxes = 0;
    out_of_room = 0;
    page_w = w;
    page_h = h;
}

static int overlap(const struct mmd_place_box *a, const struct mmd_place_box *b)
{
    return a->x0 < b->x1 && b->x0 < a->x1 && a->y0 < b->y1 && b->y0 < a->y1;
}

static int inside(const struct mmd_place_box *b, const struct mmd_place_box *w)
{
    return b->x0 >= w->x0 && b->x1 <= w->x1 && b->y0 >= w->y0 && b->y1 <= w->y1;
}

int mmd_place_free(const struct mmd_place_box *b,
                   const struct mmd_place_box *within)
{
    const struct mmd_place_box page = {0, 0, page_w, page_h, MMD_PLACE_TEXT};

    if (!inside(b, within ? within : &page) || !inside(b, &page))
        return 0;
    for (size_t k = 0; k < n_boxes; k++)
        if ((boxes[k].kind == MMD_PLACE_TEXT || b->kind == MMD_PLACE_TEXT) &&
            overlap(b, &boxes[k]))
            return 0;
    return 1;
}

void mmd_place_add(const struct mmd_place_box *b)
{
    if (n_boxes == cap) {
        size_t c = cap ? 2 * cap : 256;
        struct mmd_place_box *nb = mmd_xrealloc(boxes, c * sizeof *nb);
        if (!nb) {
            out_of_room = 1;
            return;
        }
        boxes = nb;
        cap = c;
    }
    boxes[n_boxes++] = *b;
}

size_t mmd_place_count(void)
{
    return out_of_room ? 0 : n_boxes;
}

const struct mmd_place_box *mmd_place_list(void)
{
    return boxes;
}

size_t mmd_place_format(char *buf, size_t n)
{
    size_t len = 0;
    int w = snprintf(n ? buf : NULL, n, "%.0f %.0f\n", page_w, page_h);

    len = w > 0 ? (size_t)w : 0;
    for (size_t k = 0; k < mmd_place_count(); k++) {
        const struct mmd_place_box *b = &boxes[k];
        char *at = len < n ? buf + len : NULL;
        size_t room = len < n ? n - len : 0;
        w = snprintf(at, room, "%c %.1f %.1f %.1f %.1f\n",
                     b->kind == MMD_PLACE_TEXT ? 'T' : 'M', b->x0, b->y0,
                     b->x1, b->y1);
        if (w > 0)
            len += (size_t)w;
    }
    if (n > 0 && len >= n)
        buf[n - 1] = '\0';
    return len;
}

int mmd_place_parse(const char *text, struct mmd_place_box *b, size_t max,
                    size_t *n, double *w, double *h)
{
    const char *p = text;
    int used = 0;

    *n = 0;
    if (sscanf(p, "%lf %lf%n", w, h, &used) != 2)
        return -1;
    p += used;
    for (;;) {
        char kind;
        struct mmd_place_box x;
        while (*p == '\n' || *p == ' ')
            p++;
        if (!*p)
            return 0;
        if (sscanf(p, "%c %lf %lf %lf %lf%n", &kind, &x.x0, &x.y0, &x.x1,
                   &x.y1, &used) != 5 || (kind != 'T' && kind != 'M') ||
            *n == max)
            return -1;
        x.kind = kind == 'T' ? MMD_PLACE_TEXT : MMD_PLACE_MARK;
        b[(*n)++] = x;
        p += used;
    }
}

int mmd_place_check(size_t n, const struct mmd_place_box *b, double w,
                    double h, char *msg, size_t len)
{
    const struct mmd_place_box page = {0, 0, w, h, MMD_PLACE_TEXT};

    for (size_t k = 0; k < n; k++) {
        if (b[k].kind != MMD_PLACE_TEXT)
            continue;
        if (!inside(&b[k], &page)) {
            snprintf(msg, len, "text %zu (%.1f %.1f %.1f %.1f) leaves the "
                     "%.0f x %.0f page", k, b[k].x0, b[k].y0, b[k].x1,
                     b[k].y1, w, h);
            return -1;
        }
        for (size_t j = 0; j < n; j++)
            if (j != k && (j > k || b[j].kind == MMD_PLACE_MARK) &&
                overlap(&b[k], &b[j])) {
                snprintf(msg, len, "text %zu (%.1f %.1f %.1f %.1f) overlaps "
                         "%s %zu (%.1f %.1f %.1f %.1f)", k, b[k].x0, b[k].y0,
                         b[k].x1, b[k].y1,
                         b[j].kind == MMD_PLACE_TEXT ? "text" : "mark", j,
                         b[j].x0, b[j].y0, b[j].x1, b[j].y1);
                return -1;
            }
    }
    return 0;
}
