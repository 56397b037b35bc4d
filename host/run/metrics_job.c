/*
 * metrics_job.c -- `mmd metrics`' job once the run is prepared: the
 * dedicated steady solves of the diagram's analysis (analysis/dedicated.h)
 * with no grid, isolated as the diagram's are, into metrics.json and
 * run.json, and the headline (see run.h).
 */
#include "run/run.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/analysis.h"
#include "analysis/dedicated.h"
#include "analysis/metrics_json.h"
#include "base/atomic.h"
#include "base/log.h"
#include "base/proc.h"
#include "base/progress.h"
#include "core/status.h"
#include "model/call.h"
#include "model/isolate.h"

static const char *const only_names[] = {"K", "SI", "control", "max_ay_trim",
                                         "max_ay"};
static const unsigned only_bits[] = {MMD_DED_ORIGIN, MMD_DED_ORIGIN,
                                     MMD_DED_ORIGIN, MMD_DED_TRIM,
                                     MMD_DED_MAXAY};
#define N_ONLY (sizeof only_names / sizeof only_names[0])

int mmd_run_metrics_only(const char *list, unsigned *what, char *err,
                         size_t errlen)
{
    char buf[512], *save = NULL;

    *what = 0;
    snprintf(buf, sizeof buf, "%s", list);
    for (char *w = strtok_r(buf, ", \t", &save); w;
         w = strtok_r(NULL, ", \t", &save)) {
        size_t k = 0;
        while (k < N_ONLY && strcmp(w, only_names[k]) != 0)
            k++;
        if (k == N_ONLY) {
            const char *near = mmd_nearest(w, only_names, N_ONLY);
            snprintf(err, errlen, "--only: unknown value '%s'%s%s%s (known: "
                     MMD_METRICS_ONLY_NAMES ")", w,
                     near ? " (did you mean '" : "", near ? near : "",
                     near ? "'?)" : "");
            return -1;
        }
        *what |= only_bits[k];
    }
    if (!*what) {
        snprintf(err, errlen, "--only: no value given (known: "
                 MMD_METRICS_ONLY_NAMES ")");
        return -1;
    }
    return 0;
}

/* Whether a value that `what` asked for was found. */
static int found_any(const struct mmd_analysis *a, unsigned what)
{
    const struct mmd_metrics *h = &a->headline;

    return ((what & MMD_DED_ORIGIN) &&
            isfinite(h->understeer_gradient_deg_per_g)) ||
           ((what & MMD_DED_TRIM) && isfinite(h->max_ay_trim_g)) ||
           ((what & MMD_DED_MAXAY) && isfinite(h->max_ay_g));
}

int mmd_run_metrics_compute(struct mmd_run *run, unsigned what,
                            struct mmd_diagram *d, struct mmd_analysis *a,
                            char *err, size_t errlen)
{
    int rc;

    memset(a, 0, sizeof *a);
    if (mmd_run_alloc_header(run, d) < 0) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return MMD_EXIT_NOMEM;
    }
    snprintf(d->method, sizeof d->method, "%s",
             run->method == MMD_METHOD_STEADY ? "steady" : "dynamic");
    mmd_analysis_init_empty(d, a);
    /* The dedicated solves are the steady method's, which a model that
     * steps itself cannot run, and mmd metrics has no grid to fall back
     * on. */
    if (mmd_model_steps(run->inst[0].m)) {
        snprintf(err, errlen, "model %s steps itself (a Co-Simulation FMU): "
                 "the dedicated solves are the steady method's, which it "
                 "cannot run; mmd diagram gives its metrics from the grid",
                 run->inst[0].m->name);
        return MMD_EXIT_MODEL;
    }
    /* In this process (--isolate off, or a process that is the isolation
     * already: an evaluation of mmd optimize) the solves run here, their
     * calls recorded where this process records its own. */
    if (run->sweep.isolate == MMD_ISOLATE_OFF)
        rc = mmd_dedicated_apply_what(&run->inst[0], &run->solver, d, a, what,
                                      err, errlen);
    else
        rc = mmd_dedicated_apply_isolated_what(
            run->sweep.isolate, run->sweep.point_timeout, &run->inst[0],
            &run->solver, d, a, what, err, errlen);
    if (rc > 0) {
        /* the call is named; the operating point too */
        size_t n = strlen(err);
        snprintf(err + n, errlen - n, " at %.6g km/h",
                 run->speed / MMD_MPS_PER_KPH);
        return MMD_EXIT_MODEL;
    }
    if (rc < 0)
        return MMD_EXIT_MODEL;
    if (!found_any(a, what)) {
        snprintf(err, errlen, "the dedicated solves found none of the values "
                 "asked for (metrics.json says why: origin.status, "
                 "trim_solves.status, max_ay_solve.how)");
        return MMD_EXIT_MODEL;
    }
    return MMD_EXIT_OK;
}

int mmd_run_metrics(struct mmd_run *run, unsigned what)
{
    struct mmd_diagram d;
    struct mmd_analysis a;
    char err[2048], path[4200];
    double t0 = mmd_now();
    int rc, wrc;

    if (mmd_make_dirs(run->write_dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    rc = mmd_run_metrics_compute(run, what, &d, &a, err, sizeof err);
    if (rc == MMD_EXIT_NOMEM) {
        mmd_nomem_log("%s", err);
        return rc;
    }
    if (rc != MMD_EXIT_OK)
        mmd_log(MMD_LOG_ERROR, "%s", err);
    /* What was found is written whatever was not: null where not. */
    snprintf(path, sizeof path, "%s/metrics.json", run->write_dir);
    wrc = mmd_analysis_write_json(&d, &a, path, err, sizeof err);
    snprintf(path, sizeof path, "%s/run.json", run->write_dir);
    if (wrc == 0)
        wrc = mmd_run_write_json(run, "metrics", NULL, NULL, path, err,
                                 sizeof err);
    run->wrote = wrc == 0;
    if (wrc < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        rc = MMD_EXIT_IO;
    } else if (!run->opt.quiet && !mmd_interrupted()) {
        const struct mmd_metrics *h = &a.headline;
        mmd_log(MMD_LOG_INFO, "%s, %s at %.1f km/h: dedicated solves in "
                "%.3f s; wrote %s/", d.model, d.vehicle,
                run->speed / MMD_MPS_PER_KPH, mmd_now() - t0, run->out_dir);
        mmd_log(MMD_LOG_INFO,
                "max AY %.3f g (trim %.3f g), understeer gradient %.3f "
                "deg/g, stability index %.4f /g, control %.5f /deg",
                h->max_ay_g, h->max_ay_trim_g,
                h->understeer_gradient_deg_per_g, h->stability_index_per_g,
                h->control_per_deg);
    }
    mmd_analysis_free(&a);
    mmd_diagram_free(&d);
    if (mmd_interrupted())
        return mmd_interrupt_exit_code();
    return rc;
}
