/*
 * metrics_read.c -- a computed diagram's analysis as its metrics.json says
 * (see metrics_json.h: mmd_analysis_read).
 */
#include "analysis/metrics_json.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/infile.h"
#include "base/log.h"
#include "core/status.h"

/* A number of o, NaN for null or missing. */
static double num_of(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);

    return cJSON_IsNumber(v) ? v->valuedouble : (double)NAN;
}

static void get_metrics(const cJSON *o, struct mmd_metrics *m)
{
    const cJSON *lb = cJSON_GetObjectItemCaseSensitive(o, "limit_balance");

    m->steer_gradient_deg_per_g = num_of(o, "steer_gradient_deg_per_g");
    m->understeer_gradient_deg_per_g = num_of(o, "understeer_gradient_deg_per_g");
    m->stability_index_per_g = num_of(o, "stability_index_per_g");
    m->control_per_deg = num_of(o, "control_per_deg");
    m->max_ay_trim_g = num_of(o, "max_ay_trim_g");
    m->max_ay_g = num_of(o, "max_ay_g");
    m->cn_at_max_ay = num_of(o, "cn_at_max_ay");
    m->understeer = !cJSON_IsString(lb) ? -1
                    : strcmp(lb->valuestring, "understeer") == 0 ? 1 : 0;
    double fp = num_of(o, "slope_fit_points");
    m->fit_points = fp >= 0 ? (size_t)fp : 0;
}

/* One saturation array into l[0..n-1]; -1 when its lines are not the
 * grid's. */
static int get_bounds(const cJSON *arr, const char *line_key,
                      const char *at_key, struct mmd_bound_line *l, size_t n)
{
    const cJSON *e;
    size_t k = 0;

    if (!cJSON_IsArray(arr) || (size_t)cJSON_GetArraySize(arr) != n)
        return -1;
    cJSON_ArrayForEach(e, arr)
    {
        double line = num_of(e, line_key) * MMD_RAD_PER_DEG;
        if (!(fabs(line - l[k].line) <= 1e-9 * fmax(1.0, fabs(l[k].line))))
            return -1;
        for (int s = 0; s < 2; s++) {
            const cJSON *o = cJSON_GetObjectItemCaseSensitive(
                e, s == MMD_SIDE_POS ? "positive" : "negative");
            struct mmd_bound *b = &l[k].side[s];
            b->reached = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(o, "reached"));
            b->at = b->ay_g = b->cn = b->force = NAN;
            if (!b->reached)
                continue;
            b->at = num_of(o, at_key) * MMD_RAD_PER_DEG;
            b->ay_g = num_of(o, "ay_g");
            b->cn = num_of(o, "cn");
            b->force = num_of(o, "force_N");
        }
        k++;
    }
    return 0;
}

/* metrics.json's values into a (the grid's analysis of d); -1 with a
 * reason when the file describes another diagram. */
static int overlay(const cJSON *root, const struct mmd_diagram *d,
                   struct mmd_analysis *a, char *why, size_t whylen)
{
    const cJSON *model = cJSON_GetObjectItemCaseSensitive(root, "model");
    const cJSON *src = cJSON_GetObjectItemCaseSensitive(root, "source");
    double speed = num_of(root, "speed_m_s"), points = num_of(root, "points");

    if (!cJSON_IsString(model) || strcmp(model->valuestring, d->model) != 0 ||
        !(fabs(speed - d->speed) <= 1e-9 * d->speed) ||
        points != (double)a->n_points) {
        snprintf(why, whylen, "its model, speed or number of points is not "
                 "mmd.csv's");
        return -1;
    }
    if (get_bounds(cJSON_GetObjectItemCaseSensitive(root, "front_saturation"),
                   "beta_deg", "delta_deg", a->front, a->n_front) < 0 ||
        get_bounds(cJSON_GetObjectItemCaseSensitive(root, "rear_saturation"),
                   "delta_deg", "beta_deg", a->rear, a->n_rear) < 0) {
        snprintf(why, whylen, "its saturation lines are not mmd.csv's grid "
                 "lines");
        return -1;
    }
    get_metrics(root, &a->headline);
    get_metrics(cJSON_GetObjectItemCaseSensitive(root, "positive"),
                &a->side[MMD_SIDE_POS]);
    get_metrics(cJSON_GetObjectItemCaseSensitive(root, "negative"),
                &a->side[MMD_SIDE_NEG]);
    a->from_model = cJSON_IsString(src) && strcmp(src->valuestring, "model") == 0;
    return 0;
}

int mmd_analysis_read(const char *dir, struct mmd_diagram *d,
                      struct mmd_analysis *a, cJSON **json, char *err,
                      size_t errlen)
{
    char path[4200], why[160], *text;
    cJSON *root = NULL;
    int dirfd, rc = MMD_EXIT_CONFIG;

    if (json)
        *json = NULL;
    memset(a, 0, sizeof *a);
    /* The tables and the metrics through one handle: one run's set. */
    dirfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirfd < 0) {
        mmd_errf(err, errlen, "%s: %s", dir, strerror(errno));
        return MMD_EXIT_CONFIG;
    }
    if (mmd_diagram_readat(d, dirfd, dir, err, errlen) < 0) {
        close(dirfd);
        return MMD_EXIT_CONFIG;
    }
    if (mmd_analyze(d, a, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: %s", dir, why);
        rc = MMD_EXIT_MODEL;
        goto fail_d;
    }
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    if (faccessat(dirfd, "metrics.json", F_OK, 0) != 0 && errno == ENOENT) {
        close(dirfd);   /* a folder without one: the grid's values */
        return MMD_EXIT_OK;
    }
    if (!(text = mmd_infile_readat(dirfd, "metrics.json", path,
                                   MMD_JSON_MAX_BYTES, NULL, err, errlen)))
        goto fail;
    root = cJSON_Parse(text);
    free(text);
    if (!root) {
        mmd_errf(err, errlen, "%s: not JSON (remove it, and mmd plot %s "
                 "writes the grid's metrics)", path, dir);
        goto fail;
    }
    if (overlay(root, d, a, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s does not belong to the diagram beside it: "
                 "%s", path, why);
        goto fail;
    }
    close(dirfd);
    if (json)
        *json = root;
    else
        cJSON_Delete(root);
    return MMD_EXIT_OK;
fail:
    cJSON_Delete(root);
    mmd_analysis_free(a);
fail_d:
    mmd_diagram_free(d);
    close(dirfd);
    return rc;
}
