/*
 * optimize_int.h -- what the files of host/optimize/ share: one
 * evaluation of a design and its outcome.
 */
#ifndef MMD_OPTIMIZE_INT_H
#define MMD_OPTIMIZE_INT_H

#include "optimize/optimize.h"

struct mmd_opt_eval {
    long id;                    /* its row in history.csv, from 1        */
    int start;                  /* the start (multistart) it belongs to  */
    int gradient;               /* a finite-difference point of slsqp    */
    double x[MMD_OPT_MAX_VARS];
    double m[MMD_OPT_MAX_SPEEDS][MMD_OM_COUNT]; /* NaN: not found/asked  */
    double f;                   /* the objective (penalty when failed)   */
    double c[MMD_OPT_MAX_TERMS];/* constraints, <= 0 when satisfied      */
    int feasible;               /* every c <= its tolerance              */
    char status[48];            /* ok, or why it failed                  */
    char message[512];
    double time_s;
    int resumed;                /* read back from the history (--resume) */
};

/* Evaluate x (o->n_var values) into e: metrics, status, message, time (not
 * the objective).  Waits for one of the slots mmd_opt_slots() made.
 * Thread-safe. */
void mmd_opt_evaluate(const struct mmd_opt *o, const double *x,
                      struct mmd_opt_eval *e);
void mmd_opt_slots(int jobs);

/* The convergence plot: STEM.svg/png from the history.  0 or -1. */
int mmd_opt_plot(const struct mmd_opt *o, const struct mmd_opt_eval *const *h,
                 size_t n, const char *stem, char *err, size_t errlen);

/* A setting of the study's overrides where a run takes it (paths
 * relative to the file that set them; paths[] holds them, *n counts).
 * 0, or -1 out of memory. */
struct mmd_run_options;
int mmd_opt_put_over(struct mmd_run_options *ro, const struct mmd_setting *st,
                     char (*paths)[4096], int *n);

#endif
