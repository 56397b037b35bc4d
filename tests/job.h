/*
 * job.h -- run an MMD in-process for a test, as `mmd diagram` would, and
 * keep the run (instances, constants) and the diagram for inspection.
 */
#ifndef MMD_TEST_JOB_H
#define MMD_TEST_JOB_H

#include <criterion/criterion.h>
#include <stdio.h>

#include "model/isolate.h"
#include "run/run.h"
#include "core/status.h"

/* How the next run_job_with() runs its model calls (enum mmd_isolate). */
static int job_isolate = MMD_ISOLATE_PROCESS;

struct job {
    struct mmd_run run;
    struct mmd_diagram d;
    struct mmd_sweep_stats stats;
};

/* model: a path; vehicle: an INI or NULL (the model's defaults); sets:
 * "KEY=VALUE" overrides, NULL-terminated, or NULL. */
static inline void run_job_with(struct job *j, const char *model,
                                const char *vehicle, const char *steer,
                                const char *beta, const char *jobs,
                                int method, const char *const *sets)
{
    struct mmd_run_options o;
    char err[256];

    mmd_run_options_init(&o);
    o.model = model;
    o.vehicle = vehicle;
    o.steer = steer;
    o.beta = beta;
    o.jobs = jobs;
    o.isolate = job_isolate == MMD_ISOLATE_OFF ? "off" : "process";
    o.quiet = 1;
    for (size_t i = 0; sets && sets[i]; i++)
        cr_assert_eq(mmd_settings_put_arg(&o.cli, sets[i], err, sizeof err), 0);
    cr_assert_eq(mmd_run_prepare(&j->run, &o), MMD_EXIT_OK);
    cr_assert_eq(mmd_run_alloc_diagram(&j->run, &j->d), 0);
    cr_assert_eq(mmd_run_sweep(&j->run, method, &j->d, &j->stats), MMD_EXIT_OK);
}

static inline void free_job(struct job *j)
{
    mmd_diagram_free(&j->d);
    mmd_run_free(&j->run);
}

#endif
