/*
 * stepping.c -- the dynamic method on a model that brings its own solver
 * (ABI 1.3 step(), a co-simulation FMU): the host never integrates it.
 * At each communication point, every h seconds, the tether and the speed
 * hold (controller.c) compute the inputs from the outputs sampled there;
 * the model is stepped by h with them held; the loops' own states advance
 * by h (explicit Euler on the sampled error, which has the same
 * equilibrium as the continuous loops: e = 0 and |v| = V).
 *
 * Convergence is judged on the sampled outputs with the dynamic method's
 * tolerances, made step-aware: the tests are applied at checks a window
 * of W = max(h, 0.05 s) apart (about the length of the integrator's steps
 * near a steady state, so tol_cn means about what it means there): the
 * rate of every state over the last window below tol_rate (scaled by its
 * nominal), |beta - beta_ref| below tol_beta, and CN and AY (g) changed
 * by less than tol_cn over each of the last two windows.
 *
 * The state carried from point to point is X = [the model's reported
 * state | the loops' states], which the sweep extrapolates from the
 * converged neighbours.  A model whose start from x sets its whole state
 * (MMD_STEP_SETS_STATE) restarts each point from that extrapolated X: the
 * warm start that settles soonest (on the test bicycle, 0.4 s simulated
 * a point against 1.8 s from the neighbour's own state).  Otherwise a
 * model that can keep its state (MMD_STEP_CAN_KEEP) starts each point
 * from the state the last converged point of this walk kept, with the
 * loops as they were there; and after forget() (a new line) or a guess,
 * or without either, it restarts from X as closely as it can set it.
 *
 * A step the model refuses (> 0, an FMU's Discard) fails the try; the
 * point is tried again from its start with half the step, at most
 * HALVINGS times (never for a model that takes one step size only), then
 * it is given up as model_retries.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/call.h"
#include "base/log.h"
#include "base/mem.h"
#include "core/limits.h"
#include "core/scales.h"
#include "solve/solver.h"

/* Tries of a point at half the step after a refused step. */
#define HALVINGS 3
/* The window between convergence checks, s (at least one step). */
#define CHECK_WINDOW 0.05

struct stepping {
    struct mmd_instance *mi;
    struct mmd_controller c;
    struct mmd_converge conv;
    double nominal[CTRL_NUM_STATES];
    double *nom;     /* n */
    double *Xc;      /* n: X at the last check */
    double *y;       /* outputs, guarded */
    double *y_end;   /* the outputs the step() call fills */
    double *Xkept;   /* n: X where the kept state was kept */
    double *X0;      /* n: where the point's tries start */
    double u[MMD_NUM_INPUTS];
    double wl, h;
    int fixed;
    int can_keep;
    int kept;        /* a converged state is kept and follows on */
};

static int stp_guess(void *ctx, const struct mmd_op *op,
                     const struct mmd_point *near, double *X)
{
    struct stepping *d = ctx;
    struct mmd_op at = *op;
    int rc;

    at.yaw_rate = near ? near->y[MMD_OUT_R] : 0.0;
    rc = mmd_model_initial_state(d->mi, &at, X);
    d->c.speed = op->speed;
    d->c.beta_ref = op->beta;
    d->kept = 0;
    mmd_controller_preload(&d->c, op->beta, d->c.speed,
                           near ? near->mz_ext : 0.0, near ? near->drive : 0.0,
                           X + d->mi->nx);
    return rc;
}

static void stp_forget(void *ctx)
{
    ((struct stepping *)ctx)->kept = 0;
}

static enum mmd_point_status model_status(int rc)
{
    return rc == MMD_MODEL_OVERWROTE ? MMD_POINT_OVERWROTE_OUTPUTS
                                     : MMD_POINT_MODEL_ERROR;
}

/* One try at step h from X0 (not changed) into X.  Returns 1 converged,
 * 0 not, 2 a step refused. */
static int try_point(struct stepping *d, const struct mmd_op *op, double h,
                     const double *X0, double *X, struct mmd_point *pt)
{
    const struct mmd_instance *mi = d->mi;
    size_t nx = mi->nx, n = nx + CTRL_NUM_STATES;
    double *xc = X + nx, xc_dot[CTRL_NUM_STATES];
    double t = 0.0, cn_prev[2] = {NAN, NAN}, ay_prev[2] = {NAN, NAN};
    double t_check = 0.0;
    long per_check = (long)ceil(CHECK_WINDOW / h - 1e-9), since = 0;
    int rc;

    if (per_check < 1)
        per_check = 1;
    memcpy(X, X0, n * sizeof *X);
    rc = mmd_model_step_start(mi, 0.0, X, d->kept, d->y);
    pt->rhs_evals++;
    if (rc != 0) {
        pt->status = rc > 0 ? MMD_POINT_MODEL_RETRIES : model_status(rc);
        return rc > 0 ? 2 : 0;
    }
    memcpy(d->Xc, X, n * sizeof *X);
    pt->status = MMD_POINT_TIMEOUT;
    while (t < d->conv.t_max) {
        double rate = 0.0, b, cn, ay;

        mmd_controller_inputs(&d->c, xc, d->y, d->u);
        mmd_controller_derivs(&d->c, xc, d->y, xc_dot);
        rc = mmd_model_step(mi, h, d->u, X, d->y_end);
        pt->rhs_evals++;
        pt->steps++;
        if (rc != 0) {
            pt->status = rc > 0 ? MMD_POINT_MODEL_RETRIES : model_status(rc);
            return rc > 0 ? 2 : 0;
        }
        for (size_t i = 0; i < CTRL_NUM_STATES; i++)
            xc[i] += h * xc_dot[i];
        memcpy(d->y, d->y_end, mi->ny * sizeof *d->y);
        t += h;
        if (++since < per_check)
            continue;
        for (size_t i = 0; i < n; i++) {
            double r = fabs(X[i] - d->Xc[i]) / (t - t_check) / d->nom[i];
            if (!(r <= rate))   /* also catches NaN */
                rate = r;
        }
        memcpy(d->Xc, X, n * sizeof *X);
        t_check = t;
        since = 0;
        if (t < d->conv.t_first || rate >= d->conv.tol_rate) {
            cn_prev[0] = cn_prev[1] = ay_prev[0] = ay_prev[1] = NAN;
            continue;
        }
        b = atan2(d->y[MMD_OUT_VY], d->y[MMD_OUT_VX]);
        cn = -d->u[MMD_IN_MZ_EXT] / d->wl;
        ay = d->y[MMD_OUT_AY] / MMD_GRAVITY;
        if (fabs(b - op->beta) < d->conv.tol_beta &&
            fabs(cn - cn_prev[0]) < d->conv.tol_cn &&
            fabs(cn_prev[0] - cn_prev[1]) < d->conv.tol_cn &&
            fabs(ay - ay_prev[0]) < d->conv.tol_cn &&
            fabs(ay_prev[0] - ay_prev[1]) < d->conv.tol_cn) {
            pt->sim_time = t;
            return 1;
        }
        cn_prev[1] = cn_prev[0];
        cn_prev[0] = cn;
        ay_prev[1] = ay_prev[0];
        ay_prev[0] = ay;
    }
    pt->sim_time = t;
    return 0;
}

static int stp_solve(void *ctx, const struct mmd_op *op, double *X,
                     struct mmd_point *pt)
{
    struct stepping *d = ctx;
    const struct mmd_instance *mi = d->mi;
    size_t n = mi->nx + CTRL_NUM_STATES;
    double *X0 = d->X0, h = d->h;
    int r = 0;

    d->c.speed = op->speed;
    d->c.beta_ref = op->beta;
    d->c.steer = op->steer;
    pt->rhs_evals = pt->steps = 0;
    pt->sim_time = 0.0;
    /* From a kept state, the loops start where they were at it too: the
     * neighbour's converged X, consistent with the FMU's state (an
     * extrapolated tether moment on the neighbour's state starts a
     * transient that takes longer to settle). */
    memcpy(X0, d->kept ? d->Xkept : X, n * sizeof *X0);
    for (int k = 0; k <= HALVINGS; k++, h *= 0.5) {
        r = try_point(d, op, h, X0, X, pt);
        if (r != 2 || d->fixed)
            break;
    }
    if (r != 1)
        memcpy(X, X0, n * sizeof *X);
    if (r != 1) {
        d->kept = 0;
        return -1;
    }
    memcpy(pt->y, d->y, mi->ny * sizeof *pt->y);
    d->kept = d->can_keep && mmd_model_step_keep(mi) == 0;
    if (d->kept)
        memcpy(d->Xkept, X, n * sizeof *X);
    mmd_point_accept(pt, d->u[MMD_IN_MZ_EXT], d->u[MMD_IN_DRIVE], d->wl);
    return 0;
}

static void stp_destroy(void *ctx)
{
    struct stepping *d = ctx;

    if (!d)
        return;
    free(d->nom);
    free(d->Xc);
    free(d->y);
    free(d->y_end);
    free(d->Xkept);
    free(d->X0);
    free(d);
}

double mmd_stepping_comm_step(const struct mmd_model *m, double asked)
{
    if (asked > 0.0)
        return asked;
    if (m->step_size > 0.0 && isfinite(m->step_size))
        return m->step_size;
    return MMD_COMM_STEP_DEFAULT;
}

int mmd_stepping_solver(struct mmd_instance *mi,
                        const struct mmd_solver_config *cfg,
                        struct mmd_point_solver *s, char *err, size_t errlen)
{
    struct stepping *d = mmd_xcalloc(1, sizeof *d);
    size_t n = mi->nx + CTRL_NUM_STATES;

    if (!d)
        goto oom;
    d->mi = mi;
    d->conv = cfg->converge;
    d->wl = mmd_moment_scale(&mi->k);
    d->h = mmd_stepping_comm_step(mi->m, cfg->comm_step);
    d->fixed = (mi->m->step_flags & MMD_STEP_FIXED) != 0;
    /* the kept state only where a start from x would not be exact */
    d->can_keep = mmd_model_can_keep(mi->m) &&
                  !(mi->m->step_flags & MMD_STEP_SETS_STATE);
    mmd_controller_gains(&d->c, &cfg->tuning, &mi->k);
    d->c.speed = cfg->speed;
    mmd_controller_nominals(&d->c, &mi->k, d->nominal);
    d->nom = mmd_xcalloc(n, sizeof *d->nom);
    d->Xc = mmd_xcalloc(n, sizeof *d->Xc);
    d->y = mmd_outputs_alloc(mi->ny);
    d->y_end = mmd_outputs_alloc(mi->ny);
    d->Xkept = mmd_xcalloc(n, sizeof *d->Xkept);
    d->X0 = mmd_xcalloc(n, sizeof *d->X0);
    if (!d->nom || !d->Xc || !d->y || !d->y_end || !d->Xkept || !d->X0)
        goto oom;
    for (size_t i = 0; i < mi->nx; i++)
        d->nom[i] = mi->m->states[i].nominal;
    for (size_t i = 0; i < CTRL_NUM_STATES; i++)
        d->nom[mi->nx + i] = d->nominal[i];
    s->n = n;
    s->history = 9;
    s->degree = 4;
    s->ctx = d;
    s->guess = stp_guess;
    s->forget = stp_forget;
    s->solve = stp_solve;
    s->destroy = stp_destroy;
    return 0;
oom:
    mmd_nomem_printf(err, errlen, "out of memory");
    stp_destroy(d);
    return -1;
}
