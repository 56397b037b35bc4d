/*
 * study_series.c -- reading a study's table along its keys, for the
 * tables and the plots alike: the series of cases along a varied key, the
 * characteristic speed along a speed sweep, and the sensitivities at the
 * base point (see study.h).
 */
#include "study/study.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *value_of(const struct mmd_study_case *c, const char *key)
{
    const char *v = mmd_study_case_value(c, key);
    return v ? v : "";
}

static int zipped(const struct mmd_study *s, size_t a, size_t b)
{
    return a == b || (s->keys[a].group >= 0 &&
                      s->keys[a].group == s->keys[b].group);
}

int mmd_study_series_key(const struct mmd_study *s, size_t kx)
{
    for (size_t k = 0; k < s->n_keys; k++)
        if (!zipped(s, k, kx))
            return (int)k;
    return -1;
}

static const struct mmd_study *sort_study;
static size_t sort_key;

static int by_x(const void *a, const void *b)
{
    double xa = mmd_study_case_number(&sort_study->cases[*(const size_t *)a], sort_study->keys[sort_key].key);
    double xb = mmd_study_case_number(&sort_study->cases[*(const size_t *)b], sort_study->keys[sort_key].key);
    return (xa > xb) - (xa < xb);
}

size_t mmd_study_series(const struct mmd_study *s, size_t kx, int ky,
                        size_t yv, size_t *idx)
{
    size_t n = 0;

    for (size_t i = 0; i < s->n_cases; i++) {
        const struct mmd_study_case *c = &s->cases[i];
        int take = c->in_table;
        for (size_t k = 0; k < s->n_keys && take; k++) {
            if (zipped(s, k, kx))
                continue;
            if (ky >= 0 && zipped(s, k, (size_t)ky)) {
                if (k == (size_t)ky)
                    take = strcmp(value_of(c, s->keys[k].key),
                                  s->keys[k].values[yv]) == 0;
                continue;
            }
            take = strcmp(value_of(c, s->keys[k].key), s->keys[k].values[0]) == 0;
        }
        if (take)
            idx[n++] = i;
    }
    /* Single-threaded: the tables and plots are made by one thread. */
    sort_study = s;
    sort_key = kx;
    if (s->keys[kx].numeric)
        qsort(idx, n, sizeof *idx, by_x);
    return n;
}

int mmd_study_char_speed(size_t n, const double *v_kph, const double *k_deg_g,
                         const double *ack_deg_g, double *v_out)
{
    size_t first = n;

    *v_out = NAN;
    for (size_t i = 0; i < n; i++)
        if (isfinite(k_deg_g[i]) && isfinite(ack_deg_g[i]) && k_deg_g[i] != 0) {
            first = i;
            break;
        }
    if (first == n)
        return 0;
    /* f = |K| - l g / V^2 rises through 0 at the characteristic speed. */
    for (size_t i = first; i + 1 < n; i++) {
        double f0 = fabs(k_deg_g[i]) - ack_deg_g[i];
        double f1 = fabs(k_deg_g[i + 1]) - ack_deg_g[i + 1];
        if (!isfinite(f0) || !isfinite(f1) || (f0 > 0) == (f1 > 0) ||
            (k_deg_g[i] > 0) != (k_deg_g[i + 1] > 0))
            continue;
        *v_out = v_kph[i] + (v_kph[i + 1] - v_kph[i]) * f0 / (f0 - f1);
        return k_deg_g[i] > 0 ? 1 : -1;
    }
    /* Outside the range: sqrt(l g / |K|) with l g = ack V^2. */
    *v_out = v_kph[first] * sqrt(ack_deg_g[first] / fabs(k_deg_g[first]));
    return 0;
}

int mmd_study_sensitivity(const struct mmd_study *s,
                          const struct mmd_study_result *r, size_t k, int m,
                          double *deriv, double *elasticity)
{
    const struct mmd_study_sens *z = &s->sens[k];
    double f0 = r[z->i_base].metric[m];
    double fm = r[z->i_minus].metric[m];
    double fp = r[z->i_plus].metric[m];
    double xm = mmd_study_case_number(&s->cases[z->i_minus], z->key);
    double xp = mmd_study_case_number(&s->cases[z->i_plus], z->key);

    *deriv = (fp - fm) / (xp - xm);
    /* d ln(metric) / d ln(key), at the base point. */
    *elasticity = f0 != 0 ? *deriv * z->base / f0 : (double)NAN;
    return 0;
}
