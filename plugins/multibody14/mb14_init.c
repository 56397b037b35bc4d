/*
 * mb14_init.c -- a state near equilibrium at an operating point (speed,
 * sideslip, steer, yaw-rate guess), so the host's first steps neither drop
 * the car onto its springs nor throw it into the air.
 *
 * 1. Body and wheels: the steady suspension and tire deflections for the
 *    lateral acceleration ay = r V cos(beta), from the same equations as
 *    mb14_model.c with all rates zero (springs, bars, preload, gravity's roll
 *    and pitch terms, the centripetal loads on the sprung mass, the roll-
 *    centre corner forces with the axle lateral forces split as in a trimmed
 *    turn, Fy_f = m ay b / L).  That system is linear in (heave, roll,
 *    pitch, zu_1..4); it is assembled column by column from its residual and
 *    solved once.  Longitudinal load transfer (drag, drive, the speed hold)
 *    is left to the host.
 * 2. Velocities: the whole-vehicle CG gets speed V at sideslip beta (the CG
 *    sits off the reference point once the body rolls and pitches); w = p =
 *    q = 0, wheel-hop rates 0.
 * 3. Wheel spins: free rolling, i.e. the slip at which the tire's Fx balances
 *    rolling resistance with no drive torque (omega = vx/R_e only for a tire
 *    without offsets), by Newton's method on kappa.
 */
#include <math.h>
#include <string.h>

#include "dense.h"
#include "mb14.h"

#define N_STATIC 7 /* heave, roll, pitch, zu_1..4 */

/* What the static residual needs besides the deflections. */
struct trim {
    double u, v, r;     /* reference-point velocity, yaw rate */
    double ay;          /* steady lateral acceleration, m/s2  */
    double fy_axle[2];  /* steady axle lateral forces, N      */
};

static void static_residual(const struct mb14_const *k, const struct trim *t,
                            const double *s, double *res)
{
    const double g = MMD_GRAVITY, ms = k->m_s;
    double heave = s[0], phi = s[1], theta = s[2];
    double travel[4], f_s[4];
    double sum = 0.0, roll = 0.0, pitch = 0.0;

    for (int i = 0; i < 4; i++) {
        travel[i] = s[3 + i] - (heave - k->xs[i] * theta + k->y[i] * phi);
        f_s[i] = k->preload[i] + k->k[i] * travel[i];
    }
    for (int a = 0; a < 2; a++) {
        double fb = k->k_bar[a] * (travel[2 * a] - travel[2 * a + 1]);
        f_s[2 * a] += fb;
        f_s[2 * a + 1] -= fb;
    }
    for (int i = 0; i < 4; i++) {
        sum += f_s[i];
        roll += k->y[i] * f_s[i];
        pitch -= k->xs[i] * f_s[i];
    }
    res[0] = sum - ms * g;
    res[1] = roll + ms * g * k->d_roll * phi +
             ms * k->d_roll * t->r * (t->u + t->r * k->d_roll * phi);
    res[2] = pitch + ms * g * k->d_pitch * theta +
             ms * k->d_pitch * t->r *
                 (t->v + t->r * (k->x_s + k->d_pitch * theta));
    for (int i = 0; i < 4; i++) {
        int a = i >> 1;
        double geo = (k->h_rc[a] * t->fy_axle[a] +
                      (k->h_w - k->h_rc[a]) * k->m_u_axle[a] * t->ay) /
                     k->track[a];
        double f_geo = (i & 1) ? geo : -geo;
        double fz = k->k_t[i] * (k->tire_defl0[i] - s[3 + i]);

        res[3 + i] = fz - f_s[i] - f_geo - k->m_u[i] * g;
    }
}

/* Deflections s[] solving the static residual (it is affine in s). */
static int static_deflections(const struct mb14_const *k,
                              const struct trim *t, double *s)
{
    double a[N_STATIC * N_STATIC], r0[N_STATIC], col[N_STATIC];

    memset(s, 0, N_STATIC * sizeof *s);
    static_residual(k, t, s, r0);
    for (int j = 0; j < N_STATIC; j++) {
        s[j] = 1.0;
        static_residual(k, t, s, col);
        s[j] = 0.0;
        for (int i = 0; i < N_STATIC; i++)
            a[i * N_STATIC + j] = col[i] - r0[i];
    }
    for (int i = 0; i < N_STATIC; i++)
        s[i] = -r0[i];
    return dense_solve(N_STATIC, a, s);
}

/* Tire Fx plus the rolling-resistance force, at slip kappa. */
static double spin_balance(const struct tire_params *tp, int side, double fz,
                           double alpha, double f_rr, double kappa)
{
    double fx, fy;

    tire_forces(tp, side, fz, kappa, alpha, 0.0, &fx, &fy);
    return fx + f_rr * fz;
}

/* Slip at which the spin equation balances without drive torque. */
static double free_rolling_slip(const struct tire_params *tp, int side,
                                double fz, double alpha, double f_rr)
{
    const double h = 1e-7;
    double kappa = 0.0;

    if (!(fz > 0.0))
        return 0.0;
    for (int it = 0; it < 30; it++) {
        double g0 = spin_balance(tp, side, fz, alpha, f_rr, kappa);
        double g1 = spin_balance(tp, side, fz, alpha, f_rr, kappa + h);
        double step;

        if (fabs(g0) < 1e-10 * fz || !(g1 != g0))
            break;
        step = g0 * h / (g1 - g0);
        /* never leave the near-linear part of the slip curve */
        kappa -= fmax(-0.02, fmin(0.02, step));
    }
    return kappa;
}

int mb14_initial_state(struct mb14 *m, const struct mmd_op *op, double *x)
{
    const struct mb14_const *k = &m->k;
    const struct mb14_forces *f;
    double s[N_STATIC], vx_cg = op->speed * cos(op->beta);
    double vy_cg = op->speed * sin(op->beta);
    struct trim t;

    t.r = op->yaw_rate;
    t.u = vx_cg;
    t.v = vy_cg;
    t.ay = t.r * vx_cg;
    t.fy_axle[0] = k->mass * t.ay * m->v.d.b / k->wheelbase;
    t.fy_axle[1] = k->mass * t.ay * m->v.d.a / k->wheelbase;
    if (static_deflections(k, &t, s) < 0) {
        vehicle_model_log(&m->v, MMD_LOG_ERROR,
                          "multibody14: singular static deflection system");
        return -1;
    }

    memset(x, 0, MB_N_STATES * sizeof *x);
    x[MB_HEAVE] = s[0];
    x[MB_ROLL] = s[1];
    x[MB_PITCH] = s[2];
    for (int i = 0; i < 4; i++)
        x[MB_ZU + i] = s[3 + i];
    x[MB_R] = t.r;
    /* vx, vy of the model are those of the displaced whole CG */
    x[MB_U] = vx_cg - k->m_s * t.r * k->d_roll * s[1] / k->mass;
    x[MB_V] = vy_cg - k->m_s * t.r * k->d_pitch * s[2] / k->mass;

    for (int i = 0; i < 4; i++)
        x[MB_OMEGA + i] = 0.0;
    f = mb14_forces(m, x, op->steer);
    for (int i = 0; i < 4; i++) {
        double den = fmax(fabs(f->vx_w[i]), MB14_VX_LOW);
        /* the model's fade of rolling resistance at walking pace */
        double fade = fmax(-1.0, fmin(1.0, f->vx_w[i] / MB14_VX_LOW));
        double kappa = free_rolling_slip(
            &m->v.p.tire[i >> 1], (i & 1) ? TIRE_RIGHT : TIRE_LEFT, f->fz[i],
            f->alpha[i], k->f_rr[i] * fade);

        x[MB_OMEGA + i] = (f->vx_w[i] + kappa * den) / k->r_e;
    }
    return 0;
}
