/*
 * fmu_inst.h -- an instance of an open FMU, between fmu_inst.c (its
 * Model Exchange side and the descriptor's functions) and fmu_step.c (its
 * Co-Simulation side); inside model/fmu/ only.
 */
#ifndef MMD_FMU_INST_H
#define MMD_FMU_INST_H

#include <stddef.h>

#include "model/fmu/fmu_bridge.h"

struct fmu_inst {
    struct mmd_fmu *f;
    const struct mmd_host *host;
    struct mmd_fmi_instance fi;
    double *p;               /* parameter values (np)          */
    double *xf, *x0f, *xset, *dxf, *inv, *inset, *outv, *velv;
    double tset;
    unsigned *svr;           /* value references of the FMU's states */
    double tcs;              /* Co-Simulation: the FMU's time        */
    double tkept;            /* ... when its state was kept          */
    int kept;                /* an FMU state is kept                 */
    int have_t, have_x, have_in;
    int ready;               /* set up: continuous-time mode    */
    int failed;              /* 1 after an Error, 2 after a Fatal  */
    struct mmd_constants k;
    char last_error[512];
};

#define NAME(I, call) ((I)->f->ops->name[call])
#define OPS(I) ((I)->f->ops)

/* The FMI status s of call as the model's return: 0 for OK and
 * Warning, 1 for Discard, -1 for Error and Fatal (the instance then
 * fails; the message, naming call, goes to the host's log). */
int mmd_fmu_inst_status(struct fmu_inst *I, fmi2Status s, const char *call);
/* Real (FMI 3.0: Float64) values by value reference; as the status. */
int mmd_fmu_inst_get_real(struct fmu_inst *I, const unsigned *vr, size_t n,
                          double *v);
/* The FMU back to its state after instantiation; as the status. */
int mmd_fmu_inst_reset(struct fmu_inst *I);
/* The host's inputs u into the FMU's (through the mapping), each set
 * skipped when the FMU holds the value already; as the status. */
int mmd_fmu_inst_push_inputs(struct fmu_inst *I, const double *u);
/* Parameters, experiment and initialization, from xstart (the FMU's own
 * start values when NULL).  Returns 0, or -1 with a message. */
int mmd_fmu_inst_setup(struct fmu_inst *I, const double *xstart, char *err,
                       size_t errlen);

/* The Co-Simulation side (fmu_step.c): the descriptor's step_start(),
 * step() and step_keep(), and derivatives()/outputs() that say a model
 * stepping itself has none. */
int mmd_fmu_cs_step_start(void *inst, double t, double *x, int kept,
                          double *y);
int mmd_fmu_cs_step(void *inst, double h, const double *u, double *x,
                    double *y);
int mmd_fmu_cs_step_keep(void *inst);
int mmd_fmu_cs_derivatives(void *inst, double t, const double *x,
                           const double *u, double *dx);
int mmd_fmu_cs_outputs(void *inst, double t, const double *x,
                       const double *u, double *y);

#endif
