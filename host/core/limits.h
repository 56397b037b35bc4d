/*
 * limits.h -- the host's defaults and limits, each named once: what a run
 * gets when nothing says otherwise, and the caps the host keeps to.
 * Messages that tell a limit print the constant.
 */
#ifndef MMD_LIMITS_H
#define MMD_LIMITS_H

/* The model a run loads when neither --model nor scenario.model names
 * one, and the name of such a run (its folder out/<name>). */
#define MMD_DEFAULT_MODEL "bicycle3dof"
#define MMD_DEFAULT_RUN_NAME "bigcar-70kph"

/* The speed of a run without scenario.speed_kph or --speed, km/h. */
#define MMD_DEFAULT_SPEED_KPH 70.0

/* The slowest speed of a run, as the radius of a 1 g turn in wheelbases:
 * a run below sqrt(MMD_MIN_SPEED_RADIUS_WHEELBASES * wheelbase * g) is
 * refused.  At that speed a 1 g turn has a radius of one wheelbase, its
 * kinematic (Ackermann) steer is 45 deg (the default cap on road-wheel
 * steer, MMD_DEFAULT_MAX_ANGLE_DEG) and the yaw rate's share of the
 * slip angles, wheelbase * AY / V^2, is one radian per g: below it a
 * diagram's steer range cannot reach the tires' limit, its AY shrinks as
 * V^2 and its stability index grows as 1/V^2 without saying anything of
 * the car (about 18 km/h for the Big Car's 2.7 m). */
#define MMD_MIN_SPEED_RADIUS_WHEELBASES 1.0

/* The default grid (the paper's Big Car): the steering wheel over
 * -MAX..MAX deg in STEP deg, the sideslip over -MAX..MAX deg in STEP deg.
 * `plugin check` samples the same extents. */
#define MMD_DEFAULT_HANDWHEEL_MAX_DEG 320.0
#define MMD_DEFAULT_HANDWHEEL_STEP_DEG 16.0
#define MMD_DEFAULT_BETA_MAX_DEG 9.0
#define MMD_DEFAULT_BETA_STEP_DEG 0.1

/* The caps on the grid: its size in points (memory: the points are kept
 * until the tables are written) and the plausibility of its angles, deg.
 * Beyond 45 deg of sideslip or road-wheel steer no car is in a steady
 * turn a tire model was fitted for (passenger-car steering locks are
 * 35..40 deg; sideslip in a drift rarely passes 40); at 90 deg the car
 * moves sideways, and the models' slip angles fold over, so the cap
 * itself can be raised to HARD_MAX at most. */
#define MMD_DEFAULT_MAX_POINTS 1e7
#define MMD_DEFAULT_MAX_ANGLE_DEG 45.0
#define MMD_HARD_MAX_ANGLE_DEG 89.0

/* The fraction of a grid's points (0..1) that must converge for a run to
 * succeed, without --min-converged or a study's min_converged. */
#define MMD_DEFAULT_MIN_CONVERGED 0.9

/* Workers (-j): without -j one per online processor, up to
 * MMD_JOBS_DEFAULT_MAX for a run; -j takes 1..MMD_JOBS_MAX, and the
 * sweep's per-thread arrays are MMD_JOBS_MAX long. */
#define MMD_JOBS_DEFAULT_MAX 64
#define MMD_JOBS_MAX 256

/* Default --point-timeout, s: a worker is killed when none of its model
 * calls returned for this long.  A single call of the shipped models
 * takes milliseconds; ten seconds leave orders of magnitude for slow
 * machines and sanitizer builds. */
#define MMD_POINT_TIMEOUT_DEFAULT 10.0

/* The sweep's point timeout adapts to the model: this many times the
 * slowest point finished so far (its whole solve, every call in it), at
 * least MMD_POINT_TIMEOUT_MIN s, at most --point-timeout; --point-timeout
 * itself until a first point has finished.  A hang then costs a fraction
 * of a second, not ten. */
#define MMD_POINT_TIMEOUT_FACTOR 50.0
#define MMD_POINT_TIMEOUT_MIN 0.2

/* A study's varied keys, and its sensitivity keys, at most. */
#define MMD_STUDY_MAX_KEYS 16

/* The values a study key lists one by one (not FROM:TO:STEP) that are
 * read, at most; the rest of the list is not. */
#define MMD_STUDY_MAX_LISTED_VALUES 256

/* The largest model file (shared object or FMU) whose SHA-256 run.json
 * records; it is read in pieces, so the cap is only against a file
 * without end. */
#define MMD_MODEL_FILE_MAX_BYTES (1ull << 32)

/* The communication step of a model that steps itself (a co-simulation
 * FMU) without --comm-step and without a step of its own (an FMU's
 * DefaultExperiment stepSize), s; and the range --comm-step accepts. */
#define MMD_COMM_STEP_DEFAULT 1e-3
#define MMD_COMM_STEP_MIN 1e-6
#define MMD_COMM_STEP_MAX 0.1

#endif
