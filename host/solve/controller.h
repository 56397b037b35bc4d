/*
 * controller.h -- the simulated tether and the speed hold.
 *
 * The moment method holds the car at a sideslip beta_ref with an external
 * yaw moment (the tether) while a speed hold keeps the path speed V.  Both
 * are PI(D) loops on the host's own states, appended after the model's:
 *
 *   z_beta  integral of (beta - beta_ref)                      rad.s
 *   w_beta  state of the derivative filter: dw/dt = e - wf w    rad.s
 *   z_v     integral of (V - |v|)                               m
 *
 *   mz_ext = kp e + ki z_beta + kd wf (e - wf w_beta),  e = beta - beta_ref
 *   drive  = kpv (V - |v|) + kiv z_v
 *
 * The filtered derivative kd s wf/(s + wf) e is realised so that its state
 * settles at zero: a state that settled at beta itself would carry the
 * integrator's relative tolerance (rtol |beta|) into the tether moment
 * through the large gain kd wf, a CN noise of 1e-5 on the paper grid.
 *
 * A positive yaw moment turns the car left and so lowers beta: positive
 * error calls for positive moment.  Only the state-only outputs vx, vy of
 * the model are used (plugin-api.h), so the loop has no algebraic part; at
 * steady state e = w_beta = 0 and the derivative term vanishes.
 *
 * Gains are normalised by the model's yaw inertia, mass and wheel radius:
 * near the tire limit the plant from tether moment to sideslip tends to
 * -1/(Iz s^2), for which these gains put a triple pole at -bandwidth; in
 * the linear range the tires' own damping only makes it faster.  So the
 * same defaults serve any plugin.
 */
#ifndef MMD_CONTROLLER_H
#define MMD_CONTROLLER_H

#include "plugin-api.h"

enum { CTRL_Z_BETA = 0, CTRL_W_BETA = 1, CTRL_Z_V = 2, CTRL_NUM_STATES = 3 };

struct mmd_controller {
    double kp, ki, kd, wf; /* sideslip loop: N.m/rad, N.m/(rad.s), N.m.s/rad, 1/s */
    double kpv, kiv;       /* speed loop: N.m/(m/s), N.m/m                          */
    /* the operating point */
    double beta_ref;       /* rad   */
    double speed;          /* m/s   */
    double steer;          /* rad   */
};

/* Tuning knobs in user terms (scenario [controller] section). */
struct mmd_controller_tuning {
    double bandwidth;       /* sideslip loop, 1/s (triple pole)     */
    double filter_ratio;    /* derivative filter wf / bandwidth      */
    double speed_bandwidth; /* speed loop, 1/s (double pole)         */
};

void mmd_controller_default_tuning(struct mmd_controller_tuning *t);

/* Gains from the tuning and the model's constants. */
void mmd_controller_gains(struct mmd_controller *c,
                          const struct mmd_controller_tuning *t,
                          const struct mmd_constants *k);

/* Inputs u[MMD_NUM_INPUTS] from the host states xc and the outputs y (only
 * y[MMD_OUT_VX], y[MMD_OUT_VY] are read). */
void mmd_controller_inputs(const struct mmd_controller *c, const double *xc,
                           const double *y, double *u);

/* Derivatives of the host states. */
void mmd_controller_derivs(const struct mmd_controller *c, const double *xc,
                           const double *y, double *xc_dot);

/* Host states that make the loop output mz_ext and drive exactly, at the
 * current sideslip (used to start a point from a known tether moment). */
void mmd_controller_preload(const struct mmd_controller *c, double beta,
                            double speed_now, double mz_ext, double drive,
                            double *xc);

/* Nominal magnitudes of the host states, for tolerances. */
void mmd_controller_nominals(const struct mmd_controller *c,
                             const struct mmd_constants *k, double *nom);

#endif
