/*
 * plugin_check.h -- `mmd plugin check`: a conformance report on one model.
 *
 * Every rule of plugin-api.h that a program can test is one check, run on
 * the model as loaded (any struct mmd_model behind a struct mmd_plugin,
 * whatever made it), each giving PASS, WARN or FAIL with a message that
 * says what to change, or SKIP when a check it depends on failed:
 *
 *   load            the file opens and serves a descriptor of ABI 1.x
 *   descriptor      the loader's layout checks (names, nominals, ranges,
 *                   defaults, function pointers)
 *   output_names    no extra output collides with a host column (reserved.h)
 *   param_names     no parameter in a host INI section (reserved.h)
 *   param_roundtrip every default and a few in-range values read back the
 *                   same through get_param() (numbers compared as numbers),
 *                   choices word for word; no value truncated
 *   param_refusal   malformed, out-of-range (just outside min and max) and
 *                   unknown values refused with a message, value kept
 *   instance        create, the settings, setup, get_constants as a run does
 *   buffers         outputs(), derivatives() and velocities() write every
 *                   entry of their arrays and nothing past them
 *   finite          outputs and derivatives succeed and are finite over a
 *                   sample of the default grid (5 x 5 over the default
 *                   grid's extents at its speed, core/limits.h),
 *                   at the steady states where they are found and
 *                   else at the model's initial states
 *   velocities      velocities(), if provided, equals outputs()' VX, VY, R
 *   state_outputs   VX, VY, R do not depend on u (probed: steer, tether and
 *                   drive each perturbed, and u = 0 as the host uses)
 *   accel_mz_ext    AX, AY do not depend on the tether moment (probed with
 *                   +-0.1 W l)
 *   pure            the same call twice, after other calls, and on a second
 *                   instance gives bit-identical results
 *   thread_safe     two instances on two threads, interleaved, give the
 *                   serial results bit for bit (global scratch state fails);
 *                   WARN when the threads could not be made to overlap
 *   initial_state   initial_state() succeeds, is finite, and lies within
 *                   10 nominals of the steady state (else WARN)
 *   nominals        state and output nominals against the magnitudes seen
 *                   (WARN when off by more than a factor 100)
 *   cost            CPU time per call of derivatives, outputs, velocities
 *                   (WARN above 100 us)
 *
 * Everything after "load" runs in a child process (fork) writing into
 * shared memory, so a model that crashes, calls exit() or hangs (past
 * CHECK_TIMEOUT_S) fails the check it was in, and the rest are skipped;
 * where fork() is refused the checks run in this process.
 */
#ifndef MMD_PLUGIN_CHECK_H
#define MMD_PLUGIN_CHECK_H

#include <cjson/cJSON.h>
#include <stdio.h>

#include "model/loader.h"
#include "core/settings.h"

enum mmd_check_status {
    MMD_CHECK_PASS = 0,
    MMD_CHECK_WARN = 1,
    MMD_CHECK_FAIL = 2,
    MMD_CHECK_SKIP = 3
};

#define MMD_CHECK_MAX 24

struct mmd_check_result {
    const char *name;   /* e.g. "thread_safe"                      */
    const char *what;   /* what it tests, a few words              */
    int status;         /* enum mmd_check_status                   */
    char message[1536]; /* the finding, and what to change         */
};

struct mmd_check_report {
    char model[128], id[256], version[64], path[4096];
    size_t n;
    struct mmd_check_result r[MMD_CHECK_MAX];
    int config_error;   /* the settings, not the model, were refused */
    /* cost, CPU ns per call (NaN when not measured)                 */
    double ns_derivatives, ns_outputs, ns_velocities;
};

/* The report for a plugin that could not be loaded at all: one FAIL of
 * "load" with the loader's message. */
void mmd_check_load_failed(struct mmd_check_report *rep, const char *spec,
                           const char *message);

/* Run every check on pl (opened with mmd_plugin_load, not yet validated)
 * with the model settings (vehicle file and --set; may be empty).
 * Returns the number of FAILs. */
int mmd_plugin_check(const struct mmd_plugin *pl,
                     struct mmd_settings *settings,
                     struct mmd_check_report *rep);

/* Status of a check by name, or -1 if the report has none. */
int mmd_check_status_of(const struct mmd_check_report *rep,
                        const char *name);

void mmd_check_print(const struct mmd_check_report *rep, FILE *out);
cJSON *mmd_check_json(const struct mmd_check_report *rep);

#endif
