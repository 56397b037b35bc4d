/*
 * driver.h -- the driver model of `mmd maneuver`: a path-following
 * steering controller with single-point preview, and a speed controller on
 * the drive torque.
 *
 * Steering: MacAdam's single-point preview with a steady-state internal
 * model (C. C. MacAdam, "Application of an optimal preview control for
 * simulation of closed-loop automobile driving", IEEE Trans. SMC 11(6),
 * 1981; reviewed with its multi-point successors in R. S. Sharp,
 * D. Casanova, P. Symonds, "A mathematical model for driver steering
 * control", VSD 33(5), 2000).  The driver predicts where the car will be a
 * preview time Tp ahead if the steer is held, and corrects the steer by
 * what would put it on the path there.  The free prediction follows the
 * present direction of travel chi = psi + beta and path curvature
 * kappa = r / V over the preview distance Lp = Tp V:
 *
 *   P   = (X + Lp cos chi,  Y + Lp sin chi + Lp^2 kappa / 2)
 *   e_p = (y_path(X_P) - Y_P) cos chi     the path's offset from P
 *
 * and a change of steer by d changes the curvature by d / Leff in a steady
 * turn, moving P sideways by Lp^2 d / (2 Leff), so the correction is
 *
 *   d = 2 Leff e_p / Lp^2,   delta_cmd = delta + d.
 *
 * Leff, the internal model's steer per unit path curvature, is
 * l + K V^2 / g for a car of understeer gradient K; by default cmd_maneuver
 * takes it from the MMD of the same car (steer gradient at the origin,
 * rad/g, times V^2 / g), so the driver knows the car it drives, else the
 * wheelbase (the kinematic car of pure pursuit).  The driver applies the
 * command through a first-order lag tau (so the correction is made at the
 * rate d / tau: the driver's neuromuscular and steering response), limited
 * to the handwheel range and, optionally, in rate:
 *
 *   d(delta)/dt = clamp((clamp(delta_cmd, +-delta_max) - delta) / tau,
 *                       +-rate_max)
 *
 * Tp and tau were chosen by passing the ISO 3888-1 course with the Big Car
 * (bicycle3dof) at 60, 70 and 80 km/h: Tp = 0.4 s clears the cones by
 * about 9 cm at each speed; a longer preview cuts the corners into the
 * cones, a shorter one with more lag oscillates.
 *
 * Speed: a PI on the speed error drives the wheels,
 *   drive = kpv (V - |v|) + kiv z_v,   dz_v/dt = V - |v|,
 * with kpv = 2 wv m R, kiv = wv^2 m R: a double pole at -wv for a car whose
 * drive torque accelerates it by drive / (m R) (controller.h's normalisation,
 * so one bandwidth serves any model).
 */
#ifndef MMD_DRIVER_H
#define MMD_DRIVER_H

#include "maneuver/course.h"
#include "plugin-api.h"

struct mmd_driver_config {
    double preview_time;    /* Tp, s                                      */
    double curvature_gain;  /* Leff, m; NaN: the wheelbase                */
    double lag;             /* tau, s (> 0)                               */
    double handwheel_max;   /* steering-wheel limit, rad                  */
    double handwheel_rate;  /* steering-wheel rate limit, rad/s; 0: none  */
    double speed_bandwidth; /* wv, 1/s                                    */
};

/* The defaults (scenario [driver] section without keys). */
void mmd_driver_default(struct mmd_driver_config *c);

struct mmd_driver {
    const struct mmd_course *course;   /* NULL: no path (open loop)     */
    double speed;        /* target, m/s                                   */
    double preview;      /* Lp at the target speed, m                     */
    double ky;           /* 2 Leff / Lp^2, rad/m                          */
    double lag;          /* s                                             */
    double steer_max;    /* road wheel, rad                               */
    double rate_max;     /* road wheel, rad/s; 0: none                    */
    double kpv, kiv;     /* speed loop, N.m/(m/s), N.m/m                  */
};

/* Gains from the configuration, the model's constants and the target
 * speed (m/s); course may be NULL for open-loop manoeuvres, which use only
 * the speed loop. */
void mmd_driver_init(struct mmd_driver *d, const struct mmd_driver_config *c,
                     const struct mmd_constants *k, double speed,
                     const struct mmd_course *course);

/* The limited steer command (road wheel, rad) at CG position (x, y),
 * moving in direction chi (heading plus sideslip, rad) on a path of
 * curvature kappa (1/m), with the road wheels at delta (rad). */
double mmd_driver_steer_command(const struct mmd_driver *d, double x,
                                double y, double chi, double kappa,
                                double delta);

/* d(delta)/dt for the command and the present road-wheel steer. */
double mmd_driver_steer_rate(const struct mmd_driver *d, double command,
                             double delta);

/* Drive torque (N.m) for the present speed (m/s) and speed integral z_v. */
double mmd_driver_drive(const struct mmd_driver *d, double speed, double z_v);

#endif
