/*
 * ssab.c -- stability and controllability margins off an MMD (see ssab.h).
 */
#include "analysis/ssab.h"

#include <math.h>

const char *mmd_margin_status_name(int status)
{
    static const char *const names[MMD_MARGIN_NUM_STATUS] = {
        "ok", "beyond", "outside", "no_bound"};

    return status >= 0 && status < MMD_MARGIN_NUM_STATUS ? names[status]
                                                         : "unknown";
}

/* The grid's range of lines (front entries are beta-lines, rear entries
 * delta-lines). */
static int inside(const struct mmd_bound_line *l, size_t n, double v)
{
    return n > 0 && v >= l[0].line && v <= l[n - 1].line;
}

/* One margin from a lookup's code and the signed distance. */
static void margin(int code, double distance, double *value, int *status)
{
    if (code < 0) {
        *value = NAN;
        *status = MMD_MARGIN_OUTSIDE;
    } else if (code > 0 || !isfinite(distance)) {
        *value = NAN;
        *status = MMD_MARGIN_NO_BOUND;
    } else {
        *value = distance;
        *status = distance >= 0.0 ? MMD_MARGIN_OK : MMD_MARGIN_BEYOND;
    }
}

void mmd_ssab_margins(const struct mmd_analysis *a, double beta,
                      double delta, double ay_g, struct mmd_margins *m)
{
    struct mmd_bound rear, front;
    double sigma;
    int in, code;

    m->side = ay_g >= 0.0 ? MMD_SIDE_POS : MMD_SIDE_NEG;
    sigma = m->side == MMD_SIDE_POS ? 1.0 : -1.0;
    /* A sample off the grid in either variable is outside the diagram,
     * even where a boundary line could still be looked up. */
    in = inside(a->front, a->n_front, beta) && inside(a->rear, a->n_rear, delta);

    code = in ? mmd_analysis_rear_bound(a, delta, m->side, &rear) : -1;
    m->beta_rear = code == 0 ? rear.at : (double)NAN;
    margin(code, sigma * (beta - m->beta_rear), &m->stability,
           &m->stability_status);

    code = in ? mmd_analysis_front_bound(a, beta, m->side, &front) : -1;
    m->delta_front = code == 0 ? front.at : (double)NAN;
    margin(code, sigma * (m->delta_front - delta), &m->control,
           &m->control_status);
}

static void take(struct mmd_margin_min *mm, size_t k, double v, int status)
{
    mm->count[status]++;
    if (isnan(v))
        return;
    if (!mm->found || v < mm->value) {
        mm->found = 1;
        mm->index = k;
        mm->value = v;
    }
}

void mmd_ssab_summarize(const struct mmd_margins *m, size_t n,
                        struct mmd_ssab_summary *s)
{
    *s = (struct mmd_ssab_summary){0};
    for (size_t k = 0; k < n; k++) {
        take(&s->stability, k, m[k].stability, m[k].stability_status);
        take(&s->control, k, m[k].control, m[k].control_status);
    }
}
