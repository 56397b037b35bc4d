/*
 * course.c -- ISO 3888-1 geometry, reference line and gate check (see
 * course.h).
 */
#include "maneuver/course.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Section lengths, m (docs/models.md §3.2). */
static const double section_len[6] = {15.0, 30.0, 25.0, 25.0, 15.0, 15.0};

int mmd_course_datum_parse(const char *name)
{
    if (strcmp(name, "right_edges") == 0)
        return MMD_DATUM_RIGHT_EDGES;
    if (strcmp(name, "lane1_centre") == 0)
        return MMD_DATUM_LANE1_CENTRE;
    return -1;
}

const char *mmd_course_datum_name(int datum)
{
    return datum == MMD_DATUM_LANE1_CENTRE ? "lane1_centre" : "right_edges";
}

static int add_gates(struct mmd_course *c, int k, double spacing, char *err,
                     size_t errlen)
{
    const struct mmd_lane *ln = &c->lane[k];
    size_t n = (size_t)ceil((ln->x1 - ln->x0) / spacing - 1e-9);

    if (n < 1)
        n = 1;
    if (c->n_gates + n + 1 > MMD_COURSE_MAX_GATES) {
        snprintf(err, errlen,
                 "course: gate spacing %g m gives more than %d gates", spacing,
                 MMD_COURSE_MAX_GATES);
        return -1;
    }
    for (size_t i = 0; i <= n; i++) {
        struct mmd_gate *g = &c->gate[c->n_gates++];
        g->x = ln->x0 + (ln->x1 - ln->x0) * (double)i / (double)n;
        g->y_right = ln->y_right;
        g->y_left = ln->y_left;
        g->lane = 2 * k + 1;
    }
    return 0;
}

static double lane_centre(const struct mmd_lane *l)
{
    return 0.5 * (l->y_right + l->y_left);
}

/* The quintic S, 0 -> 1 on [0, 1]: 10 s^3 - 15 s^4 + 6 s^5. */
static double quintic(double s)
{
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

/* Where the S from lane k to lane k + 1 runs: extended by e into both
 * lanes, e from the fraction s0 of the S's length that lies before the
 * lane's end, |h| quintic(s0) = half the smaller slack (quintic rises
 * monotonically on [0, 1/2], so bisection finds s0), and no further than
 * half the shorter lane. */
static void place_s(struct mmd_course *c, int k)
{
    const struct mmd_lane *a = &c->lane[k], *b = &c->lane[k + 1];
    double h = fabs(lane_centre(b) - lane_centre(a)), gap = b->x0 - a->x1;
    double slack = 0.5 * fmin(a->y_left - a->y_right, b->y_left - b->y_right) -
                   0.5 * c->width;
    double lo = 0.0, hi = 0.5, e;

    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        if (h * quintic(mid) > 0.5 * slack)
            hi = mid;
        else
            lo = mid;
    }
    e = lo * gap / (1.0 - 2.0 * lo);
    e = fmin(e, 0.5 * fmin(a->x1 - a->x0, b->x1 - b->x0));
    c->s_x0[k] = a->x1 - e;
    c->s_x1[k] = b->x0 + e;
}

int mmd_course_iso3888_1(struct mmd_course *c, double width, double offset,
                         int datum, double gate_spacing, char *err,
                         size_t errlen)
{
    double w[3], x = 0.0;

    memset(c, 0, sizeof *c);
    if (!(width > 0.3 && width < 5.0) || !(offset > 0.0 && offset < 20.0) ||
        !(gate_spacing > 0.1)) {
        snprintf(err, errlen,
                 "course: width %g m, offset %g m or gate spacing %g m out of "
                 "range",
                 width, offset, gate_spacing);
        return -1;
    }
    if (datum != MMD_DATUM_RIGHT_EDGES && datum != MMD_DATUM_LANE1_CENTRE) {
        snprintf(err, errlen, "course: unknown offset datum %d", datum);
        return -1;
    }
    c->width = width;
    c->offset = offset;
    c->datum = datum;
    w[0] = 1.1 * width + 0.25;
    w[1] = 1.2 * width + 0.25;
    w[2] = 1.3 * width + 0.25;
    for (int s = 0; s < 6; s++) {
        if (s % 2 == 0) {
            c->lane[s / 2].x0 = x;
            c->lane[s / 2].x1 = x + section_len[s];
        }
        x += section_len[s];
    }
    c->x_end = x;

    c->lane[0].y_right = -0.5 * w[0];
    if (datum == MMD_DATUM_RIGHT_EDGES) {
        c->lane[1].y_right = c->lane[0].y_right + offset;
        c->lane[2].y_right = c->lane[0].y_right;
    } else {
        c->lane[1].y_right = offset;
        c->lane[2].y_right = -0.5 * w[2];
    }
    for (int k = 0; k < MMD_COURSE_LANES; k++)
        c->lane[k].y_left = c->lane[k].y_right + w[k];
    for (int k = 0; k < MMD_COURSE_LANES; k++)
        if (add_gates(c, k, gate_spacing, err, errlen) < 0)
            return -1;
    for (int k = 0; k + 1 < MMD_COURSE_LANES; k++)
        place_s(c, k);
    return 0;
}

double mmd_course_path(const struct mmd_course *c, double x, double *slope)
{
    double y = lane_centre(&c->lane[0]), dy = 0.0;

    for (int k = 0; k + 1 < MMD_COURSE_LANES; k++) {
        double y0 = lane_centre(&c->lane[k]);
        double h = lane_centre(&c->lane[k + 1]) - y0;
        double len = c->s_x1[k] - c->s_x0[k], s = (x - c->s_x0[k]) / len;
        if (s <= 0.0)
            break;
        if (s >= 1.0) {
            y = y0 + h;
            continue;
        }
        y = y0 + h * quintic(s);
        dy = h * 30.0 * s * s * (1.0 - s) * (1.0 - s) / len;
        break;
    }
    if (slope)
        *slope = dy;
    return y;
}

void mmd_course_check_init(const struct mmd_course *c,
                           struct mmd_gate_result *res)
{
    for (size_t g = 0; g < c->n_gates; g++) {
        res[g].crossed = 0;
        res[g].done = 0;
        res[g].clearance = NAN;
        res[g].t_min = NAN;
    }
}

/* The footprint's section by the line x = xg: [*lo, *hi] in y.  Returns 0
 * if the line misses the rectangle. */
static int section_at(const double px[4], const double py[4], double xg,
                      double *lo, double *hi)
{
    int found = 0;

    for (int e = 0; e < 4; e++) {
        int f = (e + 1) % 4;
        double x0 = px[e], x1 = px[f], y;
        if ((x0 - xg) * (x1 - xg) > 0.0)
            continue;
        if (x0 == x1) {
            /* An edge lying on the line: both ends belong to the section. */
            y = py[e] < py[f] ? py[e] : py[f];
            *lo = found && *lo < y ? *lo : y;
            y = py[e] > py[f] ? py[e] : py[f];
            *hi = found && *hi > y ? *hi : y;
            found = 1;
            continue;
        }
        y = py[e] + (py[f] - py[e]) * (xg - x0) / (x1 - x0);
        *lo = found && *lo < y ? *lo : y;
        *hi = found && *hi > y ? *hi : y;
        found = 1;
    }
    return found;
}

void mmd_course_check_pose(const struct mmd_course *c,
                           const struct mmd_footprint *fp, double t,
                           double x, double y, double psi,
                           struct mmd_gate_result *res)
{
    double cp = cos(psi), sp = sin(psi);
    /* Corners in order around the rectangle: FL, FR, RR, RL. */
    const double ax[4] = {fp->front, fp->front, -fp->rear, -fp->rear};
    const double ay[4] = {fp->half_width, -fp->half_width, -fp->half_width,
                          fp->half_width};
    double px[4], py[4];

    for (int k = 0; k < 4; k++) {
        px[k] = x + ax[k] * cp - ay[k] * sp;
        py[k] = y + ax[k] * sp + ay[k] * cp;
    }
    for (size_t g = 0; g < c->n_gates; g++) {
        const struct mmd_gate *gt = &c->gate[g];
        double lo = 0.0, hi = 0.0, clr;
        if (res[g].done)
            continue;
        if (!section_at(px, py, gt->x, &lo, &hi)) {
            res[g].done = res[g].crossed;
            continue;
        }
        clr = fmin(gt->y_left - hi, lo - gt->y_right);
        if (!res[g].crossed || clr < res[g].clearance) {
            res[g].clearance = clr;
            res[g].t_min = t;
        }
        res[g].crossed = 1;
    }
}

int mmd_gate_passed(const struct mmd_gate_result *r)
{
    return r->crossed && r->clearance >= 0.0;
}
