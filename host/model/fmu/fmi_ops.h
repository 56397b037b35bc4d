/*
 * fmi_ops.h -- FMI 2.0 and 3.0 behind one table.
 *
 * The bridge (fmu.c, fmu_inst.c) speaks to an FMU's binary only through
 * a const struct mmd_fmi_ops: mmd_fmi2_ops (fmi2_ops.c) or mmd_fmi3_ops
 * (fmi3_ops.c).  bind() looks the version's functions up in the dlopen
 * handle; every other member works on one struct mmd_fmi_instance.
 *
 * Calls return an FMI 2.0 status (fmi2OK ... fmi2Pending): FMI 3.0's
 * first five status values are the same numbers, and it has no Pending.
 * A call that FMI 3.0 does not have (fmi2SetupExperiment: FMI 3.0 takes
 * its arguments in fmi3EnterInitializationMode) is NULL in its table.
 */
#ifndef MMD_FMI_OPS_H
#define MMD_FMI_OPS_H

#include <stddef.h>

#include "model/fmu/fmi2.h"

/* The calls of the bridge, to name them in messages (ops->name[]). */
enum mmd_fmi_call {
    MMD_FMI_INSTANTIATE,
    MMD_FMI_SETUP_EXPERIMENT,
    MMD_FMI_ENTER_INIT,
    MMD_FMI_EXIT_INIT,
    MMD_FMI_UPDATE_DISCRETE,
    MMD_FMI_ENTER_CONTINUOUS,
    MMD_FMI_RESET,
    MMD_FMI_SET_TIME,
    MMD_FMI_SET_STATES,
    MMD_FMI_GET_STATES,
    MMD_FMI_GET_DERIVATIVES,
    MMD_FMI_SET_REALS,
    MMD_FMI_GET_REALS,
    MMD_FMI_SET_INTEGER,
    MMD_FMI_SET_BOOLEAN,
    MMD_FMI_DO_STEP,
    MMD_FMI_GET_STATE,
    MMD_FMI_SET_STATE,
    MMD_FMI_N_CALLS
};

/* What the FMU logs, with an FMI 2.0 status. */
typedef void mmd_fmi_log_fn(void *ctx, fmi2Status status,
                            const char *category, const char *text);

/* One binary's functions, as the version's bind() found them. */
struct mmd_fmi_binary;

/* One instance of an FMU: the table, the binary, the FMU's own handle
 * (fmi2Component or fmi3Instance) and where its log goes. */
struct mmd_fmi_instance {
    const struct mmd_fmi_ops *ops;
    const struct mmd_fmi_binary *bin;
    void *c;
    mmd_fmi_log_fn *log;
    void *log_ctx;
    fmi2CallbackFunctions cb; /* FMI 2.0's callbacks, alive as long as c */
    int cosim;                /* instantiated for Co-Simulation          */
    void *state;              /* the FMU state get_state kept, or NULL   */
};

struct mmd_fmi_ops {
    int major;                /* 2 or 3                                  */
    const char *prefix;       /* "fmi2", "fmi3"                          */
    const char *platform;     /* the binaries/ folder of 64-bit Linux     */
    const char *token_name;   /* modelDescription.xml's "guid" or
                                 "instantiationToken"                     */
    const char *name[MMD_FMI_N_CALLS];

    /* Look the functions up in the dlopen handle `dl` and check the
     * version the binary reports: the Model Exchange functions, or with
     * cosim the Co-Simulation ones (and the FMU state's with can_state).
     * Returns 0, or -1 with the reason in why (`so` names the binary). */
    int (*bind)(struct mmd_fmi_binary **out, void *dl, const char *so,
                int cosim, int can_state, char *why, size_t whylen);
    void (*unbind)(struct mmd_fmi_binary *bin);

    /* The resources folder of the FMU unpacked in `dir`, as the version
     * wants it for instantiate (a file:// URI, or a plain path). */
    void (*resource_location)(const char *dir, char *out, size_t outlen);

    /* Fills in->c; 0, or -1 if the FMU refused. */
    int (*instantiate)(struct mmd_fmi_instance *in, const char *name,
                       const char *token, const char *resources,
                       int debug_logging);
    void (*free_instance)(struct mmd_fmi_instance *in);

    fmi2Status (*setup_experiment)(struct mmd_fmi_instance *in);
    fmi2Status (*enter_init)(struct mmd_fmi_instance *in);
    fmi2Status (*exit_init)(struct mmd_fmi_instance *in);
    /* *again: new discrete states needed; *stop: terminate requested */
    fmi2Status (*update_discrete)(struct mmd_fmi_instance *in, int *again,
                                  int *stop);
    fmi2Status (*enter_continuous)(struct mmd_fmi_instance *in);
    fmi2Status (*reset)(struct mmd_fmi_instance *in);

    fmi2Status (*set_time)(struct mmd_fmi_instance *in, double t);
    fmi2Status (*set_states)(struct mmd_fmi_instance *in, const double *x,
                             size_t n);
    fmi2Status (*get_states)(struct mmd_fmi_instance *in, double *x,
                             size_t n);
    fmi2Status (*get_derivatives)(struct mmd_fmi_instance *in, double *dx,
                                  size_t n);
    /* Real (FMI 3.0: Float64) variables by value reference */
    fmi2Status (*set_reals)(struct mmd_fmi_instance *in, const unsigned *vr,
                            size_t n, const double *v);
    fmi2Status (*get_reals)(struct mmd_fmi_instance *in, const unsigned *vr,
                            size_t n, double *v);
    /* one Integer (Int32) or Boolean variable */
    fmi2Status (*set_integer)(struct mmd_fmi_instance *in, unsigned vr,
                              int v);
    fmi2Status (*set_boolean)(struct mmd_fmi_instance *in, unsigned vr,
                              int v);

    /* Co-Simulation (NULL where the version's table has none): one step
     * from t by h; the FMU state kept into in->state, and back. */
    fmi2Status (*do_step)(struct mmd_fmi_instance *in, double t, double h);
    fmi2Status (*get_state)(struct mmd_fmi_instance *in);
    fmi2Status (*set_state)(struct mmd_fmi_instance *in);
};

extern const struct mmd_fmi_ops mmd_fmi2_ops;
extern const struct mmd_fmi_ops mmd_fmi3_ops;

#endif
