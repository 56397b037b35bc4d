/*
 * diagram_job.c -- `mmd diagram`'s job once the run is prepared, read top
 * down in mmd_run_diagram(): prepare, the sweep (one method or both, and
 * crosscheck.csv), the dedicated solves, the analysis and metrics.json,
 * the outputs (mmd.csv, run.json) while the picture is drawn on a thread
 * of its own (which loads the plotting libraries during the sweep), the
 * summary and the exit code.
 */
#include "run/run.h"

#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "analysis/dedicated.h"
#include "analysis/metrics_json.h"
#include "base/atomic.h"
#include "base/fmt.h"
#include "model/call.h"
#include "model/isolate.h"
#include "base/log.h"
#include "picture/plot.h"
#include "base/progress.h"
#include "core/status.h"


static size_t count_status(const struct mmd_diagram *d,
                           enum mmd_point_status status)
{
    size_t n = 0;

    for (size_t p = 0; p < d->n_steer * d->n_beta; p++)
        n += d->pt[p].status == status;
    return n;
}

/* The picture, on a thread of its own from the start: PLplot's driver
 * and the fonts load while the grid is swept, then it draws once the
 * analysis is ready.  Loading and drawing must share the thread: pango
 * keeps its font caches per thread. */
enum { PIC_WAIT, PIC_DRAW, PIC_QUIT };

struct picture_job {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int state;
    const struct mmd_diagram *d;
    const struct mmd_analysis *an;
    char stem[4200];
    int rc;
    double seconds;
    char err[2048];
};

static void picture_draw(struct picture_job *p)
{
    double t = mmd_now();

    p->rc = mmd_plot_diagram(p->d, p->an, p->stem, p->err, sizeof p->err);
    p->seconds = mmd_now() - t;
}

static void *picture_run(void *arg)
{
    struct picture_job *p = arg;
    int state;

    mmd_plot_warm_up();
    pthread_mutex_lock(&p->mu);
    while (p->state == PIC_WAIT)
        pthread_cond_wait(&p->cv, &p->mu);
    state = p->state;
    pthread_mutex_unlock(&p->mu);
    if (state == PIC_DRAW)
        picture_draw(p);
    return NULL;
}

static void picture_tell(struct picture_job *p, int state)
{
    pthread_mutex_lock(&p->mu);
    p->state = state;
    pthread_cond_signal(&p->cv);
    pthread_mutex_unlock(&p->mu);
}

/* mmd.csv and run.json. */
struct table_writer {
    const struct mmd_run *run;
    const struct mmd_diagram *d;
    const struct mmd_sweep_stats *stats;
    const char *method;
    int rc;
    double seconds;
    char err[2048];
};

static void write_tables(struct table_writer *w)
{
    char path[4200];
    double t = mmd_now();

    snprintf(path, sizeof path, "%s/mmd.csv", w->run->write_dir);
    w->rc = mmd_diagram_write_csv(w->d, path, w->err, sizeof w->err);
    snprintf(path, sizeof path, "%s/run.json", w->run->write_dir);
    if (w->rc == 0)
        w->rc = mmd_run_write_json(w->run, w->method, w->d, w->stats, path,
                                   w->err, sizeof w->err);
    w->seconds = mmd_now() - t;
}

/* DIR/crosscheck.csv: dynamic vs steady per point, and the worst
 * differences where both converged. */
static int write_crosscheck(const struct mmd_diagram *dyn,
                            const struct mmd_diagram *st, const char *path,
                            double *max_dcn, double *max_day, size_t *both,
                            char *err, size_t errlen)
{
    struct mmd_atomic_file af;

    *max_dcn = *max_day = 0.0;
    *both = 0;
    if (mmd_atomic_open(&af, path, err, errlen) < 0)
        return -1;
    fputs("delta_deg,beta_deg,cn_dynamic,cn_steady,dcn,ay_dynamic_g,"
          "ay_steady_g,day_g,converged_dynamic,converged_steady\n", af.fp);
    for (size_t i = 0; i < dyn->n_steer; i++)
        for (size_t j = 0; j < dyn->n_beta; j++) {
            const struct mmd_point *a = mmd_diagram_at(dyn, i, j);
            const struct mmd_point *b = mmd_diagram_at(st, i, j);
            int ok = a->converged && b->converged;
            double dcn = ok ? a->cn - b->cn : (double)NAN;
            double day = ok ? a->ay_g - b->ay_g : (double)NAN;
            if (ok) {
                (*both)++;
                *max_dcn = fmax(*max_dcn, fabs(dcn));
                *max_day = fmax(*max_day, fabs(day));
            }
            /* As "%.10g,%.10g,%.12g,%.12g,%.6g,%.12g,%.12g,%.6g,%d,%d",
             * without printf's cost (fmt.h). */
            const double v[8] = {dyn->steer[i] / MMD_RAD_PER_DEG, dyn->beta[j] / MMD_RAD_PER_DEG,
                                 a->cn, b->cn, dcn, a->ay_g, b->ay_g, day};
            static const int prec[8] = {10, 10, 12, 12, 6, 12, 12, 6};
            /* a method's values where it did not converge, and the
             * differences where one did not, are empty cells */
            const int have[8] = {1, 1, a->converged, b->converged, ok,
                                 a->converged, b->converged, ok};
            char row[8 * (MMD_FMT_G_MAX + 1) + 32], *p = row;
            for (int k = 0; k < 8; k++) {
                if (have[k])
                    p += mmd_fmt_g(p, v[k], prec[k]);
                *p++ = ',';
            }
            p += snprintf(p, 32, "%d,%d\n", a->converged, b->converged);
            fwrite(row, 1, (size_t)(p - row), af.fp);
        }
    return mmd_atomic_commit(&af, err, errlen);
}

/* The picture's thread, started by the sweep once its worker processes
 * are forked (so no worker is forked from a process with a thread inside
 * PLplot or fontconfig), and so that the plotting libraries load during
 * the sweep; without it (--no-plot, or no thread) the picture is drawn on
 * this thread once the analysis is ready.  The second sweep of --method
 * both forks while the thread exists: glibc's fork() keeps malloc usable
 * in the child, and a worker calls nothing else the thread may hold a
 * lock in (no stdio: mmd_log writes with write(2)). */
struct picture_thread {
    struct picture_job *pic;
    pthread_t *thread;
    int wanted;
    int *drawing;
};

static void picture_thread_start(void *ctx)
{
    struct picture_thread *pt = ctx;

    if (pt->wanted && !*pt->drawing)
        *pt->drawing = pthread_create(pt->thread, NULL, picture_run,
                                      pt->pic) == 0;
}

static void picture_start(struct picture_job *pic, pthread_t *thread,
                          int *drawing, int no_plot, struct mmd_run *run,
                          struct picture_thread *pt)
{
    pthread_mutex_init(&pic->mu, NULL);
    pthread_cond_init(&pic->cv, NULL);
    *drawing = 0;
    pt->pic = pic;
    pt->thread = thread;
    pt->wanted = !no_plot;
    pt->drawing = drawing;
    run->sweep.started = picture_thread_start;
    run->sweep.started_ctx = pt;
}

static void picture_stop(struct picture_job *pic, pthread_t thread,
                         int drawing)
{
    if (drawing) {
        picture_tell(pic, PIC_QUIT);
        pthread_join(thread, NULL);
    }
    pthread_cond_destroy(&pic->cv);
    pthread_mutex_destroy(&pic->mu);
}

/* Sweep phase: the run's method into d; with --method both the steady
 * method too, into a diagram of its own that only crosscheck.csv keeps. */
static int sweep_phase(struct mmd_run *run, struct mmd_diagram *d,
                       struct mmd_sweep_stats *stats,
                       struct mmd_dedicated_job *ded)
{
    struct mmd_diagram ds;
    struct mmd_sweep_stats sstats;
    char err[2048], path[4200];
    int rc, both = run->method == MMD_METHOD_BOTH;
    size_t total = d->n_steer * d->n_beta;

    unsigned char *keep = NULL;

    /* --resume: the complete delta-lines are kept as they are. */
    if (run->opt.resume && mmd_run_resume_keep(run, d, &keep) < 0)
        return MMD_EXIT_CONFIG;
    run->sweep.keep_line = keep;
    /* the dedicated solves once the run's method is in (dedicated_phase) */
    run->sweep.after = ded ? mmd_dedicated_job_after : NULL;
    run->sweep.after_ctx = ded;
    rc = mmd_run_sweep(run, run->method == MMD_METHOD_STEADY ? MMD_METHOD_STEADY
                                                             : MMD_METHOD_DYNAMIC,
                       d, stats);
    run->sweep.keep_line = NULL;
    run->sweep.after = NULL;
    free(keep);
    if (rc != MMD_EXIT_OK || !both || stats->interrupted)
        return rc;
    if (mmd_run_alloc_diagram(run, &ds) < 0) {
        mmd_nomem_log("out of memory for the grid");
        return MMD_EXIT_NOMEM;
    }
    rc = mmd_run_sweep(run, MMD_METHOD_STEADY, &ds, &sstats);
    if (rc == MMD_EXIT_OK) {
        double max_dcn, max_day;
        size_t nboth;
        snprintf(path, sizeof path, "%s/crosscheck.csv", run->write_dir);
        if (write_crosscheck(d, &ds, path, &max_dcn, &max_day, &nboth, err,
                             sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            rc = MMD_EXIT_IO;
        } else if (!run->opt.quiet) {
            mmd_log(MMD_LOG_INFO,
                    "crosscheck: dynamic %zu, steady %zu, both %zu of %zu "
                    "converged; max |dCN| %.2e, max |dAY| %.2e g "
                    "(dynamic %.2f s, steady %.2f s)",
                    stats->converged, sstats.converged, nboth, total, max_dcn,
                    max_day, stats->wall_time, sstats.wall_time);
        }
    }
    mmd_diagram_free(&ds);
    return rc;
}

/* A diagram run's state from phase to phase (mmd_run_diagram). */
struct diagram_job {
    struct mmd_run *run;
    struct mmd_diagram d;
    struct mmd_sweep_stats stats;
    struct mmd_dedicated_job *ded;  /* NULL: out of memory for it, or    */
    int ded_none;                   /* ... none: the model steps itself  */
    struct mmd_analysis an;
    int have_analysis;              /* an is set (and must be freed)     */
    int ded_misconduct;             /* the model misbehaved in them      */
    double t_analysis;              /* when the analysis began           */
    int out_rc;                     /* 0, or -1 with err: metrics.json or
                                       the pictures could not be written */
    char err[2048];
    struct picture_job pic;
    struct picture_thread pth;
    pthread_t picture;
    int drawing;                    /* the picture's thread is running   */
    int picture_wanted;
    struct table_writer tw;
};

/* Prepare phase: the output folder, the grid (with room for the states
 * the dedicated solves start from), the dedicated-solve job, and the
 * picture's thread, which the sweep starts.  Returns an enum mmd_exit
 * code; on failure nothing is left to free. */
static int prepare_phase(struct diagram_job *j, struct mmd_run *run)
{
    j->run = run;
    j->pic.state = PIC_WAIT;
    j->pic.rc = 0;
    if (mmd_make_dirs(run->write_dir, j->err, sizeof j->err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", j->err);
        return MMD_EXIT_IO;
    }
    if (mmd_run_alloc_diagram(run, &j->d) < 0) {
        mmd_nomem_log("out of memory for the grid");
        return MMD_EXIT_NOMEM;
    }
    if (mmd_diagram_alloc_states(&j->d, run->inst[0].nx) < 0) {
        mmd_diagram_free(&j->d);
        mmd_nomem_log("out of memory for the grid");
        return MMD_EXIT_NOMEM;
    }
    /* The dedicated solves are the steady method's, which a model that
     * steps itself cannot run: its metrics are the grid's. */
    j->ded_none = mmd_model_steps(run->inst[0].m);
    j->ded = j->ded_none ? NULL
                         : mmd_dedicated_job_new(&run->solver, j->d.n_steer,
                                                 j->d.n_beta);
    picture_start(&j->pic, &j->picture, &j->drawing, run->opt.no_plot, run,
                  &j->pth);
    return MMD_EXIT_OK;
}

/* Analysis phase: what the grid says (analysis.h). */
static void analysis_phase(struct diagram_job *j)
{
    j->t_analysis = mmd_now();
    j->have_analysis = mmd_analyze(&j->d, &j->an, j->err, sizeof j->err) == 0;
    if (!j->have_analysis)
        mmd_log(MMD_LOG_WARNING, "no analysis: %s", j->err);
}

/* Dedicated-solve phase: the values the sweep's after-job solved for
 * into the analysis (dedicated.h), or the grid's own when they are
 * missing; the job is freed. */
static void dedicated_phase(struct diagram_job *j)
{
    if (j->have_analysis) {
        if (mmd_interrupted())
            ;   /* stop within a second: the grid's metrics will do */
        else if (j->ded_none)
            mmd_log(MMD_LOG_INFO, "metrics from the grid: the dedicated "
                    "solves are the steady method's, which a model that "
                    "steps itself (a Co-Simulation FMU) cannot run");
        else if (!j->ded)
            mmd_nomem_log("metrics from the grid only: out of memory for "
                          "the dedicated solves");
        else if ((j->ded_misconduct = mmd_dedicated_job_take(
                      j->ded, &j->stats, j->d.model, &j->an, j->err,
                      sizeof j->err)) != 0)
            mmd_log(MMD_LOG_WARNING, "metrics from the grid only: %s",
                    j->err);
        j->ded_misconduct = j->ded_misconduct > 0;
    }
    mmd_dedicated_job_free(j->ded);
    j->ded = NULL;
}

/* Metrics phase: metrics.json from the analysis. */
static void metrics_phase(struct diagram_job *j)
{
    char path[4200];

    if (!j->have_analysis)
        return;
    snprintf(path, sizeof path, "%s/metrics.json", j->run->write_dir);
    j->out_rc = mmd_analysis_write_json(&j->d, &j->an, path, j->err,
                                        sizeof j->err);
    mmd_log(MMD_LOG_DEBUG, "analysis and metrics.json %.3f s",
            mmd_now() - j->t_analysis);
}

/* Picture phase, its start: the picture's thread draws mmd.svg and
 * mmd.png (or quits) while this thread writes the tables. */
static void pictures_begin(struct diagram_job *j)
{
    j->picture_wanted = j->have_analysis && j->out_rc == 0 &&
                        !j->run->opt.no_plot;
    j->pic.d = &j->d;
    j->pic.an = &j->an;
    snprintf(j->pic.stem, sizeof j->pic.stem, "%s/mmd", j->run->write_dir);
    if (j->drawing)
        picture_tell(&j->pic, j->picture_wanted ? PIC_DRAW : PIC_QUIT);
}

/* Output phase: mmd.csv and run.json. */
static void outputs_phase(struct diagram_job *j)
{
    j->tw.run = j->run;
    j->tw.d = &j->d;
    j->tw.stats = &j->stats;
    j->tw.method = j->run->method == MMD_METHOD_BOTH ? "both" : j->d.method;
    j->tw.err[0] = '\0';
    write_tables(&j->tw);
}

/* Picture phase, its end: the thread's pictures joined (or drawn here
 * when there is no thread). */
static void pictures_end(struct diagram_job *j)
{
    if (j->drawing)
        pthread_join(j->picture, NULL);
    else if (j->picture_wanted)
        picture_draw(&j->pic);
    picture_stop(&j->pic, j->picture, 0);
    if (j->picture_wanted) {
        mmd_log(MMD_LOG_DEBUG, "mmd.svg and mmd.png %.3f s", j->pic.seconds);
        if (j->pic.rc < 0) {
            j->out_rc = -1;
            snprintf(j->err, sizeof j->err, "%s", j->pic.err);
        }
    }
}

/* Summary phase: what converged, why the rest did not, the headline. */
static void summary_phase(const struct mmd_run *run,
                          const struct mmd_diagram *d,
                          const struct mmd_sweep_stats *stats,
                          const struct mmd_analysis *an, int have_analysis)
{
    if (stats->interrupted || mmd_interrupted()) {
        mmd_log(MMD_LOG_WARNING,
                "interrupted (%s): %zu/%zu points done, the rest marked "
                "interrupted; wrote %s/ (mmd diagram --resume %s goes on)",
                mmd_interrupted() == SIGINT ? "SIGINT" : "SIGTERM",
                d->n_steer * d->n_beta - count_status(d, MMD_POINT_INTERRUPTED),
                d->n_steer * d->n_beta, run->out_dir, run->out_dir);
        return;
    }
    if (run->opt.quiet)
        return;
    mmd_log(MMD_LOG_INFO,
            "%s, %s at %.1f km/h: %zu/%zu points converged in %.2f s "
            "(%d threads); wrote %s/",
            d->model, d->vehicle, run->speed / MMD_MPS_PER_KPH, stats->converged,
            d->n_steer * d->n_beta, stats->wall_time, run->jobs,
            run->out_dir);
    if (have_analysis)
        mmd_log(MMD_LOG_INFO,
                "max AY %.3f g (trim %.3f g), understeer gradient %.3f "
                "deg/g, stability index %.4f /g",
                an->headline.max_ay_g, an->headline.max_ay_trim_g,
                an->headline.understeer_gradient_deg_per_g,
                an->headline.stability_index_per_g);
}

/* Verdict: the exit code of a run whose files are written. */
static int verdict(const struct diagram_job *j)
{
    const struct mmd_sweep_stats *stats = &j->stats;
    size_t total = j->d.n_steer * j->d.n_beta;

    if (stats->interrupted || mmd_interrupted())
        return mmd_interrupt_exit_code();
    /* A model that crashed, exited, hung or overran its outputs failed,
     * however many points converged (exit() is never a success). */
    if (stats->misconduct > 0) {
        mmd_log(MMD_LOG_ERROR, "the model misbehaved at %zu of %zu points "
                "(see above); the rest was written", stats->misconduct, total);
        return MMD_EXIT_MODEL;
    }
    if (j->ded_misconduct) {
        mmd_log(MMD_LOG_ERROR, "the model misbehaved in the dedicated solves "
                "(see above); the diagram and the grid's metrics were written");
        return MMD_EXIT_MODEL;
    }
    if ((double)stats->converged < j->run->min_converged * (double)total) {
        mmd_log(MMD_LOG_ERROR,
                "only %zu of %zu points converged (minimum %.0f%%)",
                stats->converged, total, 100.0 * j->run->min_converged);
        return MMD_EXIT_MODEL;
    }
    return MMD_EXIT_OK;
}

/* What the outputs and pictures phases left: 0, or MMD_EXIT_IO with the
 * message printed when a file could not be written. */
static int outputs_written(struct diagram_job *j)
{
    mmd_log(MMD_LOG_DEBUG, "sweep %.3f s, then its dedicated solves %.3f s; "
            "mmd.csv and run.json %.3f s", j->stats.wall_time,
            j->stats.after_time, j->tw.seconds);
    j->run->wrote = j->tw.rc == 0;
    if (j->tw.rc < 0)
        snprintf(j->err, sizeof j->err, "%s", j->tw.err);
    if (j->tw.rc < 0 || j->out_rc < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", j->err);
        return MMD_EXIT_IO;
    }
    return 0;
}

static void job_free(struct diagram_job *j)
{
    if (j->have_analysis)
        mmd_analysis_free(&j->an);
    mmd_dedicated_job_free(j->ded);
    mmd_diagram_free(&j->d);
}

/* A diagram run, phase by phase. */
int mmd_run_diagram(struct mmd_run *run)
{
    struct diagram_job j = {0};
    int rc;

    /* prepare: the folder, the grid, the dedicated-solve job, the picture */
    if ((rc = prepare_phase(&j, run)) != MMD_EXIT_OK)
        return rc;
    /* sweep: every point (the dedicated solves run as its after-job) */
    rc = sweep_phase(run, &j.d, &j.stats, j.ded);
    if (rc != MMD_EXIT_OK) {
        picture_stop(&j.pic, j.picture, j.drawing);
        job_free(&j);
        return rc;
    }
    /* analysis: what the grid says */
    analysis_phase(&j);
    /* dedicated solves: their values into the analysis */
    dedicated_phase(&j);
    /* metrics: metrics.json */
    metrics_phase(&j);
    /* pictures: drawn on their thread while the outputs are written */
    pictures_begin(&j);
    /* outputs: mmd.csv and run.json */
    outputs_phase(&j);
    /* pictures: waited for */
    pictures_end(&j);
    /* every file written, or the error */
    if ((rc = outputs_written(&j)) == 0) {
        /* summary: what converged, the headline */
        summary_phase(run, &j.d, &j.stats, &j.an, j.have_analysis);
        /* verdict: the exit code */
        rc = verdict(&j);
    }
    job_free(&j);
    return rc;
}
