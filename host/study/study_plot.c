/*
 * study_plot.c -- a study's pictures (see study.h), in DIR/plots/, each as
 * STEM.svg and STEM.png through plot_out.c, drawn through canvas.h in the
 * style module's colours (series: Okabe-Ito), every point marked, the
 * legend in rows under the plot:
 *
 *   METRIC-vs-KEY      every headline metric against every numeric varied
 *                      key, one line per value of the next varied key
 *   speed              understeer gradient, stability index and control
 *                      against speed, the characteristic (K > 0) or
 *                      critical (K < 0) speed marked
 *   tornado-METRIC     the sensitivities, normalised: d ln metric / d ln key
 */
#include "study/study.h"
#include "base/log.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/atomic.h"
#include "picture/canvas.h"
#include "picture/plot_out.h"
#include "picture/style.h"
#include "base/mem.h"

/* Lines drawn per plot: the style module's series colours. */
#define MAX_SERIES MMD_STYLE_N_SERIES

/* The y axis spans at least this fraction of the largest |value|, so that
 * flat data looks flat (a 1e-4 wiggle is not blown up to the full
 * height). */
#define MIN_SPAN_FRACTION 0.1

static const struct mmd_page page = {MMD_STYLE_PAGE_W, MMD_STYLE_PAGE_H, NULL};
static const struct mmd_page tall = {MMD_STYLE_PAGE_W, 1200, NULL};

static const char *const metric_label[MMD_SM_COUNT] = {
    "steer gradient [deg/g]", "understeer gradient [deg/g]",
    "stability index [1/g]",  "control [1/deg]",
    "max AY on the trim line [g]", "max AY [g]", "CN at max AY"};

/* One line of a plot: x, y (NaN breaks it), its label. */
struct series {
    size_t n;
    double *x, *y;
    char label[128];
    char note[64];        /* a second legend line                      */
    double mark;          /* an x to mark with a vertical line, or NaN */
};

struct chart {
    const char *title, *xlabel;
    size_t n_series;
    struct series *s;
    /* Panels of the speed plot: 3, else 1. */
    int panels;
    int metric[3];
    const char *ylabel[3];
    size_t n_cases;       /* the y arrays are per panel: y + p * n_cases */
};

static void range(const struct chart *c, int panel, double *x0, double *x1,
                  double *y0, double *y1)
{
    *x0 = *y0 = INFINITY;
    *x1 = *y1 = -INFINITY;
    for (size_t k = 0; k < c->n_series; k++)
        for (size_t i = 0; i < c->s[k].n; i++) {
            double x = c->s[k].x[i], y = c->s[k].y[(size_t)panel * c->n_cases + i];
            if (!isfinite(x) || !isfinite(y))
                continue;
            *x0 = fmin(*x0, x);
            *x1 = fmax(*x1, x);
            *y0 = fmin(*y0, y);
            *y1 = fmax(*y1, y);
        }
    if (!(*x1 >= *x0)) {
        *x0 = 0;
        *x1 = 1;
    }
    if (!(*y1 >= *y0)) {
        *y0 = 0;
        *y1 = 1;
    }
    if (*x1 - *x0 < 1e-12) {
        *x0 -= 0.5;
        *x1 += 0.5;
    } else { /* the end points' markers inside the frame */
        double m = 0.04 * (*x1 - *x0);
        *x0 -= m;
        *x1 += m;
    }
    double big = fmax(fabs(*y0), fabs(*y1));
    if (*y1 - *y0 < MIN_SPAN_FRACTION * big) {
        double mid = 0.5 * (*y0 + *y1), h = 0.5 * MIN_SPAN_FRACTION * big;
        *y0 = mid - h;
        *y1 = mid + h;
    } else if (*y1 - *y0 < 1e-12) {
        *y0 -= 0.5;
        *y1 += 0.5;
    } else {
        double m = 0.06 * (*y1 - *y0);
        *y0 -= m;
        *y1 += m;
    }
}

/* The series' legend entries, a line with a marker each. */
static size_t chart_keys(const struct chart *c, struct mmd_canvas_key *k,
                         char (*text)[200])
{
    size_t n = 0;
    for (size_t s = 0; s < c->n_series && n < MAX_SERIES; s++) {
        snprintf(text[n], 200, "%s%s%s", c->s[s].label,
                 c->s[s].note[0] ? "; " : "", c->s[s].note);
        k[n] = (struct mmd_canvas_key){text[n], mmd_style_series(s), 1, 2.2, "●"};
        n++;
    }
    return n;
}

/* The axes of panel p between top and bottom (page pixels), its left
 * edge at px0 (0: as its own tick labels need). */
static struct mmd_canvas_axes panel_axes(const struct chart *c, int p,
                                         double top, double bottom, double px0)
{
    const double W = mmd_canvas_w();
    int many = c->panels > 1;
    struct mmd_canvas_axes ax = {0, top, W - 28, 0, 0, 0, 0, 0, 0,
                                 many ? 0.8 : 0.9, 0, many ? 0.8 : 0};

    range(c, p, &ax.x0, &ax.x1, &ax.y0, &ax.y1);
    ax.py1 = bottom - (8 + 1.4 * mmd_canvas_char_px(ax.scale) + 6 +
                       1.8 * mmd_canvas_char_px(1.1 * ax.scale));
    ax.px0 = px0 > 0 ? px0 : 10 + mmd_canvas_left_room(&ax);
    return ax;
}

static void panel(const struct chart *c, int p, const struct mmd_canvas_axes *a,
                  int last)
{
    struct mmd_canvas_axes ax = *a;

    mmd_canvas_axes(&ax, last ? c->xlabel : "", c->ylabel[p]);
    for (size_t k = 0; k < c->n_series; k++) {
        const struct series *s = &c->s[k];
        const double *y = s->y + (size_t)p * c->n_cases;
        mmd_canvas_pen(mmd_style_series(k));
        plwidth(2.2);
        mmd_page_polyline(s->n, s->x, y, NULL);
        for (size_t i = 0; i < s->n; i++)
            if (isfinite(s->x[i]) && isfinite(y[i]))
                mmd_canvas_mark(s->x[i], y[i], "●", 0.45);
        if (isfinite(s->mark) && s->mark >= ax.x0 && s->mark <= ax.x1) {
            double mx[2] = {s->mark, s->mark}, my[2] = {ax.y0, ax.y1};
            plwidth(1.4);
            pllsty(2);
            plline(2, mx, my);
            pllsty(1);
        }
    }
    plwidth(1.0);
}

/* Title, the panels stacked (their frames starting at one x), the legend
 * in rows under them: the plot takes the page's width. */
static void draw_chart(const void *ctx)
{
    const struct chart *c = ctx;
    const double W = mmd_canvas_w(), H = mmd_canvas_h();
    struct mmd_canvas_key keys[MAX_SERIES];
    struct mmd_canvas_axes ax[3];
    char text[MAX_SERIES][200];
    size_t nk = chart_keys(c, keys, text);
    double y, ly, px0 = 0;

    mmd_canvas_role(MMD_STYLE_INK);
    y = mmd_canvas_line(10, 0.5 * W, 0.5, 1.05, 10, W - 10, c->title) + 10;
    ly = mmd_canvas_legend(nk, keys, 20, W - 20, H - 10, 0.72, 0) - 10;
    double h = (ly - y) / c->panels;
    for (int p = 0; p < c->panels; p++) {
        ax[p] = panel_axes(c, p, y + (double)p * h + (p ? 6 : 0),
                           y + (double)(p + 1) * h, 0);
        px0 = fmax(px0, ax[p].px0);
    }
    for (int p = 0; p < c->panels; p++) {
        ax[p].px0 = px0;
        panel(c, p, &ax[p], p == c->panels - 1);
    }
    mmd_canvas_legend(nk, keys, 20, W - 20, H - 10, 0.72, 1);
}

/* ---- tornado --------------------------------------------------------- */

struct tornado {
    const char *title;
    size_t n;
    const char *name[MMD_STUDY_MAX_KEYS];
    double e[MMD_STUDY_MAX_KEYS];   /* sorted by |e|, largest first */
};

static void draw_tornado(const void *ctx)
{
    const struct tornado *t = ctx;
    const double W = mmd_canvas_w(), H = mmd_canvas_h();
    double lim = 0, widest = 0, y;
    char v[64];

    for (size_t k = 0; k < t->n; k++) {
        struct mmd_place_box b = mmd_canvas_text_box(0, 0, 1, 0, 0.8, t->name[k]);
        widest = fmax(widest, b.x1 - b.x0);
        if (isfinite(t->e[k]))
            lim = fmax(lim, fabs(t->e[k]));
    }
    if (!(lim > 0))
        lim = 1;
    lim *= 1.35; /* room for the value beside the longest bar */
    mmd_canvas_role(MMD_STYLE_INK);
    y = mmd_canvas_line(10, 0.5 * W, 0.5, 1.05, 10, W - 10, t->title) + 14;
    struct mmd_canvas_axes ax = {20 + widest + 12, y, W - 28, 0, -lim, lim,
                                 -0.5, (double)t->n - 0.5, 0, 0.85};
    ax.py1 = H - 10 - (8 + 1.4 * mmd_canvas_char_px(0.85) + 6 +
                       1.8 * mmd_canvas_char_px(0.94));
    /* x ticks and labels by the canvas (its y labels would be numbers). */
    {
        struct mmd_canvas_axes xa = ax;
        xa.no_y = 1;
        mmd_canvas_axes(&xa, "elasticity d ln(metric) / d ln(key) at the base point", NULL);
    }
    for (size_t k = 0; k < t->n; k++) {
        double yy = (double)(t->n - 1 - k), h = 0.32, px, py;
        double bx[4] = {0, t->e[k], t->e[k], 0};
        double by[4] = {yy - h, yy - h, yy + h, yy + h};
        mmd_canvas_to_page(-lim, yy, &px, &py);
        mmd_canvas_role(MMD_STYLE_INK);
        mmd_canvas_text(ax.px0 - 8, py, 1, 0, 0.8, t->name[k]);
        if (!isfinite(t->e[k])) {
            mmd_canvas_to_page(0, yy, &px, &py);
            mmd_canvas_role(MMD_STYLE_NOTE);
            mmd_canvas_text(px, py, 0.5, 0, 0.8, "no value");
            continue;
        }
        mmd_canvas_pen(mmd_style_series(t->e[k] >= 0 ? 0 : 1));
        plfill(4, bx, by);
        snprintf(v, sizeof v, "%+.3g", t->e[k]);
        mmd_canvas_to_page(t->e[k], yy, &px, &py);
        mmd_canvas_role(MMD_STYLE_INK);
        mmd_canvas_text(px + (t->e[k] >= 0 ? 6 : -6), py, t->e[k] >= 0 ? 0 : 1,
                        0, 0.8, v);
    }
    {
        double zx[2] = {0, 0}, zy[2] = {-0.5, (double)t->n - 0.5};
        mmd_canvas_role(MMD_STYLE_AXIS);
        plline(2, zx, zy);
    }
}

/* ---- the pictures ---------------------------------------------------- */

/* The lines against key kx: per value of the series key, the metrics of
 * the panels.  Returns the number of series; bufs are allocated. */
static size_t make_series(const struct mmd_study *s,
                          const struct mmd_study_result *r, size_t kx,
                          const int *metric, int panels, struct series *out,
                          size_t *idx, int with_mark)
{
    int ky = mmd_study_series_key(s, kx);
    size_t ny = ky >= 0 ? s->keys[ky].n : 1, ns = 0;

    for (size_t y = 0; y < ny && ns < MAX_SERIES; y++) {
        struct series *se = &out[ns];
        size_t n = mmd_study_series(s, kx, ky, y, idx);
        if (n == 0)
            continue;
        se->n = n;
        se->x = mmd_xcalloc(n, sizeof *se->x);
        se->y = mmd_xcalloc((size_t)panels * s->n_cases, sizeof *se->y);
        if (!se->x || !se->y) {
            free(se->x);
            free(se->y);
            break;
        }
        for (size_t j = 0; j < n; j++) {
            se->x[j] = mmd_study_case_number(&s->cases[idx[j]],
                                             s->keys[kx].key);
            for (int p = 0; p < panels; p++)
                se->y[(size_t)p * s->n_cases + j] = r[idx[j]].metric[metric[p]];
        }
        if (ky >= 0)
            snprintf(se->label, sizeof se->label, "%s = %s", s->keys[ky].name,
                     s->keys[ky].values[y]);
        else
            snprintf(se->label, sizeof se->label, "%.127s", s->name);
        se->mark = NAN;
        se->note[0] = '\0';
        if (with_mark) {
            double *k = mmd_xmalloc(2 * n * sizeof *k), vc;
            int kind;
            if (k) {
                for (size_t j = 0; j < n; j++) {
                    k[j] = r[idx[j]].metric[MMD_SM_UNDERSTEER_GRADIENT];
                    k[n + j] = r[idx[j]].ackermann_deg_per_g;
                }
                kind = mmd_study_char_speed(n, se->x, k, k + n, &vc);
                if (kind != 0) {
                    se->mark = vc;
                    snprintf(se->note, sizeof se->note,
                             "%s %.0f km/h, dashed",
                             kind > 0 ? "V_char" : "V_crit", vc);
                } else if (isfinite(vc)) {
                    snprintf(se->note, sizeof se->note,
                             "%s ~%.0f km/h, out of range",
                             k[0] > 0 ? "V_char" : "V_crit", vc);
                }
                free(k);
            }
        }
        ns++;
    }
    return ns;
}

static void free_series(struct series *s, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        free(s[k].x);
        free(s[k].y);
    }
}

static int by_magnitude(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    double ax = isfinite(x) ? fabs(x) : -1, ay = isfinite(y) ? fabs(y) : -1;
    return (ay > ax) - (ay < ax);
}

int mmd_study_plot(const struct mmd_study *s,
                   const struct mmd_study_result *r, const char *dir,
                   char *err, size_t errlen)
{
    char pdir[4200], stem[4400], title[512], xlabel[256];
    struct series se[MAX_SERIES];
    size_t *idx = mmd_xmalloc((s->n_cases ? s->n_cases : 1) * sizeof *idx);
    int rc = 0;

    snprintf(pdir, sizeof pdir, "%s/plots", dir);
    if (!idx || mmd_make_dirs(pdir, err, errlen) < 0) {
        if (!idx)
            mmd_nomem_printf(err, errlen, "out of memory");
        free(idx);
        return -1;
    }
    for (size_t kx = 0; kx < s->n_keys && rc == 0; kx++) {
        const struct mmd_study_key *k = &s->keys[kx];
        int is_speed = strcmp(k->name, "speed_kph") == 0, later = 0;
        if (!k->numeric || k->n < 2)
            continue;
        /* Zipped keys move together: plot against the first of them. */
        for (size_t j = 0; j < kx && k->group >= 0; j++)
            later |= s->keys[j].group == k->group;
        if (later)
            continue;
        if (is_speed)
            snprintf(xlabel, sizeof xlabel, "speed [km/h]");
        else if (k->unit[0])
            snprintf(xlabel, sizeof xlabel, "%s [%s]", k->name, k->unit);
        else
            snprintf(xlabel, sizeof xlabel, "%s", k->name);
        for (size_t j = kx + 1; j < s->n_keys && k->group >= 0; j++)
            if (s->keys[j].group == k->group)
                snprintf(xlabel + strlen(xlabel), sizeof xlabel - strlen(xlabel),
                         ", with %s", s->keys[j].name);
        for (int m = 0; m < MMD_SM_COUNT && rc == 0; m++) {
            struct chart c = {0};
            size_t ns = make_series(s, r, kx, &m, 1, se, idx, 0);
            snprintf(title, sizeof title, "%s: %s", s->name, metric_label[m]);
            c.title = title;
            c.xlabel = xlabel;
            c.n_series = ns;
            c.s = se;
            c.panels = 1;
            c.ylabel[0] = metric_label[m];
            c.n_cases = s->n_cases;
            snprintf(stem, sizeof stem, "%s/%s-vs-%s", pdir,
                     mmd_study_metric_names[m], k->name);
            rc = mmd_page_emit(stem, &page, draw_chart, &c, err, errlen);
            free_series(se, ns);
        }
        if (is_speed && rc == 0) {
            static const int pm[3] = {MMD_SM_UNDERSTEER_GRADIENT,
                                      MMD_SM_STABILITY, MMD_SM_CONTROL};
            struct chart c = {0};
            size_t ns = make_series(s, r, kx, pm, 3, se, idx, 1);
            snprintf(title, sizeof title, "%s: against speed", s->name);
            c.title = title;
            c.xlabel = xlabel;
            c.n_series = ns;
            c.s = se;
            c.panels = 3;
            for (int p = 0; p < 3; p++) {
                c.metric[p] = pm[p];
                c.ylabel[p] = metric_label[pm[p]];
            }
            c.n_cases = s->n_cases;
            snprintf(stem, sizeof stem, "%s/speed", pdir);
            rc = mmd_page_emit(stem, &tall, draw_chart, &c, err, errlen);
            free_series(se, ns);
        }
    }
    for (int m = 0; m < MMD_SM_COUNT && rc == 0 && s->n_sens > 0; m++) {
        struct tornado t = {0};
        double pair[MMD_STUDY_MAX_KEYS][2];
        snprintf(title, sizeof title, "%s: sensitivity of the %s", s->name,
                 metric_label[m]);
        t.title = title;
        t.n = s->n_sens;
        for (size_t k = 0; k < s->n_sens; k++) {
            double d;
            mmd_study_sensitivity(s, r, k, m, &d, &pair[k][0]);
            pair[k][1] = (double)k;
        }
        qsort(pair, s->n_sens, sizeof pair[0], by_magnitude);
        for (size_t k = 0; k < s->n_sens; k++) {
            t.e[k] = pair[k][0];
            t.name[k] = s->sens[(size_t)pair[k][1]].name;
        }
        snprintf(stem, sizeof stem, "%s/tornado-%s", pdir,
                 mmd_study_metric_names[m]);
        rc = mmd_page_emit(stem, &page, draw_tornado, &t, err, errlen);
    }
    free(idx);
    return rc;
}
