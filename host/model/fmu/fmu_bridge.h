/*
 * fmu_bridge.h -- the open FMU that the bridge's files share: fmu.c opens
 * and closes it, fmu_bind.c builds its bindings (value references and
 * expressions of states, inputs, outputs, constants and parameters),
 * fmu_inst.c runs its instances through the FMI version's table
 * (fmi_ops.h).  Not for use outside model/fmu.
 */
#ifndef MMD_FMU_BRIDGE_H
#define MMD_FMU_BRIDGE_H

#include <limits.h>
#include <pthread.h>
#include <stddef.h>

#include "model/fmu/fmi2.h"
#include "model/fmu/fmi_ops.h"
#include "model/fmu/fmu_map.h"
#include "model/fmu/fmu_md.h"
#include "plugin-api.h"

/* The operating-point quantities an initial state may use ([states]). */
enum { OP_VX, OP_VY, OP_R, OP_SPEED, OP_BETA, OP_STEER, N_OP };
/* The constants, in the order of struct mmd_constants ([constants]). */
enum { K_MASS, K_WHEELBASE, K_CG, K_IZ, K_RATIO, K_RADIUS, K_TRACK, K_WIDTH,
       N_K };

/* Value references whose Real values are fetched together. */
struct vlist {
    size_t n, cap;
    long *var;               /* index into md.v */
    fmi2ValueReference *vr;
};

struct mmd_fmu {
    char fmu_path[PATH_MAX], map_path[PATH_MAX], dir[PATH_MAX];
    char uri[3 * PATH_MAX + 16]; /* resources folder, as ops wants it */
    char name[64], id[96];
    char *description;
    struct mmd_fmu_md md;
    void *dl;
    const struct mmd_fmi_ops *ops;  /* FMI 2.0 or 3.0 */
    struct mmd_fmi_binary *bin;     /* the binary's functions */
    struct mmd_model model;  /* create2 finds the FMU from its address */
    int events_ignore;

    /* states: shown[i] indexes the FMU's continuous states */
    size_t nxf, nx, *shown;
    struct mmd_var *states;
    struct mmd_map_expr *x_init; /* nxf, over op_names; n == 0 && offset NAN:
                               keep the FMU's own initial value           */

    /* inputs: FMU input j = in_expr[j] over the standard inputs */
    size_t nin;
    fmi2ValueReference *in_vr;
    struct mmd_map_expr *in_expr;

    /* outputs over out_refs, velocities over vel_refs, constants over
     * k_refs */
    struct vlist out_refs, vel_refs, k_refs;
    struct mmd_map_expr out[MMD_NUM_STD_OUTPUTS], vel[3], k[N_K];
    size_t nextra;
    size_t *extra_ref;       /* position in out_refs */
    struct mmd_var *extras;

    /* parameters: model parameter i sets md.v[pvar[i]] */
    size_t np;
    struct mmd_param *params;
    long *pvar;

    pthread_mutex_t lock;
    int live;                /* instances alive */
    char **strings;          /* names and texts the descriptor points at */
    size_t nstrings, cap_strings;
};

/* Build the bindings of the FMU's modelDescription.xml (f->md) and the
 * mapping file (NULL for none): states, inputs, outputs, constants and
 * parameters, each mapping line used once.  Returns 0 or -1 with the
 * reason (file:line for a mapping line) in err. */
int mmd_fmu_bind(struct mmd_fmu *f, struct mmd_fmu_map *map, char *err,
                 size_t errlen);

/* A string the descriptor points at, printed like printf, freed with the
 * FMU (NULL without memory). */
char *mmd_fmu_keepf(struct mmd_fmu *f, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* The descriptor's functions (create2 ... velocities, and for cosim the
 * stepping ones) into m. */
void mmd_fmu_inst_functions(struct mmd_model *m, int cosim);

#endif
