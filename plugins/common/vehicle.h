/*
 * vehicle.h -- the vehicle description both shipped models read.
 *
 * One parameter table, one struct: the 3-DOF and the 14-DOF models accept
 * exactly the same keys, so one vehicles/NAME.ini drives both and a fidelity
 * comparison compares models, not inputs.  Keys a model does not use are
 * flagged MMD_PARAM_UNUSED in its copy of the table (vehicle_param_table()).
 *
 * Defaults are the paper's "Big Car: Baseline" (SAE 2005-01-0417 Table 3)
 * with the values it does not give taken from docs/models.md §4;
 * vehicles/bigcar.ini states the same values with their sources.
 */
#ifndef MMD_VEHICLE_H
#define MMD_VEHICLE_H

#include "params.h"
#include "tire.h"

/* Which model asks for the table: decides the MMD_PARAM_UNUSED flags. */
enum vehicle_user { VEHICLE_USER_3DOF = 0, VEHICLE_USER_14DOF = 1 };

struct vehicle_params {
    /* [vehicle] */
    double sprung_mass;         /* kg                                   */
    double unsprung_mass_front; /* kg, whole axle                       */
    double unsprung_mass_rear;  /* kg, whole axle                       */
    double wheelbase;           /* m                                    */
    double cg_to_front_axle;    /* m, whole-vehicle CG                  */
    double cg_height;           /* m, whole-vehicle CG                  */
    double track_front;         /* m                                    */
    double track_rear;          /* m                                    */
    double width;               /* m, overall (course cones)            */
    double yaw_inertia;         /* kg.m2, whole vehicle about its CG    */
    double roll_inertia;        /* kg.m2, sprung mass about its CG      */
    double pitch_inertia;       /* kg.m2, sprung mass about its CG      */
    double steering_ratio;      /* -                                    */
    double ackermann;           /* 0 parallel .. 1 full Ackermann       */
    double unsprung_cg_height;  /* m, wheel centre                      */
    double wheel_radius;        /* m, effective rolling radius: drive
                                   torque per unit of tire Fx            */
    /* [suspension] */
    double spring_rate_front;   /* N/m, wheel rate per corner           */
    double spring_rate_rear;
    double damping_front;       /* N.s/m per corner                     */
    double damping_rear;
    double antiroll_front;      /* N.m/rad, bar alone                   */
    double antiroll_rear;
    double roll_center_front;   /* m above ground                       */
    double roll_center_rear;
    /* [driveline] */
    double drive_front_share;   /* 0 rear drive .. 1 front drive        */
    double wheel_inertia;       /* kg.m2 per wheel, spin axis           */
    double diff_coupling;       /* N.m.s/rad, viscous limited-slip
                                   coupling per driven axle, 0 = open   */
    /* [aero] */
    double drag_area;           /* Cd*A, m2 (0 = off)                   */
    double air_density;         /* kg/m3                                */
    /* [tire.front], [tire.rear] */
    struct tire_params tire[2]; /* 0 front, 1 rear                      */
};

/* Derived quantities, computed by vehicle_derive() after every setup. */
struct vehicle_derived {
    double mass;            /* total, kg                                  */
    double a, b;            /* whole-vehicle CG to front / rear axle, m    */
    double a_s, b_s;        /* sprung CG to front / rear axle, m           */
    double h_s;             /* sprung CG height, m                         */
    double weight;          /* N                                           */
    double fz_static[2];    /* static load per tire, front / rear, N      */
    double roll_stiffness[2]; /* springs + bar, tires in series, N.m/rad  */
    double roll_stiffness_total; /* N.m/rad                               */
    double roll_arm;        /* sprung CG above the roll axis, m            */
    /* Lateral load transfer per tire per m/s2 of lateral acceleration,
     * front / rear, N/(m/s2): elastic (roll) + geometric (roll centre)
     * + unsprung parts (RCVD ch. 18). */
    double load_transfer[2];
};

/* The parameter table for a given user (static storage, same order for
 * every user; only the flags differ). */
const struct param_table *vehicle_param_table(enum vehicle_user user);

/* The same tables' parameter arrays, for a plugin's static descriptor
 * (n_params, params must be constant expressions there). */
#define VEHICLE_N_PARAMS 65
extern const struct mmd_param vehicle_params_3dof[VEHICLE_N_PARAMS];
extern const struct mmd_param vehicle_params_14dof[VEHICLE_N_PARAMS];

/* Check the parameters together and fill `d`.  Returns 0, or -1 with a
 * message (e.g. CG outside the wheelbase, roll moment beyond the roll
 * stiffness). */
int vehicle_derive(const struct vehicle_params *p, struct vehicle_derived *d,
                   char *err, size_t errlen);

#endif
