/*
 * controller.c -- tether and speed hold (see controller.h).
 */
#include "controller.h"

#include <math.h>

void mmd_controller_default_tuning(struct mmd_controller_tuning *t)
{
    t->bandwidth = 8.0;
    t->filter_ratio = 6.0;
    t->speed_bandwidth = 4.0;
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
                       c->kd * c->wf * (beta - xc[CTRL_F_BETA]);
    u[MMD_IN_DRIVE] = c->kpv * (c->speed - hypot(vx, vy)) +
                      c->kiv * xc[CTRL_Z_V];
}

void mmd_controller_derivs(const struct mmd_controller *c, const double *xc,
                           const double *y, double *xc_dot)
{
    double vx = y[MMD_OUT_VX], vy = y[MMD_OUT_VY];
    double beta = atan2(vy, vx);

    xc_dot[CTRL_Z_BETA] = beta - c->beta_ref;
    xc_dot[CTRL_F_BETA] = c->wf * (beta - xc[CTRL_F_BETA]);
    xc_dot[CTRL_Z_V] = c->speed - hypot(vx, vy);
}

void mmd_controller_preload(const struct mmd_controller *c, double beta,
                            double speed_now, double mz_ext, double drive,
                            double *xc)
{
    xc[CTRL_F_BETA] = beta;
    xc[CTRL_Z_BETA] = (mz_ext - c->kp * (beta - c->beta_ref)) / c->ki;
    xc[CTRL_Z_V] = (drive - c->kpv * (c->speed - speed_now)) / c->kiv;
}

void mmd_controller_nominals(const struct mmd_controller *c,
                             const struct mmd_constants *k, double *nom)
{
    /* The integrals settle at mz/ki and drive/kiv: scale by a moment of
     * 0.1 W l and a drive torque of 0.05 W R. */
    double wl = k->mass * MMD_GRAVITY * k->wheelbase;
    nom[CTRL_Z_BETA] = 0.1 * wl / c->ki;
    nom[CTRL_F_BETA] = 0.05;
    nom[CTRL_Z_V] = 0.05 * k->mass * MMD_GRAVITY * k->wheel_radius / c->kiv;
}
