/*
 * mb14_model.c -- equations of motion of the 14-DOF vehicle model.
 *
 * Formulation after T. Shim, C. Ghike, "Understanding the limitations of
 * different vehicle models for roll dynamics studies", Vehicle System
 * Dynamics 45(3):191-216, 2007 (docs/models.md §2.2): six sprung
 * DOF, four wheel-hop and four spin DOF, tire lateral forces entering the
 * sprung mass at the roll centres, geometric load transfer as corner forces.
 * ISO 8855 axes; roll > 0 is right side down, pitch > 0 nose down.
 *
 * Frames and kinematics.  A yaw frame moves with the car on the (flat) road:
 * u, v are the velocity of its reference point O (the static whole-vehicle
 * CG) in its axes, r its yaw rate.  The unsprung masses are tied to it
 * horizontally (no track change, no compliance steer) at (x_i, y_i) and move
 * vertically (zu_i).  The sprung mass heaves, rolls about the roll axis and
 * pitches about the wheel-centre line (no anti-dive/squat geometry), so with
 * small angles its CG sits at (x_s + d_p theta, -d_r phi, h_s + heave),
 * d_r = h_s - h_roll_axis, d_p = h_s - h_wheel centre.  Roll and pitch
 * inertias are taken in yaw-frame axes (products of p, q, r beyond those the
 * CG offset brings are dropped: second order, zero in a steady turn).
 *
 * Equations.  From the kinetic energy T(u, v, r, w, p, q, zu', omega; phi,
 * theta) of that system: the momentum balances in the rotating frame
 *     dPx/dt - r Py = Fx,   dPy/dt + r Px = Fy,
 *     dH/dt + u Py - v Px = Mz (about O),
 * and Lagrange's equations for roll and pitch, d/dt dT/dp - dT/dphi = Q_phi
 * (likewise theta).  The five are linear in (du, dv, dr, dp, dq) through the
 * symmetric mass matrix of T and are solved together here (dense.c); heave,
 * wheel hop and spin follow one by one.  Gravity's potential includes the
 * second-order drop of the CG as the body rolls or pitches about the low
 * axis, m_s g (heave - d_r phi^2/2 - d_p theta^2/2): that is the destabilising
 * m_s g d_r phi of the roll gradient.  Springs, bars, dampers and tires act
 * between the bodies as usual; so the model conserves energy up to dampers,
 * tire slip and rolling resistance -- except for the one term below.
 *
 * Roll centres.  Tying the wheels to the yaw frame leaves the roll moment of
 * the lateral forces below the roll axis to the frame, which has no roll
 * DOF.  The suspension links carry it to the tires instead: per axle the
 * corner forces F_geo = +/-[h_rc Fy_axle + (h_w - h_rc) m_u,axle a_y,axle]/T
 * (outer wheel loaded, inner unloaded; equal and opposite, so no jacking)
 * act on the unsprung masses.  That is Shim & Ghike's "Fdz" with the
 * unsprung masses' own lateral inertia at wheel-centre height, and it makes
 * the steady lateral load transfer the RCVD ch. 18 sum (elastic + geometric
 * + unsprung).  With the wheels tied horizontally these forces do work
 * (F_geo times the wheel-hop difference) that no track change balances; it
 * vanishes in straight running.
 *
 * Tires.  Corner contact velocity (u - r y_i, v + r x_i) rotated by the
 * wheel's steer; alpha = atan(vy / max(|vx|, v_low)), kappa = (R_e omega -
 * vx) / max(|vx|, v_low) so a standing start stays finite; gamma = 0 (the
 * wheels stay upright on the road).  Fz = max(0, k_t deflection + c_t rate)
 * (continuous; lift-off gives zero force).  tire_forces() gives the combined
 * slip forces; rolling resistance f_rr Fz R_e is a moment on the spin (it
 * becomes a retarding force through the free-rolling slip).  Drive torque is
 * split front/rear by drive_front_share and equally left/right (open
 * differentials), plus, with driveline.diff_coupling > 0, a viscous
 * limited-slip torque c (omega_R - omega_L) from the faster wheel of a
 * driven axle to the slower: an open differential lets a lightly loaded
 * inner wheel spin up whenever the speed hold asks it for more than its
 * grip.  The drive reaction acts on the sprung mass in pitch (inboard
 * driveline).  Aero drag acts at the sprung CG.
 *
 * Outputs.  vx, vy are the velocity of the actual whole-vehicle CG (it moves
 * when the body rolls): total momentum over mass; ax, ay are the external
 * forces over mass, so in a steady turn ay = vx r exactly and neither
 * depends on the tether moment.  mz_tire is taken about the same CG.
 */
#include <math.h>
#include <string.h>

#include "dense.h"
#include "mb14.h"

static int is_left(int i)
{
    return (i & 1) == 0;
}

int mb14_configure(const struct vehicle_params *p,
                   const struct vehicle_derived *d, struct mb14_const *k,
                   char *err, size_t errlen)
{
    const double g = MMD_GRAVITY, L = p->wheelbase;
    double m_u_axle[2] = {p->unsprung_mass_front, p->unsprung_mass_rear};
    double track[2] = {p->track_front, p->track_rear};
    double spring[2] = {p->spring_rate_front, p->spring_rate_rear};
    double damper[2] = {p->damping_front, p->damping_rear};
    double bar[2] = {p->antiroll_front, p->antiroll_rear};
    /* sprung weight on each corner of the axle */
    double preload[2] = {p->sprung_mass * g * d->b_s / (2.0 * L),
                         p->sprung_mass * g * d->a_s / (2.0 * L)};
    double i_zs;

    memset(k, 0, sizeof *k);
    k->m_s = p->sprung_mass;
    k->mass = d->mass;
    k->wheelbase = L;
    k->x_s = d->a - d->a_s;
    k->d_roll = d->roll_arm;
    k->d_pitch = d->h_s - p->unsprung_cg_height;
    k->i_xs = p->roll_inertia;
    k->i_ys = p->pitch_inertia;
    k->i_z = p->yaw_inertia;
    k->r_e = p->wheel_radius;
    k->h_w = p->unsprung_cg_height;
    k->i_w = p->wheel_inertia;
    k->ackermann = p->ackermann;
    k->drag = 0.5 * p->air_density * p->drag_area;
    k->x_axle[0] = d->a;
    k->x_axle[1] = -d->b;
    k->h_rc[0] = p->roll_center_front;
    k->h_rc[1] = p->roll_center_rear;
    for (int a = 0; a < 2; a++) {
        double share = a == 0 ? p->drive_front_share
                              : 1.0 - p->drive_front_share;

        k->track[a] = track[a];
        k->coupling[a] = share > 0.0 ? p->diff_coupling : 0.0;
        k->m_u_axle[a] = m_u_axle[a];
        k->k_bar[a] = bar[a] / (track[a] * track[a]);
    }
    i_zs = k->i_z - k->m_s * k->x_s * k->x_s;
    for (int i = 0; i < 4; i++) {
        int a = i >> 1;
        const struct tire_params *t = &p->tire[a];

        k->x[i] = k->x_axle[a];
        k->y[i] = (is_left(i) ? 0.5 : -0.5) * track[a];
        k->xs[i] = a == 0 ? d->a_s : -d->b_s;
        k->m_u[i] = 0.5 * m_u_axle[a];
        k->k[i] = spring[a];
        k->c[i] = damper[a];
        k->preload[i] = preload[a];
        k->k_t[i] = t->vertical_stiffness;
        k->c_t[i] = t->vertical_damping;
        k->tire_defl0[i] = (preload[a] + k->m_u[i] * g) / k->k_t[i];
        k->f_rr[i] = t->rolling_resistance;
        k->drive_share[i] =
            0.5 * (a == 0 ? p->drive_front_share : 1.0 - p->drive_front_share);
        i_zs -= k->m_u[i] * (k->x[i] * k->x[i] + k->y[i] * k->y[i]);
    }
    if (!(i_zs > 0.0)) {
        param_errf(err, errlen,
                   "vehicle.yaw_inertia = %g kg.m2 leaves the sprung mass no "
                   "yaw inertia of its own once the unsprung masses at the "
                   "wheels are counted (%g kg.m2): raise it",
                   k->i_z, i_zs);
        return -1;
    }
    if (!(k->tire_defl0[0] < p->unsprung_cg_height &&
          k->tire_defl0[2] < p->unsprung_cg_height)) {
        param_errf(err, errlen,
                   "static tire deflection (%g m front, %g m rear) reaches "
                   "the wheel centre: vertical_stiffness is too low",
                   k->tire_defl0[0], k->tire_defl0[2]);
        return -1;
    }
    return 0;
}

double mb14_wheel_steer(const struct mb14_const *k, int i, double steer)
{
    double t, ack;

    if (i >= 2)
        return 0.0;
    if (k->ackermann == 0.0)
        return steer;
    /* Full Ackermann about the rear axle for a centre-line steer `steer`:
     * tan(delta_i) = L tan(steer) / (L - y_i tan(steer)). */
    t = tan(steer);
    ack = atan2(k->wheelbase * t, k->wheelbase - k->y[i] * t);
    return steer + k->ackermann * (ack - steer);
}

void mb14_cg_velocity(const struct mb14_const *k, const double *x,
                      double *v)
{
    /* total momentum over mass: the unsprung masses move with the
     * reference point, the sprung CG also with roll and pitch */
    v[0] = x[MB_U] + k->m_s *
                         (x[MB_R] * k->d_roll * x[MB_ROLL] +
                          k->d_pitch * x[MB_Q]) /
                         k->mass;
    v[1] = x[MB_V] + k->m_s *
                         (x[MB_R] * k->d_pitch * x[MB_PITCH] -
                          k->d_roll * x[MB_P]) /
                         k->mass;
    v[2] = x[MB_R];
}

static void eval_forces(const struct mb14 *m, const double *x, double steer,
                        struct mb14_forces *f)
{
    const struct mb14_const *k = &m->k;
    const double u = x[MB_U], v = x[MB_V], r = x[MB_R];
    const double phi = x[MB_ROLL], theta = x[MB_PITCH];
    const double steer_fl = mb14_wheel_steer(k, 0, steer);
    double cs[4], sn[4], vel[3];

    cs[2] = cs[3] = 1.0;
    sn[2] = sn[3] = 0.0;
    cs[0] = cos(steer_fl);
    sn[0] = sin(steer_fl);
    if (k->ackermann == 0.0) {
        cs[1] = cs[0];
        sn[1] = sn[0];
    } else {
        double steer_fr = mb14_wheel_steer(k, 1, steer);
        cs[1] = cos(steer_fr);
        sn[1] = sin(steer_fr);
    }

    for (int i = 0; i < 4; i++) {
        int a = i >> 1;
        double vcx = u - r * k->y[i], vcy = v + r * k->x[i];
        double vx = cs[i] * vcx + sn[i] * vcy;
        double vy = -sn[i] * vcx + cs[i] * vcy;
        double den = fmax(fabs(vx), MB14_VX_LOW);
        double omega = x[MB_OMEGA + i], zu = x[MB_ZU + i];
        double vzu = x[MB_VZU + i];
        double z_body = x[MB_HEAVE] - k->xs[i] * theta + k->y[i] * phi;
        double vz_body = x[MB_W] - k->xs[i] * x[MB_Q] + k->y[i] * x[MB_P];
        double fx_w, fy_w, roll_sat;

        f->vx_w[i] = vx;
        f->alpha[i] = atan(vy / den);
        f->kappa[i] = (k->r_e * omega - vx) / den;
        f->travel[i] = zu - z_body;
        f->f_s[i] = k->preload[i] + k->k[i] * f->travel[i] +
                    k->c[i] * (vzu - vz_body);
        f->fz[i] = fmax(0.0, k->k_t[i] * (k->tire_defl0[i] - zu) -
                                 k->c_t[i] * vzu);
        tire_forces(&m->v.p.tire[a], is_left(i) ? TIRE_LEFT : TIRE_RIGHT,
                    f->fz[i], f->kappa[i], f->alpha[i], 0.0, &fx_w, &fy_w);
        f->fx_w[i] = fx_w;
        f->fy_w[i] = fy_w;
        f->fx[i] = cs[i] * fx_w - sn[i] * fy_w;
        f->fy[i] = sn[i] * fx_w + cs[i] * fy_w;
        roll_sat = fmax(-1.0, fmin(1.0, k->r_e * omega / MB14_VX_LOW));
        f->m_rr[i] = k->r_e * k->f_rr[i] * f->fz[i] * roll_sat;
    }
    for (int a = 0; a < 2; a++) {
        double fb = k->k_bar[a] * (f->travel[2 * a] - f->travel[2 * a + 1]);
        f->f_s[2 * a] += fb;
        f->f_s[2 * a + 1] -= fb;
    }

    f->v_sx = u + r * k->d_roll * phi + k->d_pitch * x[MB_Q];
    f->v_sy = v + r * (k->x_s + k->d_pitch * theta) - k->d_roll * x[MB_P];
    f->f_drag = -k->drag * f->v_sx * fabs(f->v_sx);
    /* Left + right first, so mirrored states give mirrored sums exactly. */
    f->sum_fx = (f->fx[0] + f->fx[1]) + (f->fx[2] + f->fx[3]) + f->f_drag;
    f->sum_fy = (f->fy[0] + f->fy[1]) + (f->fy[2] + f->fy[3]);
    f->mz_o = 0.0;
    for (int a = 0; a < 2; a++) {
        int l = 2 * a, rr = l + 1;
        f->mz_o += k->x[l] * (f->fy[l] + f->fy[rr]) -
                   (k->y[l] * f->fx[l] + k->y[rr] * f->fx[rr]);
    }
    f->mz_o += k->d_roll * phi * f->f_drag;
    mb14_cg_velocity(k, x, vel);
    f->p_x = k->mass * vel[0];
    f->p_y = k->mass * vel[1];
}

const struct mb14_forces *mb14_forces(struct mb14 *m, const double *x,
                                      double steer)
{
    if (!(m->memo_valid && memcmp(&steer, &m->memo_steer, sizeof steer) == 0 &&
          memcmp(x, m->memo_x, sizeof m->memo_x) == 0)) {
        eval_forces(m, x, steer, &m->memo);
        memcpy(m->memo_x, x, sizeof m->memo_x);
        m->memo_steer = steer;
        m->memo_valid = 1;
    }
    return &m->memo;
}

/* Sum over an axle's corners of w_i * f_i, left + right. */
static double pair_sum(const double *w, const double *f)
{
    return (w[0] * f[0] + w[1] * f[1]) + (w[2] * f[2] + w[3] * f[3]);
}

int mb14_derivatives(struct mb14 *m, const double *x, const double *u,
                     double *xdot)
{
    const struct mb14_const *k = &m->k;
    const struct mb14_forces *f = mb14_forces(m, x, u[MMD_IN_STEER]);
    const double g = MMD_GRAVITY, ms = k->m_s, dr = k->d_roll,
                 dp = k->d_pitch;
    const double vx = x[MB_U], vy = x[MB_V], r = x[MB_R], p = x[MB_P],
                 q = x[MB_Q], phi = x[MB_ROLL], theta = x[MB_PITCH];
    const double xs = k->x_s + dp * theta;
    const double one[4] = {1.0, 1.0, 1.0, 1.0};
    double minus_xs[4], a[25], b[5], q_phi, q_theta;

    for (int i = 0; i < 4; i++)
        minus_xs[i] = -k->xs[i];
    q_phi = pair_sum(k->y, f->f_s) + ms * g * dr * phi;
    q_theta = pair_sum(minus_xs, f->f_s) + ms * g * dp * theta -
              u[MMD_IN_DRIVE] + dp * f->f_drag;

    /* Mass matrix of T in (u, v, r, p, q): symmetric. */
    a[0] = k->mass;  a[1] = 0.0;      a[2] = ms * dr * phi;
    a[3] = 0.0;      a[4] = ms * dp;
    a[6] = k->mass;  a[7] = ms * dp * theta;
    a[8] = -ms * dr; a[9] = 0.0;
    a[12] = k->i_z + ms * (dr * dr * phi * phi + xs * xs - k->x_s * k->x_s);
    a[13] = -ms * xs * dr;
    a[14] = ms * dr * dp * phi;
    a[18] = k->i_xs + ms * dr * dr;
    a[19] = 0.0;
    a[24] = k->i_ys + ms * dp * dp;
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < i; j++)
            a[5 * i + j] = a[5 * j + i];

    /* Generalised forces less the velocity-product terms. */
    b[0] = f->sum_fx - ms * dr * r * p + r * f->p_y;
    b[1] = f->sum_fy - ms * dp * r * q - r * f->p_x;
    b[2] = f->mz_o + u[MMD_IN_MZ_EXT] -
           (ms * dr * dr * phi * r * p + ms * xs * dp * r * q +
            ms * (dr * p * f->v_sx + dp * q * f->v_sy) + vx * f->p_y -
            vy * f->p_x);
    b[3] = q_phi + ms * dr * dp * r * q + ms * dr * r * f->v_sx;
    b[4] = q_theta - ms * dp * dr * r * p + ms * dp * r * f->v_sy;
    if (dense_solve(5, a, b) < 0)
        return -1; /* the mass matrix is positive definite once set up */

    xdot[MB_U] = b[0];
    xdot[MB_V] = b[1];
    xdot[MB_R] = b[2];
    xdot[MB_P] = b[3];
    xdot[MB_Q] = b[4];
    xdot[MB_W] = pair_sum(one, f->f_s) / ms - g;
    xdot[MB_HEAVE] = x[MB_W];
    xdot[MB_ROLL] = p;
    xdot[MB_PITCH] = q;

    for (int ax = 0; ax < 2; ax++) {
        int l = 2 * ax, rt = l + 1;
        /* lateral acceleration of the axle's unsprung mass */
        double ay_u = b[1] + r * vx + b[2] * k->x_axle[ax];
        double geo = (k->h_rc[ax] * (f->fy[l] + f->fy[rt]) +
                      (k->h_w - k->h_rc[ax]) * k->m_u_axle[ax] * ay_u) /
                     k->track[ax];
        double f_geo[2] = {-geo, geo};

        for (int s = 0; s < 2; s++) {
            int i = l + s;
            xdot[MB_ZU + i] = x[MB_VZU + i];
            xdot[MB_VZU + i] =
                (f->fz[i] - f->f_s[i] - f_geo[s]) / k->m_u[i] - g;
        }
    }
    for (int ax = 0; ax < 2; ax++) {
        int l = 2 * ax, rt = l + 1;
        /* the coupling moves torque from the faster wheel to the slower */
        double shift =
            k->coupling[ax] * (x[MB_OMEGA + rt] - x[MB_OMEGA + l]);
        double torque[2] = {k->drive_share[l] * u[MMD_IN_DRIVE] + shift,
                            k->drive_share[rt] * u[MMD_IN_DRIVE] - shift};

        for (int s = 0; s < 2; s++)
            xdot[MB_OMEGA + l + s] = (torque[s] - k->r_e * f->fx_w[l + s] -
                                      f->m_rr[l + s]) /
                                     k->i_w;
    }
    return 0;
}

int mb14_outputs(struct mb14 *m, const double *x, const double *u, double *y)
{
    const struct mb14_const *k = &m->k;
    const struct mb14_forces *f = mb14_forces(m, x, u[MMD_IN_STEER]);
    /* the whole-vehicle CG, displaced by roll and pitch */
    double x_cg = k->m_s * k->d_pitch * x[MB_PITCH] / k->mass;
    double y_cg = -k->m_s * k->d_roll * x[MB_ROLL] / k->mass;

    mb14_cg_velocity(k, x, y + MMD_OUT_VX);
    y[MMD_OUT_AX] = f->sum_fx / k->mass;
    y[MMD_OUT_AY] = f->sum_fy / k->mass;
    y[MMD_OUT_MZ_TIRE] = f->mz_o - (x_cg * f->sum_fy - y_cg * f->sum_fx);
    y[MMD_OUT_FY_FRONT] = f->fy_w[0] + f->fy_w[1];
    y[MMD_OUT_FY_REAR] = f->fy_w[2] + f->fy_w[3];
    y[MMD_OUT_ROLL] = x[MB_ROLL];
    for (int i = 0; i < 4; i++) {
        y[MB_Y_FZ + i] = f->fz[i];
        y[MB_Y_FY + i] = f->fy_w[i];
        y[MB_Y_FX + i] = f->fx_w[i];
        y[MB_Y_KAPPA + i] = f->kappa[i];
        y[MB_Y_ALPHA + i] = f->alpha[i];
        y[MB_Y_TRAVEL + i] = f->travel[i];
    }
    y[MB_Y_PITCH] = x[MB_PITCH];
    y[MB_Y_HEAVE] = x[MB_HEAVE];
    return 0;
}
