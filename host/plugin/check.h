/*
 * check.h -- what the groups of checks of `mmd plugin check` share (not
 * an interface outside host/plugin/; plugin_check.h is): the sample of
 * the default grid, the context every check runs on, small helpers, and
 * one function per check.  plugin_check.c holds the table that runs them,
 * the check process and the report; check_*.c, the checks by group.
 */
#ifndef MMD_CHECK_H
#define MMD_CHECK_H

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/limits.h"
#include "core/reserved.h"
#include "core/scales.h"
#include "model/call.h"
#include "model/model.h"
#include "plugin/plugin_check.h"
#include "base/num.h"

/* The sample of the default grid: the paper's steering-wheel range
 * and sideslip extents of core/limits.h, 5 x 5, at the default speed. */
#define N_STEER 5
#define N_BETA 5
#define N_SAMPLE (N_STEER * N_BETA)
#define HANDWHEEL_MAX_DEG MMD_DEFAULT_HANDWHEEL_MAX_DEG
#define BETA_MAX_DEG MMD_DEFAULT_BETA_MAX_DEG
#define SPEED_KPH MMD_DEFAULT_SPEED_KPH

/* The tether moment probe: 0.1 W l, a CN of 0.1 (a fifth of a typical
 * diagram's range). */
#define MZ_PROBE_CN 0.1

struct check_sample {
    double steer, beta;   /* rad                                        */
    int init_rc;          /* initial_state()'s return                   */
    int steady;           /* the steady solve converged                 */
    double *x0;           /* initial state, nx                          */
    double *x;            /* the probe state: steady, else x0           */
    double u[MMD_NUM_INPUTS];
    double *y, *xdot;     /* reference outputs and derivatives          */
    int rc_y, rc_xdot;    /* their returns                              */
    int usable;           /* both 0: the point takes part in the probes */
};

struct check_ctx {
    const struct mmd_plugin *pl;
    const struct mmd_model *m;
    struct mmd_settings *settings;
    struct mmd_check_report *rep;
    int layout_ok, inst_ok, sample_ok;
    struct mmd_instance mi;
    size_t nx, ny;
    double speed, wl;     /* m/s; W l, N.m                              */
    int has_vel;          /* the model provides velocities()           */
    struct check_sample pt[N_SAMPLE];
    double *mem;
};

/* ---- Small helpers ---- */

static inline void say(struct mmd_check_result *r, int status,
                       const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static inline void say(struct mmd_check_result *r, int status,
                       const char *fmt, ...)
{
    va_list ap;

    r->status = status;
    va_start(ap, fmt);
    vsnprintf(r->message, sizeof r->message, fmt, ap);
    va_end(ap);
}

static inline int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static inline int same_vec(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

/* Index of the first entry where a and b differ bitwise, or -1. */
static inline long first_diff(const double *a, const double *b, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!same_bits(a[i], b[i]))
            return (long)i;
    return -1;
}

static inline const char *out_name(const struct check_ctx *c, size_t k)
{
    return k < MMD_NUM_STD_OUTPUTS
               ? mmd_std_output_names[k]
               : c->m->extra_outputs[k - MMD_NUM_STD_OUTPUTS].name;
}

/* "delta=2.50 deg, beta=-4.50 deg" for messages. */
static inline const char *where(const struct check_sample *s, char *buf,
                                size_t len)
{
    snprintf(buf, len, "delta=%.2f deg, beta=%.2f deg",
             s->steer * MMD_DEG_PER_RAD, s->beta * MMD_DEG_PER_RAD);
    return buf;
}

static inline double now(clockid_t clock)
{
    struct timespec ts;

    clock_gettime(clock, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- The checks, one function each (plugin_check.h says what each
 * asks); the table of plugin_check.c runs them in its order ---- */

/* check_descriptor.c: the loader's checks */
void mmd_plugin_check_descriptor(struct check_ctx *c,
                                 struct mmd_check_result *r);
void mmd_plugin_check_output_names(struct check_ctx *c,
                                   struct mmd_check_result *r);
void mmd_plugin_check_param_names(struct check_ctx *c,
                                  struct mmd_check_result *r);

/* check_params.c: parameters, on a fresh instance of their own */
void mmd_plugin_check_param_roundtrip(struct check_ctx *c,
                                      struct mmd_check_result *r);
void mmd_plugin_check_param_refusal(struct check_ctx *c,
                                    struct mmd_check_result *r);

/* check_sample.c: the configured instance (into c->mi), and the sample
 * of the grid on it (into c->pt and c->mem): 0, or -1 (out of memory, no
 * steady solver). */
void mmd_plugin_check_instance(struct check_ctx *c,
                               struct mmd_check_result *r);
int mmd_plugin_check_sample(struct check_ctx *c);

/* check_calls.c: probes of the model functions at the sample's points */
void mmd_plugin_check_buffers(struct check_ctx *c,
                              struct mmd_check_result *r);
void mmd_plugin_check_finite(struct check_ctx *c, struct mmd_check_result *r);
void mmd_plugin_check_velocities(struct check_ctx *c,
                                 struct mmd_check_result *r);
void mmd_plugin_check_state_outputs(struct check_ctx *c,
                                    struct mmd_check_result *r);
void mmd_plugin_check_accel_mz_ext(struct check_ctx *c,
                                   struct mmd_check_result *r);
void mmd_plugin_check_initial_state(struct check_ctx *c,
                                    struct mmd_check_result *r);
void mmd_plugin_check_nominals(struct check_ctx *c,
                               struct mmd_check_result *r);

/* check_repeat.c: the sample's calls again, on other instances and
 * threads, and timed */
void mmd_plugin_check_pure(struct check_ctx *c, struct mmd_check_result *r);
void mmd_plugin_check_thread_safe(struct check_ctx *c,
                                  struct mmd_check_result *r);
void mmd_plugin_check_cost(struct check_ctx *c, struct mmd_check_result *r);

/* check_step.c: a model that steps itself */
void mmd_plugin_check_step(struct check_ctx *c, struct mmd_check_result *r);

#endif
