/*
 * maneuver_out.h -- the files of `mmd maneuver`, each written atomically:
 *
 *   trajectory.csv  one row per sample (units in the column names; angles
 *                   in deg): t_s, x_m, y_m, heading_deg, vx_m_s, beta_deg,
 *                   r_deg_s, delta_deg, handwheel_deg, ay_g, cn,
 *                   fy_front_N, fy_rear_N, speed_m_s, drive_torque_N_m,
 *                   margin_side (pos|neg), stability_margin_deg,
 *                   stability_status, control_margin_deg, control_status
 *                   (ssab.h; "nan" where a margin has no value)
 *   maneuver.json   what ran and how it went: type, target speed, largest
 *                   speed deviation (%), the course, every gate (position,
 *                   cones, passed, least clearance), the driver's or the
 *                   open-loop input's settings, the final state
 *   ssab.json       the MMD the margins came from and each margin's
 *                   minimum (value, when, where, at which beta, delta, AY)
 *                   with the samples counted by status
 */
#ifndef MMD_MANEUVER_OUT_H
#define MMD_MANEUVER_OUT_H

#include <stddef.h>

#include "core/diagram.h"
#include "maneuver/maneuver.h"
#include "analysis/ssab.h"

int mmd_maneuver_write_csv(const struct mmd_trajectory *tr,
                           const struct mmd_margins *m, const char *path,
                           char *err, size_t errlen);

/* res: the course check (c->course.n_gates entries), NULL for open-loop
 * manoeuvres; fp the footprint it used. */
int mmd_maneuver_write_json(const struct mmd_maneuver_config *c,
                            const struct mmd_instance *mi,
                            const struct mmd_trajectory *tr,
                            const struct mmd_gate_result *res,
                            const struct mmd_footprint *fp, const char *path,
                            char *err, size_t errlen);

/* source: "built" or the --mmd folder; forced: --force overrode a
 * mismatch. */
int mmd_ssab_write_json(const struct mmd_diagram *d, const char *source,
                        int forced, const struct mmd_trajectory *tr,
                        const struct mmd_margins *m,
                        const struct mmd_ssab_summary *s, const char *path,
                        char *err, size_t errlen);

#endif
