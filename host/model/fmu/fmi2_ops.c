/*
 * fmi2_ops.c -- FMI 2.0 Model Exchange and Co-Simulation behind struct
 * mmd_fmi_ops (fmi_ops.h).
 */
#include "model/fmu/fmi_ops.h"

#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/fmu/fmi2.h"
#include "base/log.h"
#include "base/mem.h"

/* The FMI 2.0 functions the bridge calls. */
struct mmd_fmi_binary {
    fmi2GetTypesPlatformTYPE *getTypesPlatform;
    fmi2GetVersionTYPE *getVersion;
    fmi2SetDebugLoggingTYPE *setDebugLogging;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *getReal;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2NewDiscreteStatesTYPE *newDiscreteStates;
    fmi2EnterContinuousTimeModeTYPE *enterContinuousTimeMode;
    fmi2SetTimeTYPE *setTime;
    fmi2SetContinuousStatesTYPE *setContinuousStates;
    fmi2GetDerivativesTYPE *getDerivatives;
    fmi2GetContinuousStatesTYPE *getContinuousStates;
    fmi2DoStepTYPE *doStep;
    fmi2GetFMUstateTYPE *getFMUstate;
    fmi2SetFMUstateTYPE *setFMUstate;
    fmi2FreeFMUstateTYPE *freeFMUstate;
};

static int bind(struct mmd_fmi_binary **out, void *dl, const char *so,
                int cosim, int can_state, char *why, size_t whylen)
{
    struct mmd_fmi_binary *b = mmd_xcalloc(1, sizeof *b);
    const char *v;

    *out = NULL;
    if (!b) {
        mmd_nomem_printf(why, whylen, "out of memory");
        return -1;
    }
    const struct {
        const char *name;
        void **slot;
        int need;   /* 0 both, 1 ME, 2 CS, 3 CS with the FMU state */
    } sym[] = {
        {"fmi2GetTypesPlatform", (void **)&b->getTypesPlatform},
        {"fmi2GetVersion", (void **)&b->getVersion},
        {"fmi2SetDebugLogging", (void **)&b->setDebugLogging},
        {"fmi2Instantiate", (void **)&b->instantiate},
        {"fmi2FreeInstance", (void **)&b->freeInstance},
        {"fmi2SetupExperiment", (void **)&b->setupExperiment},
        {"fmi2EnterInitializationMode",
         (void **)&b->enterInitializationMode},
        {"fmi2ExitInitializationMode", (void **)&b->exitInitializationMode},
        {"fmi2Reset", (void **)&b->reset},
        {"fmi2GetReal", (void **)&b->getReal},
        {"fmi2SetReal", (void **)&b->setReal},
        {"fmi2SetInteger", (void **)&b->setInteger},
        {"fmi2SetBoolean", (void **)&b->setBoolean},
        {"fmi2NewDiscreteStates", (void **)&b->newDiscreteStates, 1},
        {"fmi2EnterContinuousTimeMode",
         (void **)&b->enterContinuousTimeMode, 1},
        {"fmi2SetTime", (void **)&b->setTime, 1},
        {"fmi2SetContinuousStates", (void **)&b->setContinuousStates, 1},
        {"fmi2GetDerivatives", (void **)&b->getDerivatives, 1},
        {"fmi2GetContinuousStates", (void **)&b->getContinuousStates, 1},
        {"fmi2DoStep", (void **)&b->doStep, 2},
        {"fmi2GetFMUstate", (void **)&b->getFMUstate, 3},
        {"fmi2SetFMUstate", (void **)&b->setFMUstate, 3},
        {"fmi2FreeFMUstate", (void **)&b->freeFMUstate, 3},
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
    if (!v || strcmp(v, "2.0") != 0) {
        mmd_errf(why, whylen, "fmi2GetVersion() says \"%s\", not \"2.0\"",
                 v ? v : "(null)");
        free(b);
        return -1;
    }
    v = b->getTypesPlatform();
    if (!v || strcmp(v, "default") != 0) {
        mmd_errf(why, whylen,
                 "fmi2GetTypesPlatform() says \"%s\", not \"default\"",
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

/* file:// URI of the resources folder, percent-encoding all but
 * unreserved characters and '/' (RFC 3986). */
static void resource_location(const char *dir, char *out, size_t outlen)
{
    size_t k = (size_t)snprintf(out, outlen, "file://");

    for (const char *p = dir; *p && k + 4 < outlen; p++) {
        unsigned char c = (unsigned char)*p;
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
            (c >= '0' && c <= '9') || strchr("/-._~", c))
            out[k++] = (char)c;
        else
            k += (size_t)snprintf(out + k, outlen - k, "%%%02X", c);
    }
    snprintf(out + k, outlen - k, "/resources/");
}

static void logger(fmi2ComponentEnvironment env, fmi2String instance,
                   fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    struct mmd_fmi_instance *in = env;
    char text[512];
    va_list ap;

    (void)instance;
    if (!in || !message)
        return;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    in->log(in->log_ctx, status, category, text);
}

static int instantiate(struct mmd_fmi_instance *in, const char *name,
                       const char *token, const char *resources,
                       int debug_logging)
{
    memcpy((void *)&in->cb,
           &(fmi2CallbackFunctions){logger, calloc, free, NULL, in},
           sizeof in->cb);
    in->c = in->bin->instantiate(name,
                                 in->cosim ? fmi2CoSimulation
                                           : fmi2ModelExchange,
                                 token, resources,
                                 &in->cb, fmi2False,
                                 debug_logging ? fmi2True : fmi2False);
    return in->c ? 0 : -1;
}

static void free_instance(struct mmd_fmi_instance *in)
{
    if (in->c && in->state && in->bin->freeFMUstate)
        in->bin->freeFMUstate(in->c, &in->state);
    in->state = NULL;
    if (in->c)
        in->bin->freeInstance(in->c);
    in->c = NULL;
}

static fmi2Status setup_experiment(struct mmd_fmi_instance *in)
{
    return in->bin->setupExperiment(in->c, fmi2False, 0.0, 0.0, fmi2False,
                                    0.0);
}

static fmi2Status enter_init(struct mmd_fmi_instance *in)
{
    return in->bin->enterInitializationMode(in->c);
}

static fmi2Status exit_init(struct mmd_fmi_instance *in)
{
    return in->bin->exitInitializationMode(in->c);
}

static fmi2Status update_discrete(struct mmd_fmi_instance *in, int *again,
                                  int *stop)
{
    fmi2EventInfo ev = {0};
    fmi2Status s = in->bin->newDiscreteStates(in->c, &ev);

    *again = ev.newDiscreteStatesNeeded;
    *stop = ev.terminateSimulation;
    return s;
}

static fmi2Status enter_continuous(struct mmd_fmi_instance *in)
{
    return in->bin->enterContinuousTimeMode(in->c);
}

static fmi2Status reset(struct mmd_fmi_instance *in)
{
    return in->bin->reset(in->c);
}

static fmi2Status set_time(struct mmd_fmi_instance *in, double t)
{
    return in->bin->setTime(in->c, t);
}

static fmi2Status set_states(struct mmd_fmi_instance *in, const double *x,
                             size_t n)
{
    return in->bin->setContinuousStates(in->c, x, n);
}

static fmi2Status get_states(struct mmd_fmi_instance *in, double *x,
                             size_t n)
{
    return in->bin->getContinuousStates(in->c, x, n);
}

static fmi2Status get_derivatives(struct mmd_fmi_instance *in, double *dx,
                                  size_t n)
{
    return in->bin->getDerivatives(in->c, dx, n);
}

static fmi2Status set_reals(struct mmd_fmi_instance *in, const unsigned *vr,
                            size_t n, const double *v)
{
    return in->bin->setReal(in->c, vr, n, v);
}

static fmi2Status get_reals(struct mmd_fmi_instance *in, const unsigned *vr,
                            size_t n, double *v)
{
    return in->bin->getReal(in->c, vr, n, v);
}

static fmi2Status set_integer(struct mmd_fmi_instance *in, unsigned vr,
                              int v)
{
    fmi2Integer x = v;

    return in->bin->setInteger(in->c, &vr, 1, &x);
}

static fmi2Status set_boolean(struct mmd_fmi_instance *in, unsigned vr,
                              int v)
{
    fmi2Boolean x = v;

    return in->bin->setBoolean(in->c, &vr, 1, &x);
}

static fmi2Status do_step(struct mmd_fmi_instance *in, double t, double h)
{
    return in->bin->doStep(in->c, t, h, fmi2False);
}

/* fmi2GetFMUstate overwrites the state it is given, or makes one. */
static fmi2Status get_state(struct mmd_fmi_instance *in)
{
    return in->bin->getFMUstate(in->c, &in->state);
}

static fmi2Status set_state(struct mmd_fmi_instance *in)
{
    return in->bin->setFMUstate(in->c, in->state);
}

const struct mmd_fmi_ops mmd_fmi2_ops = {
    .major = 2,
    .prefix = "fmi2",
    .platform = "linux64",
    .token_name = "guid",
    .name = {
        [MMD_FMI_INSTANTIATE] = "fmi2Instantiate",
        [MMD_FMI_SETUP_EXPERIMENT] = "fmi2SetupExperiment",
        [MMD_FMI_ENTER_INIT] = "fmi2EnterInitializationMode",
        [MMD_FMI_EXIT_INIT] = "fmi2ExitInitializationMode",
        [MMD_FMI_UPDATE_DISCRETE] = "fmi2NewDiscreteStates",
        [MMD_FMI_ENTER_CONTINUOUS] = "fmi2EnterContinuousTimeMode",
        [MMD_FMI_RESET] = "fmi2Reset",
        [MMD_FMI_SET_TIME] = "fmi2SetTime",
        [MMD_FMI_SET_STATES] = "fmi2SetContinuousStates",
        [MMD_FMI_GET_STATES] = "fmi2GetContinuousStates",
        [MMD_FMI_GET_DERIVATIVES] = "fmi2GetDerivatives",
        [MMD_FMI_SET_REALS] = "fmi2SetReal",
        [MMD_FMI_GET_REALS] = "fmi2GetReal",
        [MMD_FMI_SET_INTEGER] = "fmi2SetInteger",
        [MMD_FMI_SET_BOOLEAN] = "fmi2SetBoolean",
        [MMD_FMI_DO_STEP] = "fmi2DoStep",
        [MMD_FMI_GET_STATE] = "fmi2GetFMUstate",
        [MMD_FMI_SET_STATE] = "fmi2SetFMUstate",
    },
    .bind = bind,
    .unbind = unbind,
    .resource_location = resource_location,
    .instantiate = instantiate,
    .free_instance = free_instance,
    .setup_experiment = setup_experiment,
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
    .set_integer = set_integer,
    .get_reals = get_reals,
    .set_boolean = set_boolean,
    .do_step = do_step,
    .get_state = get_state,
    .set_state = set_state,
};
