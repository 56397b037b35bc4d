/*
 * call.h -- every call the host makes into a model goes through here:
 * which call is running (the call record, for the messages and for a
 * worker's death), the heartbeat a watcher counts quiet time by, and the
 * guard behind an outputs() buffer.  Outside host/model/ no code calls a
 * descriptor's function pointers itself (test_isolate checks the source):
 * a call made around this layer would be invisible to the watcher, so a
 * hang in it would never time out, and a crash in it would be charged to
 * the call before.
 *
 * Each mmd_model_*() wrapper enters the call record, calls the model,
 * marks the call done and returns the model's own status.
 */
#ifndef MMD_CALL_H
#define MMD_CALL_H

#include <limits.h>
#include <stdatomic.h>
#include <stddef.h>

#include "model/descriptor.h"
#include "model/model.h"
#include "plugin-api.h"

/* Model calls, for the messages. */
enum mmd_call {
    MMD_CALL_HOST = 0, /* none: the host's own code */
    MMD_CALL_LOAD,     /* dlopen and mmd_model_get */
    MMD_CALL_CREATE,
    MMD_CALL_SET_PARAM,
    MMD_CALL_GET_PARAM,
    MMD_CALL_SETUP,
    MMD_CALL_GET_CONSTANTS,
    MMD_CALL_INITIAL_STATE,
    MMD_CALL_VELOCITIES,
    MMD_CALL_DERIVATIVES,
    MMD_CALL_OUTPUTS,
    MMD_CALL_DESTROY,
    MMD_CALL_PARAM_INERT,
    MMD_CALL_STEP_START,
    MMD_CALL_STEP,
    MMD_CALL_STEP_KEEP,
    MMD_CALL_COUNT
};
extern const char *const mmd_call_names[MMD_CALL_COUNT];

/* What a thread or worker is calling now.  `calls` counts model calls
 * made; the parent sees progress when it moves. */
struct mmd_call_rec {
    atomic_int call;        /* enum mmd_call: the last model call entered */
    atomic_int inside;      /* 1 while that call has not returned         */
    atomic_ulong calls;
    atomic_int exit_status; /* exit()'s argument when a model called it */
};

/* The record this thread reports into, or NULL. */
extern _Thread_local struct mmd_call_rec *mmd_call_now;

/* Model calls made anywhere in this process and the workers it forks, in
 * memory the outermost mmd_isolated_run() watches, or NULL: the watcher
 * sees progress however the work inside is laid out (threads with call
 * records of their own, worker processes of their own).  It moves on
 * entry and on return, so it is odd while a call runs: the watcher
 * counts quiet time only then, and a long stretch of the host's own work
 * (writing a big grid's mmd.csv) is never a hang.  That holds while one
 * caller at a time calls the model, as in the work it watches (a study's
 * case on one thread, plugin info, a manoeuvre). */
extern atomic_ulong *mmd_heartbeat;

static inline void mmd_heartbeat_tick(void)
{
    if (mmd_heartbeat)
        atomic_store_explicit(
            mmd_heartbeat,
            atomic_load_explicit(mmd_heartbeat, memory_order_relaxed) + 1,
            memory_order_relaxed);
}

/* Before a model call; mmd_call_done() after it returned.  The
 * mmd_model_*() wrappers below do both; the loader's dlopen and
 * mmd_model_get (MMD_CALL_LOAD) call them directly. */
static inline void mmd_call_enter(int call)
{
    struct mmd_call_rec *r = mmd_call_now;

    if (r) {
        atomic_store_explicit(&r->call, call, memory_order_relaxed);
        atomic_store_explicit(&r->inside, 1, memory_order_relaxed);
        /* one writer: a plain increment, no locked instruction */
        atomic_store_explicit(
            &r->calls,
            atomic_load_explicit(&r->calls, memory_order_relaxed) + 1,
            memory_order_relaxed);
    }
    mmd_heartbeat_tick();
}

static inline void mmd_call_done(void)
{
    struct mmd_call_rec *r = mmd_call_now;

    if (r)
        atomic_store_explicit(&r->inside, 0, memory_order_relaxed);
    mmd_heartbeat_tick();
}

/* "in derivatives" while the call runs, "after outputs" once it returned
 * (a fault found later, e.g. a heap the model damaged). */
void mmd_call_where(const struct mmd_call_rec *r, char *buf, size_t len);

/* Output buffers for outputs(): n doubles followed by a guard the model
 * must leave alone (a model that writes past its outputs would otherwise
 * damage the host's heap unseen).  NULL when out of memory; free() it. */
double *mmd_outputs_alloc(size_t n);
/* 1 if the guard behind y[n] is intact; 0 if the model wrote into it
 * (the guard is then restored for the next call). */
int mmd_outputs_intact(double *y, size_t n);

/* What mmd_model_outputs() returns when the model returned 0 but wrote
 * into the guard behind y: below any status the ABI's models return, and
 * < 0 (an error) to a caller that does not ask. */
#define MMD_MODEL_OVERWROTE INT_MIN

/* ---- The model's functions, as plugin-api.h declares them ---- */

/* A new instance of the model `m` describes: create2(m, ...) when the
 * descriptor has it (ABI 1.2) and it is not NULL, else create(...). */
static inline void *mmd_model_create(const struct mmd_model *m,
                                     const struct mmd_host *host, char *err,
                                     size_t errlen)
{
    void *(*create2)(const struct mmd_model *, const struct mmd_host *,
                     char *, size_t) = MMD_MODEL_FIELD(m, create2);
    void *inst;

    mmd_call_enter(MMD_CALL_CREATE);
    inst = create2 ? create2(m, host, err, errlen)
                   : m->create(host, err, errlen);
    mmd_call_done();
    return inst;
}

static inline void mmd_model_destroy(const struct mmd_model *m, void *inst)
{
    mmd_call_enter(MMD_CALL_DESTROY);
    m->destroy(inst);
    mmd_call_done();
}

static inline int mmd_model_set_param(const struct mmd_model *m, void *inst,
                                      const char *name, const char *value,
                                      char *err, size_t errlen)
{
    int rc;

    mmd_call_enter(MMD_CALL_SET_PARAM);
    rc = m->set_param(inst, name, value, err, errlen);
    mmd_call_done();
    return rc;
}

static inline int mmd_model_get_param(const struct mmd_model *m, void *inst,
                                      const char *name, char *buf,
                                      size_t buflen)
{
    int rc;

    mmd_call_enter(MMD_CALL_GET_PARAM);
    rc = m->get_param(inst, name, buf, buflen);
    mmd_call_done();
    return rc;
}

static inline int mmd_model_setup(const struct mmd_model *m, void *inst,
                                  char *err, size_t errlen)
{
    int rc;

    mmd_call_enter(MMD_CALL_SETUP);
    rc = m->setup(inst, err, errlen);
    mmd_call_done();
    return rc;
}

static inline int mmd_model_get_constants(const struct mmd_model *m,
                                          void *inst, struct mmd_constants *k)
{
    int rc;

    mmd_call_enter(MMD_CALL_GET_CONSTANTS);
    rc = m->get_constants(inst, k);
    mmd_call_done();
    return rc;
}

/* param_inert() when the descriptor has it (ABI 1.3) and it is not
 * NULL, else 0 (the model does not say). */
static inline int mmd_model_param_inert(const struct mmd_model *m,
                                        void *inst, const char *name,
                                        char *why, size_t whylen)
{
    int (*fn)(void *, const char *, char *, size_t) =
        MMD_MODEL_FIELD(m, param_inert);
    int rc;

    if (!fn)
        return 0;
    mmd_call_enter(MMD_CALL_PARAM_INERT);
    rc = fn(inst, name, why, whylen);
    mmd_call_done();
    return rc;
}

/* ---- The per-point functions, on a live instance (model.h) ---- */

static inline int mmd_model_initial_state(const struct mmd_instance *mi,
                                          const struct mmd_op *op, double *x0)
{
    int rc;

    mmd_call_enter(MMD_CALL_INITIAL_STATE);
    rc = mi->m->initial_state(mi->inst, op, x0);
    mmd_call_done();
    return rc;
}

static inline int mmd_model_derivatives(const struct mmd_instance *mi,
                                        double t, const double *x,
                                        const double *u, double *xdot)
{
    int rc;

    mmd_call_enter(MMD_CALL_DERIVATIVES);
    rc = mi->m->derivatives(mi->inst, t, x, u, xdot);
    mmd_call_done();
    return rc;
}

/* outputs() into y, which must come from mmd_outputs_alloc(mi->ny): the
 * model's status, or MMD_MODEL_OVERWROTE if it returned 0 but wrote past
 * y[mi->ny - 1]. */
static inline int mmd_model_outputs(const struct mmd_instance *mi, double t,
                                    const double *x, const double *u,
                                    double *y)
{
    int rc;

    mmd_call_enter(MMD_CALL_OUTPUTS);
    rc = mi->m->outputs(mi->inst, t, x, u, y);
    mmd_call_done();
    if (rc == 0 && !mmd_outputs_intact(y, mi->ny))
        return MMD_MODEL_OVERWROTE;
    return rc;
}

/* outputs() into a buffer without the guard, for a caller that checks
 * what the model wrote itself (plugin check's sentinel probes). */
static inline int mmd_model_outputs_unguarded(const struct mmd_instance *mi,
                                              double t, const double *x,
                                              const double *u, double *y)
{
    int rc;

    mmd_call_enter(MMD_CALL_OUTPUTS);
    rc = mi->m->outputs(mi->inst, t, x, u, y);
    mmd_call_done();
    return rc;
}

/* Whether the model provides velocities() (ABI 1.1, optional). */
static inline int mmd_model_has_velocities(const struct mmd_model *m)
{
    return MMD_MODEL_FIELD(m, velocities) != NULL;
}

/* velocities() into v[3]; only where mmd_model_has_velocities(). */
static inline int mmd_model_velocities(const struct mmd_instance *mi,
                                       const double *x, double *v)
{
    int rc;

    mmd_call_enter(MMD_CALL_VELOCITIES);
    rc = mi->m->velocities(mi->inst, x, v);
    mmd_call_done();
    return rc;
}

/* Whether the model steps itself (ABI 1.3 step(), a co-simulation FMU):
 * the dynamic method then drives it by steps, and nothing may ask it
 * for derivatives. */
static inline int mmd_model_steps(const struct mmd_model *m)
{
    return MMD_MODEL_FIELD(m, step) != NULL;
}

/* Whether a stepping model can keep its state (MMD_STEP_CAN_KEEP). */
static inline int mmd_model_can_keep(const struct mmd_model *m)
{
    return mmd_model_steps(m) && MMD_MODEL_FIELD(m, step_keep) != NULL &&
           (m->step_flags & MMD_STEP_CAN_KEEP);
}

/* step_start() with y from mmd_outputs_alloc(mi->ny). */
static inline int mmd_model_step_start(const struct mmd_instance *mi,
                                       double t, double *x, int kept,
                                       double *y)
{
    int rc;

    mmd_call_enter(MMD_CALL_STEP_START);
    rc = mi->m->step_start(mi->inst, t, x, kept, y);
    mmd_call_done();
    if (rc == 0 && !mmd_outputs_intact(y, mi->ny))
        return MMD_MODEL_OVERWROTE;
    return rc;
}

/* step() with y from mmd_outputs_alloc(mi->ny): the model's status, or
 * MMD_MODEL_OVERWROTE as for mmd_model_outputs(). */
static inline int mmd_model_step(const struct mmd_instance *mi, double h,
                                 const double *u, double *x, double *y)
{
    int rc;

    mmd_call_enter(MMD_CALL_STEP);
    rc = mi->m->step(mi->inst, h, u, x, y);
    mmd_call_done();
    if (rc == 0 && !mmd_outputs_intact(y, mi->ny))
        return MMD_MODEL_OVERWROTE;
    return rc;
}

static inline int mmd_model_step_keep(const struct mmd_instance *mi)
{
    int rc;

    mmd_call_enter(MMD_CALL_STEP_KEEP);
    rc = mi->m->step_keep(mi->inst);
    mmd_call_done();
    return rc;
}

#endif
