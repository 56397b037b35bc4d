/*
 * plugin_check.c -- `mmd plugin check` (see plugin_check.h): one function
 * per check, run in order on one shared context; a check whose inputs a
 * failed check should have made is skipped.
 */
#include "plugin/plugin_check.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "model/isolate.h"
#include "model/model.h"
#include "core/reserved.h"
#include "core/scales.h"
#include "solve/solver.h"
#include "core/status.h"
#include "base/json.h"
#include "base/num.h"


/* The sample of the default grid: the paper's steering-wheel range
 * -320..320 deg and sideslip -9..9 deg (run.c's defaults), 5 x 5, at the
 * default 70 km/h. */
#define N_STEER 5
#define N_BETA 5
#define N_SAMPLE (N_STEER * N_BETA)
#define HANDWHEEL_MAX_DEG 320.0
#define BETA_MAX_DEG 9.0
#define SPEED_KPH 70.0

/* Entries past the end of each array the model writes, to catch writes
 * beyond it. */
#define GUARD 4

/* The tether moment probe: 0.1 W l, a CN of 0.1 (a fifth of a typical
 * diagram's range). */
#define MZ_PROBE_CN 0.1
/* AX and AY may move by this much (relative to |a| + 1e-3 g) when the
 * tether moment changes: a model that reaches them through a solve (a
 * Newton loop on the loads) may round differently, nothing more. */
#define ACCEL_RTOL 1e-9
/* velocities() against outputs(), relative: both compute the same
 * quantity, possibly by different operations. */
#define VEL_RTOL 1e-12
/* initial_state() more than this many nominals from the steady state in
 * any state is "far" (WARN): the host then spends most of a point's
 * work on the transient. */
#define INITIAL_FAR 10.0
/* A nominal off by more than this factor from the largest magnitude seen
 * (WARN): it sets the integrator's absolute tolerances. */
#define NOMINAL_FACTOR 100.0
/* A check process that has not finished after this long is stopped, s
 * (a model that never returns). */
#define CHECK_TIMEOUT_S 120
/* The status of a check while it runs: if the check process dies, that
 * is the check it died in. */
#define RUNNING (-1)

/* Magnitudes below this many nominals count as "at rest" for the nominal
 * comparison: what a steady state leaves of a rate is rounding. */
#define STILL 1e-9
/* Cost per call above which the check warns: 100 us makes a 7,421-point
 * diagram (about 10^5 calls) take over 10 s per thread. */
#define COST_WARN_NS 1e5
/* The thread-safety check runs its two threads until THREAD_OVERLAPS calls
 * on one have seen the other complete a call while they ran (on two cores
 * that is nearly every call; on one shared core, only a call that was
 * preempted), at least THREAD_MIN_S and at most THREAD_MAX_S seconds: a
 * model with scratch state shared between instances then corrupts about
 * as many results.  Short of the overlaps (a busy machine), the check says
 * so with a WARN rather than pass. */
#define THREAD_OVERLAPS 200
#define THREAD_MIN_S 0.1
#define THREAD_MAX_S 3.0
/* CPU time per function for the cost measurement, s. */
#define COST_SECONDS 0.05

struct sample {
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

struct ctx {
    const struct mmd_plugin *pl;
    const struct mmd_model *m;
    struct mmd_settings *settings;
    struct mmd_check_report *rep;
    int layout_ok, inst_ok, sample_ok;
    struct mmd_instance mi;
    size_t nx, ny;
    double speed, wl;     /* m/s; W l, N.m                              */
    int (*vel)(void *, const double *, double *);
    struct sample pt[N_SAMPLE];
    double *mem;
};

/* ------------------------------------------------------------------ */
/* Small helpers */

static void say(struct mmd_check_result *r, int status, const char *fmt,
                ...) __attribute__((format(printf, 3, 4)));

static void say(struct mmd_check_result *r, int status, const char *fmt,
                ...)
{
    va_list ap;

    r->status = status;
    va_start(ap, fmt);
    vsnprintf(r->message, sizeof r->message, fmt, ap);
    va_end(ap);
}

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static int same_vec(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

/* Index of the first entry where a and b differ bitwise, or -1. */
static long first_diff(const double *a, const double *b, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!same_bits(a[i], b[i]))
            return (long)i;
    return -1;
}

static const char *out_name(const struct ctx *c, size_t k)
{
    return k < MMD_NUM_STD_OUTPUTS
               ? mmd_std_output_names[k]
               : c->m->extra_outputs[k - MMD_NUM_STD_OUTPUTS].name;
}

/* "delta=2.50 deg, beta=-4.50 deg" for messages. */
static const char *where(const struct sample *s, char *buf, size_t len)
{
    snprintf(buf, len, "delta=%.2f deg, beta=%.2f deg", s->steer * MMD_DEG_PER_RAD,
             s->beta * MMD_DEG_PER_RAD);
    return buf;
}

static double now(clockid_t clock)
{
    struct timespec ts;

    clock_gettime(clock, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The model's log messages during probes are expected (refused values,
 * bad states) and not shown. */
static void quiet_log(void *host_data, int level, const char *message)
{
    (void)host_data;
    (void)level;
    (void)message;
}

/* ------------------------------------------------------------------ */
/* The loader's checks */

static void check_descriptor(struct ctx *c, struct mmd_check_result *r)
{
    char err[1024];

    if (mmd_model_validate_layout(c->m, err, sizeof err) < 0) {
        say(r, MMD_CHECK_FAIL, "%s", err);
        return;
    }
    c->layout_ok = 1;
    say(r, MMD_CHECK_PASS, "%u states, %u parameters, %u extra outputs; "
        "names, units, nominals, ranges, defaults and functions as "
        "plugin-api.h requires", (unsigned)c->m->n_states,
        (unsigned)c->m->n_params, (unsigned)c->m->n_extra_outputs);
}

static void check_output_names(struct ctx *c, struct mmd_check_result *r)
{
    char err[1024];

    if (mmd_check_output_names(c->m, err, sizeof err) < 0)
        say(r, MMD_CHECK_FAIL, "%s", err);
    else
        say(r, MMD_CHECK_PASS, "no extra output collides with a column of "
            "mmd.csv");
}

static void check_param_names(struct ctx *c, struct mmd_check_result *r)
{
    char err[1024];

    if (mmd_check_param_names(c->m, err, sizeof err) < 0)
        say(r, MMD_CHECK_FAIL, "%s", err);
    else
        say(r, MMD_CHECK_PASS, "no parameter in a host section (%s, ...)",
            mmd_host_sections[0]);
}

/* ------------------------------------------------------------------ */
/* Parameters, on a fresh instance of their own */

struct raw {
    struct mmd_host host;
    void *inst;
};

static int raw_create(struct ctx *c, struct raw *w, char *err, size_t errlen)
{
    w->host = (struct mmd_host){MMD_ABI_VERSION_MAJOR, sizeof w->host, NULL,
                                quiet_log};
    err[0] = '\0';
    w->inst = c->m->create(&w->host, err, errlen);
    return w->inst ? 0 : -1;
}

/* Set `value`, read it back; 0 if it reads back as the same (a number as
 * the same double, else the same string), else -1 with why. */
static int roundtrip(struct ctx *c, void *inst, const struct mmd_param *p,
                     const char *value, char *why, size_t whylen)
{
    char err[1024] = "", buf[MMD_PARAM_VALUE_MAX];
    int rc = c->m->set_param(inst, p->name, value, err, sizeof err);
    double a, b;

    if (rc != 0) {
        snprintf(why, whylen, "set_param(\"%s\", \"%s\") refused a valid "
                 "value (returned %d: %s)", p->name, value, rc,
                 err[0] ? err : "no message");
        return -1;
    }
    memset(buf, 0, sizeof buf);
    rc = c->m->get_param(inst, p->name, buf, sizeof buf);
    if (rc != 0) {
        snprintf(why, whylen, "get_param(\"%s\") returned %d after "
                 "set_param(\"%s\"): every parameter must read back (run.json "
                 "records it)", p->name, rc, value);
        return -1;
    }
    if (memchr(buf, '\0', sizeof buf) == NULL) {
        snprintf(why, whylen, "get_param(\"%s\") did not terminate its "
                 "string", p->name);
        return -1;
    }
    if (p->kind == MMD_PARAM_REAL) {
        if (mmd_num_parse_as(buf, MMD_NUM_BLANKS, &b) < 0 ||
            mmd_num_parse_as(value, MMD_NUM_BLANKS, &a) < 0 ||
            !same_bits(a, b)) {
            snprintf(why, whylen, "%s: set %s, get_param() gives \"%.200s\": "
                     "print with \"%%.17g\" so the value reads back as the "
                     "same double", p->name, value, buf);
            return -1;
        }
    } else if (strcmp(buf, value) != 0) {
        snprintf(why, whylen, "%s: set \"%.200s\", get_param() gives \"%.200s\"",
                 p->name, value, buf);
        return -1;
    }
    return 0;
}

/* The value must not come back truncated into a buffer one byte short. */
static int no_truncation(struct ctx *c, void *inst, const struct mmd_param *p,
                         char *why, size_t whylen)
{
    char full[MMD_PARAM_VALUE_MAX], shortbuf[MMD_PARAM_VALUE_MAX];
    size_t n;

    if (c->m->get_param(inst, p->name, full, sizeof full) != 0)
        return 0; /* reported by the round trip */
    n = strlen(full);
    if (n == 0)
        return 0;
    memset(shortbuf, 0, sizeof shortbuf);
    if (c->m->get_param(inst, p->name, shortbuf, n) == 0) {
        snprintf(why, whylen, "get_param(\"%s\") with buflen %zu returned 0 "
                 "for the %zu-character value \"%s\" (giving \"%.*s\"): a "
                 "value that does not fit must return < 0, not be truncated",
                 p->name, n, n, full, (int)(n > 0 ? n - 1 : 0), shortbuf);
        return -1;
    }
    return 0;
}

/* The values a REAL parameter is tried with: default, min, max, and one
 * with all 17 digits inside the range. */
static size_t real_values(const struct mmd_param *p, char v[4][40])
{
    size_t n = 0;
    double lo = p->min, hi = p->max, mid;

    snprintf(v[n++], 40, "%s", p->default_value);
    if (isfinite(lo))
        snprintf(v[n++], 40, "%.17g", lo);
    if (isfinite(hi))
        snprintf(v[n++], 40, "%.17g", hi);
    /* 1/pi of the way: a number no short format prints exactly */
    mid = isfinite(lo) && isfinite(hi) ? lo + (hi - lo) * 0.31830988618379067
                                       : 0.31830988618379067;
    if (mid >= lo && mid <= hi)
        snprintf(v[n++], 40, "%.17g", mid);
    return n;
}

static void check_param_roundtrip(struct ctx *c, struct mmd_check_result *r)
{
    const struct mmd_model *m = c->m;
    char why[1024] = "", err[1024];
    struct raw w;
    size_t tried = 0;

    if (raw_create(c, &w, err, sizeof err) < 0) {
        say(r, MMD_CHECK_FAIL, "create() with the defaults failed: %s",
            err[0] ? err : "no message");
        return;
    }
    for (uint32_t i = 0; i < m->n_params && !why[0]; i++) {
        const struct mmd_param *p = &m->params[i];
        char buf[MMD_PARAM_VALUE_MAX] = "", v[4][40];
        double a, b;
        int rc = m->get_param(w.inst, p->name, buf, sizeof buf);

        /* the default, as create() left it */
        if (rc != 0) {
            snprintf(why, sizeof why, "get_param(\"%s\") returned %d right "
                     "after create(): every parameter must read back (run.json "
                     "records it)", p->name, rc);
            break;
        }
        if (p->kind == MMD_PARAM_REAL
                ? !(mmd_num_parse_as(buf, MMD_NUM_BLANKS, &a) == 0 &&
                    mmd_num_parse_as(p->default_value, MMD_NUM_BLANKS,
                                     &b) == 0 &&
                    a == b)
                : strcmp(buf, p->default_value) != 0) {
            snprintf(why, sizeof why, "%s: after create() get_param() gives "
                     "\"%s\", the descriptor's default is \"%s\"", p->name,
                     buf, p->default_value);
            break;
        }
        if (p->kind == MMD_PARAM_REAL) {
            size_t n = real_values(p, v);
            for (size_t k = 0; k < n && !why[0]; k++, tried++)
                roundtrip(c, w.inst, p, v[k], why, sizeof why);
        } else if (p->kind == MMD_PARAM_CHOICE) {
            for (const char *s = p->choices; s && !why[0]; tried++) {
                size_t len = strcspn(s, "|");
                snprintf(v[0], sizeof v[0], "%.*s", (int)len, s);
                roundtrip(c, w.inst, p, v[0], why, sizeof why);
                s = s[len] ? s + len + 1 : NULL;
            }
        } else {
            roundtrip(c, w.inst, p, p->default_value, why, sizeof why);
            tried++;
        }
        if (!why[0])
            roundtrip(c, w.inst, p, p->default_value, why, sizeof why);
        if (!why[0])
            no_truncation(c, w.inst, p, why, sizeof why);
    }
    m->destroy(w.inst);
    if (why[0])
        say(r, MMD_CHECK_FAIL, "%s", why);
    else
        say(r, MMD_CHECK_PASS, "%u parameters: defaults and %zu values read "
            "back exactly", (unsigned)m->n_params, tried);
}

/* set_param must refuse `value` with a message and keep the old value. */
static int refuses(struct ctx *c, void *inst, const char *name,
                   const char *value, char *why, size_t whylen)
{
    char err[1024] = "", before[MMD_PARAM_VALUE_MAX] = "",
         after[MMD_PARAM_VALUE_MAX] = "";
    int known = c->m->get_param(inst, name, before, sizeof before) == 0;
    int rc = c->m->set_param(inst, name, value, err, sizeof err);

    if (rc >= 0) {
        snprintf(why, whylen, "set_param(\"%s\", \"%s\") returned %d: a "
                 "malformed, out-of-range or unknown value must return < 0 "
                 "with the reason in err", name, value, rc);
        return -1;
    }
    if (!err[0]) {
        snprintf(why, whylen, "set_param(\"%s\", \"%s\") refused it but "
                 "wrote no reason into err: the user sees only the file and "
                 "line", name, value);
        return -1;
    }
    if (known && (c->m->get_param(inst, name, after, sizeof after) != 0 ||
                  strcmp(before, after) != 0)) {
        snprintf(why, whylen, "set_param(\"%s\", \"%s\") refused the value "
                 "but changed the parameter from \"%s\" to \"%s\"", name,
                 value, before, after);
        return -1;
    }
    return 0;
}

static void check_param_refusal(struct ctx *c, struct mmd_check_result *r)
{
    static const char *const malformed[] = {"", "abc", "1x", "nan", "1e999",
                                            "--1"};
    const struct mmd_model *m = c->m;
    char why[1024] = "", err[1024], v[40], buf[64];
    struct raw w;
    size_t tried = 0;

    if (raw_create(c, &w, err, sizeof err) < 0) {
        say(r, MMD_CHECK_FAIL, "create() with the defaults failed: %s",
            err[0] ? err : "no message");
        return;
    }
    refuses(c, w.inst, "no_such.parameter_xyz", "1", why, sizeof why);
    tried++;
    if (!why[0] && m->get_param(w.inst, "no_such.parameter_xyz", buf,
                                sizeof buf) >= 0)
        snprintf(why, sizeof why, "get_param(\"no_such.parameter_xyz\") "
                 "returned >= 0: an unknown name must return < 0");
    for (uint32_t i = 0; i < m->n_params && !why[0]; i++) {
        const struct mmd_param *p = &m->params[i];
        if (p->kind == MMD_PARAM_REAL) {
            for (size_t k = 0; k < sizeof malformed / sizeof *malformed &&
                               !why[0]; k++, tried++)
                refuses(c, w.inst, p->name, malformed[k], why, sizeof why);
            /* the nearest doubles outside the range */
            if (!why[0] && isfinite(p->min)) {
                snprintf(v, sizeof v, "%.17g", nextafter(p->min, -INFINITY));
                refuses(c, w.inst, p->name, v, why, sizeof why);
                tried++;
            }
            if (!why[0] && isfinite(p->max)) {
                snprintf(v, sizeof v, "%.17g", nextafter(p->max, INFINITY));
                refuses(c, w.inst, p->name, v, why, sizeof why);
                tried++;
            }
        } else if (p->kind == MMD_PARAM_CHOICE) {
            refuses(c, w.inst, p->name, "no_such_choice_xyz", why,
                    sizeof why);
            if (!why[0])
                refuses(c, w.inst, p->name, "", why, sizeof why);
            tried += 2;
        }
    }
    m->destroy(w.inst);
    if (why[0])
        say(r, MMD_CHECK_FAIL, "%s", why);
    else
        say(r, MMD_CHECK_PASS, "%zu bad values refused with a message, the "
            "old value kept", tried);
}

/* ------------------------------------------------------------------ */
/* The configured instance and the sample of the grid */

static void check_instance(struct ctx *c, struct mmd_check_result *r)
{
    char err[2048] = "";
    int code;

    if (mmd_instance_create(&c->mi, c->pl, c->settings, mmd_host_sections,
                            &code, err, sizeof err) < 0) {
        c->rep->config_error = code == MMD_EXIT_CONFIG && c->settings->n > 0;
        say(r, MMD_CHECK_FAIL, "%s", err);
        return;
    }
    c->inst_ok = 1;
    c->nx = c->mi.nx;
    c->ny = c->mi.ny;
    c->wl = mmd_moment_scale(&c->mi.k);
    c->vel = MMD_MODEL_FIELD(c->m, velocities);
    say(r, MMD_CHECK_PASS, "created, %zu settings applied, set up: mass %g "
        "kg, wheelbase %g m, yaw inertia %g kg.m2, steering ratio %g",
        c->settings->n, c->mi.k.mass, c->mi.k.wheelbase, c->mi.k.yaw_inertia,
        c->mi.k.steering_ratio);
}

/* Each sample point's initial state and, where the host's steady solver
 * finds it from there, its steady state (the state a diagram would
 * show); the reference outputs and derivatives there. */
static int make_sample(struct ctx *c)
{
    struct mmd_solver_config cfg;
    struct mmd_point_solver ps;
    struct mmd_point pt;
    char err[1024];
    size_t nx = c->nx, ny = c->ny, per = 2 * nx + ny + nx + nx + 2;
    double *X;

    c->speed = SPEED_KPH * MMD_MPS_PER_KPH;
    c->mem = calloc(N_SAMPLE * per + ny, sizeof *c->mem);
    if (!c->mem)
        return -1;
    mmd_solver_config_default(&cfg, c->speed);
    if (mmd_steady_solver(&c->mi, &cfg, &ps, err, sizeof err) < 0) {
        free(c->mem);
        c->mem = NULL;
        return -1;
    }
    pt.y = c->mem + N_SAMPLE * per;
    for (int i = 0; i < N_STEER; i++)
        for (int j = 0; j < N_BETA; j++) {
            struct sample *s = &c->pt[i * N_BETA + j];
            double *p = c->mem + (size_t)(i * N_BETA + j) * per;
            s->x0 = p;
            s->x = p + nx;
            s->y = p + 2 * nx;
            s->xdot = p + 2 * nx + ny;
            X = p + 3 * nx + ny; /* nx + 2: states, tether, drive */
            s->steer = (-1.0 + 2.0 * i / (N_STEER - 1)) * HANDWHEEL_MAX_DEG *
                       MMD_RAD_PER_DEG / c->mi.k.steering_ratio;
            s->beta = (-1.0 + 2.0 * j / (N_BETA - 1)) * BETA_MAX_DEG * MMD_RAD_PER_DEG;
            struct mmd_op op = {c->speed, s->beta, s->steer, 0.0};
            ps.forget(ps.ctx);
            s->init_rc = ps.guess(ps.ctx, &op, NULL, X);
            memcpy(s->x0, X, nx * sizeof *X);
            memcpy(s->x, X, nx * sizeof *X);
            s->u[MMD_IN_STEER] = s->steer;
            if (s->init_rc == 0 &&
                ps.solve(ps.ctx, &op, X, &pt) == 0) {
                s->steady = 1;
                memcpy(s->x, X, nx * sizeof *X);
                s->u[MMD_IN_MZ_EXT] = X[nx];
                s->u[MMD_IN_DRIVE] = X[nx + 1];
            }
            s->rc_y = c->m->outputs(c->mi.inst, 0.0, s->x, s->u, s->y);
            s->rc_xdot = c->m->derivatives(c->mi.inst, 0.0, s->x, s->u,
                                           s->xdot);
            s->usable = s->rc_y == 0 && s->rc_xdot == 0;
        }
    ps.destroy(ps.ctx);
    return 0;
}

/* ------------------------------------------------------------------ */
/* Probes of the model functions */

/* A NaN with a payload no arithmetic produces. */
static double sentinel(void)
{
    const uint64_t bits = UINT64_C(0x7ff4dead5eed1234);
    double v;

    memcpy(&v, &bits, sizeof v);
    return v;
}

/* 0 if entries [0, n) were all written and [n, n + GUARD) none. */
static int guarded(const double *a, size_t n, long *bad, int *past)
{
    double s = sentinel();

    for (size_t i = 0; i < n + GUARD; i++)
        if ((i < n) == same_bits(a[i], s)) {
            *bad = (long)i;
            *past = i >= n;
            return -1;
        }
    return 0;
}

static void check_buffers(struct ctx *c, struct mmd_check_result *r)
{
    size_t n = c->ny > c->nx ? c->ny : c->nx;
    double *a = malloc((n + GUARD) * sizeof *a), s = sentinel();
    char at[96];
    long bad = 0;
    int past = 0;

    if (!a) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++) {
        const struct sample *p = &c->pt[k];
        const char *fn = NULL, *what = "";
        size_t len = 0;
        if (!p->usable)
            continue;
        for (size_t i = 0; i < n + GUARD; i++)
            a[i] = s;
        if (c->m->outputs(c->mi.inst, 0.0, p->x, p->u, a) == 0 &&
            guarded(a, c->ny, &bad, &past) < 0)
            fn = "outputs", len = c->ny,
            what = past ? "" : out_name(c, (size_t)bad);
        for (size_t i = 0; !fn && i < n + GUARD; i++)
            a[i] = s;
        if (!fn && c->m->derivatives(c->mi.inst, 0.0, p->x, p->u, a) == 0 &&
            guarded(a, c->nx, &bad, &past) < 0)
            fn = "derivatives", len = c->nx,
            what = past ? "" : c->m->states[bad].name;
        for (size_t i = 0; !fn && i < n + GUARD; i++)
            a[i] = s;
        if (!fn && c->vel && c->vel(c->mi.inst, p->x, a) == 0 &&
            guarded(a, 3, &bad, &past) < 0)
            fn = "velocities", len = 3, what = past ? "" : out_name(c, (size_t)bad);
        if (!fn)
            continue;
        if (past)
            say(r, MMD_CHECK_FAIL, "%s() at %s wrote entry %ld, past the %zu "
                "the descriptor declares: declare every output you write "
                "(n_extra_outputs) and size your own arrays from it",
                fn, where(p, at, sizeof at), bad, len);
        else
            say(r, MMD_CHECK_FAIL, "%s() at %s returned 0 without writing "
                "entry %ld (%s): write every declared entry", fn,
                where(p, at, sizeof at), bad, what);
        free(a);
        return;
    }
    free(a);
    say(r, MMD_CHECK_PASS, "outputs() writes exactly %zu entries, "
        "derivatives() %zu%s", c->ny, c->nx,
        c->vel ? ", velocities() 3" : "");
}

static void check_finite(struct ctx *c, struct mmd_check_result *r)
{
    char at[96], first[160] = "";
    int steady = 0, usable = 0, positive = 0;

    for (int k = 0; k < N_SAMPLE; k++) {
        const struct sample *p = &c->pt[k];
        const char *kind = p->steady ? "steady state" : "initial state";
        int rc = p->rc_y ? p->rc_y : p->rc_xdot;
        steady += p->steady;
        usable += p->usable;
        if (rc != 0 && (p->steady || rc < 0)) {
            say(r, MMD_CHECK_FAIL, "%s() returned %d at the %s of %s (70 "
                "km/h): %s", p->rc_y ? "outputs" : "derivatives", rc, kind,
                where(p, at, sizeof at),
                p->steady ? "the same state the model gave during the "
                            "steady solve: results must not change"
                          : "< 0 abandons the point; return > 0 where the "
                            "state is only out of the model's range");
            return;
        }
        if (rc > 0) {
            if (!positive++)
                snprintf(first, sizeof first, "%s returned %d at the initial "
                         "state of %s", p->rc_y ? "outputs()" : "derivatives()",
                         rc, where(p, at, sizeof at));
            continue;
        }
        for (size_t i = 0; i < c->ny; i++)
            if (!isfinite(p->y[i])) {
                say(r, MMD_CHECK_FAIL, "output %s = %g at the %s of %s: "
                    "outputs must be finite (return > 0 or < 0 instead)",
                    out_name(c, i), p->y[i], kind, where(p, at, sizeof at));
                return;
            }
        for (size_t i = 0; i < c->nx; i++)
            if (!isfinite(p->xdot[i])) {
                say(r, MMD_CHECK_FAIL, "d%s/dt = %g at the %s of %s: "
                    "derivatives must be finite (return > 0 or < 0 instead)",
                    c->m->states[i].name, p->xdot[i], kind,
                    where(p, at, sizeof at));
                return;
            }
    }
    if (usable == 0) {
        say(r, MMD_CHECK_FAIL, "no point of the %d sampled from the default "
            "grid could be computed (at 70 km/h)%s", N_SAMPLE, "");
        return;
    }
    c->sample_ok = 1;
    if (positive)
        say(r, MMD_CHECK_PASS, "%d points of the default grid at 70 km/h (%d "
            "at their steady state): outputs and derivatives finite at the %d "
            "computable; %d returned > 0 (out of the model's range, left out "
            "of the probes), first: %s", N_SAMPLE, steady, usable, positive,
            first);
    else
        say(r, MMD_CHECK_PASS, "%d points of the default grid at 70 km/h (%d "
            "at their steady state, the rest at the initial state): outputs "
            "and derivatives finite", N_SAMPLE, steady);
}

static void check_velocities(struct ctx *c, struct mmd_check_result *r)
{
    double v[3];
    char at[96];

    if (!c->vel) {
        say(r, MMD_CHECK_PASS, "not provided: the host calls outputs() for "
            "VX, VY, R (velocities() would make each right-hand side "
            "cheaper)");
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++) {
        const struct sample *p = &c->pt[k];
        if (!p->usable)
            continue;
        int rc = c->vel(c->mi.inst, p->x, v);
        if (rc != 0) {
            say(r, MMD_CHECK_FAIL, "velocities() returned %d at %s where "
                "outputs() succeeded", rc, where(p, at, sizeof at));
            return;
        }
        for (int i = 0; i < 3; i++)
            if (!(fabs(v[i] - p->y[i]) <= VEL_RTOL * fabs(p->y[i]))) {
                say(r, MMD_CHECK_FAIL, "velocities() gives %s = %.17g at %s, "
                    "outputs() %.17g: they must agree", mmd_std_output_names[i],
                    v[i], where(p, at, sizeof at), p->y[i]);
                return;
            }
    }
    say(r, MMD_CHECK_PASS, "equal to outputs()' VX, VY, R at %d points "
        "(to %g relative)", N_SAMPLE, VEL_RTOL);
}

static void check_state_outputs(struct ctx *c, struct mmd_check_result *r)
{
    double *y = malloc(c->ny * sizeof *y);
    char at[96];

    if (!y) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++) {
        const struct sample *p = &c->pt[k];
        if (!p->usable)
            continue;
        const double d[4][MMD_NUM_INPUTS] = {
            {0.02, 0, 0},
            {0, MZ_PROBE_CN * c->wl, 0},
            {0, 0, 0.05 * mmd_torque_scale(&c->mi.k)},
            {-p->u[0], -p->u[1], -p->u[2]}, /* u = 0, as the host uses */
        };
        static const char *const input[4] = {"steer", "mz_ext", "drive",
                                             "all inputs (u = 0)"};
        for (int q = 0; q < 4; q++) {
            double u[MMD_NUM_INPUTS];
            long i;
            for (int j = 0; j < MMD_NUM_INPUTS; j++)
                u[j] = p->u[j] + d[q][j];
            if (c->m->outputs(c->mi.inst, 0.0, p->x, u, y) != 0)
                continue; /* a changed input may leave the model's range */
            if ((i = first_diff(y, p->y, 3)) >= 0) {
                say(r, MMD_CHECK_FAIL, "%s changes when %s changes (at %s: "
                    "%.17g vs %.17g): VX, VY and R must be functions of the "
                    "state alone; the host reads them with u = 0 to form its "
                    "inputs", mmd_std_output_names[i], input[q],
                    where(p, at, sizeof at), y[i], p->y[i]);
                free(y);
                return;
            }
        }
    }
    free(y);
    say(r, MMD_CHECK_PASS, "VX, VY, R unchanged by steer, tether, drive and "
        "u = 0 at %d points", N_SAMPLE);
}

static void check_accel_mz_ext(struct ctx *c, struct mmd_check_result *r)
{
    double *y = malloc(c->ny * sizeof *y);
    char at[96];

    if (!y) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++) {
        const struct sample *p = &c->pt[k];
        if (!p->usable)
            continue;
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            double u[MMD_NUM_INPUTS] = {p->u[0], p->u[1], p->u[2]};
            u[MMD_IN_MZ_EXT] += sgn * MZ_PROBE_CN * c->wl;
            if (c->m->outputs(c->mi.inst, 0.0, p->x, u, y) != 0)
                continue;
            for (int i = MMD_OUT_AX; i <= MMD_OUT_AY; i++) {
                double tol = ACCEL_RTOL * (fabs(p->y[i]) + 1e-3 * MMD_GRAVITY);
                if (!(fabs(y[i] - p->y[i]) <= tol)) {
                    say(r, MMD_CHECK_FAIL, "%s changes by %.3g m/s2 when the "
                        "tether moment changes by %+.0f N.m (at %s): a pure "
                        "moment does not accelerate the CG, so %s must not "
                        "depend on u[MMD_IN_MZ_EXT] (add it only to the yaw "
                        "equation)", mmd_std_output_names[i], y[i] - p->y[i],
                        sgn * MZ_PROBE_CN * c->wl, where(p, at, sizeof at),
                        mmd_std_output_names[i]);
                    free(y);
                    return;
                }
            }
        }
    }
    free(y);
    say(r, MMD_CHECK_PASS, "AX, AY unchanged (to %g) by a tether moment of "
        "+-%.0f N.m at %d points", ACCEL_RTOL, MZ_PROBE_CN * c->wl, N_SAMPLE);
}

/* One sample point's outputs and derivatives into y and xdot; 0 if both
 * returned what the reference calls did. */
static int call_point(const struct mmd_model *m, void *inst,
                      const struct sample *p, double *y, double *xdot)
{
    return m->outputs(inst, 0.0, p->x, p->u, y) == p->rc_y &&
                   m->derivatives(inst, 0.0, p->x, p->u, xdot) == p->rc_xdot
               ? 0
               : -1;
}

/* Whether point k's results on inst are the reference, bit for bit. */
static int matches(const struct ctx *c, void *inst, int k, double *y,
                   double *xdot)
{
    const struct sample *p = &c->pt[k];

    if (!p->usable)
        return 1;
    return call_point(c->m, inst, p, y, xdot) == 0 &&
           same_vec(y, p->y, c->ny) && same_vec(xdot, p->xdot, c->nx);
}

static void check_pure(struct ctx *c, struct mmd_check_result *r)
{
    struct mmd_instance other;
    double *y = malloc((c->ny + c->nx) * sizeof *y), *xdot = y + c->ny;
    char err[2048], at[96];
    int code;

    if (!y) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    /* the references were made in grid order; now each twice in a row,
     * in reverse order */
    for (int k = N_SAMPLE - 1; k >= 0; k--)
        for (int rep = 0; rep < 2; rep++)
            if (!matches(c, c->mi.inst, k, y, xdot)) {
                say(r, MMD_CHECK_FAIL, "outputs()/derivatives() at %s give a "
                    "different result when called again after other calls: "
                    "they must be pure functions of (t, x, u) and the "
                    "parameters, keeping nothing between calls",
                    where(&c->pt[k], at, sizeof at));
                free(y);
                return;
            }
    if (mmd_instance_create(&other, c->pl, c->settings, mmd_host_sections,
                            &code, err, sizeof err) < 0) {
        say(r, MMD_CHECK_FAIL, "a second instance could not be made: %s", err);
        free(y);
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++)
        if (!matches(c, other.inst, k, y, xdot)) {
            say(r, MMD_CHECK_FAIL, "a second instance with the same "
                "parameters gives a different result at %s: results must "
                "depend only on the arguments and the parameters",
                where(&c->pt[k], at, sizeof at));
            mmd_instance_destroy(&other);
            free(y);
            return;
        }
    mmd_instance_destroy(&other);
    free(y);
    say(r, MMD_CHECK_PASS, "bit-identical results when called again, in "
        "another order and on a second instance (%d points)", N_SAMPLE);
}

struct worker {
    const struct ctx *c;
    struct mmd_instance mi;
    pthread_barrier_t *start;
    atomic_long *done;       /* [2]: calls each thread has completed      */
    atomic_long *overlaps;   /* calls during which the other completed one */
    int me;
    long calls, mismatches;
    int first;          /* sample index of the first mismatch, or -1 */
    double seconds;
};

static void *worker_run(void *arg)
{
    struct worker *w = arg;
    const struct ctx *c = w->c;
    double *y = malloc((c->ny + c->nx) * sizeof *y), t0;

    w->first = -1;
    pthread_barrier_wait(w->start);
    if (!y)
        return NULL;
    t0 = now(CLOCK_MONOTONIC);
    do {
        long overlapped = 0;
        for (int i = 0; i < N_SAMPLE; i++) {
            int k = w->me ? N_SAMPLE - 1 - i : i, ok;
            long other;
            if (!c->pt[k].usable)
                continue;
            other = atomic_load(&w->done[1 - w->me]);
            ok = matches(c, w->mi.inst, k, y, y + c->ny);
            overlapped += atomic_load(&w->done[1 - w->me]) != other;
            atomic_fetch_add(&w->done[w->me], 1);
            w->calls += 2;
            if (!ok) {
                if (w->first < 0)
                    w->first = k;
                w->mismatches++;
            }
        }
        atomic_fetch_add(w->overlaps, overlapped);
        w->seconds = now(CLOCK_MONOTONIC) - t0;
    } while (w->seconds < THREAD_MIN_S ||
             (w->seconds < THREAD_MAX_S &&
              atomic_load(w->overlaps) < THREAD_OVERLAPS));
    free(y);
    return NULL;
}

static void check_thread_safe(struct ctx *c, struct mmd_check_result *r)
{
    struct worker w[2];
    pthread_t th[2];
    pthread_barrier_t start;
    atomic_long done[2];
    atomic_long overlaps;
    char err[2048], at[96];
    int code, made = 0, started = 0;
    long calls = 0, bad = 0;

    memset(w, 0, sizeof w);
    atomic_init(&done[0], 0);
    atomic_init(&done[1], 0);
    atomic_init(&overlaps, 0);
    if (pthread_barrier_init(&start, NULL, 2) != 0) {
        say(r, MMD_CHECK_FAIL, "pthread_barrier_init failed");
        return;
    }
    for (; made < 2; made++) {
        w[made].c = c;
        w[made].start = &start;
        w[made].done = done;
        w[made].overlaps = &overlaps;
        w[made].me = made;
        if (mmd_instance_create(&w[made].mi, c->pl, c->settings,
                                mmd_host_sections, &code, err,
                                sizeof err) < 0) {
            say(r, MMD_CHECK_FAIL, "instance %d could not be made: %s",
                made + 1, err);
            goto done;
        }
    }
    for (; started < 2; started++)
        if (pthread_create(&th[started], NULL, worker_run, &w[started]) != 0) {
            say(r, MMD_CHECK_FAIL, "pthread_create failed");
            break;
        }
    if (started < 2) {
        /* the one thread started waits at the barrier: release it */
        if (started == 1) {
            pthread_barrier_wait(&start);
            pthread_join(th[0], NULL);
        }
        goto done;
    }
    for (int k = 0; k < 2; k++) {
        pthread_join(th[k], NULL);
        calls += w[k].calls;
        bad += w[k].mismatches;
    }
    if (bad > 0) {
        int k = w[0].first >= 0 ? w[0].first : w[1].first;
        say(r, MMD_CHECK_FAIL, "%ld of %ld calls on two instances on two "
            "threads differed from the same call made alone (first at %s): "
            "the model shares mutable state between instances (a global or "
            "static variable, a shared cache or scratch buffer); keep all of "
            "it in the instance", bad, calls,
            where(&c->pt[k], at, sizeof at));
    } else if (atomic_load(&overlaps) < THREAD_OVERLAPS) {
        say(r, MMD_CHECK_WARN, "no difference in %ld calls on two threads, "
            "but they overlapped only %ld times in %.1f s (the machine is "
            "busy): thread safety not shown; run the check again on a quieter "
            "machine", calls, (long)atomic_load(&overlaps),
            fmax(w[0].seconds, w[1].seconds));
    } else {
        say(r, MMD_CHECK_PASS, "%ld calls on two instances on two threads "
            "(%ld of them overlapping) in %.2f s: all bit-identical to the "
            "serial results", calls, (long)atomic_load(&overlaps),
            fmax(w[0].seconds, w[1].seconds));
    }
done:
    for (int k = 0; k < made; k++)
        mmd_instance_destroy(&w[k].mi);
    pthread_barrier_destroy(&start);
}

static void check_initial_state(struct ctx *c, struct mmd_check_result *r)
{
    double far = 0.0;
    const struct sample *at_far = NULL;
    size_t i_far = 0;
    int steady = 0;
    char at[96];

    for (int k = 0; k < N_SAMPLE; k++) {
        const struct sample *p = &c->pt[k];
        if (p->init_rc != 0) {
            say(r, MMD_CHECK_FAIL, "initial_state() returned %d at %s (70 "
                "km/h): give a state for every point of the grid",
                p->init_rc, where(p, at, sizeof at));
            return;
        }
        for (size_t i = 0; i < c->nx; i++)
            if (!isfinite(p->x0[i])) {
                say(r, MMD_CHECK_FAIL, "initial_state() gives %s = %g at %s",
                    c->m->states[i].name, p->x0[i], where(p, at, sizeof at));
                return;
            }
        if (!p->steady)
            continue;
        steady++;
        for (size_t i = 0; i < c->nx; i++) {
            double d = fabs(p->x0[i] - p->x[i]) / c->m->states[i].nominal;
            if (d > far) {
                far = d;
                at_far = p;
                i_far = i;
            }
        }
    }
    if (steady == 0) {
        say(r, MMD_CHECK_WARN, "the host's steady solver converged at none "
            "of the %d sample points from initial_state(): check that it "
            "gives the speed and sideslip asked for", N_SAMPLE);
    } else if (far > INITIAL_FAR) {
        say(r, MMD_CHECK_WARN, "at %s, initial_state() gives %s = %g, the "
            "steady state has %g: %.0f nominals away (more than %g); a "
            "closer guess saves the host most of each point's transient",
            where(at_far, at, sizeof at), c->m->states[i_far].name,
            at_far->x0[i_far], at_far->x[i_far], far, INITIAL_FAR);
    } else {
        say(r, MMD_CHECK_PASS, "finite at %d points; within %.2g nominals of "
            "the steady state at the %d where it was found", N_SAMPLE, far,
            steady);
    }
}

/* The largest |v| of a variable over the sample, states or outputs. */
static void check_nominals(struct ctx *c, struct mmd_check_result *r)
{
    char list[1024] = "";
    size_t used = 0, n = 0;

    for (size_t v = 0; v < c->nx + c->m->n_extra_outputs; v++) {
        int is_state = v < c->nx;
        const struct mmd_var *d = is_state
            ? &c->m->states[v] : &c->m->extra_outputs[v - c->nx];
        double most = 0.0, ratio;
        for (int k = 0; k < N_SAMPLE; k++) {
            const struct sample *p = &c->pt[k];
            if (!p->usable)
                continue;
            double a = is_state ? fabs(p->x[v])
                                : fabs(p->y[MMD_NUM_STD_OUTPUTS + v - c->nx]);
            if (a > most)
                most = a;
        }
        /* A state at rest in every steady turn (a vertical velocity, a
         * roll rate) shows only rounding here: nothing to compare. */
        if (most <= STILL * d->nominal)
            continue;
        ratio = most / d->nominal;
        if (ratio > NOMINAL_FACTOR || ratio < 1.0 / NOMINAL_FACTOR) {
            int w = snprintf(list + used, sizeof list - used,
                             "%s%s %s: nominal %g, magnitudes up to %g",
                             n ? "; " : "", is_state ? "state" : "output",
                             d->name, d->nominal, most);
            if (w > 0 && (size_t)w < sizeof list - used)
                used += (size_t)w;
            n++;
        }
    }
    if (n)
        say(r, MMD_CHECK_WARN, "%s (over %d points of the default grid): "
            "set each nominal to a typical magnitude; the host's absolute "
            "tolerances and convergence scales come from it", list,
            N_SAMPLE);
    else
        say(r, MMD_CHECK_PASS, "every nominal within a factor %g of the "
            "largest magnitude seen over %d points", NOMINAL_FACTOR,
            N_SAMPLE);
}

/* CPU ns per call of one function over the sample. */
static double cost_of(const struct ctx *c, int which, double *y)
{
    const clockid_t clk = CLOCK_THREAD_CPUTIME_ID;
    double t0 = now(clk), t;
    long calls = 0;

    do {
        for (int k = 0; k < N_SAMPLE; k++) {
            const struct sample *p = &c->pt[k];
            if (!p->usable)
                continue;
            if (which == 0)
                c->m->derivatives(c->mi.inst, 0.0, p->x, p->u, y);
            else if (which == 1)
                c->m->outputs(c->mi.inst, 0.0, p->x, p->u, y);
            else
                c->vel(c->mi.inst, p->x, y);
            calls++;
        }
    } while ((t = now(clk) - t0) < COST_SECONDS);
    return 1e9 * t / (double)calls;
}

static void check_cost(struct ctx *c, struct mmd_check_result *r)
{
    double *y = malloc((c->ny + c->nx) * sizeof *y), worst;
    struct mmd_check_report *rep = c->rep;
    char vel[64] = "";

    if (!y) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    rep->ns_derivatives = cost_of(c, 0, y);
    rep->ns_outputs = cost_of(c, 1, y);
    rep->ns_velocities = c->vel ? cost_of(c, 2, y) : (double)NAN;
    free(y);
    worst = fmax(rep->ns_derivatives, rep->ns_outputs);
    if (c->vel)
        snprintf(vel, sizeof vel, ", velocities %.0f ns", rep->ns_velocities);
    say(r, worst > COST_WARN_NS ? MMD_CHECK_WARN : MMD_CHECK_PASS,
        "CPU time per call: derivatives %.0f ns, outputs %.0f ns%s%s",
        rep->ns_derivatives, rep->ns_outputs, vel,
        worst > COST_WARN_NS ? ": over 100 us, a 7,421-point diagram "
                               "takes minutes per thread" : "");
}

/* ------------------------------------------------------------------ */
/* The table of checks */

enum need { NEED_NONE, NEED_LAYOUT, NEED_INSTANCE, NEED_SAMPLE };

static const struct {
    const char *name, *what;
    enum need need;
    void (*run)(struct ctx *c, struct mmd_check_result *r);
} checks[] = {
    {"descriptor", "layout the loader checks", NEED_NONE, check_descriptor},
    {"output_names", "extra outputs vs host columns", NEED_LAYOUT,
     check_output_names},
    {"param_names", "parameters vs host sections", NEED_LAYOUT,
     check_param_names},
    {"param_roundtrip", "set_param/get_param round trip", NEED_LAYOUT,
     check_param_roundtrip},
    {"param_refusal", "bad values refused", NEED_LAYOUT, check_param_refusal},
    {"instance", "create, settings, setup, constants", NEED_LAYOUT,
     check_instance},
    {"buffers", "arrays written exactly", NEED_INSTANCE, check_buffers},
    {"finite", "finite over the default grid", NEED_INSTANCE, check_finite},
    {"velocities", "velocities() equals outputs()", NEED_SAMPLE,
     check_velocities},
    {"state_outputs", "VX, VY, R independent of u", NEED_SAMPLE,
     check_state_outputs},
    {"accel_mz_ext", "AX, AY independent of the tether", NEED_SAMPLE,
     check_accel_mz_ext},
    {"pure", "same call, same result", NEED_SAMPLE, check_pure},
    {"thread_safe", "two threads, serial results", NEED_SAMPLE,
     check_thread_safe},
    {"initial_state", "initial_state() near steady", NEED_INSTANCE,
     check_initial_state},
    {"nominals", "nominals vs magnitudes", NEED_SAMPLE, check_nominals},
    {"cost", "CPU time per call", NEED_SAMPLE, check_cost},
};
#define N_CHECKS (sizeof checks / sizeof checks[0])

static struct mmd_check_result *add(struct mmd_check_report *rep,
                                    const char *name, const char *what)
{
    struct mmd_check_result *r = &rep->r[rep->n++];

    memset(r, 0, sizeof *r);
    r->name = name;
    r->what = what;
    return r;
}

static void identity(struct mmd_check_report *rep, const char *path)
{
    memset(rep, 0, sizeof *rep);
    rep->ns_derivatives = rep->ns_outputs = rep->ns_velocities = NAN;
    snprintf(rep->path, sizeof rep->path, "%s", path);
}

void mmd_check_load_failed(struct mmd_check_report *rep, const char *spec,
                           const char *message)
{
    identity(rep, spec);
    say(add(rep, "load", "the file serves an ABI 1.x model"), MMD_CHECK_FAIL,
        "%s", message);
}

/* Every check after "load", into rep (which may be shared memory). */
static void run_checks(const struct mmd_plugin *pl,
                       struct mmd_settings *settings,
                       struct mmd_check_report *rep)
{
    struct ctx c;

    memset(&c, 0, sizeof c);
    c.pl = pl;
    c.m = pl->model;
    c.settings = settings;
    c.rep = rep;
    for (size_t k = 0; k < N_CHECKS; k++) {
        struct mmd_check_result *r = add(rep, checks[k].name, checks[k].what);
        const char *missing = NULL;
        r->status = RUNNING;
        switch (checks[k].need) {
        case NEED_SAMPLE:
            if (!c.sample_ok)
                missing = "finite";
            /* fall through */
        case NEED_INSTANCE:
            if (!c.inst_ok)
                missing = "instance";
            /* fall through */
        case NEED_LAYOUT:
            if (!c.layout_ok)
                missing = "descriptor";
            break;
        case NEED_NONE:
            break;
        }
        if (!missing && checks[k].need >= NEED_INSTANCE && !c.mem &&
            make_sample(&c) < 0) {
            say(r, MMD_CHECK_FAIL, "could not set up the probes (out of "
                "memory or no steady solver)");
            continue;
        }
        if (missing)
            say(r, MMD_CHECK_SKIP, "not run: needs '%s' to pass", missing);
        else
            checks[k].run(&c, r);
    }
    if (c.layout_ok) {
        snprintf(rep->model, sizeof rep->model, "%s", c.m->name);
        snprintf(rep->id, sizeof rep->id, "%s", c.m->id);
        snprintf(rep->version, sizeof rep->version, "%s", c.m->version);
    }
    if (c.inst_ok)
        mmd_instance_destroy(&c.mi);
    free(c.mem);
}

/* The check process ended before the report was complete: the check that
 * was running fails with how it ended, the rest are skipped. */
static void died(struct mmd_check_report *rep, int status)
{
    char how[128];
    size_t k = rep->n;

    if (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM)
        snprintf(how, sizeof how, "did not finish within %d s",
                 CHECK_TIMEOUT_S);
    else if (WIFSIGNALED(status))
        snprintf(how, sizeof how, "crashed (signal %d, %s)", WTERMSIG(status),
                 strsignal(WTERMSIG(status)));
    else
        snprintf(how, sizeof how, "ended the process (exit status %d)",
                 WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    if (k > 0 && rep->r[k - 1].status == RUNNING)
        say(&rep->r[k - 1], MMD_CHECK_FAIL, "the model %s during this check: "
            "a crash in derivatives() or outputs() is most often a write "
            "past an array (size every array from the descriptor's counts) "
            "or a call to exit()/abort()", how);
    for (size_t j = 0; j < N_CHECKS; j++) {
        int seen = 0;
        for (size_t i = 0; i < rep->n && !seen; i++)
            seen = strcmp(rep->r[i].name, checks[j].name) == 0;
        if (!seen && rep->n < MMD_CHECK_MAX)
            say(add(rep, checks[j].name, checks[j].what), MMD_CHECK_SKIP,
                "not run: the model %s in an earlier check", how);
    }
}

int mmd_plugin_check(const struct mmd_plugin *pl,
                     struct mmd_settings *settings,
                     struct mmd_check_report *rep)
{
    struct mmd_check_report *shared;
    int fails = 0, status = 0;
    pid_t pid;

    identity(rep, pl->path);
    say(add(rep, "load", "the file serves an ABI 1.x model"), MMD_CHECK_PASS,
        "model %u of %s: ABI %u.%u, descriptor %u bytes", (unsigned)pl->index,
        pl->path, (unsigned)pl->model->abi_major,
        (unsigned)pl->model->abi_minor, (unsigned)pl->model->struct_size);
    /* The checks run in a child process, so a model that crashes or hangs
     * is reported, not fatal; where fork() is refused, in this one. */
    shared = mmap(NULL, sizeof *shared, PROT_READ | PROT_WRITE,
                  MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (shared != MAP_FAILED)
        memcpy(shared, rep, sizeof *rep);
    if (shared == MAP_FAILED || (pid = mmd_worker_fork()) < 0) {
        if (shared != MAP_FAILED)
            munmap(shared, sizeof *shared);
        run_checks(pl, settings, rep);
    } else {
        if (pid == 0) {
            alarm(CHECK_TIMEOUT_S);
            run_checks(pl, settings, shared);
            fflush(NULL);
            _exit(0);
        }
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
            ;
        memcpy(rep, shared, sizeof *rep);
        munmap(shared, sizeof *shared);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
            (rep->n > 0 && rep->r[rep->n - 1].status == RUNNING))
            died(rep, status);
    }
    for (size_t k = 0; k < rep->n; k++)
        fails += rep->r[k].status == MMD_CHECK_FAIL;
    return fails;
}

int mmd_check_status_of(const struct mmd_check_report *rep, const char *name)
{
    for (size_t k = 0; k < rep->n; k++)
        if (strcmp(rep->r[k].name, name) == 0)
            return rep->r[k].status;
    return -1;
}

/* ------------------------------------------------------------------ */
/* Output */

static const char *const status_word[] = {"PASS", "WARN", "FAIL", "SKIP"};

/* Wrap text to `width` columns after an indent of `indent`. */
static void wrapped(FILE *out, const char *text, int indent, int first_col,
                    int width)
{
    int col = first_col;

    while (*text) {
        size_t w;
        text += strspn(text, " ");
        w = strcspn(text, " ");
        if (w == 0)
            break;
        if (col > indent && col + 1 + (int)w > width) {
            fprintf(out, "\n%*s", indent, "");
            col = indent;
        } else if (col > indent) {
            fputc(' ', out);
            col++;
        }
        col += fprintf(out, "%.*s", (int)w, text);
        text += w;
    }
    fputc('\n', out);
}

void mmd_check_print(const struct mmd_check_report *rep, FILE *out)
{
    size_t count[4] = {0};

    if (rep->model[0])
        fprintf(out, "mmd plugin check: %s (%s, version %s)\n  %s\n\n",
                rep->model, rep->id, rep->version, rep->path);
    else
        fprintf(out, "mmd plugin check: %s\n\n", rep->path);
    for (size_t k = 0; k < rep->n; k++) {
        const struct mmd_check_result *r = &rep->r[k];
        int col = fprintf(out, "%s  %-16s ", status_word[r->status], r->name);
        count[r->status]++;
        wrapped(out, r->message, col, col, 100);
    }
    fprintf(out, "\n%zu checks: %zu passed, %zu warnings, %zu failed, %zu "
            "skipped%s\n", rep->n, count[MMD_CHECK_PASS],
            count[MMD_CHECK_WARN], count[MMD_CHECK_FAIL],
            count[MMD_CHECK_SKIP],
            count[MMD_CHECK_FAIL] ? "" : ": the model conforms");
}

cJSON *mmd_check_json(const struct mmd_check_report *rep)
{
    static const char *const lower[] = {"pass", "warn", "fail", "skip"};
    cJSON *root = cJSON_CreateObject(), *o, *arr;
    int fails = 0;

    if (!root)
        return NULL;
    o = cJSON_AddObjectToObject(root, "model");
    cJSON_AddStringToObject(o, "name", rep->model);
    cJSON_AddStringToObject(o, "id", rep->id);
    cJSON_AddStringToObject(o, "version", rep->version);
    cJSON_AddStringToObject(o, "path", rep->path);
    arr = cJSON_AddArrayToObject(root, "checks");
    for (size_t k = 0; k < rep->n; k++) {
        cJSON *e = cJSON_CreateObject();
        cJSON_AddStringToObject(e, "name", rep->r[k].name);
        cJSON_AddStringToObject(e, "what", rep->r[k].what);
        cJSON_AddStringToObject(e, "status", lower[rep->r[k].status]);
        cJSON_AddStringToObject(e, "message", rep->r[k].message);
        cJSON_AddItemToArray(arr, e);
        fails += rep->r[k].status == MMD_CHECK_FAIL;
    }
    o = cJSON_AddObjectToObject(root, "cost_ns_per_call");
    mmd_json_num(o, "derivatives", rep->ns_derivatives);
    mmd_json_num(o, "outputs", rep->ns_outputs);
    mmd_json_num(o, "velocities", rep->ns_velocities);
    cJSON_AddBoolToObject(root, "conforms", fails == 0);
    return root;
}
