/*
 * check_sample.c -- `mmd plugin check`: the configured instance and the
 * sample of the default grid the probes run at (check.h).
 */
#include "plugin/check.h"

#include "core/status.h"
#include "solve/solver.h"
#include "base/mem.h"

void mmd_plugin_check_instance(struct check_ctx *c, struct mmd_check_result *r)
{
    char err[2048] = "";
    int code;

    if (mmd_instance_create(&c->mi, c->pl, c->settings, mmd_host_sections,
                            &code, err, sizeof err) < 0) {
        c->rep->config_error = code == MMD_EXIT_CONFIG && c->settings->n > 0;
        say(r, MMD_CHECK_FAIL, "%s", err);
        return;
    }
    c->inst_ok = 1;
    c->nx = c->mi.nx;
    c->ny = c->mi.ny;
    c->wl = mmd_moment_scale(&c->mi.k);
    c->has_vel = mmd_model_has_velocities(c->m);
    say(r, MMD_CHECK_PASS, "created, %zu settings applied, set up: mass %g "
        "kg, wheelbase %g m, yaw inertia %g kg.m2, steering ratio %g",
        c->settings->n, c->mi.k.mass, c->mi.k.wheelbase, c->mi.k.yaw_inertia,
        c->mi.k.steering_ratio);
}

/* Each sample point's initial state and, where the host's steady solver
 * finds it from there, its steady state (the state a diagram would
 * show); the reference outputs and derivatives there. */
int mmd_plugin_check_sample(struct check_ctx *c)
{
    struct mmd_solver_config cfg;
    struct mmd_point_solver ps;
    struct mmd_point pt;
    char err[1024];
    size_t nx = c->nx, ny = c->ny, per = 2 * nx + ny + nx + nx + 2;
    double *X;

    c->speed = SPEED_KPH * MMD_MPS_PER_KPH;
    c->mem = mmd_xcalloc(N_SAMPLE * per + ny, sizeof *c->mem);
    if (!c->mem)
        return -1;
    mmd_solver_config_default(&cfg, c->speed);
    if (mmd_steady_solver(&c->mi, &cfg, &ps, err, sizeof err) < 0) {
        free(c->mem);
        c->mem = NULL;
        return -1;
    }
    pt.y = c->mem + N_SAMPLE * per;
    for (int i = 0; i < N_STEER; i++)
        for (int j = 0; j < N_BETA; j++) {
            struct check_sample *s = &c->pt[i * N_BETA + j];
            double *p = c->mem + (size_t)(i * N_BETA + j) * per;
            s->x0 = p;
            s->x = p + nx;
            s->y = p + 2 * nx;
            s->xdot = p + 2 * nx + ny;
            X = p + 3 * nx + ny; /* nx + 2: states, tether, drive */
            s->steer = (-1.0 + 2.0 * i / (N_STEER - 1)) * HANDWHEEL_MAX_DEG *
                       MMD_RAD_PER_DEG / c->mi.k.steering_ratio;
            s->beta = (-1.0 + 2.0 * j / (N_BETA - 1)) * BETA_MAX_DEG * MMD_RAD_PER_DEG;
            struct mmd_op op = {c->speed, s->beta, s->steer, 0.0};
            ps.forget(ps.ctx);
            s->init_rc = ps.guess(ps.ctx, &op, NULL, X);
            memcpy(s->x0, X, nx * sizeof *X);
            memcpy(s->x, X, nx * sizeof *X);
            s->u[MMD_IN_STEER] = s->steer;
            if (s->init_rc == 0 &&
                ps.solve(ps.ctx, &op, X, &pt) == 0) {
                s->steady = 1;
                memcpy(s->x, X, nx * sizeof *X);
                s->u[MMD_IN_MZ_EXT] = X[nx];
                s->u[MMD_IN_DRIVE] = X[nx + 1];
            }
            s->rc_y = mmd_model_outputs_unguarded(&c->mi, 0.0, s->x, s->u,
                                                  s->y);
            s->rc_xdot = mmd_model_derivatives(&c->mi, 0.0, s->x, s->u,
                                               s->xdot);
            s->usable = s->rc_y == 0 && s->rc_xdot == 0;
        }
    ps.destroy(ps.ctx);
    return 0;
}
