/*
 * diagram_read.c -- read a computed MMD back from DIR/run.json and
 * DIR/mmd.csv (layout in diagram.h), for mmd plot, mmd compare and
 * mmd maneuver --mmd.
 *
 * run.json gives the identity, speed, constants and the output list; the
 * CSV gives the points.  The grid axes are rebuilt from the distinct delta
 * and beta values, which must fill the grid exactly once each.  Output
 * columns are matched by position (they follow the writer's order) and
 * checked by name prefix, so the reader does not have to re-derive the
 * writer's unit suffixes; only the rad -> deg conversion is undone.
 */
#include "core/diagram.h"
#include "base/log.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "base/infile.h"
#include "base/num.h"
#include "base/mem.h"
#include "core/reserved.h"

/* Longest CSV field a writer makes, with room to spare: %.12g of a
 * negative number with a three-digit exponent is 19 characters. */
#define CSV_FIELD_MAX 40


/* What run.json says, held until the grid size is known. */
struct run_info {
    char model[128], vehicle[256], method[16];
    double speed;
    struct mmd_constants k;
    size_t n_out;
    double points;       /* grid.points, the rows mmd.csv must have */
    char (*name)[64];
    char (*unit)[16];
};

/* One CSV data row; its outputs live in a separate array. */
struct row {
    double delta, beta, ay_g, cn, mz_ext, drive, sim_time;
    long rhs_evals;
    int converged;
    long line;
    enum mmd_point_status status;
};

static int json_str(const cJSON *o, const char *key, char *dst, size_t len,
                    const char *path, char *err, size_t errlen)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);

    if (!cJSON_IsString(v) || strlen(v->valuestring) >= len) {
        snprintf(err, errlen, "%s: \"%s\" missing, not a string or longer than %zu",
                 path, key, len - 1);
        return -1;
    }
    strcpy(dst, v->valuestring);
    return 0;
}

static int json_num(const cJSON *o, const char *key, double *dst,
                    const char *path, char *err, size_t errlen)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);

    if (!cJSON_IsNumber(v)) {
        snprintf(err, errlen, "%s: \"%s\" missing or not a number", path, key);
        return -1;
    }
    *dst = v->valuedouble;
    return 0;
}

static int parse_run(const cJSON *root, struct run_info *r, const char *path,
                     char *err, size_t errlen)
{
    static const struct {
        const char *key;
        size_t off;
    } kc[] = {
        {"mass_kg", offsetof(struct mmd_constants, mass)},
        {"wheelbase_m", offsetof(struct mmd_constants, wheelbase)},
        {"cg_to_front_m", offsetof(struct mmd_constants, cg_to_front)},
        {"yaw_inertia_kg_m2", offsetof(struct mmd_constants, yaw_inertia)},
        {"steering_ratio", offsetof(struct mmd_constants, steering_ratio)},
        {"wheel_radius_m", offsetof(struct mmd_constants, wheel_radius)},
        {"track_m", offsetof(struct mmd_constants, track)},
        {"width_m", offsetof(struct mmd_constants, width)},
    };
    const cJSON *model = cJSON_GetObjectItemCaseSensitive(root, "model");
    const cJSON *k = cJSON_GetObjectItemCaseSensitive(root, "constants");
    const cJSON *outs = cJSON_GetObjectItemCaseSensitive(root, "outputs");
    const cJSON *o;
    size_t n = 0;

    if (!cJSON_IsObject(model) || !cJSON_IsObject(k) || !cJSON_IsArray(outs)) {
        snprintf(err, errlen, "%s: needs objects \"model\", \"constants\" and "
                 "an array \"outputs\"", path);
        return -1;
    }
    if (json_str(model, "name", r->model, sizeof r->model, path, err, errlen) ||
        json_str(root, "vehicle", r->vehicle, sizeof r->vehicle, path, err, errlen) ||
        json_str(root, "method", r->method, sizeof r->method, path, err, errlen) ||
        json_num(root, "speed_m_s", &r->speed, path, err, errlen))
        return -1;
    for (size_t c = 0; c < sizeof kc / sizeof kc[0]; c++)
        if (json_num(k, kc[c].key, (double *)((char *)&r->k + kc[c].off), path,
                     err, errlen))
            return -1;
    if (!(r->speed > 0) || !(r->k.wheelbase > 0)) {
        snprintf(err, errlen, "%s: speed_m_s and constants.wheelbase_m must be > 0",
                 path);
        return -1;
    }
    {
        const cJSON *g = cJSON_GetObjectItemCaseSensitive(root, "grid");
        if (!cJSON_IsObject(g) ||
            json_num(g, "points", &r->points, path, err, errlen) < 0)
            return -1;
        if (!(r->points >= 1 && r->points <= 1e12)) {
            snprintf(err, errlen, "%s: grid.points %g is not a point count",
                     path, r->points);
            return -1;
        }
    }
    r->n_out = (size_t)cJSON_GetArraySize(outs);
    if (r->n_out < MMD_NUM_STD_OUTPUTS) {
        snprintf(err, errlen, "%s: \"outputs\" lists %zu outputs, fewer than the "
                 "%d standard ones", path, r->n_out, MMD_NUM_STD_OUTPUTS);
        return -1;
    }
    r->name = mmd_xcalloc(r->n_out, sizeof *r->name);
    r->unit = mmd_xcalloc(r->n_out, sizeof *r->unit);
    if (!r->name || !r->unit) {
        mmd_nomem_printf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    cJSON_ArrayForEach(o, outs) {
        char where[4300];
        snprintf(where, sizeof where, "%s: outputs[%zu]", path, n);
        /* "model_unit" is the unit in memory; a run.json without it
         * (older) has that unit in "unit" */
        if (json_str(o, "name", r->name[n], sizeof r->name[n], where, err, errlen) ||
            json_str(o, cJSON_GetObjectItemCaseSensitive(o, "model_unit")
                            ? "model_unit" : "unit",
                     r->unit[n], sizeof r->unit[n], where, err, errlen))
            return -1;
        n++;
    }
    return 0;
}

static int read_run(struct run_info *r, int dirfd, const char *path,
                    char *err, size_t errlen)
{
    char *text = mmd_infile_readat(dirfd, "run.json", path,
                                   MMD_JSON_MAX_BYTES, NULL, err, errlen);
    const char *end = NULL;
    cJSON *root;
    int rc;

    if (!text)
        return -1;
    root = cJSON_ParseWithOpts(text, &end, 1);
    if (!root) {
        long line = 1;
        const char *at = end ? end : cJSON_GetErrorPtr();
        for (const char *p = text; at && p < at && *p; p++)
            line += *p == '\n';
        snprintf(err, errlen, "%s:%ld: JSON syntax error", path, line);
        free(text);
        return -1;
    }
    rc = parse_run(root, r, path, err, errlen);
    cJSON_Delete(root);
    free(text);
    return rc;
}

/* Split a CSV line in place on commas (the writer never quotes). */
static size_t split(char *s, char **f, size_t max)
{
    size_t n = 0;

    for (;;) {
        if (n < max)
            f[n] = s;
        n++;
        s = strchr(s, ',');
        if (!s)
            return n;
        *s++ = '\0';
    }
}

/* A number as mmd.csv writes it: nan and inf for what has no value. */
static int to_double(const char *s, double *v)
{
    return mmd_num_parse_as(s, MMD_NUM_NONFINITE, v);
}

/* A result cell: empty where the point has no result (a point that did
 * not converge), read as NaN. */
static int to_result(const char *s, double *v)
{
    if (s[0] == '\0') {
        *v = NAN;
        return 0;
    }
    return to_double(s, v);
}

/* The CSV's fixed (non-output) columns. */
enum col {
    C_DELTA, C_BETA, C_AY, C_CN, C_CONV, C_MZ, C_DRIVE, C_TIME, C_EVALS,
    C_STATUS, C_HANDWHEEL, C_N
};
static const char *const col_name[C_N] = {
    "delta_deg", "beta_deg", "ay_g", "cn", "converged", "mz_ext_N_m",
    "drive_torque_N_m", "sim_time_s", "rhs_evals", "status", "handwheel_deg"};

/* Map header fields to columns: fixed ones by name, the rest in order as
 * outputs (out_col[k] = field index of output k). */
static int parse_header(char **f, size_t nf, const struct run_info *r,
                        size_t *col, size_t *out_col, const char *path,
                        char *err, size_t errlen)
{
    size_t n_extra = 0;

    for (int c = 0; c < C_N; c++)
        col[c] = SIZE_MAX;
    for (size_t k = 0; k < nf; k++) {
        int c = 0;
        while (c < C_N && strcmp(f[k], col_name[c]) != 0)
            c++;
        if (c < C_N) {
            col[c] = k;
            continue;
        }
        if (n_extra == r->n_out) {
            snprintf(err, errlen, "%s:1: column '%s' beyond the %zu outputs of "
                     "run.json", path, f[k], r->n_out);
            return -1;
        }
        size_t ln = strlen(r->name[n_extra]);
        if (strncmp(f[k], r->name[n_extra], ln) != 0 ||
            (f[k][ln] != '\0' && f[k][ln] != '_')) {
            snprintf(err, errlen, "%s:1: column '%s' where run.json has output "
                     "'%s'", path, f[k], r->name[n_extra]);
            return -1;
        }
        out_col[n_extra++] = k;
    }
    for (int c = 0; c < C_HANDWHEEL; c++)
        if (col[c] == SIZE_MAX) {
            snprintf(err, errlen, "%s:1: no column '%s'", path, col_name[c]);
            return -1;
        }
    if (n_extra != r->n_out) {
        snprintf(err, errlen, "%s:1: %zu output columns, run.json lists %zu",
                 path, n_extra, r->n_out);
        return -1;
    }
    return 0;
}

static int parse_row(char **f, const size_t *col, const size_t *out_col,
                     const double *factor, size_t n_out, struct row *rw,
                     double *y, const char *path, long line, char *err,
                     size_t errlen)
{
    static const enum col num[] = {C_DELTA, C_BETA, C_TIME, C_AY, C_CN, C_MZ,
                                   C_DRIVE};
    double *dst[] = {&rw->delta, &rw->beta, &rw->sim_time, &rw->ay_g, &rw->cn,
                     &rw->mz_ext, &rw->drive};
    const size_t n_input = 3; /* the rest are results, empty when failed */

    for (size_t c = 0; c < sizeof num / sizeof num[0]; c++)
        if ((c < n_input ? to_double : to_result)(f[col[num[c]]], dst[c]) < 0) {
            snprintf(err, errlen, "%s:%ld: %s '%s' is not a number", path, line,
                     col_name[num[c]], f[col[num[c]]]);
            return -1;
        }
    if (!isfinite(rw->delta) || !isfinite(rw->beta)) {
        snprintf(err, errlen, "%s:%ld: delta_deg and beta_deg must be finite",
                 path, line);
        return -1;
    }
    const char *cv = f[col[C_CONV]];
    if ((cv[0] != '0' && cv[0] != '1') || cv[1] != '\0') {
        snprintf(err, errlen, "%s:%ld: converged '%s' is not 0 or 1", path,
                 line, cv);
        return -1;
    }
    rw->converged = cv[0] == '1';
    if (mmd_num_parse_long(f[col[C_EVALS]], LONG_MIN, LONG_MAX,
                           &rw->rhs_evals) < 0) {
        snprintf(err, errlen, "%s:%ld: rhs_evals '%s' is not an integer", path,
                 line, f[col[C_EVALS]]);
        return -1;
    }
    /* An empty status (older files) is a point never computed. */
    rw->status = MMD_POINT_NONE;
    if (f[col[C_STATUS]][0] &&
        mmd_point_status_parse(f[col[C_STATUS]], &rw->status) < 0) {
        snprintf(err, errlen, "%s:%ld: unknown status '%.64s'", path, line,
                 f[col[C_STATUS]]);
        return -1;
    }
    for (size_t k = 0; k < n_out; k++) {
        if (to_result(f[out_col[k]], &y[k]) < 0) {
            snprintf(err, errlen, "%s:%ld: output column %zu '%s' is not a "
                     "number", path, line, out_col[k] + 1, f[out_col[k]]);
            return -1;
        }
        y[k] /= factor[k];
    }
    rw->line = line;
    return 0;
}

/* Rows and their outputs, as read. */
struct table {
    struct row *rows;
    double *y;
    size_t n, cap;
};

static int read_csv(struct table *t, const struct run_info *r, int dirfd,
                    const char *path, char *err, size_t errlen)
{
    size_t max_f = C_N + r->n_out + 1;
    /* The most a writer's row can take: every field a number of at most
     * CSV_FIELD_MAX characters (the status words are shorter). */
    double max_bytes = (r->points + 1) * (double)max_f * CSV_FIELD_MAX;
    FILE *fp = mmd_infile_openat(dirfd, "mmd.csv", path,
                                 max_bytes > SIZE_MAX ? SIZE_MAX
                                                      : (size_t)max_bytes,
                                 NULL, err, errlen);
    char *line = NULL, **f = NULL;
    size_t lcap = 0, nf_head = 0, col[C_N], *out_col = NULL;
    double *factor = NULL, bytes = 0;
    long ln = 0;
    ssize_t got;
    int rc = -1;

    if (!fp)
        return -1;
    f = mmd_xmalloc(max_f * sizeof *f);
    out_col = mmd_xmalloc(r->n_out * sizeof *out_col);
    factor = mmd_xmalloc(r->n_out * sizeof *factor);
    if (!f || !out_col || !factor) {
        mmd_nomem_printf(err, errlen, "%s: out of memory", path);
        goto done;
    }
    /* The writer shows rad as deg (rad/s as deg/s); undo that. */
    for (size_t k = 0; k < r->n_out; k++)
        mmd_column_unit(r->unit[k], &factor[k]);
    while ((got = getline(&line, &lcap, fp)) >= 0) {
        size_t len = strlen(line), nf;
        ln++;
        bytes += (double)got;
        if (bytes > max_bytes || (double)t->n >= r->points + (nf_head == 0)) {
            snprintf(err, errlen, "%s:%ld: more rows than the %.0f points of "
                     "run.json", path, ln, r->points);
            goto done;
        }
        if (len != (size_t)got) {
            snprintf(err, errlen, "%s:%ld: NUL byte in the line", path, ln);
            goto done;
        }
        while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r'))
            line[--len] = '\0';
        if (len == 0)
            continue;
        nf = split(line, f, max_f);
        if (nf_head == 0) {
            if (nf > max_f) {
                snprintf(err, errlen, "%s:%ld: %zu columns, run.json allows %zu",
                         path, ln, nf, max_f - 1);
                goto done;
            }
            if (parse_header(f, nf, r, col, out_col, path, err, errlen) < 0)
                goto done;
            nf_head = nf;
            continue;
        }
        if (nf != nf_head) {
            snprintf(err, errlen, "%s:%ld: %zu fields, the header has %zu", path,
                     ln, nf, nf_head);
            goto done;
        }
        if (t->n == t->cap) {
            size_t nc = t->cap ? 2 * t->cap : 1024;
            struct row *nr = mmd_xrealloc(t->rows, nc * sizeof *nr);
            if (nr)
                t->rows = nr;
            double *ny = nr ? mmd_xrealloc(t->y, nc * r->n_out * sizeof *ny) : NULL;
            if (!ny) {
                mmd_nomem_printf(err, errlen, "%s: out of memory", path);
                goto done;
            }
            t->y = ny;
            t->cap = nc;
        }
        if (parse_row(f, col, out_col, factor, r->n_out, &t->rows[t->n],
                      t->y + t->n * r->n_out, path, ln, err, errlen) < 0)
            goto done;
        t->n++;
    }
    if (ferror(fp))
        snprintf(err, errlen, "%s: read error", path);
    else if (nf_head == 0)
        snprintf(err, errlen, "%s: empty file", path);
    else if (t->n == 0)
        snprintf(err, errlen, "%s: no points", path);

    else
        rc = 0;
done:
    free(line);
    free(f);
    free(out_col);
    free(factor);
    fclose(fp);
    return rc;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Sorted distinct values of v[0..n-1] into u; returns their count. */
static size_t distinct(double *u, const double *v, size_t n)
{
    size_t m = 0;

    memcpy(u, v, n * sizeof *u);
    qsort(u, n, sizeof *u, cmp_double);
    for (size_t k = 0; k < n; k++)
        if (m == 0 || u[k] != u[m - 1])
            u[m++] = u[k];
    return m;
}

static size_t index_of(const double *u, size_t n, double v)
{
    const double *p = bsearch(&v, u, n, sizeof *u, cmp_double);
    return (size_t)(p - u);
}

/* Build the diagram from the rows: axes, then one point per grid cell. */
static int fill_grid(struct mmd_diagram *d, const struct table *t,
                     const struct run_info *r, const char *path, char *err,
                     size_t errlen)
{
    double *v = mmd_xmalloc(3 * t->n * sizeof *v), *ud, *ub;
    unsigned char *seen = NULL;
    size_t ns, nb;
    int rc = -1;

    if (!v) {
        mmd_nomem_printf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    ud = v + t->n;
    ub = ud + t->n;
    for (size_t k = 0; k < t->n; k++)
        v[k] = t->rows[k].delta;
    ns = distinct(ud, v, t->n);
    for (size_t k = 0; k < t->n; k++)
        v[k] = t->rows[k].beta;
    nb = distinct(ub, v, t->n);
    if (ns * nb != t->n) {
        snprintf(err, errlen, "%s: %zu points do not fill the grid of %zu delta "
                 "x %zu beta values", path, t->n, ns, nb);
        goto done;
    }
    seen = mmd_xcalloc(t->n ? t->n : 1, 1);
    if (!seen || mmd_diagram_alloc(d, ns, nb, r->n_out) < 0) {
        mmd_nomem_printf(err, errlen, "%s: out of memory", path);
        goto done;
    }
    strcpy(d->model, r->model);
    strcpy(d->vehicle, r->vehicle);
    strcpy(d->method, r->method);
    d->speed = r->speed;
    d->k = r->k;
    memcpy(d->out_name, r->name, r->n_out * sizeof *r->name);
    memcpy(d->out_unit, r->unit, r->n_out * sizeof *r->unit);
    for (size_t i = 0; i < ns; i++)
        d->steer[i] = ud[i] / MMD_DEG_PER_RAD;
    for (size_t j = 0; j < nb; j++)
        d->beta[j] = ub[j] / MMD_DEG_PER_RAD;
    for (size_t k = 0; k < t->n; k++) {
        const struct row *rw = &t->rows[k];
        size_t at = index_of(ud, ns, rw->delta) * nb + index_of(ub, nb, rw->beta);
        struct mmd_point *p = &d->pt[at];
        if (seen[at]++) {
            snprintf(err, errlen, "%s:%ld: second point at delta %g deg, beta "
                     "%g deg", path, rw->line, rw->delta, rw->beta);
            mmd_diagram_free(d);
            goto done;
        }
        p->converged = rw->converged;
        p->status = rw->status;
        p->ay_g = rw->ay_g;
        p->cn = rw->cn;
        p->mz_ext = rw->mz_ext;
        p->drive = rw->drive;
        p->sim_time = rw->sim_time;
        p->rhs_evals = rw->rhs_evals;
        memcpy(p->y, t->y + k * r->n_out, r->n_out * sizeof *p->y);
    }
    rc = 0;
done:
    free(seen);
    free(v);
    return rc;
}

int mmd_diagram_read(struct mmd_diagram *d, const char *dir, char *err,
                     size_t errlen)
{
    /* Both files through one handle on the folder: one run's pair even if
     * the folder is switched for a newer run meanwhile (outdir.h). */
    int dirfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC), rc;

    if (dirfd < 0) {
        memset(d, 0, sizeof *d);
        snprintf(err, errlen, "%s/run.json: %s", dir, strerror(errno));
        return -1;
    }
    rc = mmd_diagram_readat(d, dirfd, dir, err, errlen);
    close(dirfd);
    return rc;
}

int mmd_diagram_readat(struct mmd_diagram *d, int dirfd, const char *dir,
                       char *err, size_t errlen)
{
    struct run_info r = {0};
    struct table t = {0};
    char path[4200];
    int rc = -1;

    memset(d, 0, sizeof *d);
    snprintf(path, sizeof path, "%s/run.json", dir);
    if (read_run(&r, dirfd, path, err, errlen) < 0)
        goto done;
    snprintf(path, sizeof path, "%s/mmd.csv", dir);
    if (read_csv(&t, &r, dirfd, path, err, errlen) < 0)
        goto done;
    rc = fill_grid(d, &t, &r, path, err, errlen);
    if (rc == 0 && (double)t.n != r.points) {
        snprintf(err, errlen, "%s: %zu points, run.json says %.0f (not the "
                 "run that wrote run.json?)", path, t.n, r.points);
        mmd_diagram_free(d);
        rc = -1;
    }
done:
    free(r.name);
    free(r.unit);
    free(t.rows);
    free(t.y);
    return rc;
}
