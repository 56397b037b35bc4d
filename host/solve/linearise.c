/*
 * linearise.c -- dedicated steady solves and their derivatives with
 * respect to steer and sideslip (see linearise.h).
 */
#include "base/log.h"
#include "solve/linearise.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin-api.h"
#include "core/point_status.h"
#include "model/call.h"
#include "core/scales.h"
#include "base/mem.h"

/* LAPACK: LU solve of a dense system with several right-hand sides. */
void dgesv_(const int *n, const int *nrhs, double *a, const int *lda,
            int *ipiv, double *b, const int *ldb, int *info);

/* Central-difference steps: relative to each unknown's typical magnitude
 * (or its value, if larger), and in rad for steer.  1e-6 balances the
 * truncation error (~h^2, 1e-12 relative) against rounding in R (~1e-16
 * |terms| / h, 1e-10 relative). */
#define H_REL 1e-6
#define H_ANGLE 1e-6   /* rad */
/* Forward differences (a Newton iteration's Jacobian): near sqrt(eps),
 * errors ~1e-7 relative for n + 2 evaluations instead of 2 n + 2. */
#define H_REL_FORWARD 1e-7
#define H_ANGLE_FORWARD 1e-7   /* rad */

int mmd_lin_init(struct mmd_lin *l, struct mmd_instance *mi,
                 const struct mmd_solver_config *cfg, char *err,
                 size_t errlen)
{
    memset(l, 0, sizeof *l);
    l->mi = mi;
    l->speed = cfg->speed;
    if (mmd_steady_solver(mi, cfg, &l->ps, err, errlen) < 0) {
        memset(&l->ps, 0, sizeof l->ps);
        return -1;
    }
    l->n = l->ps.n;
    l->nx = mi->nx;
    l->wl = mmd_moment_scale(&mi->k);
    l->z = mmd_xcalloc(l->n, sizeof *l->z);
    l->pt.y = mmd_xcalloc(mi->ny, sizeof *l->pt.y);
    l->dz[0] = mmd_xcalloc(2 * l->n, sizeof *l->dz[0]);
    l->work = mmd_xcalloc(l->n * l->n + 5 * l->n + 4 * mi->ny, sizeof *l->work);
    l->ipiv = mmd_xcalloc(l->n, sizeof *l->ipiv);
    l->y = mmd_outputs_alloc(mi->ny);
    if (!l->z || !l->pt.y || !l->dz[0] || !l->work || !l->ipiv || !l->y) {
        mmd_lin_free(l);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    l->dz[1] = l->dz[0] + l->n;
    return 0;
}

void mmd_lin_free(struct mmd_lin *l)
{
    if (l->ps.destroy)
        l->ps.destroy(l->ps.ctx);
    free(l->z);
    free(l->pt.y);
    free(l->dz[0]);
    free(l->work);
    free(l->ipiv);
    free(l->y);
    memset(l, 0, sizeof *l);
}

int mmd_lin_solve(struct mmd_lin *l, double steer, double beta,
                  const double *z0)
{
    struct mmd_point_solver *ps = &l->ps;
    double *y = l->pt.y;
    int rc;

    struct mmd_op op = {l->speed, beta, steer, 0.0};

    memset(&l->pt, 0, sizeof l->pt);
    l->pt.y = y;
    l->solves++;
    if (z0)
        memcpy(l->z, z0, l->n * sizeof *l->z);
    else if (ps->guess(ps->ctx, &op, NULL, l->z) != 0) {
        l->pt.status = MMD_POINT_MODEL_ERROR;
        l->failed++;
        return -1;
    }
    rc = ps->solve(ps->ctx, &op, l->z, &l->pt);
    l->rhs_evals += l->pt.rhs_evals;
    l->steer = steer;
    l->beta = beta;
    if (rc != 0)
        l->failed++;
    return rc == 0 ? 0 : -1;
}

/* The outputs at unknowns z and steer into y (through l->y, guarded). */
static int outputs_at(struct mmd_lin *l, const double *z, double steer,
                      double *y)
{
    double u[MMD_NUM_INPUTS] = {steer, z[l->nx], z[l->nx + 1]};
    int rc = mmd_model_outputs(l->mi, 0.0, z, u, l->y);

    if (rc == 0)
        memcpy(y, l->y, l->mi->ny * sizeof *y);
    return rc;
}

int mmd_lin_slopes(struct mmd_lin *l, int central, struct mmd_slopes *s)
{
    size_t n = l->n, ny = l->mi->ny;
    double *J = l->work, *B = J + n * n, *fp = B + 2 * n, *fm = fp + n;
    double *zt = fm + n, *yp = zt + n, *ym = yp + ny;
    const double *us = mmd_steady_unit_scale(l->ps.ctx);
    void *ctx = l->ps.ctx;
    double hr = central ? H_REL : H_REL_FORWARD;
    double ha = central ? H_ANGLE : H_ANGLE_FORWARD;
    int nn = (int)n, two = 2, info = 0;

    /* Forward differences share R(z) and y(z) as their lower point. */
    if (!central) {
        if (mmd_steady_residual(ctx, l->steer, l->beta, l->z, fm) != 0 ||
            outputs_at(l, l->z, l->steer, ym) != 0)
            return -1;
        l->rhs_evals++;
    }
    memcpy(zt, l->z, n * sizeof *zt);
    for (size_t j = 0; j < n; j++) {
        double h = hr * fmax(fabs(l->z[j]), 1.0 / us[j]);
        zt[j] = l->z[j] + h;
        int rc = mmd_steady_residual(ctx, l->steer, l->beta, zt, fp);
        l->rhs_evals++;
        if (central) {
            zt[j] = l->z[j] - h;
            rc |= mmd_steady_residual(ctx, l->steer, l->beta, zt, fm);
            l->rhs_evals++;
        }
        zt[j] = l->z[j];
        if (rc != 0)
            return -1;
        for (size_t i = 0; i < n; i++)
            J[j * n + i] = (fp[i] - fm[i]) / ((central ? 2 : 1) * h);
    }
    /* fm still holds R(z) for forward differences: it is only
     * overwritten by the central ones. */
    if (mmd_steady_residual(ctx, l->steer + ha, l->beta, l->z, fp) != 0 ||
        (central &&
         mmd_steady_residual(ctx, l->steer - ha, l->beta, l->z, fm) != 0))
        return -1;
    l->rhs_evals += central ? 2 : 1;
    for (size_t i = 0; i < n; i++) {
        B[i] = -(fp[i] - fm[i]) / ((central ? 2 : 1) * ha);
        B[n + i] = 0.0;
    }
    B[n + l->nx] = 1.0;   /* -dR/d(beta): R[nx] = atan2(vy, vx) - beta */
    /* the next dedicated solve (nearby) starts with this Jacobian */
    if (mmd_steady_set_jacobian(ctx, J) != 0)
        return -1;
    dgesv_(&nn, &two, J, &nn, l->ipiv, B, &nn, &info);
    if (info != 0)
        return -1;
    memcpy(l->dz[0], B, 2 * n * sizeof *B);
    for (int p = 0; p < 2; p++) {
        double ds = p == MMD_P_STEER ? ha : 0.0;
        for (size_t i = 0; i < n; i++)
            zt[i] = l->z[i] + ha * l->dz[p][i];
        if (outputs_at(l, zt, l->steer + ds, yp) != 0)
            return -1;
        if (central) {
            for (size_t i = 0; i < n; i++)
                zt[i] = l->z[i] - ha * l->dz[p][i];
            if (outputs_at(l, zt, l->steer - ds, ym) != 0)
                return -1;
        }
        double w = (central ? 2 : 1) * ha;
        s->ay_g[p] = (yp[MMD_OUT_AY] - ym[MMD_OUT_AY]) / (w * MMD_GRAVITY);
        s->fy_front[p] = (yp[MMD_OUT_FY_FRONT] - ym[MMD_OUT_FY_FRONT]) / w;
        s->fy_rear[p] = (yp[MMD_OUT_FY_REAR] - ym[MMD_OUT_FY_REAR]) / w;
        s->cn[p] = -l->dz[p][l->nx] / l->wl;
    }
    return 0;
}

void mmd_lin_predict(const struct mmd_lin *l, const double *z, double dsteer,
                     double dbeta, double *out)
{
    for (size_t i = 0; i < l->n; i++)
        out[i] = z[i] + l->dz[MMD_P_STEER][i] * dsteer +
                 l->dz[MMD_P_BETA][i] * dbeta;
}

int mmd_lin_grid_start(const struct mmd_lin *l, const struct mmd_diagram *d,
                       size_t i, size_t j, double *out)
{
    const struct mmd_point *p = mmd_diagram_at(d, i, j);

    if (!d->x || d->nx != l->nx || !p->converged)
        return -1;
    memcpy(out, d->x + (i * d->n_beta + j) * d->nx, l->nx * sizeof *out);
    out[l->nx] = p->mz_ext;
    out[l->nx + 1] = p->drive;
    return 0;
}
