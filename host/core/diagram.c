/*
 * diagram.c -- the in-memory MMD and its CSV file (see diagram.h).
 */
#include "core/diagram.h"
#include "base/log.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/atomic.h"
#include "base/fmt.h"
#include "core/reserved.h"
#include "base/mem.h"

int mmd_diagram_alloc(struct mmd_diagram *d, size_t n_steer, size_t n_beta,
                      size_t n_out)
{
    size_t n = n_steer * n_beta, ny = n * n_out;
    double *y;

    memset(d, 0, sizeof *d);
    d->n_steer = n_steer;
    d->n_beta = n_beta;
    d->n_out = n_out;
    d->steer = mmd_xcalloc(n_steer ? n_steer : 1, sizeof *d->steer);
    d->beta = mmd_xcalloc(n_beta ? n_beta : 1, sizeof *d->beta);
    d->out_name = mmd_xcalloc(n_out ? n_out : 1, sizeof *d->out_name);
    d->out_unit = mmd_xcalloc(n_out ? n_out : 1, sizeof *d->out_unit);
    d->pt = mmd_xcalloc(n ? n : 1, sizeof *d->pt);
    y = mmd_xcalloc(ny > 0 ? ny : 1, sizeof *y);
    if (!d->steer || !d->beta || !d->out_name || !d->out_unit || !d->pt || !y) {
        free(y);
        mmd_diagram_free(d);
        return -1;
    }
    for (size_t i = 0; i < n; i++)
        d->pt[i].y = y + i * n_out;
    d->pt[0].y = y;   /* also when there are no points: freed through it */
    return 0;
}

void mmd_diagram_free(struct mmd_diagram *d)
{
    if (d->pt)
        free(d->pt[0].y);
    free(d->pt);
    free(d->steer);
    free(d->beta);
    free(d->out_name);
    free(d->out_unit);
    free(d->x);
    memset(d, 0, sizeof *d);
}

int mmd_diagram_alloc_states(struct mmd_diagram *d, size_t nx)
{
    free(d->x);
    d->nx = nx;
    d->x = mmd_xcalloc(d->n_steer * d->n_beta * nx + 1, sizeof *d->x);
    return d->x ? 0 : -1;
}

int mmd_diagram_output(const struct mmd_diagram *d, const char *name)
{
    for (size_t i = 0; i < d->n_out; i++)
        if (strcmp(d->out_name[i], name) == 0)
            return (int)i;
    return -1;
}

/* Rows are formatted into a buffer (mmd_fmt_g, not printf: see fmt.h)
 * and written in chunks of about CHUNK bytes.  A row is at most n_out + 11
 * fields (status included: under 32 bytes) of at most MMD_FMT_G_MAX bytes
 * with its comma. */
#define CHUNK 65536
#define ROW_MAX(n_out) (((n_out) + 12) * (MMD_FMT_G_MAX + 1) + 64)

struct row {
    char *p;
};

static void put_g(struct row *r, double v, int prec)
{
    r->p += mmd_fmt_g(r->p, v, prec);
    *r->p++ = ',';
}

/* An empty cell: a value the point does not have. */
static void put_none(struct row *r)
{
    *r->p++ = ',';
}

static void put_long(struct row *r, long v)
{
    char t[24];
    size_t n = 0;
    unsigned long u = v < 0 ? 0UL - (unsigned long)v : (unsigned long)v;

    if (v < 0)
        *r->p++ = '-';
    do {
        t[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    while (n)
        *r->p++ = t[--n];
    *r->p++ = ',';
}

static void put_str(struct row *r, const char *s)
{
    size_t n = strlen(s);
    memcpy(r->p, s, n);
    r->p += n;
    *r->p++ = ',';
}

int mmd_diagram_write_csv(const struct mmd_diagram *d, const char *path,
                          char *err, size_t errlen)
{
    struct mmd_atomic_file af;
    double *factor;
    const double deg = MMD_DEG_PER_RAD;
    char name[96], *buf;
    size_t row_max = ROW_MAX(d->n_out);

    factor = mmd_xmalloc((d->n_out ? d->n_out : 1) * sizeof *factor);
    buf = mmd_xmalloc(CHUNK + row_max);
    if (!factor || !buf) {
        free(factor);
        free(buf);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    if (mmd_atomic_open(&af, path, err, errlen) < 0) {
        free(factor);
        free(buf);
        return -1;
    }
    for (const char *const *c = mmd_csv_lead_columns; *c; c++)
        mmd_atomic_printf(&af, "%s%s", c == mmd_csv_lead_columns ? "" : ",", *c);
    for (size_t k = 0; k < d->n_out; k++) {
        factor[k] = mmd_column_name(d->out_name[k], d->out_unit[k], name,
                                    sizeof name);
        mmd_atomic_printf(&af, ",%s", name);
        if (k + 1 == MMD_NUM_STD_OUTPUTS)
            for (const char *const *c = mmd_csv_host_columns; *c; c++)
                mmd_atomic_printf(&af, ",%s", *c);
    }
    fputc('\n', af.fp);
    struct row r = {buf};
    for (size_t i = 0; i < d->n_steer; i++) {
        for (size_t j = 0; j < d->n_beta; j++) {
            const struct mmd_point *p = mmd_diagram_at(d, i, j);
            /* A point that did not converge has no result: its result
             * cells are empty (never 0); converged, status, sim_time_s and
             * rhs_evals say what became of it. */
            int ok = p->converged != 0;
            put_g(&r, d->steer[i] * deg, 10);
            put_g(&r, d->steer[i] * deg * d->k.steering_ratio, 10);
            put_g(&r, d->beta[j] * deg, 10);
            ok ? put_g(&r, p->ay_g, 10) : put_none(&r);
            ok ? put_g(&r, p->cn, 10) : put_none(&r);
            put_long(&r, p->converged);
            for (size_t k = 0; k < d->n_out; k++) {
                ok ? put_g(&r, p->y[k] * factor[k], 10) : put_none(&r);
                if (k + 1 == MMD_NUM_STD_OUTPUTS) {
                    ok ? put_g(&r, p->mz_ext, 10) : put_none(&r);
                    ok ? put_g(&r, p->drive, 10) : put_none(&r);
                    put_g(&r, p->sim_time, 6);
                    put_long(&r, p->rhs_evals);
                    put_str(&r, mmd_point_status_name(p->status));
                }
            }
            r.p[-1] = '\n'; /* the last comma ends the row */
            if ((size_t)(r.p - buf) >= CHUNK) {
                fwrite(buf, 1, (size_t)(r.p - buf), af.fp);
                r.p = buf;
            }
        }
    }
    fwrite(buf, 1, (size_t)(r.p - buf), af.fp);
    free(factor);
    free(buf);
    return mmd_atomic_commit(&af, err, errlen);
}

int mmd_point_usable(const struct mmd_point *p)
{
    return p->converged && isfinite(p->ay_g) && isfinite(p->cn);
}
