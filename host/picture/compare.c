/*
 * compare.c -- several computed MMDs on one picture with a zoom on the
 * maximum-AY region, and their Table 1 metrics side by side (see
 * compare.h).
 */
#include "picture/compare.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "analysis/analysis.h"
#include "analysis/metrics_json.h"
#include "base/atomic.h"
#include "core/diagram.h"
#include "base/log.h"
#include "base/outdir.h"
#include "picture/plot.h"
#include "core/status.h"

/* Speeds closer than this (relative) are the same speed. */
#define SPEED_TOL 1e-3

/* A metric row: a field of struct mmd_metrics, or the limit balance. */
static const struct row {
    const char *name, *unit;
    size_t off; /* SIZE_MAX: limit_balance */
} rows[] = {
#define M(f) offsetof(struct mmd_metrics, f)
    {"steer_gradient_deg_per_g", "deg/g", M(steer_gradient_deg_per_g)},
    {"understeer_gradient_deg_per_g", "deg/g", M(understeer_gradient_deg_per_g)},
    {"stability_index_per_g", "1/g", M(stability_index_per_g)},
    {"control_per_deg", "1/deg", M(control_per_deg)},
    {"max_ay_trim_g", "g", M(max_ay_trim_g)},
    {"max_ay_g", "g", M(max_ay_g)},
    {"cn_at_max_ay", "", M(cn_at_max_ay)},
    {"limit_balance", "", SIZE_MAX},
#undef M
};

struct entry {
    const char *dir;   /* where it is read from  */
    const char *shown; /* as the user named it   */
    char name[128];   /* column name: the folder's last component   */
    char legend[512]; /* picture legend: name, and what differs     */
    struct mmd_diagram d;
    struct mmd_analysis a;
};

/* Part 0 is the headline, 1 the AY > 0 side, 2 the AY < 0 side. */
static const char *const part_prefix[3] = {"", "positive.", "negative."};

static const struct mmd_metrics *part_of(const struct mmd_analysis *a, int part)
{
    return part == 0 ? &a->headline
                     : &a->side[part == 1 ? MMD_SIDE_POS : MMD_SIDE_NEG];
}

static double metric(const struct mmd_analysis *a, int part, const struct row *r)
{
    return *(const double *)((const char *)part_of(a, part) + r->off);
}

static const char *balance(const struct mmd_analysis *a, int part)
{
    int u = part_of(a, part)->understeer;
    return u < 0 ? "" : u ? "understeer" : "oversteer";
}

/* Where a diagram's values come from: its metrics.json's source. */
static const char *source(const struct mmd_analysis *a)
{
    return a->from_model ? "model" : "grid";
}

/* A CSV field, quoted when it needs to be (RFC 4180). */
static void csv_field(FILE *fp, const char *s)
{
    if (!strpbrk(s, ",\"\n\r")) {
        fputs(s, fp);
        return;
    }
    fputc('"', fp);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', fp);
        fputc(*s, fp);
    }
    fputc('"', fp);
}

static void num(char *buf, size_t len, double v)
{
    if (isfinite(v))
        snprintf(buf, len, "%.6g", v);
    else
        buf[0] = '\0';
}

static int write_csv(const struct entry *e, size_t n, const char *path,
                     char *err, size_t errlen)
{
    struct mmd_atomic_file af;
    char buf[64], key[300];

    if (mmd_atomic_open(&af, path, err, errlen) < 0)
        return -1;
    fputs("metric,unit", af.fp);
    for (size_t k = 0; k < n; k++) {
        fputc(',', af.fp);
        csv_field(af.fp, e[k].name);
    }
    for (size_t k = 1; k < n; k++) {
        snprintf(key, sizeof key, "%s-%s", e[k].name, e[0].name);
        fputc(',', af.fp);
        csv_field(af.fp, key);
    }
    fputc('\n', af.fp);
    fputs("speed_kph,km/h", af.fp);
    for (size_t k = 0; k < n; k++)
        mmd_atomic_printf(&af, ",%.6g", e[k].d.speed * MMD_KPH_PER_MPS);
    for (size_t k = 1; k < n; k++)
        mmd_atomic_printf(&af, ",%.6g", (e[k].d.speed - e[0].d.speed) * MMD_KPH_PER_MPS);
    fputc('\n', af.fp);
    fputs("source,", af.fp);
    for (size_t k = 0; k < n; k++)
        mmd_atomic_printf(&af, ",%s", source(&e[k].a));
    for (size_t k = 1; k < n; k++)
        fputc(',', af.fp);
    fputc('\n', af.fp);
    for (int part = 0; part < 3; part++) {
        for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) {
            mmd_atomic_printf(&af, "%s%s,%s", part_prefix[part], rows[r].name, rows[r].unit);
            for (size_t k = 0; k < n; k++) {
                if (rows[r].off == SIZE_MAX) {
                    mmd_atomic_printf(&af, ",%s", balance(&e[k].a, part));
                    continue;
                }
                num(buf, sizeof buf, metric(&e[k].a, part, &rows[r]));
                mmd_atomic_printf(&af, ",%s", buf);
            }
            for (size_t k = 1; k < n; k++) {
                buf[0] = '\0';
                if (rows[r].off != SIZE_MAX)
                    num(buf, sizeof buf, metric(&e[k].a, part, &rows[r]) -
                                             metric(&e[0].a, part, &rows[r]));
                mmd_atomic_printf(&af, ",%s", buf);
            }
            fputc('\n', af.fp);
        }
    }
    return mmd_atomic_commit(&af, err, errlen);
}

/* Markdown cell text: '|' would end the cell. */
static void md_text(FILE *fp, const char *s)
{
    for (; *s; s++) {
        if (*s == '|')
            fputc('\\', fp);
        fputc(*s, fp);
    }
}

static int write_md(const struct entry *e, size_t n, const char *path,
                    char *err, size_t errlen)
{
    struct mmd_atomic_file af;
    char buf[64];

    if (mmd_atomic_open(&af, path, err, errlen) < 0)
        return -1;
    fputs("# MMD comparison\n\n", af.fp);
    for (size_t k = 0; k < n; k++) {
        fputs("- **", af.fp);
        md_text(af.fp, e[k].name);
        fputs("**: ", af.fp);
        md_text(af.fp, e[k].shown);
        fputs(" (vehicle ", af.fp);
        md_text(af.fp, e[k].d.vehicle);
        fputs(", model ", af.fp);
        md_text(af.fp, e[k].d.model);
        mmd_atomic_printf(&af, ", %.1f km/h, %s; %zu of %zu points converged; "
                "metrics %s)\n",
                e[k].d.speed * MMD_KPH_PER_MPS, e[k].d.method, e[k].a.n_converged,
                e[k].a.n_points,
                e[k].a.from_model ? "from the model (its metrics.json)"
                                  : "from the grid only (its metrics.json says "
                                    "source grid, or it has none)");
    }
    fputs("\nThe values are each folder's metrics.json, written by the run that "
          "had the model (its `methods` say how each was found); headline limits "
          "are (positive - negative) / 2; positive.* is AY > 0, negative.* AY < 0 "
          "(signed). Differences are from the first diagram.\n\n"
          "| metric | unit |", af.fp);
    for (size_t k = 0; k < n; k++) {
        fputc(' ', af.fp);
        md_text(af.fp, e[k].name);
        fputs(" |", af.fp);
    }
    for (size_t k = 1; k < n; k++) {
        fputc(' ', af.fp);
        md_text(af.fp, e[k].name);
        fputs(" - ", af.fp);
        md_text(af.fp, e[0].name);
        fputs(" |", af.fp);
    }
    fputs("\n|---|---|", af.fp);
    for (size_t k = 1; k < 2 * n; k++)
        fputs("---:|", af.fp);
    fputc('\n', af.fp);
    for (int part = 0; part < 3; part++) {
        for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) {
            mmd_atomic_printf(&af, "| %s%s | %s |", part_prefix[part], rows[r].name,
                    rows[r].unit);
            for (size_t k = 0; k < n; k++) {
                if (rows[r].off == SIZE_MAX) {
                    const char *b = balance(&e[k].a, part);
                    mmd_atomic_printf(&af, " %s |", b[0] ? b : "n/a");
                    continue;
                }
                num(buf, sizeof buf, metric(&e[k].a, part, &rows[r]));
                mmd_atomic_printf(&af, " %s |", buf[0] ? buf : "n/a");
            }
            for (size_t k = 1; k < n; k++) {
                if (rows[r].off == SIZE_MAX) {
                    mmd_atomic_printf(&af, " %s |", strcmp(balance(&e[k].a, part),
                                                   balance(&e[0].a, part))
                                                ? "differs" : "same");
                    continue;
                }
                num(buf, sizeof buf, metric(&e[k].a, part, &rows[r]) -
                                         metric(&e[0].a, part, &rows[r]));
                mmd_atomic_printf(&af, " %s |", buf[0] ? buf : "n/a");
            }
            fputc('\n', af.fp);
        }
    }
    fputs("\nPictures: compare.svg / compare.png (all diagrams), "
          "compare-zoom.svg / compare-zoom.png (maximum-AY region).\n", af.fp);
    return mmd_atomic_commit(&af, err, errlen);
}

/* The folder's last component, "#2"... appended when names repeat. */
static void name_entries(struct entry *e, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        char buf[4096];
        size_t len;
        snprintf(buf, sizeof buf, "%s", e[k].shown);
        len = strlen(buf);
        while (len > 1 && buf[len - 1] == '/')
            buf[--len] = '\0';
        const char *base = strrchr(buf, '/');
        snprintf(e[k].name, sizeof e[k].name, "%.100s", base ? base + 1 : buf);
        for (size_t o = 0; o < k; o++)
            if (strcmp(e[o].name, e[k].name) == 0) {
                char tmp[128];
                snprintf(tmp, sizeof tmp, "%.100s#%zu", e[k].name, k + 1);
                strcpy(e[k].name, tmp);
                break;
            }
    }
    /* The legend says of each what tells it apart: its name, then the
     * model, vehicle and speed where they differ between the diagrams
     * (the title gives a common speed). */
    int models = 0, vehicles = 0, speeds = 0;
    for (size_t k = 1; k < n; k++) {
        models |= strcmp(e[k].d.model, e[0].d.model) != 0;
        vehicles |= strcmp(e[k].d.vehicle, e[0].d.vehicle) != 0;
        speeds |= fabs(e[k].d.speed - e[0].d.speed) > 1e-3 * e[0].d.speed;
    }
    for (size_t k = 0; k < n; k++) {
        size_t len = (size_t)snprintf(e[k].legend, sizeof e[k].legend, "%s",
                                      e[k].name);
        if (models && strcmp(e[k].d.model, e[k].name) && len < sizeof e[k].legend)
            len += (size_t)snprintf(e[k].legend + len, sizeof e[k].legend - len,
                                    "%s%s", len ? ": " : "", e[k].d.model);
        if (vehicles && strcmp(e[k].d.vehicle, e[k].name) && len < sizeof e[k].legend)
            len += (size_t)snprintf(e[k].legend + len, sizeof e[k].legend - len,
                                    "%s%s", models ? ", " : ": ", e[k].d.vehicle);
        if (speeds && len < sizeof e[k].legend)
            snprintf(e[k].legend + len, sizeof e[k].legend - len, "%s%.0f km/h",
                     models || vehicles ? ", " : ": ",
                     e[k].d.speed * MMD_KPH_PER_MPS);
    }
}

static int compare_entries(struct entry *e, size_t n, const char *out,
                           const char *write_dir,
                           int allow, int plots)
{
    char err[4400], stem[4200], zoom[4200], path[4200];
    const struct mmd_diagram *dp[MMD_COMPARE_MAX];
    const struct mmd_analysis *ap[MMD_COMPARE_MAX];
    const char *labels[MMD_COMPARE_MAX];

    /* Each folder's own metrics.json: the values of the run that had the
     * model, the same that run printed. */
    for (size_t k = 0; k < n; k++) {
        int rc = mmd_analysis_read(e[k].dir, &e[k].d, &e[k].a, NULL, err,
                                   sizeof err);
        if (rc != MMD_EXIT_OK) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            return rc;
        }
    }
    name_entries(e, n);
    for (size_t k = 1; k < n; k++) {
        double v0 = e[0].d.speed, v = e[k].d.speed;
        if (fabs(v - v0) <= SPEED_TOL * v0)
            continue;
        if (!allow) {
            mmd_log(MMD_LOG_ERROR, "%s is at %.2f km/h but %s at %.2f km/h: an MMD "
                    "holds for one speed (--allow-speed-mismatch compares anyway)",
                    e[0].shown, v0 * MMD_KPH_PER_MPS, e[k].shown, v * MMD_KPH_PER_MPS);
            return MMD_EXIT_MISMATCH;
        }
        mmd_log(MMD_LOG_WARNING, "comparing %s at %.2f km/h with %s at %.2f km/h",
                e[0].shown, v0 * MMD_KPH_PER_MPS, e[k].shown, v * MMD_KPH_PER_MPS);
    }
    for (size_t k = 0; k < n; k++) {
        dp[k] = &e[k].d;
        ap[k] = &e[k].a;
        labels[k] = e[k].legend;
    }
    snprintf(stem, sizeof stem, "%s/compare", write_dir);
    snprintf(zoom, sizeof zoom, "%s/compare-zoom", write_dir);
    if (mmd_make_dirs(write_dir, err, sizeof err) < 0 ||
        (plots &&
         mmd_plot_compare(n, dp, ap, labels, stem, zoom, err, sizeof err) < 0))
        goto io;
    snprintf(path, sizeof path, "%s/compare.csv", write_dir);
    if (write_csv(e, n, path, err, sizeof err) < 0)
        goto io;
    snprintf(path, sizeof path, "%s/compare.md", write_dir);
    if (write_md(e, n, path, err, sizeof err) < 0)
        goto io;
    mmd_log(MMD_LOG_INFO, "wrote %s/%scompare.md, compare.csv", out,
            plots ? "compare.{svg,png}, compare-zoom.{svg,png}, " : "");
    return MMD_EXIT_OK;
io:
    mmd_log(MMD_LOG_ERROR, "%s", err);
    return MMD_EXIT_IO;
}

int mmd_compare_into(const char *const *dirs, const char *const *shown,
                     size_t n, const char *out, const char *write_dir,
                     int allow_speed_mismatch, int plots)
{
    struct entry e[MMD_COMPARE_MAX];
    int rc;

    if (n < 2 || n > MMD_COMPARE_MAX) {
        mmd_log(MMD_LOG_ERROR, "compare: %zu diagrams given, 2 to %d expected",
                n, MMD_COMPARE_MAX);
        return MMD_EXIT_USAGE;
    }
    memset(e, 0, sizeof e);
    for (size_t k = 0; k < n; k++) {
        e[k].dir = dirs[k];
        e[k].shown = shown[k];
    }
    rc = compare_entries(e, n, out, write_dir, allow_speed_mismatch, plots);
    for (size_t k = 0; k < n; k++) {
        mmd_analysis_free(&e[k].a);
        mmd_diagram_free(&e[k].d);
    }
    return rc;
}

int mmd_compare(const char *const *dirs, size_t n, const char *out,
                int allow_speed_mismatch, int plots,
                int (*finish)(const char *aside, void *ctx), void *ctx)
{
    struct mmd_outdir od;
    char err[4400];
    int rc, busy;

    if (mmd_outdir_begin(&od, out, &busy, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    /* Inputs inside OUT (compare DIR/a DIR/b -o DIR) stay in the new set. */
    for (size_t k = 0; k < n; k++)
        if (mmd_outdir_keep(&od, dirs[k], err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            mmd_outdir_abort(&od);
            return MMD_EXIT_IO;
        }
    rc = mmd_compare_into(dirs, dirs, n, out, od.aside, allow_speed_mismatch,
                          plots);
    if (rc == MMD_EXIT_OK && finish)
        rc = finish(od.aside, ctx);
    if (rc != MMD_EXIT_OK) {
        mmd_outdir_abort(&od);
    } else if (mmd_outdir_commit(&od, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        rc = MMD_EXIT_IO;
    }
    return rc;
}
