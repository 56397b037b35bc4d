/*
 * fmu_inst.c -- the instances of an open FMU: the descriptor's functions,
 * which move numbers between the host's arrays and the FMU through its
 * FMI version's table (fmi_ops.h), each set skipped when the FMU already
 * holds the value.
 */
#include "model/fmu/fmu_bridge.h"
#include "model/fmu/fmu_inst.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/log.h"
#include "base/num.h"
#include "base/mem.h"


int mmd_fmu_inst_status(struct fmu_inst *I, fmi2Status s, const char *call)
{
    char msg[700];

    if (s == fmi2OK || s == fmi2Warning)
        return 0;
    if (s == fmi2Discard)
        return 1;
    I->failed = s == fmi2Fatal ? 2 : 1;
    I->ready = 0;
    snprintf(msg, sizeof msg, "%s returned %s%s%s%s", call,
             I->f->ops->prefix,
             s == fmi2Error ? "Error" : s == fmi2Fatal ? "Fatal" : "Pending",
             I->last_error[0] ? ": " : "", I->last_error);
    if (I->host && I->host->log)
        I->host->log(I->host->host_data, MMD_LOG_ERROR, msg);
    return -1;
}

/* The calls an instance makes, named in the version's own words. */

static int x_set_time(struct fmu_inst *I, double t)
{
    return mmd_fmu_inst_status(I, OPS(I)->set_time(&I->fi, t),
                     NAME(I, MMD_FMI_SET_TIME));
}

static int x_set_states(struct fmu_inst *I, const double *x, size_t n)
{
    return mmd_fmu_inst_status(I, OPS(I)->set_states(&I->fi, x, n),
                     NAME(I, MMD_FMI_SET_STATES));
}

static int x_get_states(struct fmu_inst *I, double *x, size_t n)
{
    return mmd_fmu_inst_status(I, OPS(I)->get_states(&I->fi, x, n),
                     NAME(I, MMD_FMI_GET_STATES));
}

static int x_get_derivatives(struct fmu_inst *I, double *dx, size_t n)
{
    return mmd_fmu_inst_status(I, OPS(I)->get_derivatives(&I->fi, dx, n),
                     NAME(I, MMD_FMI_GET_DERIVATIVES));
}

static int x_set_real(struct fmu_inst *I, const unsigned *vr, size_t n,
                      const double *v)
{
    return mmd_fmu_inst_status(I, OPS(I)->set_reals(&I->fi, vr, n, v),
                     NAME(I, MMD_FMI_SET_REALS));
}

int mmd_fmu_inst_get_real(struct fmu_inst *I, const unsigned *vr, size_t n,
                          double *v)
{
    if (n == 0)
        return 0;
    return mmd_fmu_inst_status(I, OPS(I)->get_reals(&I->fi, vr, n, v),
                     NAME(I, MMD_FMI_GET_REALS));
}

int mmd_fmu_inst_reset(struct fmu_inst *I)
{
    return mmd_fmu_inst_status(I, OPS(I)->reset(&I->fi), NAME(I, MMD_FMI_RESET));
}

/* The FMU's log (struct mmd_fmi_instance's log, ctx the instance). */
static void log_text(void *ctx, fmi2Status status, const char *category,
                     const char *text)
{
    struct fmu_inst *I = ctx;
    char line[700];
    int level = status >= fmi2Error    ? MMD_LOG_ERROR
                : status == fmi2Warning ? MMD_LOG_WARNING
                                        : MMD_LOG_DEBUG;

    if (status >= fmi2Error)
        snprintf(I->last_error, sizeof I->last_error, "%s", text);
    if (level > mmd_log_verbosity() && level > MMD_LOG_WARNING)
        return;
    snprintf(line, sizeof line, "FMU [%s] %s", category ? category : "",
             text);
    if (I->host && I->host->log)
        I->host->log(I->host->host_data, level, line);
}

/* A call of the table whose status fails the set-up with its name. */
#define CALL(I, expr, call)                                                \
    do {                                                                   \
        const char *name_ = NAME(I, call);                                 \
        int rc_ = mmd_fmu_inst_status((I), (expr), name_);                           \
        if (rc_ != 0) {                                                    \
            mmd_errf(err, errlen, "%s failed%s%s", name_,                  \
                     (I)->last_error[0] ? ": " : "", (I)->last_error);     \
            return rc_ < 0 ? -1 : 1;                                       \
        }                                                                  \
    } while (0)

/* The standard inputs u[] as the FMU's inputs. */
static void inputs_of(const struct mmd_fmu *f, const double *u, double *out)
{
    for (size_t j = 0; j < f->nin; j++)
        out[j] = mmd_map_expr_eval(&f->in_expr[j], u);
}

/* A call that returned rc != 0 fails the set-up with its name. */
#define TRY(I, expr, call)                                                 \
    do {                                                                   \
        int rc_ = (expr);                                                  \
        if (rc_ != 0) {                                                    \
            mmd_errf(err, errlen, "%s failed%s%s", NAME(I, call),          \
                     (I)->last_error[0] ? ": " : "", (I)->last_error);     \
            return rc_ < 0 ? -1 : 1;                                       \
        }                                                                  \
    } while (0)

static int set_params(struct fmu_inst *I, char *err, size_t errlen)
{
    struct mmd_fmu *f = I->f;

    for (size_t i = 0; i < f->np; i++) {
        const struct mmd_fmu_var *v = &f->md.v[f->pvar[i]];
        fmi2ValueReference vr = v->vr;
        if (v->type == MMD_FMU_REAL)
            TRY(I, x_set_real(I, &vr, 1, &I->p[i]), MMD_FMI_SET_REALS);
        else if (v->type == MMD_FMU_INTEGER)
            CALL(I, OPS(I)->set_integer(&I->fi, vr, (int)I->p[i]),
                 MMD_FMI_SET_INTEGER);
        else
            CALL(I, OPS(I)->set_boolean(&I->fi, vr, I->p[i] != 0),
                 MMD_FMI_SET_BOOLEAN);
    }
    return 0;
}

/* Bounds the event iteration after initialization: a model that keeps
 * asking for new discrete states this often never settles. */
#define MAX_EVENT_ITERATIONS 100

/* Instantiated -> initialization mode (parameters before, inputs at zero
 * inside) -> event mode -> continuous-time mode. */
static int initialize(struct fmu_inst *I, const double *xstart, char *err,
                      size_t errlen)
{
    struct mmd_fmu *f = I->f;
    double u0[MMD_NUM_INPUTS] = {0};
    int n = 0, again = 1, stop = 0;

    if (OPS(I)->setup_experiment)
        CALL(I, OPS(I)->setup_experiment(&I->fi), MMD_FMI_SETUP_EXPERIMENT);
    if (set_params(I, err, errlen) != 0)
        return -1;
    /* A Co-Simulation restart from a state: the start values of the
     * states that have one (settable before initialization, as a start
     * value with initial exact or approx is); the others start where the
     * FMU starts them. */
    for (size_t i = 0; xstart && i < f->nxf; i++)
        if (f->md.v[f->md.state[i]].start_text)
            TRY(I, x_set_real(I, &I->svr[i], 1, &xstart[i]),
                MMD_FMI_SET_REALS);
    CALL(I, OPS(I)->enter_init(&I->fi), MMD_FMI_ENTER_INIT);
    inputs_of(f, u0, I->inv);
    if (f->nin)
        TRY(I, x_set_real(I, f->in_vr, f->nin, I->inv), MMD_FMI_SET_REALS);
    CALL(I, OPS(I)->exit_init(&I->fi), MMD_FMI_EXIT_INIT);
    if (f->md.cosim) {   /* stepping mode: the FMU handles its events */
        I->tcs = 0.0;
        return 0;
    }
    while (again) {
        if (++n > MAX_EVENT_ITERATIONS) {
            mmd_errf(err, errlen, "the event iteration after initialization did "
                              "not settle in %d rounds",
                 MAX_EVENT_ITERATIONS);
            return -1;
        }
        CALL(I, OPS(I)->update_discrete(&I->fi, &again, &stop),
             MMD_FMI_UPDATE_DISCRETE);
        if (stop) {
            mmd_errf(err, errlen, "the FMU asked to terminate at initialization");
            return -1;
        }
    }
    CALL(I, OPS(I)->enter_continuous(&I->fi), MMD_FMI_ENTER_CONTINUOUS);
    return 0;
}

int mmd_fmu_inst_setup(struct fmu_inst *I, const double *xstart, char *err,
                       size_t errlen)
{
    struct mmd_fmu *f = I->f;
    double kv[N_K], *kr;

    I->ready = 0;
    I->have_t = I->have_x = I->have_in = 0;
    I->last_error[0] = '\0';
    if (I->failed == 2) {
        mmd_errf(err, errlen, "the FMU returned %sFatal before: no further "
                          "calls",
             f->ops->prefix);
        return -1;
    }
    if (initialize(I, xstart, err, errlen) != 0)
        return -1;
    if (f->nxf && f->md.cosim)
        TRY(I, mmd_fmu_inst_get_real(I, I->svr, f->nxf, xstart ? I->xf : I->x0f),
            MMD_FMI_GET_REALS);
    else if (f->nxf)
        TRY(I, x_get_states(I, I->x0f, f->nxf), MMD_FMI_GET_STATES);
    if (!xstart)
        memcpy(I->xf, I->x0f, f->nxf * sizeof *I->xf);
    kr = mmd_xcalloc(f->k_refs.n + 1, sizeof *kr);
    if (!kr) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    if (mmd_fmu_inst_get_real(I, f->k_refs.vr, f->k_refs.n, kr) != 0) {
        mmd_errf(err, errlen, "%s of the constants failed%s%s",
             NAME(I, MMD_FMI_GET_REALS),
             I->last_error[0] ? ": " : "", I->last_error);
        free(kr);
        return -1;
    }
    for (int k = 0; k < N_K; k++)
        kv[k] = mmd_map_expr_eval(&f->k[k], kr);
    free(kr);
    I->k = (struct mmd_constants){kv[K_MASS],  kv[K_WHEELBASE], kv[K_CG],
                                  kv[K_IZ],    kv[K_RATIO],     kv[K_RADIUS],
                                  kv[K_TRACK], kv[K_WIDTH]};
    I->ready = 1;
    I->failed = 0;
    return 0;
}

static void inst_free(struct fmu_inst *I)
{
    if (I->fi.c)
        OPS(I)->free_instance(&I->fi);
    free(I->p);
    free(I->xf);
    free(I->x0f);
    free(I->xset);
    free(I->dxf);
    free(I->inv);
    free(I->inset);
    free(I->outv);
    free(I->velv);
    free(I->svr);
    free(I);
}

static void *fmu_create(struct mmd_fmu *f, const struct mmd_host *host,
                        char *err, size_t errlen)
{
    struct fmu_inst *I;
    size_t nxf;

    if (!f) {
        mmd_errf(err, errlen, "FMU bridge: no FMU behind this descriptor");
        return NULL;
    }
    nxf = f->nxf + 1;
    pthread_mutex_lock(&f->lock);
    if (f->md.once_per_process && f->live > 0) {
        pthread_mutex_unlock(&f->lock);
        mmd_errf(err, errlen,
             "%s: canBeInstantiatedOnlyOncePerProcess, and an instance is "
             "alive: one instance at a time (-j 1)",
             f->fmu_path);
        return NULL;
    }
    f->live++;
    pthread_mutex_unlock(&f->lock);

    I = mmd_xcalloc(1, sizeof *I);
    if (I) {
        I->f = f;
        I->host = host;
        I->p = mmd_xcalloc(f->np + 1, sizeof *I->p);
        I->xf = mmd_xcalloc(nxf, sizeof *I->xf);
        I->x0f = mmd_xcalloc(nxf, sizeof *I->x0f);
        I->xset = mmd_xcalloc(nxf, sizeof *I->xset);
        I->dxf = mmd_xcalloc(nxf, sizeof *I->dxf);
        I->inv = mmd_xcalloc(f->nin + 1, sizeof *I->inv);
        I->inset = mmd_xcalloc(f->nin + 1, sizeof *I->inset);
        I->outv = mmd_xcalloc(f->out_refs.n + 1, sizeof *I->outv);
        I->velv = mmd_xcalloc(f->vel_refs.n + 1, sizeof *I->velv);
        I->svr = mmd_xcalloc(nxf, sizeof *I->svr);
    }
    if (!I || !I->p || !I->xf || !I->x0f || !I->xset || !I->dxf || !I->inv ||
        !I->inset || !I->outv || !I->velv || !I->svr) {
        mmd_nomem_printf(err, errlen, "out of memory");
        goto fail;
    }
    for (size_t i = 0; i < f->np; i++)
        I->p[i] = f->md.v[f->pvar[i]].start;
    I->fi.ops = f->ops;
    I->fi.bin = f->bin;
    I->fi.log = log_text;
    I->fi.log_ctx = I;
    I->fi.cosim = f->md.cosim;
    for (size_t i = 0; i < f->nxf; i++)
        I->svr[i] = f->md.v[f->md.state[i]].vr;
    if (f->ops->instantiate(&I->fi, f->name, f->md.guid, f->uri,
                            mmd_log_verbosity() >= MMD_LOG_DEBUG) != 0) {
        mmd_errf(err, errlen, "%s failed%s%s", NAME(I, MMD_FMI_INSTANTIATE),
             I->last_error[0] ? ": " : "", I->last_error);
        goto fail;
    }
    return I;
fail:
    if (I)
        inst_free(I);
    pthread_mutex_lock(&f->lock);
    f->live--;
    pthread_mutex_unlock(&f->lock);
    return NULL;
}

static void fmu_destroy(void *inst)
{
    struct fmu_inst *I = inst;
    struct mmd_fmu *f = I->f;

    inst_free(I);
    pthread_mutex_lock(&f->lock);
    f->live--;
    pthread_mutex_unlock(&f->lock);
}

static long param_index(const struct mmd_fmu *f, const char *name)
{
    for (size_t i = 0; i < f->np; i++)
        if (strcmp(f->params[i].name, name) == 0)
            return (long)i;
    return -1;
}

static int fmu_set_param(void *inst, const char *name, const char *value,
                         char *err, size_t errlen)
{
    struct fmu_inst *I = inst;
    long i = param_index(I->f, name);
    const struct mmd_param *p;
    double v;

    if (i < 0) {
        mmd_errf(err, errlen, "unknown parameter '%s'", name);
        return -1;
    }
    p = &I->f->params[i];
    if (p->kind == MMD_PARAM_CHOICE) {
        if (strcmp(value, "true") && strcmp(value, "false")) {
            mmd_errf(err, errlen, "%s: '%s' is not true or false", name, value);
            return -1;
        }
        I->p[i] = strcmp(value, "true") == 0;
        return 0;
    }
    if (mmd_num_parse_as(value, MMD_NUM_BLANKS, &v) < 0 ||
        v < p->min || v > p->max) {
        mmd_errf(err, errlen, "%s: '%s' is not a number in [%g, %g]", name, value,
             p->min, p->max);
        return -1;
    }
    if (I->f->md.v[I->f->pvar[i]].type == MMD_FMU_INTEGER &&
        (v != floor(v) || fabs(v) > 2147483647.0)) {
        mmd_errf(err, errlen, "%s: '%s' is not an integer", name, value);
        return -1;
    }
    I->p[i] = v;
    return 0;
}

static int fmu_get_param(void *inst, const char *name, char *buf,
                         size_t buflen)
{
    struct fmu_inst *I = inst;
    long i = param_index(I->f, name);
    int n;

    if (i < 0)
        return -1;
    if (I->f->params[i].kind == MMD_PARAM_CHOICE)
        n = snprintf(buf, buflen, "%s", I->p[i] != 0 ? "true" : "false");
    else /* %.17g: set_param() reads back the same double */
        n = snprintf(buf, buflen, "%.17g", I->p[i]);
    /* a value that does not fit is an error, never truncated */
    return n >= 0 && (size_t)n < buflen ? 0 : -1;
}

static int fmu_setup(void *inst, char *err, size_t errlen)
{
    struct fmu_inst *I = inst;

    if (I->ready || I->failed == 1) {
        I->last_error[0] = '\0';
        TRY(I, mmd_fmu_inst_reset(I), MMD_FMI_RESET);
    }
    I->kept = 0;
    return mmd_fmu_inst_setup(I, NULL, err, errlen) == 0 ? 0 : -1;
}

static int fmu_get_constants(void *inst, struct mmd_constants *c)
{
    struct fmu_inst *I = inst;

    if (!I->ready)
        return -1;
    *c = I->k;
    return 0;
}

static int fmu_initial_state(void *inst, const struct mmd_op *op, double *x0)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    double ov[N_OP];

    ov[OP_VX] = op->speed * cos(op->beta);
    ov[OP_VY] = op->speed * sin(op->beta);
    ov[OP_R] = op->yaw_rate;
    ov[OP_SPEED] = op->speed;
    ov[OP_BETA] = op->beta;
    ov[OP_STEER] = op->steer;
    for (size_t i = 0; i < f->nx; i++) {
        const struct mmd_map_expr *e = &f->x_init[f->shown[i]];
        x0[i] = isnan(e->offset) ? I->x0f[f->shown[i]]
                                 : mmd_map_expr_eval(e, ov);
    }
    return 0;
}

/* After an Error status the instance is reset and set up again once. */
static int usable(struct fmu_inst *I)
{
    char err[512];

    if (I->ready)
        return 0;
    if (I->failed == 2)
        return -1;
    I->last_error[0] = '\0';
    if (mmd_fmu_inst_reset(I) != 0 ||
        mmd_fmu_inst_setup(I, NULL, err, sizeof err) != 0) {
        if (I->host && I->host->log)
            I->host->log(I->host->host_data, MMD_LOG_ERROR, err);
        return -1;
    }
    return 0;
}

/* Time and states into the FMU, each only if it changed. */
static int push_states(struct fmu_inst *I, double t, const double *x)
{
    const struct mmd_fmu *f = I->f;
    int rc;

    if (!I->have_t || t != I->tset) {
        if ((rc = x_set_time(I, t)) != 0)
            return rc;
        I->tset = t;
        I->have_t = 1;
    }
    for (size_t i = 0; i < f->nx; i++)
        I->xf[f->shown[i]] = x[i];
    if (!I->have_x || memcmp(I->xf, I->xset, f->nxf * sizeof *I->xf)) {
        I->have_x = 0;
        rc = x_set_states(I, I->xf, f->nxf);
        if (rc != 0)
            return rc;
        memcpy(I->xset, I->xf, f->nxf * sizeof *I->xf);
        I->have_x = 1;
    }
    return 0;
}

int mmd_fmu_inst_push_inputs(struct fmu_inst *I, const double *u)
{
    const struct mmd_fmu *f = I->f;
    int rc;

    inputs_of(f, u, I->inv);
    if (I->have_in && !memcmp(I->inv, I->inset, f->nin * sizeof *I->inv))
        return 0;
    I->have_in = 0;
    rc = x_set_real(I, f->in_vr, f->nin, I->inv);
    if (rc != 0)
        return rc;
    memcpy(I->inset, I->inv, f->nin * sizeof *I->inv);
    I->have_in = 1;
    return 0;
}

static int fmu_derivatives(void *inst, double t, const double *x,
                           const double *u, double *xdot)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    int rc;

    if (usable(I) < 0)
        return -1;
    if ((rc = push_states(I, t, x)) != 0 || (rc = mmd_fmu_inst_push_inputs(I, u)) != 0)
        return rc;
    rc = x_get_derivatives(I, I->dxf, f->nxf);
    if (rc != 0)
        return rc;
    for (size_t i = 0; i < f->nx; i++)
        xdot[i] = I->dxf[f->shown[i]];
    return 0;
}

static int fmu_outputs(void *inst, double t, const double *x,
                       const double *u, double *y)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    int rc;

    if (usable(I) < 0)
        return -1;
    if ((rc = push_states(I, t, x)) != 0 || (rc = mmd_fmu_inst_push_inputs(I, u)) != 0)
        return rc;
    rc = mmd_fmu_inst_get_real(I, f->out_refs.vr, f->out_refs.n, I->outv);
    if (rc != 0)
        return rc;
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
        y[k] = mmd_map_expr_eval(&f->out[k], I->outv);
    for (size_t j = 0; j < f->nextra; j++)
        y[MMD_NUM_STD_OUTPUTS + j] = I->outv[f->extra_ref[j]];
    return 0;
}

static int fmu_velocities(void *inst, const double *x, double *v)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    int rc;

    if (usable(I) < 0)
        return -1;
    if ((rc = push_states(I, I->have_t ? I->tset : 0.0, x)) != 0)
        return rc;
    rc = mmd_fmu_inst_get_real(I, f->vel_refs.vr, f->vel_refs.n, I->velv);
    if (rc != 0)
        return rc;
    for (int k = 0; k < 3; k++)
        v[k] = mmd_map_expr_eval(&f->vel[k], I->velv);
    return 0;
}

/* ------------------------------------------------------------------ */
/* create2(): each open FMU's descriptor lives inside its struct mmd_fmu,
 * so the descriptor the host calls through leads back to its FMU. */

static void *fmu_create2(const struct mmd_model *self,
                         const struct mmd_host *host, char *err,
                         size_t errlen)
{
    struct mmd_fmu *f =
        self ? (struct mmd_fmu *)((uintptr_t)self -
                                  offsetof(struct mmd_fmu, model))
             : NULL;

    return fmu_create(f, host, err, errlen);
}

void mmd_fmu_inst_functions(struct mmd_model *m, int cosim)
{
    m->create = NULL;
    m->destroy = fmu_destroy;
    m->set_param = fmu_set_param;
    m->get_param = fmu_get_param;
    m->setup = fmu_setup;
    m->get_constants = fmu_get_constants;
    m->initial_state = fmu_initial_state;
    m->derivatives = fmu_derivatives;
    m->outputs = fmu_outputs;
    m->velocities = fmu_velocities;
    m->create2 = fmu_create2;
    if (cosim) {
        m->derivatives = mmd_fmu_cs_derivatives;
        m->outputs = mmd_fmu_cs_outputs;
        m->velocities = NULL;
        m->step_start = mmd_fmu_cs_step_start;
        m->step = mmd_fmu_cs_step;
        m->step_keep = mmd_fmu_cs_step_keep;
    }
}
