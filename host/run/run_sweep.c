/*
 * run_sweep.c -- the run's grid as a diagram, and the sweep of it with
 * the run's solver, workers and progress line (see run.h).
 */
#include "run/run.h"

#include <stdio.h>

#include "base/log.h"
#include "base/progress.h"
#include "core/status.h"
#include "model/isolate.h"

static int alloc_diagram(const struct mmd_run *run, struct mmd_diagram *d,
                         size_t ns, size_t nb)
{
    const struct mmd_instance *mi = &run->inst[0];

    if (mmd_diagram_alloc(d, ns, nb, mi->ny) < 0)
        return -1;
    snprintf(d->model, sizeof d->model, "%s", mi->m->name);
    snprintf(d->vehicle, sizeof d->vehicle, "%s", run->vehicle);
    d->speed = run->speed;
    d->k = mi->k;
    for (size_t i = 0; i < ns; i++)
        d->steer[i] = mmd_range_value(&run->steer_deg, i) * MMD_RAD_PER_DEG;
    for (size_t j = 0; j < nb; j++)
        d->beta[j] = mmd_range_value(&run->beta_deg, j) * MMD_RAD_PER_DEG;
    for (size_t k = 0; k < mi->ny; k++) {
        const char *name, *unit;
        if (k < MMD_NUM_STD_OUTPUTS) {
            name = mmd_std_output_names[k];
            unit = mmd_std_output_units[k];
        } else {
            name = mi->m->extra_outputs[k - MMD_NUM_STD_OUTPUTS].name;
            unit = mi->m->extra_outputs[k - MMD_NUM_STD_OUTPUTS].unit;
        }
        snprintf(d->out_name[k], sizeof d->out_name[k], "%s", name);
        snprintf(d->out_unit[k], sizeof d->out_unit[k], "%s", unit);
    }
    return 0;
}

int mmd_run_alloc_diagram(const struct mmd_run *run, struct mmd_diagram *d)
{
    return alloc_diagram(run, d, mmd_range_count(&run->steer_deg),
                         mmd_range_count(&run->beta_deg));
}

int mmd_run_alloc_header(const struct mmd_run *run, struct mmd_diagram *d)
{
    return alloc_diagram(run, d, 0, 0);
}

/* The sweep's progress on the terminal line (progress.h). */
static void progress_line(void *ctx, size_t done, size_t total)
{
    (void)total;
    mmd_progress_update(ctx, done);
}

int mmd_run_sweep(struct mmd_run *run, int method, struct mmd_diagram *d,
                  struct mmd_sweep_stats *stats)
{
    char err[1024] = "";
    mmd_solver_factory f = mmd_dynamic_solver;
    struct mmd_progress line;
    struct mmd_sweep_progress pr = {progress_line, &line};
    int rc;

    snprintf(d->method, sizeof d->method, "%s",
             method == MMD_METHOD_STEADY ? "steady" : "dynamic");
    if (method == MMD_METHOD_STEADY)
        f = mmd_steady_solver;
    mmd_progress_start(&line, "mmd", d->n_steer * d->n_beta);
    if (run->opt.quiet)
        line.enabled = 0;
    run->sweep.quiet = run->opt.quiet;
    /* threads take an instance each (sweep.h) */
    rc = mmd_sweep_run(d, run->inst,
                       run->sweep.isolate == MMD_ISOLATE_OFF &&
                               run->n_inst < run->jobs
                           ? run->n_inst
                           : run->jobs,
                       f, &run->solver, &pr,
                       &run->sweep, stats, err, sizeof err);
    mmd_progress_end(&line);
    if (rc < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_MODEL;
    }
    return MMD_EXIT_OK;
}
