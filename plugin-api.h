/*
 * plugin-api.h -- the mmd vehicle-model ABI, version 1.
 *
 * A vehicle model is a shared object that exports one function,
 *
 *     const struct mmd_model *mmd_model_get(uint32_t index);
 *
 * returning a static descriptor for model number `index`, or NULL past the
 * last one (one .so may hold several models).  Everything else reaches the
 * host through the descriptor.  This header is the whole contract: a vendor
 * can implement a model from it alone (`mmd plugin new NAME` writes a
 * complete, building example; `mmd plugin check MODEL` tests a model
 * against every rule below that a program can test).
 *
 * Build a plugin with -fPIC -fvisibility=hidden and mark the entry point
 * MMD_EXPORT, so it is the only exported symbol:
 *
 *     cc -std=c11 -O2 -fPIC -fvisibility=hidden -shared \
 *        $(pkg-config --cflags mmd-plugin) my.c -o my.so -lm
 *
 * C++: include this header as is (it wraps itself in extern "C"), define
 * mmd_model_get inside extern "C" { } too, and build with
 * -fvisibility=hidden -fvisibility-inlines-hidden, so no inline function or
 * template instance of the C++ library is exported (they would be shared
 * with, and could be taken from, another plugin in the same process).  No
 * exception may leave any function below: catch everything and return < 0.
 * Fill the descriptor in the order of the struct (C++20 designated
 * initializers must follow it).
 *
 * Conventions
 * -----------
 * Units are SI throughout (m, s, kg, N, rad); unit strings are plain ASCII
 * ("m/s", "rad", "N.m", "kg.m2").  Axes follow ISO 8855: x forward, y left,
 * z up; steer, sideslip, yaw rate and lateral acceleration are positive to
 * the left.  Names of states, parameters and outputs match [a-z_][a-z0-9_.]*
 * and are unique within their list.
 *
 * Slip angles (ISO 8855): a tire's slip angle is the angle from its wheel
 * plane to the velocity of its contact centre, positive to the left
 * (counter-clockwise seen from above):
 *     alpha_front = atan((vy + a r) / vx) - delta,
 *     alpha_rear  = atan((vy - b r) / vx),
 * with a, b the distances from the CG to the axles.  A positive slip angle
 * gives a negative (rightward) lateral force: Fy = -C alpha near zero.  In
 * a left turn (delta > 0) both axles run at alpha < 0 and push left.
 *
 * Reserved names
 * --------------
 * The loader refuses a descriptor that uses a name the host keeps:
 *   - an extra output named as a standard output (vx, vy, r, ax, ay,
 *     mz_tire, fy_front, fy_rear, roll) or as a column the host writes into
 *     mmd.csv (delta, handwheel, beta, ay, cn, converged, mz_ext,
 *     drive_torque, sim_time, rhs_evals, status), or whose CSV column
 *     collides with one of those after the unit is appended (the column is
 *     name + "_" + unit with '/' and '.' made '_', "rad" shown as "deg" and
 *     "rad/s" as "deg_s": "beta" in rad would be "beta_deg"); or two extra
 *     outputs that end up in the same column;
 *   - a parameter in one of the host's INI sections: scenario., grid.,
 *     controller., maneuver., driver., course.  (Scenario files give those
 *     sections to the host; such a parameter could never be set.)
 *
 * Return codes
 * ------------
 * Every int-returning function below returns 0 on success.  derivatives(),
 * outputs() and velocities() follow SUNDIALS CVODE's right-hand-side
 * convention, so a model's code can be handed to the integrator unchanged:
 *     0   success;
 *    >0   recoverable failure (e.g. a slip out of the tire model's range):
 *         the integrator discards the step and retries with a step a
 *         quarter of the size (the steady method's Newton solver shortens
 *         its step instead).  Each > 0 costs one rejected step, i.e. a
 *         few right-hand sides and often a new Jacobian (n_states + 1
 *         more calls); after 10 in one step CVODE gives up and the point
 *         is recorded as not converged;
 *    <0   unrecoverable failure: the host abandons the operating point at
 *         once (recorded with status model_error; what the model logged
 *         is printed) and goes on with the next one.  A run whose
 *         model fails this way on too many points exits with code 4.
 * The other functions treat any non-zero return as failure; the message
 * they write into err is shown to the user (set_param()'s after the file
 * and line of the setting that caused it).
 *
 * Lifecycle and threads
 * ---------------------
 * Every member below is tagged with the threads it may be called on:
 *   [any-thread]   at any time, from any thread, concurrently;
 *   [main-thread]  on the thread that loaded the plugin, never while a
 *                  worker is using that instance;
 *   [worker]       on the one worker thread that owns the instance at that
 *                  time (the main thread, when the host runs without
 *                  workers).
 * What the host does, in order:
 *   1. dlopen()s the file and calls mmd_model_get(0), (1), ... until it
 *      returns NULL [any-thread]; reads the descriptor, which must stay valid and
 *      unchanged until dlclose().
 *   2. create() (or create2(), when the descriptor has it) one instance
 *      per worker thread it will run (one when it runs without workers;
 *      `mmd plugin check` makes a few more), then
 *      set_param() for each setting, setup(), get_param() of every
 *      parameter (recorded in run.json) and get_constants(), all on the
 *      main thread.  set_param() and setup() may be repeated later on the
 *      main thread while no worker holds the instance.
 *   3. Hands each instance to one worker thread, which alone calls its
 *      initial_state(), velocities(), derivatives() and outputs() until it
 *      is done.  Distinct instances run on different threads at the same
 *      time; one instance is never called concurrently, but may be called
 *      from a different thread in a later run.
 *   4. destroy() every instance it created, always, on the main thread,
 *      after its workers have finished (also when setup() or a point
 *      failed), then dlclose().
 * A plugin therefore keeps all mutable state in its instance: no writable
 * globals or function-local statics, no caches shared between instances.
 * derivatives(), outputs() and velocities() are pure: the same arguments
 * on the same parameters give bit-identical results, whatever was called
 * before and on whichever instance.
 *
 * Conduct
 * -------
 * A plugin never prints, never calls exit() or abort(), and lets no C++
 * exception cross this interface.  It reports through the host's log
 * callback and its return codes.
 *
 * Versioning
 * ----------
 * The descriptor starts with the ABI major and minor version and its own
 * size.  A host refuses a model of another major version.  Minor versions
 * only append fields to the end of struct mmd_model (and struct mmd_host);
 * a reader reads a field only if struct_size covers it (MMD_STRUCT_HAS),
 * so older plugins keep loading in newer hosts, and newer plugins can tell
 * what an older host gives them.
 */
#ifndef MMD_PLUGIN_API_H
#define MMD_PLUGIN_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MMD_ABI_VERSION_MAJOR 1
#define MMD_ABI_VERSION_MINOR 3

#if defined(_WIN32)
#define MMD_EXPORT __declspec(dllexport)
#else
#define MMD_EXPORT __attribute__((visibility("default")))
#endif

/* Standard gravity, m/s2.  The host divides by it for AY (g) and CN = N/(m g l);
 * models should weigh the vehicle with the same value. */
#define MMD_GRAVITY 9.80665

/* Unit conversions, for the edges where degrees and km/h meet SI (host and
 * models use the same names, one meaning each): a value in unit B times
 * MMD_A_PER_B is the value in unit A. */
#define MMD_PI 3.14159265358979323846
#define MMD_RAD_PER_DEG (MMD_PI / 180.0)
#define MMD_DEG_PER_RAD (180.0 / MMD_PI)
#define MMD_MPS_PER_KPH (1.0 / 3.6)
#define MMD_KPH_PER_MPS 3.6

/* Whether a struct that starts with a struct_size member (struct
 * mmd_model, struct mmd_host) is large enough to hold `field`: a field
 * added by a later minor version is read only when this holds, e.g.
 *     if (MMD_STRUCT_HAS(m, struct mmd_model, velocities) && m->velocities)
 */
#define MMD_STRUCT_HAS(p, type, field)                                    \
    ((size_t)(p)->struct_size >=                                           \
     offsetof(type, field) + sizeof(((const type *)0)->field))

/* The size of the buffer the host passes to get_param(): values must fit
 * in it, terminator included. */
#define MMD_PARAM_VALUE_MAX 4096

/* The entry point's name and type, for hosts that dlsym() it. */
#define MMD_ENTRY_SYMBOL "mmd_model_get"
struct mmd_model;
typedef const struct mmd_model *(*mmd_model_get_fn)(uint32_t index);

/* ---------------------------------------------------------------------
 * Standard inputs: the host drives these, every model accepts them.
 * u[] passed to derivatives()/outputs() has exactly MMD_NUM_INPUTS entries.
 * ------------------------------------------------------------------- */
enum mmd_input {
    MMD_IN_STEER = 0,    /* front road-wheel steer angle, rad (left +)     */
    MMD_IN_MZ_EXT = 1,   /* external yaw moment about the CG, N.m: the
                            tether of the moment method (left/nose-left +) */
    MMD_IN_DRIVE = 2,    /* drive torque at the driven wheels, N.m, summed
                            over them (>0 accelerates)                     */
    MMD_NUM_INPUTS = 3
};

/* ---------------------------------------------------------------------
 * Standard outputs: every model computes these, in this order, at the start
 * of y[]; the model's extra outputs (descriptor `extra_outputs`) follow them.
 *
 * MMD_OUT_VX, MMD_OUT_VY and MMD_OUT_R are functions of the state x alone
 * (not of u): the host reads them to compute its control inputs before it
 * asks for the derivatives.
 *
 * MMD_OUT_AX and MMD_OUT_AY are the acceleration of the whole vehicle's
 * centre of gravity in body axes, centripetal part included (in a steady
 * turn ay = vx * r).  They must not depend on u[MMD_IN_MZ_EXT] directly: a
 * pure moment does not accelerate the centre of gravity.  The host relies
 * on this to close its sideslip loop without an algebraic loop, and AY is
 * the abscissa of the diagram.
 *
 * MMD_OUT_FY_FRONT and MMD_OUT_FY_REAR define the diagram's saturation
 * boundaries: the front boundary is where FY_FRONT reaches its extreme
 * value along each beta-line (as steer grows), the rear boundary where
 * FY_REAR reaches its extreme along each delta-line (as sideslip grows),
 * on each side; the SSAB margins of `mmd maneuver` are distances to them.
 * A tire law whose force never peaks (linear, or saturating without a
 * maximum) gives no boundary ("not reached") and no margins: to get them,
 * the axle force must have a maximum inside the grid.
 * ------------------------------------------------------------------- */
enum mmd_output {
    MMD_OUT_VX = 0,       /* longitudinal velocity of the CG, m/s          */
    MMD_OUT_VY = 1,       /* lateral velocity of the CG, m/s               */
    MMD_OUT_R = 2,        /* yaw rate, rad/s                               */
    MMD_OUT_AX = 3,       /* longitudinal acceleration of the CG, m/s2     */
    MMD_OUT_AY = 4,       /* lateral acceleration of the CG, m/s2          */
    MMD_OUT_MZ_TIRE = 5,  /* yaw moment the tires (and aero) put about the
                             CG, N.m: everything but u[MMD_IN_MZ_EXT]      */
    MMD_OUT_FY_FRONT = 6, /* front axle lateral force, tire axes, N        */
    MMD_OUT_FY_REAR = 7,  /* rear axle lateral force, tire axes, N         */
    MMD_OUT_ROLL = 8,     /* sprung-mass roll angle, rad (right side down +) */
    MMD_NUM_STD_OUTPUTS = 9
};

/* Log levels for struct mmd_host.log. */
enum mmd_log_level {
    MMD_LOG_ERROR = 0,
    MMD_LOG_WARNING = 1,
    MMD_LOG_INFO = 2,
    MMD_LOG_DEBUG = 3
};

/* What the host gives an instance.  The plugin may keep the pointer for the
 * instance's lifetime.  The host may pass NULL (tests do): check before
 * use. */
struct mmd_host {
    uint32_t abi_major;
    uint32_t struct_size;   /* sizeof(struct mmd_host) as the host built it */
    void *host_data;        /* opaque, passed back to log()                 */
    /* [any-thread] One line, no newline needed; the host prefixes the
     * model's name.  Callable from the instance's functions only. */
    void (*log)(void *host_data, int level, const char *message);
};

/* A state or an extra output. */
struct mmd_var {
    const char *name;
    const char *unit;
    const char *description;
    /* Typical magnitude in a manoeuvre, > 0.  The host derives absolute
     * integration tolerances and convergence scales from it. */
    double nominal;
};

/* Kinds of parameter value.  All values cross the ABI as strings; the kind
 * tells the host how to present and pre-process them. */
enum mmd_param_kind {
    MMD_PARAM_REAL = 0,   /* decimal number, checked against [min, max]      */
    MMD_PARAM_CHOICE = 1, /* one of the '|'-separated words in `choices`     */
    MMD_PARAM_PATH = 2    /* file name; the host makes a relative path
                             absolute against the file that gave it          */
};

/* Parameter flags. */
#define MMD_PARAM_UNUSED 1u /* accepted so one vehicle file can serve several
                               models, but has no effect in this one: the
                               host refuses it from the command line or a
                               scenario (a vehicle file may carry it)     */

struct mmd_param {
    const char *name;          /* "section.key", e.g. "vehicle.wheelbase"    */
    const char *unit;          /* SI unit, "" if dimensionless or not a number */
    const char *default_value; /* as a string, valid for set_param()         */
    double min, max;           /* inclusive valid range (MMD_PARAM_REAL)     */
    const char *choices;       /* "linear|pacejka89|mf" (MMD_PARAM_CHOICE)   */
    int kind;                  /* enum mmd_param_kind                         */
    unsigned flags;            /* MMD_PARAM_* flags                           */
    const char *doc;           /* one line: meaning and source of the default */
};

/* The operating point an initial state is asked for. */
struct mmd_op {
    double speed;     /* magnitude of the CG velocity, m/s (> 0)  */
    double beta;      /* sideslip at the CG, rad                  */
    double steer;     /* front road-wheel steer angle, rad        */
    double yaw_rate;  /* a guess, rad/s, or 0 when the host has none
                         (it has none for grid points: the model's own
                         estimate from steer and sideslip is better) */
};

/* Constants the host needs from an instance with its parameters set. */
struct mmd_constants {
    double mass;           /* total vehicle mass, kg                     */
    double wheelbase;      /* m                                          */
    double cg_to_front;    /* CG to front axle, m                        */
    double yaw_inertia;    /* total yaw inertia about the CG, kg.m2      */
    double steering_ratio; /* steering-wheel angle / road-wheel angle    */
    double wheel_radius;   /* effective rolling radius: drive torque per
                              unit of longitudinal tire force, m         */
    double track;          /* mean track width, m                        */
    double width;          /* overall vehicle width (course cones), m    */
};

/* The descriptor.  All pointers refer to static, immutable data.  The
 * fields are read [any-thread]; the functions are tagged one by one. */
struct mmd_model {
    uint32_t abi_major;    /* MMD_ABI_VERSION_MAJOR                       */
    uint32_t abi_minor;    /* MMD_ABI_VERSION_MINOR                       */
    uint32_t struct_size;  /* sizeof(struct mmd_model)                    */

    const char *id;          /* reverse-DNS, e.g. "org.mmd.bicycle3dof"   */
    const char *name;        /* short name, a valid file stem; `--model
                                NAME` finds it by this name too           */
    const char *version;     /* the model's own version                   */
    const char *description; /* one paragraph                             */

    uint32_t n_states;              /* > 0                                */
    const struct mmd_var *states;   /* dynamics only: velocities and the
                                       positions that are stationary in a
                                       steady turn; never global position or
                                       heading (the host adds those)      */
    uint32_t n_params;
    const struct mmd_param *params;
    uint32_t n_extra_outputs;       /* outputs after the standard ones    */
    const struct mmd_var *extra_outputs;

    /* [main-thread] Make an instance with every parameter at its default.
     * On failure return NULL and write a message into err (errlen bytes,
     * errlen > 0).  May be NULL in an ABI 1.2 descriptor that fills
     * create2 (below) instead; one of the two must be there. */
    void *(*create)(const struct mmd_host *host, char *err, size_t errlen);
    /* [main-thread] Free everything the instance holds.  Called exactly
     * once for every instance create() (or create2()) returned, whatever
     * failed since. */
    void (*destroy)(void *instance);

    /* [main-thread] Set a parameter by name from its string value.
     * Returns 0, or < 0 for an unknown name, a malformed value or one
     * outside its range, with the reason in err; a refused value leaves
     * the parameter as it was.  Values take effect at the next setup(). */
    int (*set_param)(void *instance, const char *name, const char *value,
                     char *err, size_t errlen);
    /* [main-thread] The current value into buf (buflen bytes, at least
     * MMD_PARAM_VALUE_MAX from the host), as a string that set_param()
     * would accept and that reads back exactly: the same double for a
     * REAL (print with "%.17g"), the same word or path otherwise.
     * Returns 0; < 0 for an unknown name, or if the value and its
     * terminator do not fit in buflen (never truncate).  Every declared
     * parameter must read back: the host records them all in run.json and
     * refuses an instance where one fails or a number it set reads back
     * as another double. */
    int (*get_param)(void *instance, const char *name, char *buf,
                     size_t buflen);

    /* [main-thread] Validate the parameters together, load files, derive
     * quantities.  Called after the last set_param() and before anything
     * below; may be called again after further set_param() calls.
     * Returns 0, or non-zero with the reason in err. */
    int (*setup)(void *instance, char *err, size_t errlen);

    /* [main-thread] The constants for the parameters as set up.  Returns
     * 0 after filling every field (finite; all > 0 but cg_to_front, which
     * lies in [0, wheelbase]); non-zero if it cannot, and the host gives
     * up with exit code 3. */
    int (*get_constants)(void *instance, struct mmd_constants *c);

    /* [worker] A state close to steady state at the operating point (x0
     * has n_states entries): the host converges it from there, so the
     * closer, the cheaper (a velocity-only guess from speed and beta
     * works; `mmd plugin check` warns when it is far).  Returns 0 with
     * every entry finite; non-zero if there is no state for this point,
     * which is then recorded as not converged (status model_error). */
    int (*initial_state)(void *instance, const struct mmd_op *op, double *x0);

    /* [worker] dx/dt = f(t, x, u) and y = g(t, x, u): pure functions of
     * their arguments and the parameters (no hidden integration state).
     * u has MMD_NUM_INPUTS entries, xdot n_states and y exactly
     * MMD_NUM_STD_OUTPUTS + n_extra_outputs (write each one, no more).
     * Returns 0, > 0 or < 0 as described under "Return codes". */
    int (*derivatives)(void *instance, double t, const double *x,
                       const double *u, double *xdot);
    int (*outputs)(void *instance, double t, const double *x,
                   const double *u, double *y);

    /* ---- Added in ABI 1.1 (a host reads it only if struct_size covers
     * it; 1.0 plugins keep loading) ---- */

    /* [worker] Optional, may be NULL: the state-only standard outputs into
     * v[0] = vx, v[1] = vy, v[2] = r, equal to what outputs() gives, but
     * cheaply.  The host needs only these in every right-hand side to form
     * its control inputs; without this function it calls outputs().
     * Returns as derivatives(). */
    int (*velocities)(void *instance, const double *x, double *v);

    /* ---- Added in ABI 1.2 ---- */

    /* [main-thread] Optional, may be NULL: create() with the descriptor
     * it is called through, `self` (the pointer mmd_model_get returned),
     * so one function can serve descriptors made at run time, each
     * recovering its own data from `self`.  When it is present the host
     * calls it instead of create(); a plugin that fills both makes them
     * do the same.  Returns as create(). */
    void *(*create2)(const struct mmd_model *self, const struct mmd_host *host,
                     char *err, size_t errlen);

    /* ---- Added in ABI 1.3 ---- */

    /* [main-thread] Optional, may be NULL: whether parameter `name` has
     * no effect under the values the last successful setup() accepted,
     * where MMD_PARAM_UNUSED (which says "never") cannot tell: a linear
     * tire's cornering stiffness while the tire model is mf, say.
     * Returns 1 when it has none, with one sentence in why (whylen bytes)
     * naming what would have an effect ("the MF tire takes its cornering
     * stiffness from the .tir file; scale it with
     * tire.front.scale.lky"); 0 when it has an effect or the model cannot
     * tell; < 0 for an unknown name.  The host asks after setup() about
     * each parameter the command line or a scenario set, and refuses the
     * run when one has no effect; values from a vehicle file, which
     * several models share, are not asked about. */
    int (*param_inert)(void *instance, const char *name, char *why,
                       size_t whylen);
    /* A model that brings its own solver (a co-simulation FMU) fills
     * step(); the host then never integrates it: the dynamic method sets
     * the inputs, steps the model by the communication step and runs its
     * loops on the outputs sampled there.  Such a model has no
     * derivatives() the host could use (they may return < 0), so the
     * steady method and everything built on it refuse it.  A model without
     * step() leaves these members zero/NULL. */
    double step_size;     /* the communication step the model proposes, s;
                             0: none (the host takes 1 ms)                  */
    uint32_t step_flags;  /* MMD_STEP_* below                               */
    /* [worker] Restart the model's own simulation at time t from the
     * state x (n_states entries, as initial_state() or step() gave them),
     * as closely as the model can set its state; with kept != 0 (only
     * when MMD_STEP_CAN_KEEP), from the state the last step_keep() kept,
     * which it then writes into x.  y gets the outputs there (vx, vy and r
     * are what the host's loops read before the first step).  Returns as
     * derivatives(). */
    int (*step_start)(void *instance, double t, double *x, int kept,
                      double *y);
    /* [worker] Hold the inputs u and advance by h (> 0); then x gets the
     * state reached (n_states) and y the outputs there (as outputs()).
     * Returns as derivatives(): > 0 the step was refused (the host may
     * retry the point with a shorter step), < 0 the point is lost. */
    int (*step)(void *instance, double h, const double *u, double *x,
                double *y);
    /* [worker] Optional (MMD_STEP_CAN_KEEP): keep the current state, for a
     * later step_start(..., kept = 1).  Returns 0 or < 0. */
    int (*step_keep)(void *instance);
};

/* step_flags */
#define MMD_STEP_FIXED 1u     /* takes no step but step_size               */
#define MMD_STEP_CAN_KEEP 2u  /* step_keep() and step_start(kept) work     */
#define MMD_STEP_SETS_STATE 4u /* step_start() from x sets the whole state:
                                  a start from x is exact                  */

/* [any-thread] The one symbol a plugin exports. */
MMD_EXPORT const struct mmd_model *mmd_model_get(uint32_t index);

#ifdef __cplusplus
}
#endif

#endif /* MMD_PLUGIN_API_H */
