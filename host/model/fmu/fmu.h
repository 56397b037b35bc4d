/*
 * fmu.h -- FMI 2.0 and 3.0 Model Exchange FMUs as mmd models.
 *
 * The bridge presents an FMU as an ordinary struct mmd_model, so every
 * command that takes a plugin takes an FMU (docs/fmu.md):
 *
 *   create2       fmi2Instantiate (Model Exchange)
 *   set_param     remembered; applied by setup
 *   setup         fmi2SetupExperiment, the parameters, initialization mode
 *                 with the inputs at zero, event iteration, continuous-time
 *                 mode; reads the initial states and the constants
 *   derivatives   fmi2SetTime, fmi2SetContinuousStates, fmi2SetReal of the
 *                 inputs, fmi2GetDerivatives (each set skipped when the
 *                 FMU already holds the value)
 *   outputs       the same sets, then fmi2GetReal of the variables the
 *                 standard and extra outputs are made of
 *   velocities    fmi2SetContinuousStates, fmi2GetReal of vx, vy, r
 *
 * These are the FMI 2.0 names; an FMI 3.0 FMU gets the same sequence
 * through its own functions (fmi3InstantiateModelExchange, parameters
 * before fmi3EnterInitializationMode, fmi3UpdateDiscreteStates,
 * fmi3SetFloat64, fmi3GetContinuousStateDerivatives, ...), from
 * binaries/x86_64-linux/ instead of binaries/linux64/.
 *
 * fmi2OK and fmi2Warning return 0, fmi2Discard 1 (recoverable), fmi2Error,
 * fmi2Fatal and fmi2Pending -1; an instance that returned fmi2Error is
 * reset and set up again before its next use.  The FMU's logger goes to the
 * host's log: errors and warnings always, the rest with -v (which also
 * turns the FMU's own debug logging on).
 *
 * A name ending in ".fmu" is an FMU whose variables use mmd's names; a
 * name ending in ".ini" is a mapping file (fmu_map.h) that names its FMU.
 * Each open FMU has its own descriptor, and its create2() (ABI 1.2)
 * finds the FMU from it: any number of FMUs may be open at once.
 */
#ifndef MMD_FMU_H
#define MMD_FMU_H

#include <stddef.h>
#include <stdio.h>

#include "plugin-api.h"

struct mmd_fmu;

/* Whether mmd_plugin_open should hand `name` to the bridge. */
int mmd_fmu_is_fmu_name(const char *name);

/* Unpack, read, check and dlopen an FMU or mapping file.  On success
 * *model is the validated-to-be descriptor, valid until mmd_fmu_close.
 * On failure returns -1 with a reason that names the file. */
int mmd_fmu_open(struct mmd_fmu **out, const char *path,
                 const struct mmd_model **model, char *err, size_t errlen);
void mmd_fmu_close(struct mmd_fmu *f);

/* The file the user named: the mapping file, or else the FMU. */
const char *mmd_fmu_source(const struct mmd_fmu *f);

/* The FMU file itself (resolved), and its binary's dlopen handle. */
const char *mmd_fmu_path(const struct mmd_fmu *f);
void *mmd_fmu_handle(const struct mmd_fmu *f);

/* canBeInstantiatedOnlyOncePerProcess: at most one live instance. */
int mmd_fmu_once_per_process(const struct mmd_fmu *f);

/* The FMU's own facts for `mmd plugin info`. */
void mmd_fmu_print_info(const struct mmd_fmu *f, FILE *out);

/* Which interface an FMU is run through: AUTO (the default) takes Model
 * Exchange where the FMU has it, else Co-Simulation; ME and CS force one
 * (--fmu-interface), and an FMU without it is refused.  Set before the
 * FMU is opened; it holds for the process. */
enum { MMD_FMU_IFACE_AUTO = 0, MMD_FMU_IFACE_ME = 1, MMD_FMU_IFACE_CS = 2 };
void mmd_fmu_set_interface(int iface);

#endif
