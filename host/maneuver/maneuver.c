/*
 * maneuver.c -- the manoeuvre simulation: the host's law (heading and
 * position, speed loop, driver or open-loop steer) on the integrator, and
 * the samples it records (see maneuver.h).
 */
#include "maneuver/maneuver.h"
#include "base/log.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solve/integrator.h"
#include "solve/solver.h"
#include "model/call.h"
#include "core/scales.h"
#include "base/mem.h"

enum { H_PSI = 0, H_X = 1, H_Y = 2, H_ZV = 3, H_DELTA = 4, H_MAX = 5 };

struct law_ctx {
    const struct mmd_maneuver_config *c;
    struct mmd_driver drv;
    double ratio;          /* steering ratio */
    int closed;            /* the driver steers (H_DELTA exists) */
};

const char *mmd_maneuver_type_name(int type)
{
    switch (type) {
    case MMD_MAN_STEP_STEER: return "step_steer";
    case MMD_MAN_SINE_STEER: return "sine_steer";
    default: return "lane_change";
    }
}

int mmd_maneuver_type_parse(const char *name)
{
    for (int k = MMD_MAN_LANE_CHANGE; k <= MMD_MAN_SINE_STEER; k++)
        if (strcmp(name, mmd_maneuver_type_name(k)) == 0)
            return k;
    return -1;
}

double mmd_maneuver_handwheel(const struct mmd_maneuver_config *c, double t)
{
    double s = t - c->start;

    if (s <= 0.0)
        return 0.0;
    if (c->type == MMD_MAN_STEP_STEER)
        return s >= c->ramp ? c->handwheel : c->handwheel * s / c->ramp;
    if (c->type == MMD_MAN_SINE_STEER && s < c->cycles / c->frequency)
        return c->handwheel * sin(2.0 * M_PI * c->frequency * s);
    return 0.0;
}

static void law_inputs(void *ctx, double t, const double *xh, const double *y,
                       double *u)
{
    const struct law_ctx *l = ctx;

    u[MMD_IN_STEER] = l->closed ? xh[H_DELTA]
                                : mmd_maneuver_handwheel(l->c, t) / l->ratio;
    u[MMD_IN_MZ_EXT] = 0.0;
    u[MMD_IN_DRIVE] = mmd_driver_drive(
        &l->drv, hypot(y[MMD_OUT_VX], y[MMD_OUT_VY]), xh[H_ZV]);
}

static void law_derivs(void *ctx, double t, const double *xh, const double *y,
                       const double *u, double *xh_dot)
{
    const struct law_ctx *l = ctx;
    double vx = y[MMD_OUT_VX], vy = y[MMD_OUT_VY], psi = xh[H_PSI];

    (void)t;
    (void)u;
    xh_dot[H_PSI] = y[MMD_OUT_R];
    xh_dot[H_X] = vx * cos(psi) - vy * sin(psi);
    xh_dot[H_Y] = vx * sin(psi) + vy * cos(psi);
    xh_dot[H_ZV] = l->drv.speed - hypot(vx, vy);
    if (l->closed) {
        double cmd = mmd_driver_steer_command(
            &l->drv, xh[H_X], xh[H_Y], psi + atan2(vy, vx),
            y[MMD_OUT_R] / hypot(vx, vy), xh[H_DELTA]);
        xh_dot[H_DELTA] = mmd_driver_steer_rate(&l->drv, cmd, xh[H_DELTA]);
    }
}

static int push(struct mmd_trajectory *tr, const struct mmd_sample *s)
{
    if (tr->n == tr->cap && tr->fixed)
        return -1;
    if (tr->n == tr->cap) {
        size_t cap = tr->cap ? 2 * tr->cap : 1024;
        struct mmd_sample *p = mmd_xrealloc(tr->s, cap * sizeof *p);
        if (!p)
            return -1;
        tr->s = p;
        tr->cap = cap;
    }
    tr->s[tr->n++] = *s;
    return 0;
}

/* The sample at the integrator's present state. */
static int record(struct mmd_integrator *in, struct mmd_instance *mi,
                  double t, double wl, double *u, double *y,
                  struct mmd_sample *s)
{
    const double *X = mmd_integrator_state(in), *xh = X + mi->nx;

    if (mmd_integrator_eval(in, t, X, u, y) != 0)
        return -1;
    s->t = t;
    s->x = xh[H_X];
    s->y = xh[H_Y];
    s->psi = xh[H_PSI];
    s->vx = y[MMD_OUT_VX];
    s->vy = y[MMD_OUT_VY];
    s->r = y[MMD_OUT_R];
    s->beta = atan2(s->vy, s->vx);
    s->speed = hypot(s->vx, s->vy);
    s->delta = u[MMD_IN_STEER];
    s->handwheel = s->delta * mi->k.steering_ratio;
    s->ay = y[MMD_OUT_AY];
    s->cn = y[MMD_OUT_MZ_TIRE] / wl;
    s->fy_front = y[MMD_OUT_FY_FRONT];
    s->fy_rear = y[MMD_OUT_FY_REAR];
    s->drive = u[MMD_IN_DRIVE];
    return 0;
}

/* The sample at time t from the sampled outputs y, the inputs u held
 * over the step that reached them, and the host states xh. */
static void sample_of(const struct mmd_instance *mi, double t, double wl,
                      const double *xh, const double *u, const double *y,
                      struct mmd_sample *s)
{
    s->t = t;
    s->x = xh[H_X];
    s->y = xh[H_Y];
    s->psi = xh[H_PSI];
    s->vx = y[MMD_OUT_VX];
    s->vy = y[MMD_OUT_VY];
    s->r = y[MMD_OUT_R];
    s->beta = atan2(s->vy, s->vx);
    s->speed = hypot(s->vx, s->vy);
    s->delta = u[MMD_IN_STEER];
    s->handwheel = s->delta * mi->k.steering_ratio;
    s->ay = y[MMD_OUT_AY];
    s->cn = y[MMD_OUT_MZ_TIRE] / wl;
    s->fy_front = y[MMD_OUT_FY_FRONT];
    s->fy_rear = y[MMD_OUT_FY_REAR];
    s->drive = u[MMD_IN_DRIVE];
}

/* The manoeuvre on a model that steps itself (a Co-Simulation FMU): the
 * driver's inputs from the outputs sampled at each communication point,
 * held over the step; the host states advance by the step (explicit
 * Euler); a sample is recorded at the first communication point at or
 * after each sample time. */
static int run_stepping(struct mmd_instance *mi,
                        const struct mmd_maneuver_config *c,
                        struct law_ctx *l, struct mmd_trajectory *tr,
                        double x_stop, double *X, char *err, size_t errlen)
{
    double h = mmd_stepping_comm_step(mi->m, c->comm_step);
    double wl = mmd_moment_scale(&mi->k), t = -c->settle;
    double u[MMD_NUM_INPUTS] = {0}, xh_dot[H_MAX] = {0}, *xh = X + mi->nx;
    double *y = mmd_outputs_alloc(mi->ny), *y1 = mmd_outputs_alloc(mi->ny);
    size_t nh = l->closed ? H_MAX : H_DELTA;
    int rc = 0;

    if (!y || !y1) {
        mmd_nomem_printf(err, errlen, "out of memory");
        rc = -1;
        goto out;
    }
    if (mmd_model_step_start(mi, t, X, 0, y) != 0) {
        snprintf(tr->failure, sizeof tr->failure,
                 "model_error (step_start) at t = %.3f s", t);
        rc = 1;
        goto out;
    }
    law_inputs(l, t, xh, y, u);
    for (long k = 0;; k++) {
        double tk = (double)k * c->sample;
        struct mmd_sample s;
        if (tk > c->duration + 1e-9 * c->sample)
            break;
        while (t < tk - 1e-9 * h) {
            int r;
            law_inputs(l, t, xh, y, u);
            law_derivs(l, t, xh, y, u, xh_dot);
            if ((r = mmd_model_step(mi, h, u, X, y1)) != 0) {
                snprintf(tr->failure, sizeof tr->failure, "%s at t = %.3f s",
                         r > 0 ? "model_retries (step refused)"
                         : r == MMD_MODEL_OVERWROTE ? "overwrote_outputs"
                                                    : "model_error (step)",
                         t);
                rc = 1;
                goto out;
            }
            for (size_t i = 0; i < nh; i++)
                xh[i] += h * xh_dot[i];
            memcpy(y, y1, mi->ny * sizeof *y);
            t += h;
        }
        sample_of(mi, t, wl, xh, u, y, &s);
        if (push(tr, &s) < 0) {
            mmd_nomem_printf(err, errlen, "out of memory for the trajectory");
            rc = -1;
            break;
        }
        if (s.x >= x_stop)
            break;
    }
out:
    free(y);
    free(y1);
    return rc;
}

int mmd_maneuver_run(struct mmd_instance *mi,
                     const struct mmd_maneuver_config *c,
                     struct mmd_trajectory *tr, char *err, size_t errlen)
{
    struct law_ctx l = {.c = c, .ratio = mi->k.steering_ratio};
    struct mmd_law law;
    struct mmd_integrator *in;
    struct mmd_op op = {c->speed, 0.0, 0.0, 0.0};
    double nominal[H_MAX], u[MMD_NUM_INPUTS], *X = NULL, *y = NULL;
    double wl = mmd_moment_scale(&mi->k), t = -c->settle;
    double x_stop = INFINITY;
    int rc = 0;

    if (tr->fixed) {
        tr->n = 0;
        tr->failure[0] = '\0';
    } else {
        memset(tr, 0, sizeof *tr);
    }
    l.closed = c->type == MMD_MAN_LANE_CHANGE;
    mmd_driver_init(&l.drv, &c->driver, &mi->k, c->speed,
                    l.closed ? &c->course : NULL);
    nominal[H_PSI] = 0.1;
    nominal[H_X] = 10.0;
    nominal[H_Y] = 1.0;
    /* The integral settles at drive / kiv: scale by 0.05 W R of torque. */
    nominal[H_ZV] = 0.05 * mmd_torque_scale(&mi->k) /
                    l.drv.kiv;
    nominal[H_DELTA] = 0.05;
    law.n = l.closed ? H_MAX : H_DELTA;
    law.nominal = nominal;
    law.ctx = &l;
    law.inputs = law_inputs;
    law.derivs = law_derivs;

    in = mmd_model_steps(mi->m)
             ? NULL
             : mmd_integrator_create(mi, &law, c->rtol, err, errlen);
    if (!in && !mmd_model_steps(mi->m))
        return -1;
    X = mmd_xcalloc(mi->nx + H_MAX, sizeof *X);
    y = mmd_xcalloc(mi->ny, sizeof *y);
    if (!X || !y) {
        mmd_nomem_printf(err, errlen, "out of memory");
        rc = -1;
        goto done;
    }
    rc = mmd_model_initial_state(mi, &op, X);
    if (rc != 0) {
        snprintf(err, errlen, "%s: no initial state for %.2f m/s straight",
                 mi->m->name, c->speed);
        rc = -1;
        goto done;
    }
    if (l.closed) {
        X[mi->nx + H_X] = -c->run_in - c->speed * c->settle;
        X[mi->nx + H_Y] = mmd_course_path(&c->course, X[mi->nx + H_X], NULL);
        x_stop = c->course.x_end + c->run_out;
    }
    if (!in) {
        rc = run_stepping(mi, c, &l, tr, x_stop, X, err, errlen);
        goto done;
    }
    if (mmd_integrator_reset(in, t, X, 0, 0.0) < 0) {
        snprintf(err, errlen, "cannot start the integrator");
        rc = -1;
        goto done;
    }
    for (long k = 0;; k++) {
        double tk = (double)k * c->sample;
        struct mmd_sample s;
        if (tk > c->duration + 1e-9 * c->sample)
            break;
        if (tk > t && mmd_integrator_advance(in, tk, &t) < 0) {
            snprintf(tr->failure, sizeof tr->failure, "%s at t = %.3f s",
                     mmd_point_status_name(mmd_integrator_failure(in)), t);
            rc = 1;
            break;
        }
        if (record(in, mi, t, wl, u, y, &s) < 0) {
            snprintf(tr->failure, sizeof tr->failure,
                     "model_error (outputs) at t = %.3f s", t);
            rc = 1;
            break;
        }
        if (push(tr, &s) < 0) {
            mmd_nomem_printf(err, errlen, "out of memory for the trajectory");
            rc = -1;
            break;
        }
        if (s.x >= x_stop)
            break;
    }
done:
    mmd_integrator_free(in);
    free(X);
    free(y);
    if (rc < 0)
        mmd_trajectory_free(tr);
    return rc;
}

void mmd_trajectory_free(struct mmd_trajectory *tr)
{
    if (!tr->fixed)
        free(tr->s);
    tr->s = NULL;
    tr->n = tr->cap = 0;
}

double mmd_trajectory_speed_deviation(const struct mmd_trajectory *tr,
                                      double target)
{
    double worst = 0.0;

    for (size_t k = 0; k < tr->n; k++) {
        double e = fabs(tr->s[k].speed - target) / target * 100.0;
        if (!(e <= worst))
            worst = e;
    }
    return worst;
}

/* Heading difference wrapped to (-pi, pi], for interpolation. */
static double wrap(double a)
{
    return a - 2.0 * M_PI * floor((a + M_PI) / (2.0 * M_PI));
}

void mmd_trajectory_check_course(const struct mmd_trajectory *tr,
                                 const struct mmd_course *c,
                                 const struct mmd_footprint *fp,
                                 int substeps, struct mmd_gate_result *res)
{
    mmd_course_check_init(c, res);
    if (substeps < 1)
        substeps = 1;
    for (size_t k = 0; k < tr->n; k++) {
        const struct mmd_sample *a = &tr->s[k];
        const struct mmd_sample *b = k + 1 < tr->n ? &tr->s[k + 1] : a;
        int m = k + 1 < tr->n ? substeps : 1;
        for (int i = 0; i < m; i++) {
            double f = (double)i / (double)m;
            mmd_course_check_pose(c, fp, a->t + f * (b->t - a->t),
                                  a->x + f * (b->x - a->x),
                                  a->y + f * (b->y - a->y),
                                  a->psi + f * wrap(b->psi - a->psi), res);
        }
    }
}
