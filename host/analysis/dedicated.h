/*
 * dedicated.h -- the values of an MMD's analysis that dedicated steady
 * solves of the model give independently of the grid: the metrics at
 * AY -> 0 (origin.h), the trim line's levels and largest AY (trim.h),
 * the largest AY of each side (maxay.h) and the axle saturation
 * boundaries (boundary.h).  The diagram job and the
 * manoeuvre's margins call mmd_dedicated_apply_isolated() after
 * mmd_analyze(); the
 * grid's own trim contour stays in the analysis (it is what the picture
 * draws).  Tools without the model (mmd plot, mmd compare) keep the
 * grid's values, and metrics.json says which were found how.
 */
#ifndef MMD_DEDICATED_H
#define MMD_DEDICATED_H

#include <stddef.h>

#include <cjson/cJSON.h>

#include "analysis/analysis.h"
#include "analysis/maxay.h"
#include "model/model.h"
#include "analysis/origin.h"
#include "solve/solver.h"
#include "solve/sweep.h"
#include "analysis/trim.h"

struct mmd_dedicated {
    struct mmd_origin origin;
    struct mmd_trim trim;
    struct mmd_maxay maxay;
    size_t n_front, n_rear;
    unsigned char (*how_front)[2], (*how_rear)[2];  /* enum mmd_bound_how */
    long solves, failed, rhs_evals;   /* the dedicated solves' work       */
    double seconds;
    unsigned what;                    /* the solves that ran (MMD_DED_*)  */
};

/* Solve on mi (its steady solver, cfg's speed) and put the results into
 * a (a->dedicated owns them; mmd_analysis_free frees them).  Returns 0,
 * or -1 with a message when no solver could be made (a is then the
 * grid's analysis, unchanged). */
int mmd_dedicated_apply(struct mmd_instance *mi,
                        const struct mmd_solver_config *cfg,
                        const struct mmd_diagram *d, struct mmd_analysis *a,
                        char *err, size_t errlen);

/* Which dedicated solves to run (mmd_dedicated_apply runs them all).
 * MMD_DED_MAXAY starts from the trim line's fold, so it brings
 * MMD_DED_TRIM with it; MMD_DED_BOUNDS follows the grid's lines and does
 * nothing on a diagram without points.  A value whose solves did not run
 * keeps what a holds (NaN in an analysis of mmd_analysis_init_empty), and
 * its status or how says "not asked". */
enum {
    MMD_DED_ORIGIN = 1, /* K, steer gradient, stability index, control */
    MMD_DED_TRIM = 2,   /* the trim line's largest AY                   */
    MMD_DED_MAXAY = 4,  /* max AY, CN there, the limit balance          */
    MMD_DED_BOUNDS = 8, /* the axle saturation boundaries               */
    MMD_DED_ALL = 15
};
int mmd_dedicated_apply_what(struct mmd_instance *mi,
                             const struct mmd_solver_config *cfg,
                             const struct mmd_diagram *d,
                             struct mmd_analysis *a, unsigned what,
                             char *err, size_t errlen);
void mmd_dedicated_free(struct mmd_dedicated *x);

/* The dedicated solves as a sweep's after-job (sweep.h), so they run in
 * one of the sweep's worker processes instead of a fork of their own:
 * made before the sweep with the grid's size (NULL: out of memory); the
 * worker analyses the finished diagram itself and solves; _take() puts
 * the values into the caller's own analysis of the same diagram and
 * returns as mmd_dedicated_apply_isolated() below. */
struct mmd_dedicated_job;
struct mmd_dedicated_job *mmd_dedicated_job_new(
    const struct mmd_solver_config *cfg, size_t n_steer, size_t n_beta);
/* The after-job itself: mmd_sweep_opts.after, with the job as its ctx. */
void mmd_dedicated_job_after(void *job, struct mmd_instance *mi,
                             const struct mmd_diagram *d);
int mmd_dedicated_job_take(struct mmd_dedicated_job *j,
                           const struct mmd_sweep_stats *st,
                           const char *model, struct mmd_analysis *a,
                           char *err, size_t errlen);
void mmd_dedicated_job_free(struct mmd_dedicated_job *j);

/* mmd_dedicated_apply() in a worker process (isolate.h; in this process
 * with MMD_ISOLATE_OFF), killed when no model call returned for `timeout`
 * s: a model that crashes, exits or hangs there costs the dedicated
 * values, not the run.  Returns 0 as mmd_dedicated_apply; -1 with err as
 * it (or out of memory); 1 with err when the model misbehaved ("model X
 * crashed:SIGSEGV in derivatives during the dedicated solves").  With
 * anything but 0, a is the grid's analysis, unchanged. */
int mmd_dedicated_apply_isolated(int isolate, double timeout,
                                 struct mmd_instance *mi,
                                 const struct mmd_solver_config *cfg,
                                 const struct mmd_diagram *d,
                                 struct mmd_analysis *a, char *err,
                                 size_t errlen);
/* The same with a choice of solves (MMD_DED_*). */
int mmd_dedicated_apply_isolated_what(int isolate, double timeout,
                                      struct mmd_instance *mi,
                                      const struct mmd_solver_config *cfg,
                                      const struct mmd_diagram *d,
                                      struct mmd_analysis *a, unsigned what,
                                      char *err, size_t errlen);

/* Add what the dedicated solves found, and how, to metrics.json's root
 * (called by mmd_analysis_write_json when a->dedicated is set). */
void mmd_dedicated_put_json(cJSON *root, const struct mmd_analysis *a);

#endif
