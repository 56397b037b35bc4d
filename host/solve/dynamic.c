/*
 * dynamic.c -- the paper's point solver: simulate the model with the tether
 * and speed hold until it is in steady state (SAE 2005-01-0417, Fig. 6).
 *
 * The state carried from point to point is the whole integrated vector,
 * controller integrators included, so an extrapolated start is close in
 * the tether moment too, not only in the model's states.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solve/integrator.h"
#include "model/call.h"
#include "base/log.h"
#include "core/scales.h"
#include "solve/solver.h"
#include "base/mem.h"

/* Steps per point before it is given up: a converging point takes tens,
 * a cold start a few hundred. */
#define MAX_STEPS 20000

struct dynamic {
    struct mmd_instance *mi;
    struct mmd_controller c;
    struct mmd_converge conv;
    struct mmd_integrator *in;
    double nominal[CTRL_NUM_STATES];
    double *rate;   /* n */
    double *nom;    /* n: nominal of every integrated state */
    double u[MMD_NUM_INPUTS];
    double wl;      /* W l, N.m */
    double rtol, rtol_transient;
    int fresh;      /* the next solve forms its own Jacobian          */
    int cold;       /* ... and starts from the model's guess          */
};

static void law_inputs(void *ctx, double t, const double *xh, const double *y,
                       double *u)
{
    (void)t;
    mmd_controller_inputs(ctx, xh, y, u);
}

static void law_derivs(void *ctx, double t, const double *xh, const double *y,
                       const double *u, double *xh_dot)
{
    (void)t;
    (void)u;
    mmd_controller_derivs(ctx, xh, y, xh_dot);
}

static int dyn_guess(void *ctx, const struct mmd_op *op,
                     const struct mmd_point *near, double *X)
{
    struct dynamic *d = ctx;
    struct mmd_op at = *op;
    int rc;

    at.yaw_rate = near ? near->y[MMD_OUT_R] : 0.0;
    rc = mmd_model_initial_state(d->mi, &at, X);

    d->c.speed = op->speed;
    d->c.beta_ref = op->beta;
    d->fresh = d->cold = 1;
    mmd_controller_preload(&d->c, op->beta, d->c.speed,
                           near ? near->mz_ext : 0.0, near ? near->drive : 0.0,
                           X + d->mi->nx);
    return rc;
}

static void dyn_forget(void *ctx)
{
    ((struct dynamic *)ctx)->fresh = 1;
}

static double scaled_rate(const struct dynamic *d, size_t n)
{
    double worst = 0.0;

    for (size_t i = 0; i < n; i++) {
        double r = fabs(d->rate[i]) / d->nom[i];
        if (!(r <= worst))   /* also catches NaN */
            worst = r;
    }
    return worst;
}

static int dyn_solve(void *ctx, const struct mmd_op *op, double *X,
                     struct mmd_point *pt)
{
    struct dynamic *d = ctx;
    size_t n = mmd_integrator_size(d->in);
    long evals0 = mmd_integrator_rhs_evals(d->in);
    long steps0 = mmd_integrator_steps(d->in);
    double t = 0.0, cn_prev[2] = {NAN, NAN}, ay_prev[2] = {NAN, NAN};
    int converged = 0, settled;

    d->c.speed = op->speed;
    d->c.beta_ref = op->beta;
    d->c.steer = op->steer;
    pt->status = MMD_POINT_TIMEOUT;
    /* A warm start is near its steady state: begin with a step that suits
     * the settling rather than CVODE's tolerance-scaled guess (about 10%
     * fewer steps on the paper grid); a cold start keeps the guess. */
    if (mmd_integrator_reset(d->in, 0.0, X, !d->fresh, d->cold ? 0.0 : 0.02) < 0) {
        pt->status = MMD_POINT_INTEGRATOR_FAILURE;
        return -1;
    }
    d->fresh = d->cold = 0;
    /* Only where the settling ends counts, not the path to it: until the
     * rates are down to 10 tol_rate (or a tenth of t_max has passed) the
     * integrator runs at rtol_transient, which lets BDF take long steps
     * through the ride and controller transients (and damp them); then at
     * rtol, whose noise floor the CN and AY stationarity test needs. */
    settled = d->rtol_transient <= d->rtol;
    mmd_integrator_tolerance(d->in, settled ? d->rtol : d->rtol_transient);
    while (t < d->conv.t_max) {
        const double *Xt;
        double b, cn, ay, rate;
        int rc;

        if (mmd_integrator_step(d->in, d->conv.t_max, &t) < 0) {
            pt->status = mmd_integrator_failure(d->in);
            break;
        }
        /* One step at a time, CVODE's own step limit never applies: a car
         * chattering on a wheel's lift-off (14-DOF, open differential)
         * took steps of nanoseconds without end. */
        if (mmd_integrator_steps(d->in) - steps0 >= MAX_STEPS) {
            pt->status = MMD_POINT_TOO_MUCH_WORK;
            break;
        }
        if (t < d->conv.t_first)
            continue;
        /* The rates come free from CVODE's history; only when they are
         * small is the model asked for beta and the tether moment. */
        if (mmd_integrator_rate(d->in, t, d->rate) < 0) {
            pt->status = MMD_POINT_INTEGRATOR_FAILURE;
            break;
        }
        rate = scaled_rate(d, n);
        if (!settled && (rate < 10.0 * d->conv.tol_rate ||
                         t > 0.1 * d->conv.t_max)) {
            settled = 1;
            mmd_integrator_tolerance(d->in, d->rtol);
        }
        if (!settled || rate >= d->conv.tol_rate) {
            cn_prev[0] = cn_prev[1] = ay_prev[0] = ay_prev[1] = NAN;
            continue;
        }
        Xt = mmd_integrator_state(d->in);
        if ((rc = mmd_integrator_eval(d->in, t, Xt, d->u, pt->y)) != 0) {
            pt->status = rc == MMD_MODEL_OVERWROTE
                             ? MMD_POINT_OVERWROTE_OUTPUTS
                             : MMD_POINT_MODEL_ERROR;
            break;
        }
        b = atan2(pt->y[MMD_OUT_VY], pt->y[MMD_OUT_VX]);
        cn = -d->u[MMD_IN_MZ_EXT] / d->wl;
        ay = pt->y[MMD_OUT_AY] / MMD_GRAVITY;
        /* What the diagram shows, CN and AY, must have stopped moving over
         * the last two steps (steps are long by now): the rate test alone
         * sits on the integrator's noise floor, lambda * rtol, and one step
         * can land on the zero crossing of a small oscillation that BDF's
         * higher orders keep alive (3e-6 in CN, four steps a period). */
        if (fabs(b - op->beta) < d->conv.tol_beta &&
            fabs(cn - cn_prev[0]) < d->conv.tol_cn &&
            fabs(cn_prev[0] - cn_prev[1]) < d->conv.tol_cn &&
            fabs(ay - ay_prev[0]) < d->conv.tol_cn &&
            fabs(ay_prev[0] - ay_prev[1]) < d->conv.tol_cn) {
            converged = 1;
            break;
        }
        cn_prev[1] = cn_prev[0];
        cn_prev[0] = cn;
        ay_prev[1] = ay_prev[0];
        ay_prev[0] = ay;
    }
    memcpy(X, mmd_integrator_state(d->in), n * sizeof *X);
    pt->sim_time = t;
    pt->rhs_evals = mmd_integrator_rhs_evals(d->in) - evals0;
    pt->steps = mmd_integrator_steps(d->in) - steps0;
    if (!converged)
        return -1;
    mmd_point_accept(pt, d->u[MMD_IN_MZ_EXT], d->u[MMD_IN_DRIVE], d->wl);
    return 0;
}

static void dyn_destroy(void *ctx)
{
    struct dynamic *d = ctx;

    if (!d)
        return;
    mmd_integrator_free(d->in);
    free(d->rate);
    free(d->nom);
    free(d);
}

int mmd_dynamic_solver(struct mmd_instance *mi,
                       const struct mmd_solver_config *cfg,
                       struct mmd_point_solver *s, char *err, size_t errlen)
{
    struct dynamic *d;
    struct mmd_law law;
    size_t n = mi->nx + CTRL_NUM_STATES;

    if (mmd_model_steps(mi->m))
        return mmd_stepping_solver(mi, cfg, s, err, errlen);
    d = mmd_xcalloc(1, sizeof *d);
    if (!d)
        goto oom;
    d->mi = mi;
    d->conv = cfg->converge;
    d->wl = mmd_moment_scale(&mi->k);
    mmd_controller_gains(&d->c, &cfg->tuning, &mi->k);
    d->c.speed = cfg->speed;
    mmd_controller_nominals(&d->c, &mi->k, d->nominal);
    d->rate = mmd_xcalloc(n, sizeof *d->rate);
    d->nom = mmd_xcalloc(n, sizeof *d->nom);
    if (!d->rate || !d->nom)
        goto oom;
    for (size_t i = 0; i < mi->nx; i++)
        d->nom[i] = mi->m->states[i].nominal;
    for (size_t i = 0; i < CTRL_NUM_STATES; i++)
        d->nom[mi->nx + i] = d->nominal[i];
    law.n = CTRL_NUM_STATES;
    law.nominal = d->nominal;
    law.ctx = &d->c;
    law.inputs = law_inputs;
    law.derivs = law_derivs;
    d->rtol = cfg->rtol;
    d->rtol_transient = cfg->rtol_transient;
    d->in = mmd_integrator_create(mi, &law, cfg->rtol, err, errlen);
    if (!d->in) {
        dyn_destroy(d);
        return -1;
    }
    s->n = n;
    /* A point stops with a residual transient of its own (the 14-DOF's
     * ride modes decay at ~2 1/s), which interpolation amplifies: a
     * quartic fitted to nine neighbours took 25% fewer steps than the
     * cubic through four (14-DOF), 14% (3-DOF). */
    s->history = 9;
    s->degree = 4;
    s->ctx = d;
    s->guess = dyn_guess;
    s->forget = dyn_forget;
    s->solve = dyn_solve;
    s->destroy = dyn_destroy;
    return 0;
oom:
    mmd_nomem_printf(err, errlen, "out of memory");
    dyn_destroy(d);
    return -1;
}
