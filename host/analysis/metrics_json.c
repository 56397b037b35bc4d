/*
 * metrics_json.c -- DIR/metrics.json from an analysis (see metrics_json.h).
 */
#include "analysis/metrics_json.h"
#include "base/log.h"

#include <math.h>
#include <stdio.h>

#include <cjson/cJSON.h>

#include "analysis/dedicated.h"
#include "base/json.h"


/* A number, or null when it is not one (not computable). */
static void put_balance(cJSON *o, int understeer)
{
    if (understeer < 0)
        cJSON_AddNullToObject(o, "limit_balance");
    else
        cJSON_AddStringToObject(o, "limit_balance",
                                understeer ? "understeer" : "oversteer");
}

static void put_metrics(cJSON *o, const struct mmd_metrics *m)
{
    mmd_json_num(o, "steer_gradient_deg_per_g", m->steer_gradient_deg_per_g);
    mmd_json_num(o, "understeer_gradient_deg_per_g", m->understeer_gradient_deg_per_g);
    mmd_json_num(o, "stability_index_per_g", m->stability_index_per_g);
    mmd_json_num(o, "control_per_deg", m->control_per_deg);
    mmd_json_num(o, "max_ay_trim_g", m->max_ay_trim_g);
    mmd_json_num(o, "max_ay_g", m->max_ay_g);
    mmd_json_num(o, "cn_at_max_ay", m->cn_at_max_ay);
    put_balance(o, m->understeer);
    cJSON_AddNumberToObject(o, "slope_fit_points", (double)m->fit_points);
}

/* The curve's points of one side, outward from its start, as columns. */
static void put_trim_side(cJSON *o, const struct mmd_analysis *a, int side)
{
    static const char *const keys[] = {
        "ay_g", "delta_deg", "beta_deg", "steer_gradient_deg_per_g",
        "understeer_gradient_deg_per_g", "stability_index_per_g",
        "control_per_deg"};
    cJSON *col[7], *t = cJSON_AddObjectToObject(o, "trim_line");
    double s = side == MMD_SIDE_POS ? 1.0 : -1.0;

    for (int c = 0; c < 7; c++)
        col[c] = cJSON_AddArrayToObject(t, keys[c]);
    for (size_t m = 0; m < a->n_curve; m++) {
        size_t at = side == MMD_SIDE_POS ? a->curve_start + m
                                         : a->curve_start - m;
        if (at >= a->n_curve)
            break;
        const struct mmd_trim_point *p = &a->trim[a->curve[at]];
        double v[7] = {p->ay_g, p->delta * MMD_DEG_PER_RAD, p->beta * MMD_DEG_PER_RAD,
                       p->steer_gradient_deg_per_g,
                       p->understeer_gradient_deg_per_g,
                       p->stability_index_per_g, p->control_per_deg};
        if (!(s * p->ay_g > MMD_AY_ZERO_G))
            continue;
        for (int c = 0; c < 7; c++)
            cJSON_AddItemToArray(col[c], isfinite(v[c]) ? cJSON_CreateNumber(v[c])
                                                        : cJSON_CreateNull());
    }
}

static void put_bounds(cJSON *root, const char *key, const char *line_key,
                       const char *at_key, const struct mmd_bound_line *l,
                       size_t n)
{
    cJSON *arr = cJSON_AddArrayToObject(root, key);

    for (size_t k = 0; k < n; k++) {
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, line_key, l[k].line * MMD_DEG_PER_RAD);
        for (int s = 0; s < 2; s++) {
            const struct mmd_bound *b = &l[k].side[s];
            cJSON *o = cJSON_AddObjectToObject(e, s == MMD_SIDE_POS ? "positive"
                                                                    : "negative");
            cJSON_AddBoolToObject(o, "reached", b->reached);
            if (!b->reached)
                continue;
            mmd_json_num(o, at_key, b->at * MMD_DEG_PER_RAD);
            mmd_json_num(o, "ay_g", b->ay_g);
            mmd_json_num(o, "cn", b->cn);
            mmd_json_num(o, "force_N", b->force);
        }
        cJSON_AddItemToArray(arr, e);
    }
}

/* How every value was found when only the grid was there. */
static void put_grid_methods(cJSON *root, const struct mmd_analysis *a)
{
    cJSON *m = cJSON_AddObjectToObject(root, "methods");

    cJSON_AddStringToObject(m, "metrics_at_origin",
                            "grid: least-squares planes (see slope_fit)");
    for (int s = MMD_SIDE_POS; s >= MMD_SIDE_NEG; s--) {
        const char *side = s == MMD_SIDE_POS ? "positive" : "negative";
        char key[48];
        snprintf(key, sizeof key, "max_ay_trim_g_%s", side);
        cJSON_AddStringToObject(m, key, "grid's trim contour");
        snprintf(key, sizeof key, "max_ay_g_%s", side);
        cJSON_AddStringToObject(m, key, "grid's outermost converged point");
    }
    cJSON_AddStringToObject(m, "saturation",
                            "grid: the parabola through each grid line's "
                            "largest axle force and its two neighbours");
    cJSON_AddStringToObject(m, "trim_line", "the grid's CN = 0 contour");
    static const char *const keys[2] = {"front_saturation", "rear_saturation"};
    for (int k = 0; k < 2; k++) {
        cJSON *e, *arr = cJSON_GetObjectItemCaseSensitive(root, keys[k]);
        cJSON_ArrayForEach(e, arr)
        {
            cJSON *o;
            cJSON_ArrayForEach(o, e)
                if (cJSON_IsObject(o))
                    cJSON_AddStringToObject(o, "how", "grid");
        }
    }
    (void)a;
}

void mmd_analysis_put_grid_fit(cJSON *root, const struct mmd_analysis *g)
{
    cJSON_DeleteItemFromObjectCaseSensitive(root, "grid_fit");
    cJSON *o = cJSON_AddObjectToObject(root, "grid_fit");

    cJSON_AddStringToObject(
        o, "how",
        "the grid alone (mmd plot --refit), beside the model's values, never "
        "instead of them: metrics at AY -> 0 from least-squares planes over "
        "the grid lines through and next to the origin, trim maximum from the "
        "grid's trim contour, max AY the grid's outermost converged point");
    mmd_json_num(o, "beta_half_width_deg", g->fit_beta * MMD_DEG_PER_RAD);
    mmd_json_num(o, "delta_half_width_deg", g->fit_delta * MMD_DEG_PER_RAD);
    put_metrics(o, &g->headline);
    for (int s = MMD_SIDE_POS; s >= MMD_SIDE_NEG; s--)
        put_metrics(cJSON_AddObjectToObject(o, s == MMD_SIDE_POS ? "positive"
                                                                 : "negative"),
                    &g->side[s]);
}

int mmd_analysis_write_json(const struct mmd_diagram *d,
                            const struct mmd_analysis *a, const char *path,
                            char *err, size_t errlen)
{
    cJSON *root = cJSON_CreateObject();

    if (!root)
        goto oom;
    cJSON_AddStringToObject(root, "vehicle", d->vehicle);
    cJSON_AddStringToObject(root, "model", d->model);
    cJSON_AddStringToObject(root, "method", d->method);
    mmd_json_num(root, "speed_m_s", d->speed);
    mmd_json_num(root, "speed_kph", d->speed * MMD_KPH_PER_MPS);
    cJSON_AddNumberToObject(root, "points", (double)a->n_points);
    cJSON_AddNumberToObject(root, "converged", (double)a->n_converged);
    mmd_json_num(root, "ackermann_deg_per_g", a->ackermann_deg_per_g);
    /* no grid (mmd metrics): no plane fit either */
    cJSON *fit = a->n_points ? cJSON_AddObjectToObject(root, "slope_fit")
                             : cJSON_CreateObject();
    cJSON_AddStringToObject(
        fit, "method",
        "AY -> 0 slopes from least-squares planes AY(beta, delta) and "
        "CN(beta, delta) over the converged points with |beta| <= "
        "beta_half_width_deg and |delta| <= delta_half_width_deg (the grid "
        "lines through and next to the origin); per side only points with AY "
        "of that sign. Headline limit values are (positive - negative) / 2.");
    mmd_json_num(fit, "beta_half_width_deg", a->fit_beta * MMD_DEG_PER_RAD);
    mmd_json_num(fit, "delta_half_width_deg", a->fit_delta * MMD_DEG_PER_RAD);
    if (!a->n_points)
        cJSON_Delete(fit);
    put_metrics(root, &a->headline);
    for (int s = MMD_SIDE_POS; s >= MMD_SIDE_NEG; s--) {
        cJSON *o = cJSON_AddObjectToObject(root, s == MMD_SIDE_POS ? "positive"
                                                                   : "negative");
        put_metrics(o, &a->side[s]);
        put_trim_side(o, a, s);
    }
    cJSON *other = cJSON_AddArrayToObject(root, "trim_other_roots");
    for (size_t k = 0; k < a->n_trim; k++) {
        const struct mmd_trim_point *t = &a->trim[k];
        if (t->principal)
            continue;
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "delta_deg", t->delta * MMD_DEG_PER_RAD);
        cJSON_AddNumberToObject(e, "beta_deg", t->beta * MMD_DEG_PER_RAD);
        cJSON_AddNumberToObject(e, "ay_g", t->ay_g);
        cJSON_AddItemToArray(other, e);
    }
    put_bounds(root, "front_saturation", "beta_deg", "delta_deg", a->front,
               a->n_front);
    put_bounds(root, "rear_saturation", "delta_deg", "beta_deg", a->rear,
               a->n_rear);
    cJSON_AddStringToObject(root, "source", a->dedicated ? "model" : "grid");
    if (a->dedicated)
        mmd_dedicated_put_json(root, a);
    else
        put_grid_methods(root, a);
    return mmd_json_write(root, path, err, errlen);
oom:
    mmd_nomem_printf(err, errlen, "%s: out of memory", path);
    return -1;
}
