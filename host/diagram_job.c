/*
 * diagram_job.c -- `mmd diagram`'s job once the run is prepared: the sweep
 * (one method or both), mmd.csv and run.json on a second thread while the
 * main thread analyses and draws, crosscheck.csv, the summary.
 */
#include "run.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "analysis.h"
#include "atomic.h"
#include "log.h"
#include "plot.h"
#include "progress.h"
#include "status.h"

#define KPH (1.0 / 3.6)
#define DEG (M_PI / 180.0)

/* Failed points by reason, for the summary. */
static void report_failures(const struct mmd_diagram *d)
{
    const char *reasons[8];
    size_t counts[8], nr = 0, n = d->n_steer * d->n_beta;

    for (size_t p = 0; p < n; p++) {
        const char *s = d->pt[p].status;
        size_t r = 0;
        if (d->pt[p].converged)
            continue;
        while (r < nr && strcmp(reasons[r], s) != 0)
            r++;
        if (r == nr && nr < 8) {
            reasons[nr] = s;
            counts[nr++] = 0;
        }
        if (r < nr)
            counts[r]++;
    }
    for (size_t r = 0; r < nr; r++)
        mmd_log(MMD_LOG_WARNING, "%zu points not converged: %s", counts[r],
                reasons[r]);
}

/* mmd.csv and run.json, on their own thread. */
struct table_writer {
    const struct mmd_run *run;
    const struct mmd_diagram *d;
    const struct mmd_sweep_stats *stats;
    const char *method;
    int rc;
    double seconds;
    char err[2048];
};

static void *write_tables(void *arg)
{
    struct table_writer *w = arg;
    char path[4200];
    double t = mmd_now();

    snprintf(path, sizeof path, "%s/mmd.csv", w->run->out_dir);
    w->rc = mmd_diagram_write_csv(w->d, path, w->err, sizeof w->err);
    snprintf(path, sizeof path, "%s/run.json", w->run->out_dir);
    if (w->rc == 0)
        w->rc = mmd_run_write_json(w->run, w->method, w->d, w->stats, path,
                                   w->err, sizeof w->err);
    w->seconds = mmd_now() - t;
    return NULL;
}

/* DIR/crosscheck.csv: dynamic vs steady per point, and the worst
 * differences where both converged. */
static int write_crosscheck(const struct mmd_diagram *dyn,
                            const struct mmd_diagram *st, const char *path,
                            double *max_dcn, double *max_day, size_t *both,
                            char *err, size_t errlen)
{
    struct atomic_file af;

    *max_dcn = *max_day = 0.0;
    *both = 0;
    if (atomic_open(&af, path, err, errlen) < 0)
        return -1;
    fputs("delta_deg,beta_deg,cn_dynamic,cn_steady,dcn,ay_dynamic_g,"
          "ay_steady_g,day_g,converged_dynamic,converged_steady\n", af.fp);
    for (size_t i = 0; i < dyn->n_steer; i++)
        for (size_t j = 0; j < dyn->n_beta; j++) {
            const struct mmd_point *a = mmd_diagram_at(dyn, i, j);
            const struct mmd_point *b = mmd_diagram_at(st, i, j);
            int ok = a->converged && b->converged;
            double dcn = ok ? a->cn - b->cn : NAN;
            double day = ok ? a->ay_g - b->ay_g : NAN;
            if (ok) {
                (*both)++;
                *max_dcn = fmax(*max_dcn, fabs(dcn));
                *max_day = fmax(*max_day, fabs(day));
            }
            fprintf(af.fp, "%.10g,%.10g,%.12g,%.12g,%.6g,%.12g,%.12g,%.6g,%d,%d\n",
                    dyn->steer[i] / DEG, dyn->beta[j] / DEG, a->cn, b->cn, dcn,
                    a->ay_g, b->ay_g, day, a->converged, b->converged);
        }
    return atomic_commit(&af, err, errlen);
}

int mmd_run_diagram(struct mmd_run *run)
{
    struct mmd_diagram d, ds;
    struct mmd_sweep_stats stats, sstats;
    struct mmd_analysis an;
    char err[2048], path[4200];
    int rc, have_analysis, both = run->method == 2, threaded, plot_rc = 0;
    size_t total;
    double t;
    struct table_writer tw;
    pthread_t writer;

    if (make_dirs(run->out_dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    if (mmd_run_alloc_diagram(run, &d) < 0 ||
        (both && mmd_run_alloc_diagram(run, &ds) < 0)) {
        mmd_log(MMD_LOG_ERROR, "out of memory for the grid");
        return MMD_EXIT_MODEL;
    }
    total = d.n_steer * d.n_beta;
    rc = mmd_run_sweep(run, run->method == MMD_METHOD_STEADY ? MMD_METHOD_STEADY
                                                             : MMD_METHOD_DYNAMIC,
                       &d, &stats);
    if (rc == MMD_EXIT_OK && both)
        rc = mmd_run_sweep(run, MMD_METHOD_STEADY, &ds, &sstats);
    if (rc != MMD_EXIT_OK) {
        mmd_diagram_free(&d);
        if (both)
            mmd_diagram_free(&ds);
        return rc;
    }
    if (both) {
        double max_dcn, max_day;
        size_t nboth;
        snprintf(path, sizeof path, "%s/crosscheck.csv", run->out_dir);
        if (write_crosscheck(&d, &ds, path, &max_dcn, &max_day, &nboth, err,
                             sizeof err) < 0) {
            mmd_diagram_free(&ds);
            goto io;
        }
        if (!run->opt.quiet)
            mmd_log(MMD_LOG_INFO,
                    "crosscheck: dynamic %zu, steady %zu, both %zu of %zu "
                    "converged; max |dCN| %.2e, max |dAY| %.2e g "
                    "(dynamic %.2f s, steady %.2f s)",
                    stats.converged, sstats.converged, nboth, total, max_dcn,
                    max_day, stats.wall_time, sstats.wall_time);
        mmd_diagram_free(&ds);
    }
    /* mmd.csv and run.json are written by a second thread while this one
     * analyses and draws (PLplot must stay on one thread). */
    tw.run = run;
    tw.d = &d;
    tw.stats = &stats;
    tw.method = both ? "both" : d.method;
    tw.err[0] = '\0';
    threaded = pthread_create(&writer, NULL, write_tables, &tw) == 0;
    if (!threaded)
        write_tables(&tw);
    t = mmd_now();
    have_analysis = mmd_analyze(&d, &an, err, sizeof err) == 0;
    if (!have_analysis) {
        mmd_log(MMD_LOG_WARNING, "no analysis: %s", err);
    } else {
        snprintf(path, sizeof path, "%s/metrics.json", run->out_dir);
        plot_rc = mmd_analysis_write_json(&d, &an, path, err, sizeof err);
        mmd_log(MMD_LOG_DEBUG, "analysis and metrics.json %.3f s",
                mmd_now() - t);
        t = mmd_now();
        snprintf(path, sizeof path, "%s/mmd", run->out_dir);
        if (plot_rc == 0)
            plot_rc = mmd_plot_diagram(&d, &an, path, err, sizeof err);
        mmd_log(MMD_LOG_DEBUG, "mmd.svg and mmd.png %.3f s", mmd_now() - t);
        if (plot_rc < 0)
            mmd_analysis_free(&an);
    }
    if (threaded)
        pthread_join(writer, NULL);
    mmd_log(MMD_LOG_DEBUG, "sweep %.3f s, mmd.csv and run.json %.3f s",
            stats.wall_time, tw.seconds);
    if (tw.rc < 0) {
        snprintf(err, sizeof err, "%s", tw.err);
        if (have_analysis && plot_rc == 0)
            mmd_analysis_free(&an);
        goto io;
    }
    if (plot_rc < 0)
        goto io;
    if (!run->opt.quiet) {
        report_failures(&d);
        mmd_log(MMD_LOG_INFO,
                "%s, %s at %.1f km/h: %zu/%zu points converged in %.2f s "
                "(%d threads); wrote %s/",
                d.model, d.vehicle, run->speed / KPH, stats.converged, total,
                stats.wall_time, run->jobs, run->out_dir);
        if (have_analysis)
            mmd_log(MMD_LOG_INFO,
                    "max AY %.3f g (trim %.3f g), understeer gradient %.3f "
                    "deg/g, stability index %.4f /g",
                    an.headline.max_ay_g, an.headline.max_ay_trim_g,
                    an.headline.understeer_gradient_deg_per_g,
                    an.headline.stability_index_per_g);
    }
    if (have_analysis)
        mmd_analysis_free(&an);
    mmd_diagram_free(&d);
    if ((double)stats.converged < run->min_converged * (double)total) {
        mmd_log(MMD_LOG_ERROR,
                "only %zu of %zu points converged (minimum %.0f%%)",
                stats.converged, total, 100.0 * run->min_converged);
        return MMD_EXIT_MODEL;
    }
    return MMD_EXIT_OK;
io:
    mmd_log(MMD_LOG_ERROR, "%s", err);
    mmd_diagram_free(&d);
    return MMD_EXIT_IO;
}
