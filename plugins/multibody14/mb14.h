/*
 * mb14.h -- the 14-DOF multibody vehicle model, internal interface shared by
 * mb14_model.c (equations of motion), mb14_init.c (the quasi-static initial
 * state) and mb14_plugin.c (the plugin-api.h glue); dense.c solves their
 * small linear systems.
 *
 * States (21), in this order:
 *   u, v, r        reference-point velocity in yaw axes and yaw rate; the
 *                  reference point is fixed in the yaw frame at the static
 *                  whole-vehicle CG
 *   w, p, q        sprung-mass heave, roll and pitch rates
 *   heave, roll, pitch   sprung-mass position relative to the yaw frame
 *   zu_i           wheel-centre height above its static position (4)
 *   vzu_i          its rate (4)
 *   omega_i        wheel spin (4)
 * Corner order FL, FR, RL, RR everywhere.
 */
#ifndef MMD_MB14_H
#define MMD_MB14_H

#include "plugin-api.h"
#include "vehicle.h"
#include "vehicle_model.h"

enum {
    MB_U, MB_V, MB_R, MB_W, MB_P, MB_Q, MB_HEAVE, MB_ROLL, MB_PITCH,
    MB_ZU,                 /* four */
    MB_VZU = MB_ZU + 4,    /* four */
    MB_OMEGA = MB_VZU + 4, /* four */
    MB_N_STATES = MB_OMEGA + 4
};

/* Extra outputs after the standard ones, each block of four FL FR RL RR. */
enum {
    MB_Y_FZ = MMD_NUM_STD_OUTPUTS,
    MB_Y_FY = MB_Y_FZ + 4,     /* tire axes */
    MB_Y_FX = MB_Y_FY + 4,     /* tire axes */
    MB_Y_KAPPA = MB_Y_FX + 4,
    MB_Y_ALPHA = MB_Y_KAPPA + 4,
    MB_Y_TRAVEL = MB_Y_ALPHA + 4, /* suspension compression, + = bump */
    MB_Y_PITCH = MB_Y_TRAVEL + 4,
    MB_Y_HEAVE,
    MB_N_OUTPUTS
};

/* Everything the equations need, fixed by mb14_configure(). */
struct mb14_const {
    double m_s, mass;        /* sprung, total, kg                         */
    double wheelbase;        /* m                                         */
    double x_s;              /* sprung CG ahead of the whole CG, m        */
    double d_roll;           /* sprung CG above the roll axis, m          */
    double d_pitch;          /* sprung CG above the wheel centres, m      */
    double i_xs, i_ys;       /* sprung roll and pitch inertia, kg.m2      */
    double i_z;              /* whole-vehicle yaw inertia about its CG    */
    double r_e;              /* effective rolling radius, m               */
    double h_w;              /* wheel-centre height, m                    */
    double i_w;              /* wheel spin inertia, kg.m2                 */
    double ackermann;        /* 0 parallel .. 1 full Ackermann            */
    double drag;             /* rho Cd A / 2, kg/m                        */
    /* per axle (front, rear) */
    double track[2], h_rc[2], m_u_axle[2], x_axle[2];
    double k_bar[2];         /* bar rate per unit compression difference,
                                K_bar / T^2, N/m                          */
    /* per corner */
    double x[4], y[4];       /* from the whole CG, m                      */
    double xs[4];            /* from the sprung CG, m                     */
    double m_u[4];           /* unsprung mass, kg                         */
    double k[4], c[4];       /* wheel rate N/m, damping N.s/m             */
    double preload[4];       /* spring force at zero travel, N            */
    double k_t[4], c_t[4];   /* tire vertical stiffness, damping          */
    double tire_defl0[4];    /* static tire deflection, m                 */
    double f_rr[4];          /* rolling-resistance coefficient            */
    double drive_share[4];   /* fraction of u[MMD_IN_DRIVE] per wheel     */
    double coupling[2];      /* limited-slip coupling per axle, N.m.s/rad
                                (0 on an undriven axle: no differential)  */
};

/* What the state and the steer give before any acceleration is known. */
struct mb14_forces {
    double fz[4];            /* tire normal load, N                       */
    double fx_w[4], fy_w[4]; /* tire axes, N                              */
    double fx[4], fy[4];     /* yaw axes, N                               */
    double kappa[4], alpha[4];
    double vx_w[4];          /* contact-point speed along the wheel, m/s  */
    double travel[4];        /* suspension compression, m                 */
    double f_s[4];           /* suspension force on the body, N (up)      */
    double m_rr[4];          /* rolling-resistance moment on the wheel    */
    double f_drag;           /* aero force along x at the sprung CG, N    */
    double sum_fx, sum_fy;   /* all external horizontal forces, N         */
    double mz_o;             /* their yaw moment about the reference, N.m */
    double p_x, p_y;         /* total horizontal momentum, yaw axes, N.s  */
    double v_sx, v_sy;       /* sprung-CG horizontal velocity, m/s        */
};

struct mb14 {
    struct vehicle_model v; /* parameters, derived values, host (first)  */
    struct mb14_const k;
    /* outputs() and derivatives() are often asked about the same state
     * (a solver's residual, then the outputs it reports): the forces of
     * the last (x, steer) are kept and reused. */
    int memo_valid;
    double memo_x[MB_N_STATES], memo_steer;
    struct mb14_forces memo;
};

/* Below this wheel speed the slips use it as their denominator and
 * rolling resistance fades out linearly (the Sedan file's VXLOW), m/s. */
#define MB14_VX_LOW 1.0

/* Fill k from the parameters and what vehicle_derive() made of them.
 * Returns 0, or -1 with a message. */
int mb14_configure(const struct vehicle_params *p,
                   const struct vehicle_derived *d, struct mb14_const *k,
                   char *err, size_t errlen);

/* The forces at (x, steer), reusing the last evaluation when it matches. */
const struct mb14_forces *mb14_forces(struct mb14 *m, const double *x,
                                      double steer);

/* dx/dt.  Returns 0, or -1 if the mass matrix is singular (it is positive
 * definite for any parameters setup() accepts). */
int mb14_derivatives(struct mb14 *m, const double *x, const double *u,
                     double *xdot);

/* Velocity of the whole-vehicle CG (vx, vy, yaw axes) and yaw rate: the
 * state-only standard outputs. */
void mb14_cg_velocity(const struct mb14_const *k, const double *x,
                      double *v);

/* Standard and extra outputs. */
int mb14_outputs(struct mb14 *m, const double *x, const double *u,
                 double *y);

/* Road-wheel steer of corner i for the front steer input, rad. */
double mb14_wheel_steer(const struct mb14_const *k, int i, double steer);

/* Near-equilibrium state at the operating point (mb14_init.c). */
int mb14_initial_state(struct mb14 *m, const struct mmd_op *op, double *x);

#endif
