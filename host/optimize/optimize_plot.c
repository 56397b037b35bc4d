/*
 * optimize_plot.c -- the convergence plot (optimize_int.h): the objective
 * of every evaluation against its number, the best feasible one so far as
 * a line, infeasible evaluations hollow, failed ones as crosses along the
 * top; colours and words from picture/style.h, the files through
 * picture/plot_out.h.
 */
#include "optimize/optimize_int.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/log.h"
#include "base/mem.h"
#include "picture/plot_out.h"
#include "picture/style.h"

enum { C_PAGE, C_INK, C_NOTE, C_GRID, C_WARN, C_EVAL, C_BEST, C_N };

static void colours(void)
{
    static const int role[C_N] = {-1, MMD_STYLE_INK, MMD_STYLE_NOTE,
                                  MMD_STYLE_GRID, MMD_STYLE_WARN, -2, -3};
    plscmap0n(C_N);
    plscol0(C_PAGE, 255, 255, 255);
    for (int k = 1; k < C_N; k++) {
        struct mmd_style_rgb c = role[k] >= 0
            ? mmd_style_colour((enum mmd_style_role)role[k])
            : mmd_style_series(role[k] == -2 ? 0 : 1);
        plscol0(k, c.r, c.g, c.b);
    }
}

struct conv {
    const struct mmd_opt *o;
    size_t n;
    double *x, *y, *best;   /* y: NaN for a failed one            */
    int *kind;              /* 0 feasible, 1 infeasible, 2 failed */
    int logy;
    char title[512];
};

static void draw(const void *ctx)
{
    const struct conv *c = ctx;
    double ymin = INFINITY, ymax = -INFINITY;

    for (size_t k = 0; k < c->n; k++)
        if (isfinite(c->y[k])) {
            ymin = fmin(ymin, c->y[k]);
            ymax = fmax(ymax, c->y[k]);
        }
    if (!isfinite(ymin))
        ymin = 0, ymax = 1;
    if (ymax - ymin < 1e-12 * fmax(1, fabs(ymax)))
        ymin -= 0.5, ymax += 0.5;
    double pad = 0.06 * (ymax - ymin);
    ymin -= pad;
    ymax += 2 * pad; /* room for the failed ones' crosses */
    pladv(0);
    plvpor(0.12, 0.95, 0.12, 0.84);
    plwind(0.5, (double)c->n + 0.5, ymin, ymax);
    plcol0(C_GRID);
    plwidth(0.8);
    plbox("g", 0, 0, c->logy ? "gl" : "g", 0, 0);
    plcol0(C_INK);
    plwidth(1.0);
    plschr(0, 0.85);
    plbox("bcnst", 0, 0, c->logy ? "bcnstlv" : "bcnstv", 0, 0);
    plschr(0, 1.0);
    plmtex("b", 2.8, 0.5, 0.5, "evaluation");
    plmtex("l", 5.0, 0.5, 0.5,
           c->logy ? "objective (log scale)" : "objective");
    plschr(0, 1.1);
    plmtex("t", 3.2, 0.5, 0.5, c->title);
    plschr(0, 0.75);
    plcol0(C_NOTE);
    plmtex("t", 1.9, 0.5, 0.5,
           "● feasible   ○ a constraint violated   line: the best feasible "
           "so far");
    plmtex("t", 0.7, 0.5, 0.5,
           "× along the top: the evaluation failed (history.csv's status "
           "and message say why)");
    for (size_t k = 0; k < c->n; k++) {
        double px = c->x[k], py = c->y[k];
        if (c->kind[k] == 2) {
            py = ymax - pad;
            plcol0(C_WARN);
            plstring(1, &px, &py, "×");
            continue;
        }
        plcol0(C_EVAL);
        plstring(1, &px, &py, c->kind[k] == 0 ? "●" : "○");
    }
    plcol0(C_BEST);
    plwidth(2.5);
    mmd_page_polyline(c->n, c->x, c->best, NULL);
    plwidth(1.0);
}

int mmd_opt_plot(const struct mmd_opt *o, const struct mmd_opt_eval *const *h,
                 size_t n, const char *stem, char *err, size_t errlen)
{
    static const struct mmd_page page = {MMD_STYLE_PAGE_W, MMD_STYLE_PAGE_H,
                                         colours};
    struct conv c = {.o = o, .n = n};
    double best = INFINITY;
    int rc, all_pos = 1;

    c.x = mmd_xcalloc(3 * n, sizeof *c.x);
    c.kind = mmd_xcalloc(n, sizeof *c.kind);
    if (!c.x || !c.kind) {
        free(c.x);
        free(c.kind);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    c.y = c.x + n;
    c.best = c.y + n;
    for (size_t k = 0; k < n; k++) {
        int ok = strcmp(h[k]->status, "ok") == 0;
        c.x[k] = (double)h[k]->id;
        c.y[k] = ok ? h[k]->f : (double)NAN;
        c.kind[k] = !ok ? 2 : h[k]->feasible ? 0 : 1;
        if (ok && !(h[k]->f > 0))
            all_pos = 0;
    }
    /* in the order of evaluation (a resumed history is in it already) */
    c.logy = all_pos;
    for (size_t k = 0; k < n; k++) {
        if (c.kind[k] == 0 && c.y[k] < best)
            best = c.y[k];
        c.best[k] = isfinite(best) ? best : (double)NAN;
    }
    if (c.logy)
        for (size_t k = 0; k < n; k++) {
            c.y[k] = log10(c.y[k]);
            c.best[k] = log10(c.best[k]);
        }
    snprintf(c.title, sizeof c.title, "%s: %s, %zu evaluations", o->name,
             mmd_opt_method_names[o->method], n);
    rc = mmd_page_emit(stem, &page, draw, &c, err, errlen);
    free(c.x);
    free(c.kind);
    return rc;
}
