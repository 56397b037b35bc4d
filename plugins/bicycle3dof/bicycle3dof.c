/*
 * bicycle3dof.c -- the paper's 3-DOF vehicle model (SAE 2005-01-0417,
 * appendix: states vx, vy, r) on four wheels.
 *
 * Each wheel carries its own normal load: static share, longitudinal load
 * transfer (tire x-forces times h / L) and lateral load transfer per axle
 * (vehicle_derive(): roll stiffness split, roll centres, unsprung masses).
 * Both wheels of an axle share the axle slip angle,
 *     alpha_f = atan((vy + a r)/vx) - delta,  alpha_r = atan((vy - b r)/vx),
 * and give pure-slip lateral force from tire_fy_slip(), mirrored on the
 * right.  Drive torque becomes T / R_e at the driven wheels, split equally
 * left/right but for a viscous coupling's share (driveline.diff_coupling,
 * from the free-rolling wheel-speed difference); rolling
 * resistance f_rr Fz opposes; aero drag acts along body x at the CG.
 *
 *     m (dvx/dt - r vy) = sum Fx,  m (dvy/dt + r vx) = sum Fy,
 *     Iz dr/dt = Mz_tires + u[MMD_IN_MZ_EXT].
 *
 * The loads depend on the accelerations, which depend on the tire forces.
 * That loop is solved to rounding level by Newton's method on the two
 * tire-force accelerations (ax_t, ay) from a start fixed by x, so
 * derivatives() is a smooth, deterministic function of (x, u)
 * (docs/models.md §2.3: a loosely iterated load transfer upsets CVODE's
 * Newton iteration and the steady-state solver).  Every sum runs left + right
 * within an axle, so the model is exactly mirror-symmetric when the tires
 * are.
 */
#include <math.h>
#include <string.h>

#include "plugin-api.h"
#include "tire.h"
#include "vehicle.h"
#include "vehicle_model.h"

enum { X_VX, X_VY, X_R, N_STATES };
enum { W_FL, W_FR, W_RL, W_RR, N_WHEELS };
enum {
    Y_ALPHA_F = MMD_NUM_STD_OUTPUTS,
    Y_ALPHA_R,
    Y_FZ,                  /* four, FL FR RL RR */
    Y_FY = Y_FZ + N_WHEELS, /* four */
    N_OUTPUTS = Y_FY + N_WHEELS
};

/* Below this forward speed the slip angles are meaningless. */
#define VX_MIN 0.1
/* Load-transfer loop: convergence on the accelerations, relative to
 * (|a| + g), and an iteration bound well above the 3-7 it takes. */
#define LOOP_TOL 1e-12
#define LOOP_MAX_ITER 40

static const int wheel_side[N_WHEELS] = {TIRE_LEFT, TIRE_RIGHT, TIRE_LEFT,
                                         TIRE_RIGHT};

struct bike {
    struct vehicle_model v; /* parameters, derived values, host (first) */
};
/* What one evaluation at (x, u) gives. */
struct eval {
    double alpha[2];      /* front, rear axle slip angle, rad        */
    double fz[N_WHEELS];  /* normal loads, N                         */
    double fx[N_WHEELS];  /* wheel axes, N                           */
    double fy[N_WHEELS];
    double ax, ay;        /* CG acceleration, body axes, m/s2        */
    double mz;            /* tire yaw moment about the CG, N.m       */
};

/* The part of an evaluation fixed before the load loop. */
struct slip {
    struct tire_slip tire[N_WHEELS]; /* each wheel's slip, prepared once
                                        for the loop's many loads      */
    double cos_d, sin_d;  /* of the road-wheel steer                 */
    double drive[4];      /* drive force per wheel, FL FR RL RR, N   */
    double start[2];      /* first guess of (ax_t, ay), m/s2         */
};

/* Wheel loads when the tire forces accelerate the car by (ax, ay), m/s2.
 * An axle that would lift its inner wheel hands the rest of its share of
 * the roll moment to the other axle (rigid body), so vertical and roll
 * balance hold until both inner wheels lift; no load goes negative.
 * dfz[i] gets d(Fz_i)/d(ax, ay) along the same branches, for Newton: the
 * lift-off cases are where the loop needs most iterations. */
static void wheel_loads(const struct bike *b, double ax, double ay,
                        double fz[N_WHEELS], double dfz[N_WHEELS][2])
{
    const struct vehicle_derived *d = &b->v.d;
    const double track[2] = {b->v.p.track_front, b->v.p.track_rear};
    double k_lon = d->mass * b->v.p.cg_height / (2.0 * b->v.p.wheelbase);
    double lon = d->mass * b->v.p.cg_height * ax / (2.0 * b->v.p.wheelbase);
    double n[2], lat[2], dn[2][2], dlat[2][2]; /* [axle][d/dax, d/day] */

    n[0] = fmax(0.0, d->fz_static[0] - lon);
    n[1] = fmax(0.0, d->fz_static[1] + lon);
    for (int i = 0; i < 2; i++) {
        dn[i][0] = n[i] > 0.0 ? (i == 0 ? -k_lon : k_lon) : 0.0;
        dn[i][1] = 0.0;
        lat[i] = d->load_transfer[i] * ay;
        dlat[i][0] = 0.0;
        dlat[i][1] = d->load_transfer[i];
    }
    for (int i = 0; i < 2; i++) {
        double excess = fabs(lat[i]) - n[i];
        if (excess > 0.0) {
            double sg = copysign(1.0, lat[i]);
            double ratio = track[i] / track[1 - i];
            /* n exactly, not lat - excess: the lifted wheel's load must be
             * 0, not a rounding error (a linear tire has its full force
             * at any load > 0) */
            lat[i] = sg * n[i];
            lat[1 - i] += sg * excess * ratio;
            for (int k = 0; k < 2; k++) {
                dlat[1 - i][k] += (dlat[i][k] - sg * dn[i][k]) * ratio;
                dlat[i][k] = sg * dn[i][k];
            }
        }
    }
    for (int i = 0; i < 2; i++) {
        double sg = lat[i] > n[i] ? 1.0 : lat[i] < -n[i] ? -1.0 : 0.0;
        if (sg != 0.0) { /* both inner wheels lifted: the car tips */
            lat[i] = sg * n[i];
            dlat[i][0] = sg * dn[i][0];
            dlat[i][1] = sg * dn[i][1];
        }
        fz[2 * i] = n[i] - lat[i];     /* left: unloaded in a left turn */
        fz[2 * i + 1] = n[i] + lat[i];
        for (int k = 0; k < 2; k++) {
            dfz[2 * i][k] = dn[i][k] - dlat[i][k];
            dfz[2 * i + 1][k] = dn[i][k] + dlat[i][k];
        }
    }
}

/* Sum of per-wheel values, left + right within each axle. */
static double axle_sum(const double v[N_WHEELS])
{
    return (v[W_FL] + v[W_FR]) + (v[W_RL] + v[W_RR]);
}

/* Tire forces in body axes, summed left + right per axle. */
static void body_forces(const struct bike *b, const struct slip *s,
                        const double fx[N_WHEELS], const double fy[N_WHEELS],
                        double *sum_x, double *sum_y, double *mz)
{
    double bx[N_WHEELS], by[N_WHEELS];

    for (int i = 0; i < N_WHEELS; i++) {
        if (i < W_RL) {
            bx[i] = fx[i] * s->cos_d - fy[i] * s->sin_d;
            by[i] = fx[i] * s->sin_d + fy[i] * s->cos_d;
        } else {
            bx[i] = fx[i];
            by[i] = fy[i];
        }
    }
    *sum_x = axle_sum(bx);
    *sum_y = axle_sum(by);
    *mz = (b->v.d.a * (by[W_FL] + by[W_FR]) -
           0.5 * b->v.p.track_front * (bx[W_FL] - bx[W_FR])) +
          (-b->v.d.b * (by[W_RL] + by[W_RR]) -
           0.5 * b->v.p.track_rear * (bx[W_RL] - bx[W_RR]));
}

/* Jacobian of the tire-force accelerations G(ax_t, ay) with respect to
 * (ax_t, ay), through the loads: their derivatives dfz from wheel_loads()
 * and the tire load sensitivities slope[i] = d(Fy_i)/d(Fz_i). */
static void loop_jacobian(const struct bike *b, const struct slip *s,
                          const double slope[N_WHEELS],
                          const double dfz[N_WHEELS][2], double jg[2][2])
{
    double xx[N_WHEELS], xy[N_WHEELS], yx[N_WHEELS], yy[N_WHEELS];

    for (int i = 0; i < N_WHEELS; i++) {
        double f_rr = b->v.p.tire[i / 2].rolling_resistance;
        double d_x = -f_rr, d_y = slope[i]; /* body forces per N of load */

        if (i < W_RL) {
            d_x = -f_rr * s->cos_d - slope[i] * s->sin_d;
            d_y = -f_rr * s->sin_d + slope[i] * s->cos_d;
        }
        xx[i] = d_x * dfz[i][0];
        xy[i] = d_x * dfz[i][1];
        yx[i] = d_y * dfz[i][0];
        yy[i] = d_y * dfz[i][1];
    }
    jg[0][0] = axle_sum(xx) / b->v.d.mass;
    jg[0][1] = axle_sum(xy) / b->v.d.mass;
    jg[1][0] = axle_sum(yx) / b->v.d.mass;
    jg[1][1] = axle_sum(yy) / b->v.d.mass;
}

/* Solve the load-transfer loop and fill e.  Returns 0, or +1 if it did
 * not converge (recoverable: the integrator cuts its step).  Newton's
 * Jacobian needs the tire load sensitivities d(Fy)/d(Fz): the first forces
 * come with theirs (tire_fy_slip(), the formula's own derivative: no extra
 * tire call), later iterates take the secant through the last two loads,
 * which is free (the derivative at every iterate saves fewer iterations
 * than it costs); a change of load too small for a clean secant keeps the
 * previous slope. */
static int solve_loads(const struct bike *b, const struct slip *s,
                       struct eval *e)
{
    const double g = MMD_GRAVITY;
    double acc[2] = {s->start[0], s->start[1]}; /* loads come from these */
    double jg[2][2], dfz[N_WHEELS][2];
    double slope[N_WHEELS], fz_prev[N_WHEELS], fy_prev[N_WHEELS];

    for (int it = 0; it < LOOP_MAX_ITER; it++) {
        double sum_x, sum_y, res[2], j[2][2], det;

        wheel_loads(b, acc[0], acc[1], e->fz, dfz);
        for (int i = 0; i < N_WHEELS; i++) {
            double min_dfz = 1e-7 * b->v.d.fz_static[i / 2]; /* N */

            e->fy[i] = tire_fy_slip(&b->v.p.tire[i / 2], &s->tire[i], e->fz[i],
                                    it == 0 ? &slope[i] : NULL);
            if (it > 0 && fabs(e->fz[i] - fz_prev[i]) > min_dfz)
                slope[i] = (e->fy[i] - fy_prev[i]) / (e->fz[i] - fz_prev[i]);
            fz_prev[i] = e->fz[i];
            fy_prev[i] = e->fy[i];
            e->fx[i] = s->drive[i] -
                       b->v.p.tire[i / 2].rolling_resistance * e->fz[i];
        }
        body_forces(b, s, e->fx, e->fy, &sum_x, &sum_y, &e->mz);
        e->ax = sum_x / b->v.d.mass;
        e->ay = sum_y / b->v.d.mass;
        res[0] = acc[0] - e->ax;
        res[1] = acc[1] - e->ay;
        if (fabs(res[0]) <= LOOP_TOL * (fabs(acc[0]) + g) &&
            fabs(res[1]) <= LOOP_TOL * (fabs(acc[1]) + g))
            return 0;

        loop_jacobian(b, s, slope, dfz, jg);
        j[0][0] = 1.0 - jg[0][0];
        j[0][1] = -jg[0][1];
        j[1][0] = -jg[1][0];
        j[1][1] = 1.0 - jg[1][1];
        det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if (fabs(det) < 1e-3) { /* degenerate: plain fixed-point step */
            acc[0] -= res[0];
            acc[1] -= res[1];
        } else {
            acc[0] -= (j[1][1] * res[0] - j[0][1] * res[1]) / det;
            acc[1] -= (j[0][0] * res[1] - j[1][0] * res[0]) / det;
        }
    }
    return 1;
}

/* Everything derivatives() and outputs() need at (x, u). */
static int evaluate(const struct bike *b, const double *x, const double *u,
                    struct eval *e)
{
    double vx = x[X_VX], vy = x[X_VY], r = x[X_R];
    double delta = u[MMD_IN_STEER], torque = u[MMD_IN_DRIVE];
    double share = b->v.p.drive_front_share;
    struct slip s;
    int rc;

    if (!b->v.ready) {
        vehicle_model_log(&b->v, MMD_LOG_ERROR, "evaluated before a successful setup()");
        return -1;
    }
    if (!isfinite(vx) || !isfinite(vy) || !isfinite(r) || !isfinite(delta) ||
        !isfinite(u[MMD_IN_MZ_EXT]) || !isfinite(torque)) {
        vehicle_model_log(&b->v, MMD_LOG_ERROR,
                 "non-finite input: vx %g, vy %g, r %g, steer %g, mz_ext %g, "
                 "drive %g",
                 vx, vy, r, delta, u[MMD_IN_MZ_EXT], torque);
        return -1;
    }
    if (vx <= VX_MIN) {
        vehicle_model_log(&b->v, MMD_LOG_DEBUG, "vx = %g m/s: below %g m/s", vx, VX_MIN);
        return 1;
    }

    s.cos_d = cos(delta);
    s.sin_d = sin(delta);
    {
        double q_f = (vy + b->v.d.a * r) / vx, q_r = (vy - b->v.d.b * r) / vx;
        /* tan(atan(q_f) - delta) in closed form (no tan; sound at any
         * delta): the MF's slip is tan alpha */
        double tan_a[2] = {
            (q_f * s.cos_d - s.sin_d) / (s.cos_d + q_f * s.sin_d), q_r};

        e->alpha[0] = atan(q_f) - delta;
        e->alpha[1] = atan(q_r);
        for (int i = 0; i < N_WHEELS; i++)
            tire_slip_prepare(&b->v.p.tire[i / 2], wheel_side[i],
                              e->alpha[i / 2], tan_a[i / 2], 0.0, &s.tire[i]);
    }
    /* Equal torques left and right, plus what a viscous coupling moves
     * from the faster (outer) wheel to the slower: the free-rolling speed
     * difference across an axle is r T cos(delta) / R_e (front) and
     * r T / R_e (rear), as the 14-DOF's spinning wheels give it. */
    {
        double re = b->v.p.wheel_radius, c = b->v.p.diff_coupling;
        double shift_f = share > 0.0 ? c * r * b->v.p.track_front * s.cos_d / (re * re) : 0.0;
        double shift_r = share < 1.0 ? c * r * b->v.p.track_rear / (re * re) : 0.0;
        double f_front = share * torque / (2.0 * re);
        double f_rear = (1.0 - share) * torque / (2.0 * re);
        s.drive[W_FL] = f_front + shift_f;
        s.drive[W_FR] = f_front - shift_f;
        s.drive[W_RL] = f_rear + shift_r;
        s.drive[W_RR] = f_rear - shift_r;
    }
    /* The steady-turn accelerations (-r vy, r vx): where the host spends
     * its evaluations, this start saves a Newton iteration. */
    s.start[0] = -r * vy;
    s.start[1] = r * vx;

    rc = solve_loads(b, &s, e);
    if (rc != 0) {
        static const char *const wheel[N_WHEELS] = {
            "front-left", "front-right", "rear-left", "rear-right"};
        int lifted = -1;

        for (int i = N_WHEELS - 1; i >= 0; i--)
            if (!(e->fz[i] > 0.0))
                lifted = i;
        if (lifted >= 0)
            /* A tire whose force does not fall with its load (linear)
             * jumps to 0 as its wheel lifts: the loop has no solution. */
            vehicle_model_log(&b->v, MMD_LOG_DEBUG,
                     "wheel lift: the load transfer takes all the load off "
                     "the %s wheel and does not converge%s, "
                     "at vx %g, vy %g, r %g, steer %g", wheel[lifted],
                     b->v.p.tire[lifted / 2].model == TIRE_LINEAR
                         ? " (a linear tire has no friction limit: its "
                           "force stays whole down to zero load)"
                         : "",
                     vx, vy, r, delta);
        else
            vehicle_model_log(&b->v, MMD_LOG_DEBUG,
                     "load transfer did not converge at vx %g, vy %g, r %g, "
                     "steer %g",
                     vx, vy, r, delta);
        return rc;
    }
    if (b->v.p.drag_area > 0.0)
        e->ax -= 0.5 * b->v.p.air_density * b->v.p.drag_area * vx * vx /
                 b->v.d.mass;
    if (!isfinite(e->ax) || !isfinite(e->ay) || !isfinite(e->mz)) {
        vehicle_model_log(&b->v, MMD_LOG_ERROR,
                 "tire forces not finite at vx %g, vy %g, r %g, steer %g", vx,
                 vy, r, delta);
        return -1;
    }
    return 0;
}

static void *bike_create(const struct mmd_host *host, char *err,
                         size_t errlen)
{
    /* the 3-DOF's tires give lateral pure slip only */
    return vehicle_model_create(sizeof(struct bike), host, "bicycle3dof",
                                VEHICLE_USER_3DOF, 1, err, errlen);
}

static int bike_setup(void *instance, char *err, size_t errlen)
{
    struct bike *b = instance;
    struct vehicle_params p;
    struct vehicle_derived d;

    if (vehicle_model_prepare(&b->v, &p, &d, err, errlen) < 0)
        return -1;
    vehicle_model_accept(&b->v, &p, &d);
    return 0;
}

static int bike_initial_state(void *instance, const struct mmd_op *op,
                              double *x0)
{
    const struct bike *b = instance;

    if (!(op->speed > VX_MIN) || !isfinite(op->speed) ||
        !isfinite(op->beta) || !isfinite(op->yaw_rate)) {
        vehicle_model_log(&b->v, MMD_LOG_ERROR,
                 "no initial state at speed %g m/s, beta %g, yaw rate %g",
                 op->speed, op->beta, op->yaw_rate);
        return -1;
    }
    x0[X_VX] = op->speed * cos(op->beta);
    x0[X_VY] = op->speed * sin(op->beta);
    x0[X_R] = op->yaw_rate;
    return 0;
}

static int bike_derivatives(void *instance, double t, const double *x,
                            const double *u, double *xdot)
{
    const struct bike *b = instance;
    struct eval e;
    int rc;

    (void)t;
    rc = evaluate(b, x, u, &e);
    if (rc != 0)
        return rc;
    xdot[X_VX] = e.ax + x[X_R] * x[X_VY];
    xdot[X_VY] = e.ay - x[X_R] * x[X_VX];
    xdot[X_R] = (e.mz + u[MMD_IN_MZ_EXT]) / b->v.p.yaw_inertia;
    return 0;
}

static int bike_outputs(void *instance, double t, const double *x,
                        const double *u, double *y)
{
    const struct bike *b = instance;
    double tip = b->v.p.sprung_mass * MMD_GRAVITY * b->v.d.roll_arm;
    struct eval e;
    int rc;

    (void)t;
    /* The state outputs do not depend on u, nor on the evaluation. */
    y[MMD_OUT_VX] = x[X_VX];
    y[MMD_OUT_VY] = x[X_VY];
    y[MMD_OUT_R] = x[X_R];
    rc = evaluate(b, x, u, &e);
    if (rc != 0)
        return rc;
    y[MMD_OUT_AX] = e.ax;
    y[MMD_OUT_AY] = e.ay;
    y[MMD_OUT_MZ_TIRE] = e.mz;
    y[MMD_OUT_FY_FRONT] = e.fy[W_FL] + e.fy[W_FR];
    y[MMD_OUT_FY_REAR] = e.fy[W_RL] + e.fy[W_RR];
    y[MMD_OUT_ROLL] = b->v.p.sprung_mass * e.ay * b->v.d.roll_arm /
                      (b->v.d.roll_stiffness_total - tip);
    y[Y_ALPHA_F] = e.alpha[0];
    y[Y_ALPHA_R] = e.alpha[1];
    for (int i = 0; i < N_WHEELS; i++) {
        y[Y_FZ + i] = e.fz[i];
        y[Y_FY + i] = e.fy[i];
    }
    return 0;
}

/* The states are the velocities: the host's cheap path to them. */
static int bike_velocities(void *instance, const double *x, double *v)
{
    (void)instance;
    v[0] = x[X_VX];
    v[1] = x[X_VY];
    v[2] = x[X_R];
    return 0;
}

static const struct mmd_var states[N_STATES] = {
    {"vx", "m/s", "longitudinal velocity of the CG, body axes", 20.0},
    {"vy", "m/s", "lateral velocity of the CG, body axes", 1.0},
    {"r", "rad/s", "yaw rate", 0.5},
};

static const struct mmd_var extra_outputs[N_OUTPUTS - MMD_NUM_STD_OUTPUTS] = {
    {"alpha_front", "rad", "front axle slip angle", 0.05},
    {"alpha_rear", "rad", "rear axle slip angle", 0.05},
    {"fz_fl", "N", "normal load, front left", 5000.0},
    {"fz_fr", "N", "normal load, front right", 5000.0},
    {"fz_rl", "N", "normal load, rear left", 3000.0},
    {"fz_rr", "N", "normal load, rear right", 3000.0},
    {"fy_fl", "N", "lateral force, front left, tire axes", 3000.0},
    {"fy_fr", "N", "lateral force, front right, tire axes", 3000.0},
    {"fy_rl", "N", "lateral force, rear left, tire axes", 2000.0},
    {"fy_rr", "N", "lateral force, rear right, tire axes", 2000.0},
};

static const struct mmd_model bicycle3dof = {
    .abi_major = MMD_ABI_VERSION_MAJOR,
    .abi_minor = MMD_ABI_VERSION_MINOR,
    .struct_size = sizeof(struct mmd_model),
    .id = "org.mmd.bicycle3dof",
    .name = "bicycle3dof",
    .version = "1.0.0",
    .description =
        "The 3-DOF model of SAE 2005-01-0417's appendix (vx, vy, r) on four "
        "wheels: quasi-static lateral and longitudinal load transfer, axle "
        "slip angles, pure-slip tire forces (linear, Pacejka 89 or MF from a "
        ".tir file), drive torque, rolling resistance and optional drag.",
    .n_states = N_STATES,
    .states = states,
    .n_params = VEHICLE_N_PARAMS,
    .params = vehicle_params_3dof,
    .n_extra_outputs = N_OUTPUTS - MMD_NUM_STD_OUTPUTS,
    .extra_outputs = extra_outputs,
    .create = bike_create,
    .destroy = vehicle_model_destroy,
    .set_param = vehicle_model_set_param,
    .get_param = vehicle_model_get_param,
    .setup = bike_setup,
    .get_constants = vehicle_model_get_constants,
    .initial_state = bike_initial_state,
    .derivatives = bike_derivatives,
    .outputs = bike_outputs,
    .velocities = bike_velocities,
    .param_inert = vehicle_model_param_inert,
};

MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index)
{
    return index == 0 ? &bicycle3dof : NULL;
}
