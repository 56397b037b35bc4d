/*
 * study_plot.c -- a study's pictures (see study.h), in DIR/plots/, each as
 * STEM.svg and STEM.png through plot_out.c, in the diagrams' style
 * (white page, light grid, Okabe-Ito series colours):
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
#include "picture/plot_out.h"
#include "base/mem.h"

/* Lines drawn per plot: the palette's strong colours. */
#define MAX_SERIES 8

enum { C_WHITE, C_BLACK, C_GRID, C_AXIS, C_NOTE, C_POS, C_NEG, C_SERIES };

static const unsigned char series_rgb[MAX_SERIES][3] = {
    {0, 114, 178}, {213, 94, 0}, {0, 158, 115}, {204, 121, 167},
    {230, 159, 0}, {86, 180, 233}, {0, 0, 0}, {120, 120, 120}};

static void palette(void)
{
    plscmap0n(C_SERIES + MAX_SERIES);
    plscol0(C_WHITE, 255, 255, 255);
    plscol0(C_BLACK, 0, 0, 0);
    plscol0(C_GRID, 225, 225, 225);
    plscol0(C_AXIS, 150, 150, 150);
    plscol0(C_NOTE, 70, 70, 70);
    plscol0(C_POS, 0, 114, 178);
    plscol0(C_NEG, 213, 94, 0);
    for (int k = 0; k < MAX_SERIES; k++)
        plscol0(C_SERIES + k, series_rgb[k][0], series_rgb[k][1],
                series_rgb[k][2]);
}

static const struct mmd_page page = {1100, 800, palette};
static const struct mmd_page tall = {1100, 1200, palette};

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
    }
    if (*y1 - *y0 < 1e-12 * fmax(1, fabs(*y0))) {
        double h = fmax(0.05 * fabs(*y0), 1e-6);
        *y0 -= h;
        *y1 += h;
    } else {
        double m = 0.06 * (*y1 - *y0);
        *y0 -= m;
        *y1 += m;
    }
}

static void panel(const struct chart *c, int p, double ybot, double ytop,
                  int last)
{
    double x0, x1, y0, y1;

    range(c, p, &x0, &x1, &y0, &y1);
    plvpor(0.11, 0.70, ybot, ytop);
    plwind(x0, x1, y0, y1);
    plsyax(5, 0); /* plain numbers down to 1e-4, no "x10^n" label */
    plcol0(C_GRID);
    plwidth(0.8);
    plbox("g", 0, 0, "g", 0, 0);
    plcol0(C_BLACK);
    plwidth(1.0);
    plschr(0, 0.85);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    plschr(0, 0.95);
    if (last)
        plmtex("b", 2.8, 0.5, 0.5, c->xlabel);
    plmtex("l", 5.0, 0.5, 0.5, c->ylabel[p]);
    if (p == 0) {
        plschr(0, 1.0);
        plmtex("t", 2.2, 0.5, 0.5, c->title);
    }
    for (size_t k = 0; k < c->n_series; k++) {
        const struct series *s = &c->s[k];
        plcol0(C_SERIES + (int)(k % MAX_SERIES));
        plwidth(2.2);
        plschr(0, 0.6);
        mmd_page_polyline(s->n, s->x, s->y + (size_t)p * c->n_cases, "●");
        if (isfinite(s->mark) && s->mark >= x0 && s->mark <= x1) {
            double mx[2] = {s->mark, s->mark}, my[2] = {y0, y1};
            plwidth(1.4);
            pllsty(2);
            plline(2, mx, my);
            pllsty(1);
        }
    }
    plwidth(1.0);
    /* The legend: a column right of the first panel, two lines a line. */
    if (p == 0)
        for (size_t k = 0; k < c->n_series; k++) {
            /* Line spacing as a fraction of the panel's height. */
            double line = c->panels == 1 ? 0.032 : 0.085;
            double fy = 1.0 - 2.6 * line * (double)k;
            plcol0(C_SERIES + (int)(k % MAX_SERIES));
            plschr(0, 0.65);
            plmtex("rv", 1.0, fy, 0.0, c->s[k].label);
            plmtex("rv", 1.0, fy - line, 0.0, c->s[k].note);
        }
    plschr(0, 1.0);
}

static void draw_chart(const void *ctx)
{
    const struct chart *c = ctx;

    pladv(0);
    if (c->panels == 1) {
        panel(c, 0, 0.12, 0.86, 1);
        return;
    }
    panel(c, 0, 0.68, 0.92, 0);
    panel(c, 1, 0.38, 0.63, 0);
    panel(c, 2, 0.08, 0.33, 1);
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
    double lim = 0;
    char v[64];

    for (size_t k = 0; k < t->n; k++)
        if (isfinite(t->e[k]))
            lim = fmax(lim, fabs(t->e[k]));
    if (!(lim > 0))
        lim = 1;
    lim *= 1.35; /* room for the value beside the longest bar */
    pladv(0);
    plvpor(0.28, 0.95, 0.12, 0.88);
    plwind(-lim, lim, -0.5, (double)t->n - 0.5);
    plcol0(C_GRID);
    plwidth(0.8);
    plbox("g", 0, 0, "", 0, 0);
    plcol0(C_BLACK);
    plwidth(1.0);
    plschr(0, 0.85);
    plbox("bcnst", 0, 0, "bc", 0, 0);
    plschr(0, 0.95);
    plmtex("b", 2.8, 0.5, 0.5,
           "elasticity d ln(metric) / d ln(key) at the base point");
    plschr(0, 1.1);
    plmtex("t", 1.5, 0.5, 0.5, t->title);
    for (size_t k = 0; k < t->n; k++) {
        double y = (double)(t->n - 1 - k), h = 0.32;
        double bx[4] = {0, t->e[k], t->e[k], 0};
        double by[4] = {y - h, y - h, y + h, y + h};
        plschr(0, 0.8);
        plcol0(C_BLACK);
        plmtex("lv", 0.8, (y + 0.5) / (double)t->n, 1.0, t->name[k]);
        if (!isfinite(t->e[k])) {
            plcol0(C_NOTE);
            plptex(0, y, 1, 0, 0.5, "no value");
            continue;
        }
        plcol0(t->e[k] >= 0 ? C_POS : C_NEG);
        plfill(4, bx, by);
        snprintf(v, sizeof v, "%+.3g", t->e[k]);
        plcol0(C_BLACK);
        plptex(t->e[k], y, 1, 0, t->e[k] >= 0 ? -0.05 : 1.05, v);
    }
    {
        double zx[2] = {0, 0}, zy[2] = {-0.5, (double)t->n - 0.5};
        plcol0(C_AXIS);
        plline(2, zx, zy);
    }
    plschr(0, 1.0);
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
