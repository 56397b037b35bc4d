/*
 * maneuver.h -- closed-loop and open-loop manoeuvres of a model plugin at
 * constant speed: the ISO 3888-1 double lane change driven by the preview
 * driver (driver.h, course.h), and open-loop step steer and sine steer for
 * model checks.  The same instance, with the same parameters, that an MMD
 * is computed from (SAE 2005-01-0417: one model for diagram and
 * manoeuvre).
 *
 * The integrated vector is the model's states followed by the host's
 * (integrator.h):  psi (heading), X, Y (CG in the course's axes, ISO 8855:
 * X along the course, Y to its left), z_v (speed-loop integral) and, with
 * the driver, delta (road-wheel steer behind the driver's lag).  Only the
 * state-only outputs vx, vy, r enter the law.
 *
 * Time.  The run starts at t = -settle with the car driving straight at
 * the target speed from the model's own initial state; that settling run
 * lets speed loop and model transients die out and is not recorded.
 * Samples are taken every `sample` seconds from t = 0 to `duration`; an
 * open-loop input starts at `start` >= 0; the lane change puts the CG
 * run_in metres before the first gate at t = 0 and ends run_out metres
 * after the course (or at `duration`).
 */
#ifndef MMD_MANEUVER_H
#define MMD_MANEUVER_H

#include <stddef.h>

#include "maneuver/course.h"
#include "maneuver/driver.h"
#include "model/model.h"

struct mmd_settings;

enum mmd_maneuver_type {
    MMD_MAN_LANE_CHANGE = 0, /* ISO 3888-1 with the preview driver */
    MMD_MAN_STEP_STEER = 1,  /* handwheel ramped to a constant      */
    MMD_MAN_SINE_STEER = 2   /* handwheel sine, whole periods       */
};

struct mmd_maneuver_config {
    int type;               /* enum mmd_maneuver_type                    */
    double speed;           /* target, m/s                               */
    double duration;        /* recorded time, s                          */
    double sample;          /* output interval, s                        */
    double settle;          /* unrecorded straight run before t = 0, s   */
    double rtol;            /* integrator relative tolerance             */
    double comm_step;       /* a model that steps itself: its step, s
                               (0: its own, mmd_stepping_comm_step)      */
    /* open loop */
    double handwheel;       /* amplitude, rad (steering wheel)           */
    double start;           /* s                                         */
    double ramp;            /* step: time from 0 to the amplitude, s     */
    double frequency;       /* sine: Hz                                  */
    double cycles;          /* sine: periods                             */
    /* lane change */
    struct mmd_driver_config driver;
    struct mmd_course course;
    double run_in, run_out; /* m                                         */
};

/* Defaults for a type at a speed (m/s) for a car of width `width` (m):
 * what a scenario without keys gets.  Returns 0 or -1 with a message. */
int mmd_maneuver_default(struct mmd_maneuver_config *c, int type,
                         double speed, double width, char *err,
                         size_t errlen);

/* The [maneuver], [driver] and [course] keys of `settings` (marked used)
 * over the defaults for a vehicle `width` m wide at `speed` m/s, each
 * checked with its file:line.  Returns 0 or -1 with a message. */
int mmd_maneuver_configure(const struct mmd_settings *settings, double width,
                           double speed, double rtol,
                           struct mmd_maneuver_config *c, char *err,
                           size_t errlen);

/* Every [maneuver], [driver] and [course] key mmd_maneuver_configure()
 * reads, each with what it means in a comment beside it; NULL-terminated.
 * A key of those sections that is not here is an error (run.h). */
extern const char *const mmd_maneuver_keys[];

/* "lane_change" / "step_steer" / "sine_steer"; -1 if none. */
int mmd_maneuver_type_parse(const char *name);
const char *mmd_maneuver_type_name(int type);

/* Steering-wheel angle (rad) of an open-loop input at time t. */
double mmd_maneuver_handwheel(const struct mmd_maneuver_config *c, double t);

struct mmd_sample {
    double t;               /* s                                          */
    double x, y, psi;       /* CG position (m), heading (rad)             */
    double vx, vy, r;       /* m/s, m/s, rad/s                            */
    double beta, speed;     /* atan2(vy, vx) (rad), |v| (m/s)             */
    double delta;           /* road-wheel steer, rad                      */
    double handwheel;       /* delta times the steering ratio, rad        */
    double ay;              /* m/s2                                       */
    double cn;              /* tires' yaw moment / (W l)                  */
    double fy_front, fy_rear;   /* N                                      */
    double drive;           /* N.m                                        */
};

struct mmd_trajectory {
    size_t n, cap;
    struct mmd_sample *s;
    char failure[64];       /* "" or why the run stopped early           */
    int fixed;              /* s is the caller's (cap samples, e.g. shared
                               with a parent process): never reallocated
                               or freed                                   */
};

/* Most samples a manoeuvre records. */
size_t mmd_maneuver_max_samples(const struct mmd_maneuver_config *c);

/* Run the manoeuvre on the instance.  Returns 0 when it ran to the end;
 * 1 when the model or integrator failed on the way (tr->failure says why;
 * the samples up to then are kept); -1 with a message when it could not
 * start (out of memory, the model's initial state failed). */
int mmd_maneuver_run(struct mmd_instance *mi,
                     const struct mmd_maneuver_config *c,
                     struct mmd_trajectory *tr, char *err, size_t errlen);
void mmd_trajectory_free(struct mmd_trajectory *tr);

/* mmd_maneuver_run in a worker process (isolate.h): a model that crashes,
 * exits or hangs (no call returned for `timeout` s) stops the manoeuvre
 * there, as a model failure does (returns 1, tr->failure says what and
 * in which call, the samples up to then are kept). */
int mmd_maneuver_run_isolated(int isolate, double timeout,
                              struct mmd_instance *mi,
                              const struct mmd_maneuver_config *c,
                              struct mmd_trajectory *tr, char *err,
                              size_t errlen);

/* Largest |speed - target| / target over the samples, %. */
double mmd_trajectory_speed_deviation(const struct mmd_trajectory *tr,
                                      double target);

/* The course check over a trajectory: poses interpolated between samples
 * (`substeps` per interval) so that no corner crossing of a gate is
 * missed by more than a few mm.  res has c->n_gates entries. */
void mmd_trajectory_check_course(const struct mmd_trajectory *tr,
                                 const struct mmd_course *c,
                                 const struct mmd_footprint *fp,
                                 int substeps, struct mmd_gate_result *res);

#endif
