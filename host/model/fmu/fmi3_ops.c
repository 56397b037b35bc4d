/*
 * fmi3_ops.c -- FMI 3.0 Model Exchange and Co-Simulation behind struct
 * mmd_fmi_ops (fmi_ops.h).  Its status values are FMI 2.0's first five.
 * Co-Simulation is instantiated without event mode and without early
 * return, so after initialization the FMU is in step mode throughout.
 */
#include "model/fmu/fmi_ops.h"

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/fmu/fmi3.h"
#include "base/log.h"
#include "base/mem.h"

/* The FMI 3.0 functions the bridge calls. */
struct mmd_fmi_binary {
    fmi3GetVersionTYPE *getVersion;
    fmi3InstantiateModelExchangeTYPE *instantiate;
    fmi3InstantiateCoSimulationTYPE *instantiateCS;
    fmi3DoStepTYPE *doStep;
    fmi3GetFMUStateTYPE *getFMUState;
    fmi3SetFMUStateTYPE *setFMUState;
    fmi3FreeFMUStateTYPE *freeFMUState;
    fmi3FreeInstanceTYPE *freeInstance;
    fmi3EnterInitializationModeTYPE *enterInitializationMode;
    fmi3ExitInitializationModeTYPE *exitInitializationMode;
    fmi3ResetTYPE *reset;
    fmi3GetFloat64TYPE *getFloat64;
    fmi3SetFloat64TYPE *setFloat64;
    fmi3SetInt32TYPE *setInt32;
    fmi3SetBooleanTYPE *setBoolean;
    fmi3UpdateDiscreteStatesTYPE *updateDiscreteStates;
    fmi3EnterContinuousTimeModeTYPE *enterContinuousTimeMode;
    fmi3SetTimeTYPE *setTime;
    fmi3SetContinuousStatesTYPE *setContinuousStates;
    fmi3GetContinuousStateDerivativesTYPE *getDerivatives;
    fmi3GetContinuousStatesTYPE *getContinuousStates;
};

static int bind(struct mmd_fmi_binary **out, void *dl, const char *so,
                int cosim, int can_state, char *why, size_t whylen)
{
    struct mmd_fmi_binary *b;
    const char *v;

    *out = NULL;
    b = mmd_xcalloc(1, sizeof *b);
    if (!b) {
        mmd_nomem_printf(why, whylen, "out of memory");
        return -1;
    }
    const struct {
        const char *name;
        void **slot;
        int need;   /* 0 both, 1 ME, 2 CS, 3 CS with the FMU state */
    } sym[] = {
        {"fmi3GetVersion", (void **)&b->getVersion},
        {"fmi3InstantiateModelExchange", (void **)&b->instantiate, 1},
        {"fmi3FreeInstance", (void **)&b->freeInstance},
        {"fmi3EnterInitializationMode",
         (void **)&b->enterInitializationMode},
        {"fmi3ExitInitializationMode", (void **)&b->exitInitializationMode},
        {"fmi3Reset", (void **)&b->reset},
        {"fmi3GetFloat64", (void **)&b->getFloat64},
        {"fmi3SetFloat64", (void **)&b->setFloat64},
        {"fmi3SetInt32", (void **)&b->setInt32},
        {"fmi3SetBoolean", (void **)&b->setBoolean},
        {"fmi3UpdateDiscreteStates", (void **)&b->updateDiscreteStates, 1},
        {"fmi3EnterContinuousTimeMode",
         (void **)&b->enterContinuousTimeMode, 1},
        {"fmi3SetTime", (void **)&b->setTime, 1},
        {"fmi3SetContinuousStates", (void **)&b->setContinuousStates, 1},
        {"fmi3GetContinuousStateDerivatives", (void **)&b->getDerivatives, 1},
        {"fmi3GetContinuousStates", (void **)&b->getContinuousStates, 1},
        {"fmi3InstantiateCoSimulation", (void **)&b->instantiateCS, 2},
        {"fmi3DoStep", (void **)&b->doStep, 2},
        {"fmi3GetFMUState", (void **)&b->getFMUState, 3},
        {"fmi3SetFMUState", (void **)&b->setFMUState, 3},
        {"fmi3FreeFMUState", (void **)&b->freeFMUState, 3},
    };

    for (size_t i = 0; i < sizeof sym / sizeof sym[0]; i++) {
        int need = sym[i].need == 0 ||
                   (sym[i].need == 1 && !cosim) ||
                   (sym[i].need == 2 && cosim) ||
                   (sym[i].need == 3 && cosim && can_state);
        if (!need)
            continue;
        *sym[i].slot = dlsym(dl, sym[i].name);
        if (!*sym[i].slot) {
            mmd_errf(why, whylen, "%s does not export %s", so, sym[i].name);
            free(b);
            return -1;
        }
    }
    v = b->getVersion();
    if (!v || strncmp(v, "3.", 2) != 0) {
        mmd_errf(why, whylen, "fmi3GetVersion() says \"%s\", not \"3.x\"",
                 v ? v : "(null)");
        free(b);
        return -1;
    }
    *out = b;
    return 0;
}

static void unbind(struct mmd_fmi_binary *b)
{
    free(b);
}

/* FMI 3.0 takes the resources folder as a plain path. */
static void resource_location(const char *dir, char *out, size_t outlen)
{
    snprintf(out, outlen, "%s/resources/", dir);
}

/* FMI 3.0's logger takes the message as it is. */
static void logger(fmi3InstanceEnvironment env, fmi3Status status,
                   fmi3String category, fmi3String message)
{
    struct mmd_fmi_instance *in = env;

    if (in && message)
        in->log(in->log_ctx, (fmi2Status)status, category, message);
}

static int instantiate(struct mmd_fmi_instance *in, const char *name,
                       const char *token, const char *resources,
                       int debug_logging)
{
    if (in->cosim)
        in->c = in->bin->instantiateCS(name, token, resources, false,
                                       debug_logging != 0, false, false,
                                       NULL, 0, in, logger, NULL);
    else
        in->c = in->bin->instantiate(name, token, resources, false,
                                     debug_logging != 0, in, logger);
    return in->c ? 0 : -1;
}

static void free_instance(struct mmd_fmi_instance *in)
{
    if (in->c && in->state && in->bin->freeFMUState)
        in->bin->freeFMUState(in->c, &in->state);
    in->state = NULL;
    if (in->c)
        in->bin->freeInstance(in->c);
    in->c = NULL;
}

static fmi2Status enter_init(struct mmd_fmi_instance *in)
{
    return (fmi2Status)in->bin->enterInitializationMode(in->c, false, 0.0,
                                                        0.0, false, 0.0);
}

static fmi2Status exit_init(struct mmd_fmi_instance *in)
{
    return (fmi2Status)in->bin->exitInitializationMode(in->c);
}

static fmi2Status update_discrete(struct mmd_fmi_instance *in, int *again,
                                  int *stop)
{
    fmi3Boolean need = false, term = false, nom, val, tdef;
    fmi3Float64 tnext;
    fmi3Status s = in->bin->updateDiscreteStates(in->c, &need, &term, &nom,
                                                 &val, &tdef, &tnext);

    *again = need;
    *stop = term;
    return (fmi2Status)s;
}

static fmi2Status enter_continuous(struct mmd_fmi_instance *in)
{
    return (fmi2Status)in->bin->enterContinuousTimeMode(in->c);
}

static fmi2Status reset(struct mmd_fmi_instance *in)
{
    return (fmi2Status)in->bin->reset(in->c);
}

static fmi2Status set_time(struct mmd_fmi_instance *in, double t)
{
    return (fmi2Status)in->bin->setTime(in->c, t);
}

static fmi2Status set_states(struct mmd_fmi_instance *in, const double *x,
                             size_t n)
{
    return (fmi2Status)in->bin->setContinuousStates(in->c, x, n);
}

static fmi2Status get_states(struct mmd_fmi_instance *in, double *x,
                             size_t n)
{
    return (fmi2Status)in->bin->getContinuousStates(in->c, x, n);
}

static fmi2Status get_derivatives(struct mmd_fmi_instance *in, double *dx,
                                  size_t n)
{
    return (fmi2Status)in->bin->getDerivatives(in->c, dx, n);
}

static fmi2Status set_reals(struct mmd_fmi_instance *in, const unsigned *vr,
                            size_t n, const double *v)
{
    return (fmi2Status)in->bin->setFloat64(in->c, vr, n, v, n);
}

static fmi2Status get_reals(struct mmd_fmi_instance *in, const unsigned *vr,
                            size_t n, double *v)
{
    return (fmi2Status)in->bin->getFloat64(in->c, vr, n, v, n);
}

static fmi2Status set_integer(struct mmd_fmi_instance *in, unsigned vr,
                              int v)
{
    fmi3ValueReference r = vr;
    fmi3Int32 x = v;

    return (fmi2Status)in->bin->setInt32(in->c, &r, 1, &x, 1);
}

static fmi2Status set_boolean(struct mmd_fmi_instance *in, unsigned vr,
                              int v)
{
    fmi3ValueReference r = vr;
    fmi3Boolean x = v != 0;

    return (fmi2Status)in->bin->setBoolean(in->c, &r, 1, &x, 1);
}

/* One step in step mode: an FMU that asks for event handling or to
 * terminate, or returns early, has not taken the step mmd asked for. */
static fmi2Status do_step(struct mmd_fmi_instance *in, double t, double h)
{
    fmi3Boolean event = false, stop = false, early = false;
    fmi3Float64 last = t;
    fmi3Status s = in->bin->doStep(in->c, t, h, false, &event, &stop,
                                   &early, &last);

    if (s <= fmi3Warning && (stop || early))
        return fmi2Error;
    return (fmi2Status)s;
}

static fmi2Status get_state(struct mmd_fmi_instance *in)
{
    return (fmi2Status)in->bin->getFMUState(in->c, &in->state);
}

static fmi2Status set_state(struct mmd_fmi_instance *in)
{
    return (fmi2Status)in->bin->setFMUState(in->c, in->state);
}

const struct mmd_fmi_ops mmd_fmi3_ops = {
    .major = 3,
    .prefix = "fmi3",
    .platform = "x86_64-linux",
    .token_name = "instantiationToken",
    .name = {
        [MMD_FMI_INSTANTIATE] = "fmi3InstantiateModelExchange",
        [MMD_FMI_SETUP_EXPERIMENT] = "",
        [MMD_FMI_ENTER_INIT] = "fmi3EnterInitializationMode",
        [MMD_FMI_EXIT_INIT] = "fmi3ExitInitializationMode",
        [MMD_FMI_UPDATE_DISCRETE] = "fmi3UpdateDiscreteStates",
        [MMD_FMI_ENTER_CONTINUOUS] = "fmi3EnterContinuousTimeMode",
        [MMD_FMI_RESET] = "fmi3Reset",
        [MMD_FMI_SET_TIME] = "fmi3SetTime",
        [MMD_FMI_SET_STATES] = "fmi3SetContinuousStates",
        [MMD_FMI_GET_STATES] = "fmi3GetContinuousStates",
        [MMD_FMI_GET_DERIVATIVES] = "fmi3GetContinuousStateDerivatives",
        [MMD_FMI_SET_REALS] = "fmi3SetFloat64",
        [MMD_FMI_GET_REALS] = "fmi3GetFloat64",
        [MMD_FMI_SET_INTEGER] = "fmi3SetInt32",
        [MMD_FMI_SET_BOOLEAN] = "fmi3SetBoolean",
        [MMD_FMI_DO_STEP] = "fmi3DoStep",
        [MMD_FMI_GET_STATE] = "fmi3GetFMUState",
        [MMD_FMI_SET_STATE] = "fmi3SetFMUState",
    },
    .bind = bind,
    .unbind = unbind,
    .resource_location = resource_location,
    .instantiate = instantiate,
    .free_instance = free_instance,
    .setup_experiment = NULL, /* fmi3EnterInitializationMode takes them */
    .enter_init = enter_init,
    .exit_init = exit_init,
    .update_discrete = update_discrete,
    .enter_continuous = enter_continuous,
    .reset = reset,
    .set_time = set_time,
    .set_states = set_states,
    .get_states = get_states,
    .get_derivatives = get_derivatives,
    .set_reals = set_reals,
    .get_reals = get_reals,
    .set_integer = set_integer,
    .set_boolean = set_boolean,
    .do_step = do_step,
    .get_state = get_state,
    .set_state = set_state,
};
