/*
 * vehicle.c -- the shared vehicle parameter table and what follows from it
 * (see vehicle.h).
 *
 * The table is written once, as the X-macro VEHICLE_PARAMS below, and
 * expanded into one static struct mmd_param array per model (they differ
 * only in the MMD_PARAM_UNUSED flags) plus one array of storage offsets.
 * Defaults are the paper's Big Car (SAE 2005-01-0417 Table 3) completed by
 * docs/models.md §4; vehicles/bigcar.ini repeats them with their sources.
 */
#include "vehicle.h"

#include <stddef.h>

/* Bit masks of the users that ignore a parameter. */
#define IGN_NONE 0u
#define IGN_3DOF (1u << VEHICLE_USER_3DOF)

#define PK_REAL MMD_PARAM_REAL
#define PK_CHOICE MMD_PARAM_CHOICE
#define PK_PATH MMD_PARAM_PATH
#define TIRE_MODELS "linear|pacejka89|mf"

/* Per-axle tire keys: A is the axle index, S its section, CY and CX the
 * linear model's default stiffnesses. */
#define TIRE_PARAMS(X, A, S, CY, CX)                                          \
    X(PK_CHOICE, S ".model", "", "mf", 0, 0, TIRE_MODELS, IGN_NONE,           \
      tire[A].model,                                                          \
      "tire model; mf with the Sedan PAC2002 file (docs/models.md §5)")       \
    X(PK_PATH, S ".file", "", "builtin:Sedan_Pac02Tire.tir", 0, 0, NULL,      \
      IGN_NONE, tire[A].file,                                                 \
      "mf: .tir file; Chrono Sedan 245/40 R18 PAC2002, embedded copy")        \
    X(PK_REAL, S ".cornering_stiffness", "N/rad", CY, 1, 1e7, NULL, IGN_NONE, \
      tire[A].cornering_stiffness,                                            \
      "linear: per tire; Sedan Kya at the static load (docs/models.md §4.3)") \
    X(PK_REAL, S ".longitudinal_stiffness", "N", CX, 1, 1e7, NULL, IGN_3DOF,  \
      tire[A].longitudinal_stiffness,                                         \
      "linear: per tire, N per unit slip; Sedan Kxk at the static load")      \
    X(PK_REAL, S ".vertical_stiffness", "N/m", "220000", 1e3, 1e8, NULL,      \
      IGN_NONE, tire[A].vertical_stiffness,                                   \
      "per tire, overrides the file's; Table 3 (220 N/mm)")                   \
    X(PK_REAL, S ".vertical_damping", "N.s/m", "2000", 0, 1e6, NULL,          \
      IGN_3DOF, tire[A].vertical_damping,                                     \
      "per tire; VERTICAL_DAMPING of the Sedan file")                         \
    X(PK_REAL, S ".rolling_resistance", "", "0.01", 0, 0.1, NULL, IGN_NONE,   \
      tire[A].rolling_resistance,                                             \
      "f_rr, Fx = -f_rr Fz; QSY1 of the shipped mf_185_80R14.tir")            \
    X(PK_REAL, S ".mu_scale", "", "1", 0.01, 5, NULL, IGN_NONE,               \
      tire[A].mu_scale, "multiplies the tire friction; 1 = as the file")      \
    X(PK_REAL, S ".pressure", "Pa", "0", 0, 1e7, NULL, IGN_NONE,              \
      tire[A].pressure, "MF 6.1 inflation pressure; 0 = the file's INFLPRES") \
    X(PK_REAL, S ".scale.lky", "", "1", 0.01, 100, NULL, IGN_NONE, \
      tire[A].scale.lky, "mf: multiplies the file's LKY, Fy cornering stiffness (Kya)") \
    X(PK_REAL, S ".scale.lmuy", "", "1", 0.01, 100, NULL, IGN_NONE, \
      tire[A].scale.lmuy, "mf: multiplies the file's LMUY, Fy peak friction (muy)") \
    X(PK_REAL, S ".scale.lcy", "", "1", 0.01, 100, NULL, IGN_NONE, \
      tire[A].scale.lcy, "mf: multiplies the file's LCY, Fy shape factor (Cy)") \
    X(PK_REAL, S ".scale.ley", "", "1", 0, 100, NULL, IGN_NONE, \
      tire[A].scale.ley, "mf: multiplies the file's LEY, Fy curvature factor (Ey)") \
    X(PK_REAL, S ".scale.lhy", "", "1", 0, 100, NULL, IGN_NONE, \
      tire[A].scale.lhy, "mf: multiplies the file's LHY, Fy horizontal shift (SHy)") \
    X(PK_REAL, S ".scale.lvy", "", "1", 0, 100, NULL, IGN_NONE, \
      tire[A].scale.lvy, "mf: multiplies the file's LVY, Fy vertical shift (SVy)") \
    X(PK_REAL, S ".scale.lkx", "", "1", 0.01, 100, NULL, IGN_3DOF, \
      tire[A].scale.lkx, "mf: multiplies the file's LKX, Fx slip stiffness (Kxk)") \
    X(PK_REAL, S ".scale.lmux", "", "1", 0.01, 100, NULL, IGN_3DOF, \
      tire[A].scale.lmux, "mf: multiplies the file's LMUX, Fx peak friction (mux)") \
    X(PK_REAL, S ".scale.lcx", "", "1", 0.01, 100, NULL, IGN_3DOF, \
      tire[A].scale.lcx, "mf: multiplies the file's LCX, Fx shape factor (Cx)")

/* X(kind, name, unit, default, min, max, choices, ignored-by, field, doc) */
#define VEHICLE_PARAMS(X)                                                     \
    X(PK_REAL, "vehicle.sprung_mass", "kg", "1527", 10, 1e5, NULL, IGN_NONE,  \
      sprung_mass, "sprung mass; Table 3")                                    \
    X(PK_REAL, "vehicle.unsprung_mass_front", "kg", "100", 1, 1e4, NULL,      \
      IGN_NONE, unsprung_mass_front,                                          \
      "front unsprung mass, whole axle; Table 3")                             \
    X(PK_REAL, "vehicle.unsprung_mass_rear", "kg", "80", 1, 1e4, NULL,        \
      IGN_NONE, unsprung_mass_rear,                                           \
      "rear unsprung mass, whole axle; Table 3")                              \
    X(PK_REAL, "vehicle.wheelbase", "m", "2.69", 0.5, 20, NULL, IGN_NONE,     \
      wheelbase, "wheelbase; Table 3")                                        \
    X(PK_REAL, "vehicle.cg_to_front_axle", "m", "1.014", 0, 20, NULL,         \
      IGN_NONE, cg_to_front_axle,                                             \
      "whole-vehicle CG behind the front axle; Table 3 a")                    \
    X(PK_REAL, "vehicle.cg_height", "m", "0.542", 0.05, 5, NULL, IGN_NONE,    \
      cg_height, "whole-vehicle CG height; Table 3")                          \
    X(PK_REAL, "vehicle.track_front", "m", "1.54", 0.3, 5, NULL, IGN_NONE,    \
      track_front, "front track; Table 3")                                    \
    X(PK_REAL, "vehicle.track_rear", "m", "1.54", 0.3, 5, NULL, IGN_NONE,     \
      track_rear, "rear track; Table 3 gives one track")                      \
    X(PK_REAL, "vehicle.width", "m", "1.85", 0.3, 6, NULL, IGN_NONE, width,   \
      "overall width (course cones); assumed, docs/models.md §4.2")           \
    X(PK_REAL, "vehicle.yaw_inertia", "kg.m2", "2901", 1, 1e7, NULL,          \
      IGN_NONE, yaw_inertia,                                                  \
      "whole vehicle about its CG; k^2/(ab) = 1, docs/models.md §4.2")        \
    X(PK_REAL, "vehicle.roll_inertia", "kg.m2", "411", 1, 1e7, NULL,          \
      IGN_3DOF, roll_inertia,                                                 \
      "sprung mass about its CG; docs/models.md §4.2")                        \
    X(PK_REAL, "vehicle.pitch_inertia", "kg.m2", "2694", 1, 1e7, NULL,        \
      IGN_3DOF, pitch_inertia,                                                \
      "sprung mass about its CG; docs/models.md §4.2")                        \
    X(PK_REAL, "vehicle.steering_ratio", "", "16", 1, 100, NULL, IGN_NONE,    \
      steering_ratio, "handwheel / road-wheel angle; Table 3")                \
    X(PK_REAL, "vehicle.ackermann", "", "0", -1, 2, NULL, IGN_3DOF,           \
      ackermann,                                                              \
      "0 parallel steer, 1 full Ackermann; not in the paper: parallel")       \
    X(PK_REAL, "vehicle.unsprung_cg_height", "m", "0.33", 0.05, 2, NULL,      \
      IGN_NONE, unsprung_cg_height,                                           \
      "unsprung CG = wheel centre height; docs/models.md §4.2")               \
    X(PK_REAL, "vehicle.wheel_radius", "m", "0.33", 0.05, 2, NULL, IGN_NONE,  \
      wheel_radius, "effective rolling radius R_e; docs/models.md §4.2")      \
    X(PK_REAL, "suspension.spring_rate_front", "N/m", "31300", 100, 1e7,      \
      NULL, IGN_NONE, spring_rate_front,                                      \
      "wheel rate per corner; 1.20 Hz ride, docs/models.md §4.2")             \
    X(PK_REAL, "suspension.spring_rate_rear", "N/m", "22300", 100, 1e7, NULL, \
      IGN_NONE, spring_rate_rear,                                             \
      "wheel rate per corner; 1.35 Hz ride, docs/models.md §4.2")             \
    X(PK_REAL, "suspension.damping_front", "N.s/m", "2330", 0, 1e6, NULL,     \
      IGN_3DOF, damping_front,                                                \
      "per corner; 0.3 of critical, docs/models.md §4.2")                     \
    X(PK_REAL, "suspension.damping_rear", "N.s/m", "1505", 0, 1e6, NULL,      \
      IGN_3DOF, damping_rear,                                                 \
      "per corner; 0.3 of critical, docs/models.md §4.2")                     \
    X(PK_REAL, "suspension.antiroll_front", "N.m/rad", "22002", 0, 1e7, NULL, \
      IGN_NONE, antiroll_front, "bar alone; Table 3, 384 N.m/deg")            \
    X(PK_REAL, "suspension.antiroll_rear", "N.m/rad", "19710", 0, 1e7, NULL,  \
      IGN_NONE, antiroll_rear, "bar alone; Table 3, 344 N.m/deg")             \
    X(PK_REAL, "suspension.roll_center_front", "m", "0.07", -1, 3, NULL,      \
      IGN_NONE, roll_center_front, "front roll-centre height; Table 3")       \
    X(PK_REAL, "suspension.roll_center_rear", "m", "0.07", -1, 3, NULL,       \
      IGN_NONE, roll_center_rear,                                             \
      "not in the paper: roll axis parallel, docs/models.md §4.2")            \
    X(PK_REAL, "driveline.drive_front_share", "", "0", 0, 1, NULL, IGN_NONE,  \
      drive_front_share, "0 rear .. 1 front drive; not in the paper: rear")   \
    X(PK_REAL, "driveline.wheel_inertia", "kg.m2", "1.1", 0.01, 100, NULL,    \
      IGN_3DOF, wheel_inertia, "per wheel, spin axis; docs/models.md §4.2")   \
    X(PK_REAL, "driveline.diff_coupling", "N.m.s/rad", "30", 0, 1e5, NULL,    \
      IGN_NONE, diff_coupling,                                                \
      "viscous LSD per driven axle, 0 = open diff; docs/models.md §2.4")      \
    X(PK_REAL, "aero.drag_area", "m2", "0", 0, 20, NULL, IGN_NONE, drag_area, \
      "Cd A, 0 = no aero; the paper's models have none")                      \
    X(PK_REAL, "aero.air_density", "kg/m3", "1.225", 0, 5, NULL, IGN_NONE,    \
      air_density, "ISA sea level")                                           \
    TIRE_PARAMS(X, 0, "tire.front", "79345", "125640")                        \
    TIRE_PARAMS(X, 1, "tire.rear", "59545", "67220")

/* One struct mmd_param; the flag depends on which user the copy is for. */
#define AS_PARAM(user, kind, name, unit, def, lo, hi, choices, ign, doc)     \
    {name, unit, def, lo, hi, choices, kind,                                  \
     ((ign) & (1u << (user))) ? MMD_PARAM_UNUSED : 0u, doc},
#define PARAM_3DOF(kind, name, unit, def, lo, hi, choices, ign, field, doc)   \
    AS_PARAM(VEHICLE_USER_3DOF, kind, name, unit, def, lo, hi, choices, ign,  \
             doc)
#define PARAM_14DOF(kind, name, unit, def, lo, hi, choices, ign, field, doc)  \
    AS_PARAM(VEHICLE_USER_14DOF, kind, name, unit, def, lo, hi, choices, ign, \
             doc)
#define OFFSET(kind, name, unit, def, lo, hi, choices, ign, field, doc)       \
    offsetof(struct vehicle_params, field),

const struct mmd_param vehicle_params_3dof[] = {VEHICLE_PARAMS(PARAM_3DOF)};
const struct mmd_param vehicle_params_14dof[] = {
    VEHICLE_PARAMS(PARAM_14DOF)};
static const size_t offsets[] = {VEHICLE_PARAMS(OFFSET)};

_Static_assert(sizeof offsets / sizeof offsets[0] == VEHICLE_N_PARAMS,
               "VEHICLE_N_PARAMS must count the rows of VEHICLE_PARAMS");

/* param_set() stores PATH values in PARAM_PATH_MAX bytes and CHOICE values
 * as an int whose index follows TIRE_MODELS. */
_Static_assert(sizeof(((struct tire_params *)0)->file) == PARAM_PATH_MAX,
               "tire file buffer must hold a PATH parameter");
_Static_assert(TIRE_LINEAR == 0 && TIRE_PACEJKA89 == 1 && TIRE_MF == 2,
               "TIRE_MODELS order must match enum tire_model");

static const struct param_table table_3dof = {vehicle_params_3dof, offsets,
                                              VEHICLE_N_PARAMS};
static const struct param_table table_14dof = {vehicle_params_14dof, offsets,
                                               VEHICLE_N_PARAMS};

const struct param_table *vehicle_param_table(enum vehicle_user user)
{
    return user == VEHICLE_USER_14DOF ? &table_14dof : &table_3dof;
}

/* Roll stiffness of one axle: springs (k T^2 / 2) plus the bar, in series
 * with the tires (k_t T^2 / 2). */
static double axle_roll_stiffness(double spring, double bar, double tire_k,
                                  double track)
{
    double k_susp = spring * track * track / 2.0 + bar;
    double k_tire = tire_k * track * track / 2.0;

    return k_susp * k_tire / (k_susp + k_tire);
}

int vehicle_derive(const struct vehicle_params *p, struct vehicle_derived *d,
                   char *err, size_t errlen)
{
    const double g = MMD_GRAVITY;
    double L = p->wheelbase;
    double m_u = p->unsprung_mass_front + p->unsprung_mass_rear;
    const double track[2] = {p->track_front, p->track_rear};
    const double h_rc[2] = {p->roll_center_front, p->roll_center_rear};
    const double m_u_axle[2] = {p->unsprung_mass_front, p->unsprung_mass_rear};
    double m_s_axle[2], h_roll_axis, tip;

    if (!(p->cg_to_front_axle > 0.0 && p->cg_to_front_axle < L)) {
        param_errf(err, errlen,
                   "vehicle.cg_to_front_axle = %.15g m must lie strictly inside "
                   "vehicle.wheelbase = %.15g m",
                   p->cg_to_front_axle, L);
        return -1;
    }
    if (p->width < p->track_front || p->width < p->track_rear) {
        param_errf(err, errlen,
                   "vehicle.width = %.15g m is less than a track (front %.15g m, "
                   "rear %.15g m): it is the overall width",
                   p->width, p->track_front, p->track_rear);
        return -1;
    }

    d->mass = p->sprung_mass + m_u;
    d->weight = d->mass * g;
    d->a = p->cg_to_front_axle;
    d->b = L - d->a;
    /* The unsprung masses sit on the axles at wheel-centre height; the
     * sprung CG is what remains of the whole-vehicle CG. */
    d->a_s = (d->mass * d->a - p->unsprung_mass_rear * L) / p->sprung_mass;
    d->b_s = L - d->a_s;
    d->h_s = (d->mass * p->cg_height - m_u * p->unsprung_cg_height) /
             p->sprung_mass;
    if (!(d->a_s > 0.0 && d->a_s < L)) {
        param_errf(err, errlen,
                   "the sprung-mass CG (%g m behind the front axle) falls "
                   "outside the wheelbase: check vehicle.cg_to_front_axle "
                   "and the unsprung masses",
                   d->a_s);
        return -1;
    }
    if (!(d->h_s > 0.0)) {
        param_errf(err, errlen,
                   "the sprung-mass CG height comes out at %g m: "
                   "vehicle.cg_height = %.15g m is too low for the unsprung "
                   "masses at vehicle.unsprung_cg_height = %.15g m",
                   d->h_s, p->cg_height, p->unsprung_cg_height);
        return -1;
    }

    d->fz_static[0] = d->weight * d->b / (2.0 * L);
    d->fz_static[1] = d->weight * d->a / (2.0 * L);
    d->roll_stiffness[0] =
        axle_roll_stiffness(p->spring_rate_front, p->antiroll_front,
                            p->tire[0].vertical_stiffness, p->track_front);
    d->roll_stiffness[1] =
        axle_roll_stiffness(p->spring_rate_rear, p->antiroll_rear,
                            p->tire[1].vertical_stiffness, p->track_rear);
    d->roll_stiffness_total = d->roll_stiffness[0] + d->roll_stiffness[1];

    /* Roll axis height under the sprung CG, then the roll arm h'. */
    h_roll_axis = h_rc[0] + (h_rc[1] - h_rc[0]) * d->a_s / L;
    d->roll_arm = d->h_s - h_roll_axis;
    tip = p->sprung_mass * g * d->roll_arm;
    if (!(d->roll_stiffness_total > tip)) {
        param_errf(err, errlen,
                   "roll stiffness %g N.m/rad does not hold the sprung mass's "
                   "own roll moment %g N.m/rad (m_s g h'): stiffen the "
                   "suspension or lower the roll arm",
                   d->roll_stiffness_total, tip);
        return -1;
    }

    /* Per tire per m/s2 (RCVD ch. 18, docs/models.md §2.3, divided by g):
     * elastic part through the roll angle, geometric part of the sprung mass
     * carried by the axle at its roll centre, unsprung part at wheel-centre
     * height. */
    m_s_axle[0] = p->sprung_mass * d->b_s / L;
    m_s_axle[1] = p->sprung_mass * d->a_s / L;
    for (int i = 0; i < 2; i++) {
        double elastic = d->roll_stiffness[i] * p->sprung_mass * d->roll_arm /
                         (d->roll_stiffness_total - tip);
        d->load_transfer[i] = (elastic + m_s_axle[i] * h_rc[i] +
                               m_u_axle[i] * p->unsprung_cg_height) /
                              track[i];
    }
    return 0;
}
