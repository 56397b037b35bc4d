/*
 * diagram.h -- a computed MMD in memory, and its files.
 *
 * The grid is road-wheel steer (delta) by sideslip (beta); point (i, j),
 * the j-th beta of the i-th delta-line, is pt[i * n_beta + j].  Values are
 * SI in memory (rad, m/s, N, N.m); degrees and g appear only in files.
 *
 * DIR/mmd.csv columns, in this order (units in the names; angles in deg):
 *   delta_deg,handwheel_deg,beta_deg,ay_g,cn,converged,
 *   <standard outputs: vx_m_s,vy_m_s,r_deg_s,ax_m_s2,ay_m_s2,mz_tire_N_m,
 *    fy_front_N,fy_rear_N,roll_deg>,
 *   mz_ext_N_m,drive_torque_N_m,sim_time_s,rhs_evals,status,
 *   <the model's extra outputs, same naming rule>
 * Naming rule: name + "_" + unit with '/' and '.' turned into '_', "rad"
 * shown as "deg" (value converted) and "rad/s" as "deg_s"; no suffix for
 * dimensionless values.  status is "ok" or a one-word reason
 * (point_status.h).
 *
 * A point that did not converge has its result cells (ay_g, cn, the
 * outputs, mz_ext_N_m, drive_torque_N_m) empty; the reader takes them as
 * NaN.
 *
 * DIR/run.json records what ran (see run_json.c and
 * docs/schema/run.schema.json): at least
 *   model.name, model.id, model.version, model.path, vehicle,
 *   parameters{name: number for a real parameter, else string},
 *   speed_m_s, speed_kph, method,
 *   constants{mass_kg, wheelbase_m, cg_to_front_m, yaw_inertia_kg_m2,
 *             steering_ratio, wheel_radius_m, track_m, width_m},
 *   grid{steer_deg{from,to,step}, beta_deg{from,to,step}, points},
 *   outputs[{name, column, unit, model_unit}] (every output, std first:
 *   unit as in the CSV, model_unit as the model declares it; a file
 *   without model_unit has the model's unit in unit),
 *   counts{converged, failed}, wall_time_s.
 */
#ifndef MMD_DIAGRAM_H
#define MMD_DIAGRAM_H

#include <stddef.h>

#include "plugin-api.h"
#include "core/point_status.h"

struct mmd_point {
    int converged;        /* 1 if every convergence test passed          */
    enum mmd_point_status status; /* MMD_POINT_OK or why not              */
    double ay_g;          /* lateral acceleration, g                     */
    double cn;            /* yaw-moment coefficient N/(W l), N = -mz_ext  */
    double mz_ext;        /* tether moment at the end, N.m               */
    double drive;         /* drive torque at the end, N.m                */
    double sim_time;      /* simulated seconds to converge               */
    long rhs_evals;       /* model derivative calls for this point       */
    long steps;           /* integrator steps, or Newton iterations      */
    double *y;            /* n_out outputs, SI (std first, then extras)  */
};

struct mmd_diagram {
    char model[128];      /* model name                                  */
    char vehicle[256];    /* vehicle label: file stem or "default"       */
    char method[16];      /* "dynamic" or "steady"                       */
    double speed;         /* m/s                                         */
    struct mmd_constants k;
    size_t n_steer, n_beta;
    double *steer;        /* rad, n_steer, increasing                    */
    double *beta;         /* rad, n_beta, increasing                     */
    size_t n_out;         /* MMD_NUM_STD_OUTPUTS + model extras          */
    char (*out_name)[64]; /* output names, as the model declares them    */
    char (*out_unit)[16]; /* SI units, as the model declares them        */
    struct mmd_point *pt; /* n_steer * n_beta                            */
    /* Optional (NULL unless mmd_diagram_alloc_states was called): each
     * converged point's model states, nx a point, as the sweep left them;
     * the dedicated solves start from them.  Not written to mmd.csv.   */
    size_t nx;
    double *x;
};

static inline struct mmd_point *mmd_diagram_at(const struct mmd_diagram *d,
                                               size_t i_steer, size_t i_beta)
{
    return &d->pt[i_steer * d->n_beta + i_beta];
}

/* Allocate the grid arrays and points (values zeroed, status
 * MMD_POINT_NONE).
 * Returns 0 or -1 (out of memory). */
int mmd_diagram_alloc(struct mmd_diagram *d, size_t n_steer, size_t n_beta,
                      size_t n_out);
void mmd_diagram_free(struct mmd_diagram *d);

/* Keep the model states (nx a point) of every point the sweep converges.
 * Returns 0 or -1 (out of memory). */
int mmd_diagram_alloc_states(struct mmd_diagram *d, size_t nx);

/* Index of an output by name, or -1. */
int mmd_diagram_output(const struct mmd_diagram *d, const char *name);

/* Write DIR/mmd.csv atomically.  Returns 0 or -1 with a message. */
int mmd_diagram_write_csv(const struct mmd_diagram *d, const char *path,
                          char *err, size_t errlen);

/* Read DIR/mmd.csv and DIR/run.json back (for mmd plot, mmd compare,
 * mmd maneuver --mmd).  Returns 0 or -1 with "file:line: reason". */
int mmd_diagram_read(struct mmd_diagram *d, const char *dir, char *err,
                     size_t errlen);
/* The same from the folder open at dirfd (named dir in messages), for a
 * reader that takes more files of that folder through the same handle. */
int mmd_diagram_readat(struct mmd_diagram *d, int dirfd, const char *dir,
                       char *err, size_t errlen);

/* 1 if the analysis and the pictures use the point: converged, with
 * finite AY and CN. */
int mmd_point_usable(const struct mmd_point *p);

#endif
