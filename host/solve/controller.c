/*
 * controller.c -- tether and speed hold (see controller.h).
 */
#include "solve/controller.h"

#include <math.h>

#include "core/scales.h"

void mmd_controller_default_tuning(struct mmd_controller_tuning *t)
{
    t->bandwidth = 12.0;
    t->filter_ratio = 6.0;
    t->speed_bandwidth = 12.0;
}

void mmd_controller_gains(struct mmd_controller *c,
                          const struct mmd_controller_tuning *t,
                          const struct mmd_constants *k)
{
    double w = t->bandwidth, iz = k->yaw_inertia;
    double wv = t->speed_bandwidth, mr = k->mass * k->wheel_radius;

    /* (s + w)^3 = s^3 + 3w s^2 + 3w^2 s + w^3 against Iz s^2 beta = -mz. */
    c->kd = 3.0 * iz * w;
    c->kp = 3.0 * iz * w * w;
    c->ki = iz * w * w * w;
    c->wf = t->filter_ratio * w;
    /* (s + wv)^2 against m R s v = drive. */
    c->kpv = 2.0 * wv * mr;
    c->kiv = wv * wv * mr;
}

void mmd_controller_inputs(const struct mmd_controller *c, const double *xc,
                           const double *y, double *u)
{
    double vx = y[MMD_OUT_VX], vy = y[MMD_OUT_VY];
    double beta = atan2(vy, vx), e = beta - c->beta_ref;

    u[MMD_IN_STEER] = c->steer;
    u[MMD_IN_MZ_EXT] = c->kp * e + c->ki * xc[CTRL_Z_BETA] +
                       c->kd * c->wf * (e - c->wf * xc[CTRL_W_BETA]);
    u[MMD_IN_DRIVE] = c->kpv * (c->speed - hypot(vx, vy)) +
                      c->kiv * xc[CTRL_Z_V];
}

void mmd_controller_derivs(const struct mmd_controller *c, const double *xc,
                           const double *y, double *xc_dot)
{
    double vx = y[MMD_OUT_VX], vy = y[MMD_OUT_VY];
    double e = atan2(vy, vx) - c->beta_ref;

    xc_dot[CTRL_Z_BETA] = e;
    xc_dot[CTRL_W_BETA] = e - c->wf * xc[CTRL_W_BETA];
    xc_dot[CTRL_Z_V] = c->speed - hypot(vx, vy);
}

void mmd_controller_preload(const struct mmd_controller *c, double beta,
                            double speed_now, double mz_ext, double drive,
                            double *xc)
{
    double e = beta - c->beta_ref;

    xc[CTRL_W_BETA] = e / c->wf;  /* the filter at rest on e */
    xc[CTRL_Z_BETA] = (mz_ext - c->kp * e) / c->ki;
    xc[CTRL_Z_V] = (drive - c->kpv * (c->speed - speed_now)) / c->kiv;
}

void mmd_controller_nominals(const struct mmd_controller *c,
                             const struct mmd_constants *k, double *nom)
{
    /* The integrals' nominals are what moves their loop's output by
     * 0.1 W l (tether) or 0.05 W R (drive).  The filter state settles at
     * zero, so only its absolute tolerance counts: a nominal worth 10 W l
     * of tether keeps the moment's noise under the convergence test's
     * tol_cn (measured on the paper grid) without resolving transients
     * more finely than the rest of the state (100x tighter cost 2.7x the
     * steps). */
    double wl = mmd_moment_scale(k);
    nom[CTRL_Z_BETA] = 0.1 * wl / c->ki;
    nom[CTRL_W_BETA] = 10.0 * wl / (c->kd * c->wf * c->wf);
    nom[CTRL_Z_V] = 0.05 * mmd_torque_scale(k) / c->kiv;
}
