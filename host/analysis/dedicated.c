/*
 * dedicated.c -- an analysis' values from dedicated steady solves (see
 * dedicated.h).
 */
#include "analysis/dedicated.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/boundary.h"
#include "solve/linearise.h"
#include "base/log.h"
#include "base/progress.h"
#include "base/json.h"
#include "base/mem.h"


static void apply_origin(const struct mmd_origin *o, struct mmd_analysis *a)
{
    if (!o->ok)
        return;
    mmd_metrics_from_slopes(&o->lin, a->ackermann_deg_per_g, &a->headline);
    /* The model is smooth at the origin: the AY -> 0 limits of both sides
     * are its derivatives there. */
    for (int s = 0; s < 2; s++)
        mmd_metrics_from_slopes(&o->lin, a->ackermann_deg_per_g, &a->side[s]);
}

static void apply_trim(const struct mmd_trim *t, struct mmd_analysis *a)
{
    for (int s = 0; s < 2; s++)
        if (t->side[s].max_found)
            a->side[s].max_ay_trim_g = t->side[s].max_ay_g;
    a->headline.max_ay_trim_g = (a->side[MMD_SIDE_POS].max_ay_trim_g -
                                 a->side[MMD_SIDE_NEG].max_ay_trim_g) / 2;
}

static void apply_maxay(const struct mmd_maxay *m, struct mmd_analysis *a)
{
    for (int s = 0; s < 2; s++) {
        const struct mmd_maxay_side *o = &m->side[s];
        double sigma = s == MMD_SIDE_POS ? 1.0 : -1.0;
        if (!o->found || o->at_limit)
            continue;
        a->side[s].max_ay_g = o->ay_g;
        a->side[s].cn_at_max_ay = o->cn;
        a->side[s].understeer = sigma * o->cn < 0;
    }
    const struct mmd_metrics *p = &a->side[MMD_SIDE_POS], *n = &a->side[MMD_SIDE_NEG];
    a->headline.max_ay_g = (p->max_ay_g - n->max_ay_g) / 2;
    a->headline.cn_at_max_ay = (p->cn_at_max_ay - n->cn_at_max_ay) / 2;
    a->headline.understeer = isfinite(a->headline.cn_at_max_ay)
        ? a->headline.cn_at_max_ay < 0 : -1;
}

int mmd_dedicated_apply(struct mmd_instance *mi,
                        const struct mmd_solver_config *cfg,
                        const struct mmd_diagram *d, struct mmd_analysis *a,
                        char *err, size_t errlen)
{
    return mmd_dedicated_apply_what(mi, cfg, d, a, MMD_DED_ALL, err, errlen);
}

int mmd_dedicated_apply_what(struct mmd_instance *mi,
                             const struct mmd_solver_config *cfg,
                             const struct mmd_diagram *d,
                             struct mmd_analysis *a, unsigned what,
                             char *err, size_t errlen)
{
    struct mmd_dedicated *x = mmd_xcalloc(1, sizeof *x);
    struct mmd_lin l;
    double t0 = mmd_now();

    if (!x) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    x->how_front = mmd_xcalloc(a->n_front + 1, sizeof *x->how_front);
    x->how_rear = mmd_xcalloc(a->n_rear + 1, sizeof *x->how_rear);
    if (!x->how_front || !x->how_rear) {
        mmd_dedicated_free(x);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    if (mmd_lin_init(&l, mi, cfg, err, errlen) < 0) {
        mmd_dedicated_free(x);
        return -1;
    }
    x->n_front = a->n_front;
    x->n_rear = a->n_rear;
    if (what & MMD_DED_MAXAY)
        what |= MMD_DED_TRIM;   /* its start: the trim line's fold */
    x->what = what;
    if (what & MMD_DED_ORIGIN) {
        mmd_origin_solve(&l, &x->origin);
        apply_origin(&x->origin, a);
    } else {
        snprintf(x->origin.status, sizeof x->origin.status, "not asked");
    }
    long s0 = l.solves, e0 = l.rhs_evals;
    if (what & MMD_DED_TRIM) {
        mmd_trim_solve(&l, a->ackermann_deg_per_g, &x->trim);
        apply_trim(&x->trim, a);
    } else {
        for (int s = 0; s < 2; s++)
            snprintf(x->trim.side[s].status, sizeof x->trim.side[s].status,
                     "not asked");
    }
    long s1 = l.solves, e1 = l.rhs_evals;
    if (what & MMD_DED_MAXAY) {
        mmd_maxay_solve(&l, d, &x->trim, &x->maxay);
        apply_maxay(&x->maxay, a);
    } else {
        for (int s = 0; s < 2; s++) {
            struct mmd_maxay_side *o = &x->maxay.side[s];
            o->ay_g = o->cn = o->delta = o->beta = o->grad_g_per_rad = NAN;
            snprintf(o->how, sizeof o->how, "not asked");
        }
    }
    long s2 = l.solves, e2 = l.rhs_evals;
    if (what & MMD_DED_BOUNDS)
        mmd_boundary_solve(&l, d, a, x->how_front, x->how_rear);
    mmd_log(MMD_LOG_DEBUG, "dedicated solves: origin %ld (%ld evaluations), "
            "trim %ld (%ld), max AY %ld (%ld), boundaries %ld (%ld)", s0, e0,
            s1 - s0, e1 - e0, s2 - s1, e2 - e1, l.solves - s2,
            l.rhs_evals - e2);
    x->solves = l.solves;
    x->failed = l.failed;
    x->rhs_evals = l.rhs_evals;
    mmd_lin_free(&l);
    x->seconds = mmd_now() - t0;
    a->dedicated = x;
    a->from_model = 1;
    return 0;
}

void mmd_dedicated_free(struct mmd_dedicated *x)
{
    if (!x)
        return;
    mmd_trim_free(&x->trim);
    free(x->how_front);
    free(x->how_rear);
    free(x);
}

static void put_slopes(cJSON *o, const char *key, const struct mmd_slopes *s)
{
    cJSON *e = cJSON_AddObjectToObject(o, key);

    mmd_json_num(e, "day_ddelta_g_per_deg", s->ay_g[MMD_P_STEER] / MMD_DEG_PER_RAD);
    mmd_json_num(e, "day_dbeta_g_per_deg", s->ay_g[MMD_P_BETA] / MMD_DEG_PER_RAD);
    mmd_json_num(e, "dcn_ddelta_per_deg", s->cn[MMD_P_STEER] / MMD_DEG_PER_RAD);
    mmd_json_num(e, "dcn_dbeta_per_deg", s->cn[MMD_P_BETA] / MMD_DEG_PER_RAD);
}

static void put_origin(cJSON *root, const struct mmd_origin *o)
{
    cJSON *e = cJSON_AddObjectToObject(root, "origin");

    cJSON_AddStringToObject(
        e, "method",
        o->ok ? "linearised at origin: derivatives of the steady state with "
                "respect to steer and sideslip at (0, 0) by the implicit "
                "function theorem on the steady-state equations KINSOL solves "
                "(every state derivative = 0, beta = beta_ref, path speed = V); "
                "the same for --method dynamic and steady, whose steady states "
                "agree; cross-checked by central differences of dedicated "
                "solves at +-h"
              : "not computed: the values are the grid's least-squares planes");
    cJSON_AddStringToObject(e, "status", o->status);
    if (!o->ok)
        return;
    put_slopes(e, "linearised", &o->lin);
    put_slopes(e, "central_differences", &o->fd);
    mmd_json_num(e, "crosscheck_step_deg", o->h * MMD_DEG_PER_RAD);
    mmd_json_num(e, "crosscheck_max_relative_difference", o->crosscheck_rel);
    mmd_json_num(e, "control_at_constant_ay_per_deg",
            o->control_at_constant_ay_per_deg);
}

static void put_trim(cJSON *side, const struct mmd_trim_side *t)
{
    static const char *const keys[] = {
        "ay_g", "delta_deg", "beta_deg", "steer_gradient_deg_per_g",
        "understeer_gradient_deg_per_g", "stability_index_per_g",
        "control_per_deg"};
    cJSON *o = cJSON_AddObjectToObject(side, "trim_solves"), *col[7];

    cJSON_AddStringToObject(
        o, "method",
        "dedicated steady solves on CN = 0 at AY levels, Newton in (delta, "
        "beta) with the linearised steady state's Jacobian; local metrics "
        "from the linearisation at each level; the largest AY where the "
        "trim line folds (d(AY)/ds = 0 along it, pseudo-arclength "
        "continuation, Illinois bracketing)");
    mmd_json_num(o, "level_step_g", MMD_TRIM_LEVEL_G);
    cJSON_AddStringToObject(o, "status", t->status);
    cJSON_AddBoolToObject(o, "max_found", t->max_found);
    mmd_json_num(o, "max_ay_g", t->max_ay_g);
    mmd_json_num(o, "max_delta_deg", t->max_delta * MMD_DEG_PER_RAD);
    mmd_json_num(o, "max_beta_deg", t->max_beta * MMD_DEG_PER_RAD);
    mmd_json_num(o, "max_dayds_g_per_rad", t->max_slope_g_per_rad);
    for (int c = 0; c < 7; c++)
        col[c] = cJSON_AddArrayToObject(o, keys[c]);
    for (size_t k = 0; k < t->n; k++) {
        const struct mmd_trim_level *lv = &t->lv[k];
        double v[7] = {lv->ay_g, lv->delta * MMD_DEG_PER_RAD, lv->beta * MMD_DEG_PER_RAD,
                       lv->m.steer_gradient_deg_per_g,
                       lv->m.understeer_gradient_deg_per_g,
                       lv->m.stability_index_per_g, lv->m.control_per_deg};
        for (int c = 0; c < 7; c++)
            cJSON_AddItemToArray(col[c], isfinite(v[c]) ? cJSON_CreateNumber(v[c])
                                                        : cJSON_CreateNull());
    }
}

static void put_maxay(cJSON *side, const struct mmd_maxay_side *m)
{
    cJSON *o = cJSON_AddObjectToObject(side, "max_ay_solve");

    cJSON_AddStringToObject(
        o, "method",
        "dedicated steady solves: the largest AY of this side over every "
        "(delta, beta) within limit_deg, where the gradient of AY vanishes "
        "(trust-region Newton on the linearised steady state's gradient, "
        "Hessian by differences of gradients), started from the trim line's "
        "fold and from the grid's outermost point, the larger kept");
    cJSON_AddStringToObject(o, "how", m->how);
    cJSON_AddBoolToObject(o, "found", m->found);
    if (m->found)
        cJSON_AddStringToObject(o, "start", m->start);
    mmd_json_num(o, "ay_g", m->ay_g);
    mmd_json_num(o, "cn", m->cn);
    mmd_json_num(o, "delta_deg", m->delta * MMD_DEG_PER_RAD);
    mmd_json_num(o, "beta_deg", m->beta * MMD_DEG_PER_RAD);
    mmd_json_num(o, "gradient_g_per_rad", m->grad_g_per_rad);
    cJSON_AddNumberToObject(o, "iterations", m->iterations);
}

/* "how" into every side of every entry of a saturation array. */
static void put_how(cJSON *root, const char *key,
                    const unsigned char (*how)[2], size_t n)
{
    cJSON *arr = cJSON_GetObjectItemCaseSensitive(root, key), *e;
    size_t k = 0;

    cJSON_ArrayForEach(e, arr)
    {
        if (k >= n)
            break;
        for (int s = 0; s < 2; s++) {
            cJSON *o = cJSON_GetObjectItemCaseSensitive(
                e, s == MMD_SIDE_POS ? "positive" : "negative");
            if (o)
                cJSON_AddStringToObject(o, "how", mmd_bound_how_name(how[k][s]));
        }
        k++;
    }
}

/* What a value that the solves did not give holds: the grid's where
 * there is a grid, nothing (null) where there is none (mmd metrics). */
static const char *fallback(const struct mmd_analysis *a, unsigned what,
                            unsigned bit, const char *grid)
{
    if (a->n_points > 0)
        return grid;
    return what & bit ? "not found (null): no grid to fall back on"
                      : "not asked (null): not in --only";
}

void mmd_dedicated_put_json(cJSON *root, const struct mmd_analysis *a)
{
    const struct mmd_dedicated *x = a->dedicated;
    cJSON *m = cJSON_AddObjectToObject(root, "methods");

    cJSON_AddStringToObject(m, "metrics_at_origin",
                            x->origin.ok ? "linearised at origin (see origin)"
                                         : fallback(a, x->what, MMD_DED_ORIGIN,
                                                    "grid (see slope_fit)"));
    for (int s = MMD_SIDE_POS; s >= MMD_SIDE_NEG; s--) {
        char key[48];
        snprintf(key, sizeof key, "max_ay_trim_g_%s",
                 s == MMD_SIDE_POS ? "positive" : "negative");
        cJSON_AddStringToObject(m, key, x->trim.side[s].max_found
                                            ? "trim solves: fold of the trim line"
                                            : fallback(a, x->what, MMD_DED_TRIM,
                                                       "grid's trim contour"));
        snprintf(key, sizeof key, "max_ay_g_%s",
                 s == MMD_SIDE_POS ? "positive" : "negative");
        const struct mmd_maxay_side *mx = &x->maxay.side[s];
        cJSON_AddStringToObject(
            m, key, mx->found && !mx->at_limit
                        ? "max AY solves: the outermost steady state (see "
                          "max_ay_solve)"
                    : mx->at_limit
                        ? fallback(a, x->what, MMD_DED_MAXAY,
                                   "grid's outermost converged point (AY "
                                   "still grows at limit_deg: no maximum "
                                   "within it, see max_ay_solve)")
                        : fallback(a, x->what, MMD_DED_MAXAY,
                                   "grid's outermost converged point (see "
                                   "max_ay_solve)"));
    }
    cJSON_AddStringToObject(
        m, "saturation",
        a->n_points == 0
            ? "not computed: the saturation boundaries are found along the "
              "grid's lines, and this run had no grid (mmd diagram finds them)"
            : "dedicated steady solves along each grid line from the grid's "
              "largest axle force, walked on past the grid if needed, the "
              "peak located by Brent's method; followed to limit_deg of "
              "sideslip (rear) or road-wheel steer (front); each side's "
              "\"how\" says how it was found");
    mmd_json_num(m, "limit_deg", MMD_BOUND_LIMIT_DEG);
    mmd_json_num(m, "peak_tolerance_deg", MMD_BOUND_XTOL_RAD * MMD_DEG_PER_RAD);
    cJSON_AddStringToObject(m, "trim_line",
                            a->n_points == 0
                                ? "no grid, so no CN = 0 contour; "
                                  "trim_solves of each side are the "
                                  "dedicated solves"
                                : "the grid's CN = 0 contour (what the "
                                  "picture draws); trim_solves of each side "
                                  "are the dedicated solves");
    put_origin(root, &x->origin);
    for (int s = MMD_SIDE_POS; s >= MMD_SIDE_NEG; s--) {
        cJSON *side = cJSON_GetObjectItemCaseSensitive(
            root, s == MMD_SIDE_POS ? "positive" : "negative");
        if (side) {
            put_trim(side, &x->trim.side[s]);
            put_maxay(side, &x->maxay.side[s]);
        }
    }
    put_how(root, "front_saturation", x->how_front, x->n_front);
    put_how(root, "rear_saturation", x->how_rear, x->n_rear);
    cJSON *c = cJSON_AddObjectToObject(root, "dedicated_solves");
    cJSON_AddNumberToObject(c, "solves", (double)x->solves);
    cJSON_AddNumberToObject(c, "failed", (double)x->failed);
    cJSON_AddNumberToObject(c, "rhs_evals", (double)x->rhs_evals);
}
