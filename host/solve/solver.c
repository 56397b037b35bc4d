/*
 * solver.c -- what both point solvers share (see solver.h): the default
 * configuration and how a converged point is recorded.
 */
#include "solve/solver.h"

static void converge_default(struct mmd_converge *c)
{
    c->tol_beta = 1e-7;
    c->tol_rate = 1e-4;
    c->tol_cn = 3e-7;
    c->t_first = 0.1;
    c->t_max = 30.0;
}

void mmd_solver_config_default(struct mmd_solver_config *c, double speed)
{
    mmd_controller_default_tuning(&c->tuning);
    converge_default(&c->converge);
    c->speed = speed;
    c->rtol = 1e-6;
    c->rtol_transient = 1e-5;
}

void mmd_point_accept(struct mmd_point *pt, double mz_ext, double drive,
                      double wl)
{
    pt->converged = 1;
    pt->status = MMD_POINT_OK;
    pt->mz_ext = mz_ext;
    pt->drive = drive;
    pt->cn = -mz_ext / wl;
    pt->ay_g = pt->y[MMD_OUT_AY] / MMD_GRAVITY;
}
