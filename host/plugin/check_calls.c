/*
 * check_calls.c -- `mmd plugin check`: probes of the model functions at
 * the sample's points (check.h): what each call writes, finite results,
 * velocities() against outputs(), what VX, VY, R, AX and AY may depend on,
 * the initial state and the nominals.
 */
#include "plugin/check.h"
#include "base/mem.h"

#include <math.h>
#include <stdint.h>

/* Entries past the end of each array the model writes, to catch writes
 * beyond it. */
#define GUARD 4
/* AX and AY may move by this much (relative to |a| + 1e-3 g) when the
 * tether moment changes: a model that reaches them through a solve (a
 * Newton loop on the loads) may round differently, nothing more. */
#define ACCEL_RTOL 1e-9
/* velocities() against outputs(), relative: both compute the same
 * quantity, possibly by different operations. */
#define VEL_RTOL 1e-12
/* initial_state() more than this many nominals from the steady state in
 * any state is "far" (WARN): the host then spends most of a point's
 * work on the transient. */
#define INITIAL_FAR 10.0
/* A nominal off by more than this factor from the largest magnitude seen
 * (WARN): it sets the integrator's absolute tolerances. */
#define NOMINAL_FACTOR 100.0
/* Magnitudes below this many nominals count as "at rest" for the nominal
 * comparison: what a steady state leaves of a rate is rounding. */
#define STILL 1e-9

/* A NaN with a payload no arithmetic produces. */
static double sentinel(void)
{
    const uint64_t bits = UINT64_C(0x7ff4dead5eed1234);
    double v;

    memcpy(&v, &bits, sizeof v);
    return v;
}

/* 0 if entries [0, n) were all written and [n, n + GUARD) none. */
static int guarded(const double *a, size_t n, long *bad, int *past)
{
    double s = sentinel();

    for (size_t i = 0; i < n + GUARD; i++)
        if ((i < n) == same_bits(a[i], s)) {
            *bad = (long)i;
            *past = i >= n;
            return -1;
        }
    return 0;
}

void mmd_plugin_check_buffers(struct check_ctx *c, struct mmd_check_result *r)
{
    size_t n = c->ny > c->nx ? c->ny : c->nx;
    double *a = mmd_xmalloc((n + GUARD) * sizeof *a), s = sentinel();
    char at[96];
    long bad = 0;
    int past = 0;

    if (!a) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++) {
        const struct check_sample *p = &c->pt[k];
        const char *fn = NULL, *what = "";
        size_t len = 0;
        if (!p->usable)
            continue;
        for (size_t i = 0; i < n + GUARD; i++)
            a[i] = s;
        if (mmd_model_outputs_unguarded(&c->mi, 0.0, p->x, p->u, a) == 0 &&
            guarded(a, c->ny, &bad, &past) < 0)
            fn = "outputs", len = c->ny,
            what = past ? "" : out_name(c, (size_t)bad);
        for (size_t i = 0; !fn && i < n + GUARD; i++)
            a[i] = s;
        if (!fn && mmd_model_derivatives(&c->mi, 0.0, p->x, p->u, a) == 0 &&
            guarded(a, c->nx, &bad, &past) < 0)
            fn = "derivatives", len = c->nx,
            what = past ? "" : c->m->states[bad].name;
        for (size_t i = 0; !fn && i < n + GUARD; i++)
            a[i] = s;
        if (!fn && c->has_vel && mmd_model_velocities(&c->mi, p->x, a) == 0 &&
            guarded(a, 3, &bad, &past) < 0)
            fn = "velocities", len = 3, what = past ? "" : out_name(c, (size_t)bad);
        if (!fn)
            continue;
        if (past)
            say(r, MMD_CHECK_FAIL, "%s() at %s wrote entry %ld, past the %zu "
                "the descriptor declares: declare every output you write "
                "(n_extra_outputs) and size your own arrays from it",
                fn, where(p, at, sizeof at), bad, len);
        else
            say(r, MMD_CHECK_FAIL, "%s() at %s returned 0 without writing "
                "entry %ld (%s): write every declared entry", fn,
                where(p, at, sizeof at), bad, what);
        free(a);
        return;
    }
    free(a);
    say(r, MMD_CHECK_PASS, "outputs() writes exactly %zu entries, "
        "derivatives() %zu%s", c->ny, c->nx,
        c->has_vel ? ", velocities() 3" : "");
}

void mmd_plugin_check_finite(struct check_ctx *c, struct mmd_check_result *r)
{
    char at[96], first[160] = "";
    int steady = 0, usable = 0, positive = 0;

    for (int k = 0; k < N_SAMPLE; k++) {
        const struct check_sample *p = &c->pt[k];
        const char *kind = p->steady ? "steady state" : "initial state";
        int rc = p->rc_y ? p->rc_y : p->rc_xdot;
        steady += p->steady;
        usable += p->usable;
        if (rc != 0 && (p->steady || rc < 0)) {
            say(r, MMD_CHECK_FAIL, "%s() returned %d at the %s of %s (70 "
                "km/h): %s", p->rc_y ? "outputs" : "derivatives", rc, kind,
                where(p, at, sizeof at),
                p->steady ? "the same state the model gave during the "
                            "steady solve: results must not change"
                          : "< 0 abandons the point; return > 0 where the "
                            "state is only out of the model's range");
            return;
        }
        if (rc > 0) {
            if (!positive++)
                snprintf(first, sizeof first, "%s returned %d at the initial "
                         "state of %s", p->rc_y ? "outputs()" : "derivatives()",
                         rc, where(p, at, sizeof at));
            continue;
        }
        for (size_t i = 0; i < c->ny; i++)
            if (!isfinite(p->y[i])) {
                say(r, MMD_CHECK_FAIL, "output %s = %g at the %s of %s: "
                    "outputs must be finite (return > 0 or < 0 instead)",
                    out_name(c, i), p->y[i], kind, where(p, at, sizeof at));
                return;
            }
        for (size_t i = 0; i < c->nx; i++)
            if (!isfinite(p->xdot[i])) {
                say(r, MMD_CHECK_FAIL, "d%s/dt = %g at the %s of %s: "
                    "derivatives must be finite (return > 0 or < 0 instead)",
                    c->m->states[i].name, p->xdot[i], kind,
                    where(p, at, sizeof at));
                return;
            }
    }
    if (usable == 0) {
        say(r, MMD_CHECK_FAIL, "no point of the %d sampled from the default "
            "grid could be computed (at %.0f km/h)%s", N_SAMPLE, SPEED_KPH,
            "");
        return;
    }
    c->sample_ok = 1;
    if (positive)
        say(r, MMD_CHECK_PASS, "%d points of the default grid at %.0f km/h "
            "(%d at their steady state): outputs and derivatives finite at "
            "the %d computable; %d returned > 0 (out of the model's range, "
            "left out of the probes), first: %s", N_SAMPLE, SPEED_KPH, steady,
            usable, positive, first);
    else
        say(r, MMD_CHECK_PASS, "%d points of the default grid at %.0f km/h "
            "(%d at their steady state, the rest at the initial state): "
            "outputs and derivatives finite", N_SAMPLE, SPEED_KPH, steady);
}

void mmd_plugin_check_velocities(struct check_ctx *c,
                                 struct mmd_check_result *r)
{
    double v[3];
    char at[96];

    if (!c->has_vel) {
        say(r, MMD_CHECK_PASS, "not provided: the host calls outputs() for "
            "VX, VY, R (velocities() would make each right-hand side "
            "cheaper)");
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++) {
        const struct check_sample *p = &c->pt[k];
        if (!p->usable)
            continue;
        int rc = mmd_model_velocities(&c->mi, p->x, v);
        if (rc != 0) {
            say(r, MMD_CHECK_FAIL, "velocities() returned %d at %s where "
                "outputs() succeeded", rc, where(p, at, sizeof at));
            return;
        }
        for (int i = 0; i < 3; i++)
            if (!(fabs(v[i] - p->y[i]) <= VEL_RTOL * fabs(p->y[i]))) {
                say(r, MMD_CHECK_FAIL, "velocities() gives %s = %.17g at %s, "
                    "outputs() %.17g: they must agree", mmd_std_output_names[i],
                    v[i], where(p, at, sizeof at), p->y[i]);
                return;
            }
    }
    say(r, MMD_CHECK_PASS, "equal to outputs()' VX, VY, R at %d points "
        "(to %g relative)", N_SAMPLE, VEL_RTOL);
}

void mmd_plugin_check_state_outputs(struct check_ctx *c,
                                    struct mmd_check_result *r)
{
    double *y = mmd_xmalloc(c->ny * sizeof *y);
    char at[96];

    if (!y) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++) {
        const struct check_sample *p = &c->pt[k];
        if (!p->usable)
            continue;
        const double d[4][MMD_NUM_INPUTS] = {
            {0.02, 0, 0},
            {0, MZ_PROBE_CN * c->wl, 0},
            {0, 0, 0.05 * mmd_torque_scale(&c->mi.k)},
            {-p->u[0], -p->u[1], -p->u[2]}, /* u = 0, as the host uses */
        };
        static const char *const input[4] = {"steer", "mz_ext", "drive",
                                             "all inputs (u = 0)"};
        for (int q = 0; q < 4; q++) {
            double u[MMD_NUM_INPUTS];
            long i;
            for (int j = 0; j < MMD_NUM_INPUTS; j++)
                u[j] = p->u[j] + d[q][j];
            if (mmd_model_outputs_unguarded(&c->mi, 0.0, p->x, u, y) != 0)
                continue; /* a changed input may leave the model's range */
            if ((i = first_diff(y, p->y, 3)) >= 0) {
                say(r, MMD_CHECK_FAIL, "%s changes when %s changes (at %s: "
                    "%.17g vs %.17g): VX, VY and R must be functions of the "
                    "state alone; the host reads them with u = 0 to form its "
                    "inputs", mmd_std_output_names[i], input[q],
                    where(p, at, sizeof at), y[i], p->y[i]);
                free(y);
                return;
            }
        }
    }
    free(y);
    say(r, MMD_CHECK_PASS, "VX, VY, R unchanged by steer, tether, drive and "
        "u = 0 at %d points", N_SAMPLE);
}

void mmd_plugin_check_accel_mz_ext(struct check_ctx *c,
                                   struct mmd_check_result *r)
{
    double *y = mmd_xmalloc(c->ny * sizeof *y);
    char at[96];

    if (!y) {
        say(r, MMD_CHECK_FAIL, "out of memory");
        return;
    }
    for (int k = 0; k < N_SAMPLE; k++) {
        const struct check_sample *p = &c->pt[k];
        if (!p->usable)
            continue;
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            double u[MMD_NUM_INPUTS] = {p->u[0], p->u[1], p->u[2]};
            u[MMD_IN_MZ_EXT] += sgn * MZ_PROBE_CN * c->wl;
            if (mmd_model_outputs_unguarded(&c->mi, 0.0, p->x, u, y) != 0)
                continue;
            for (int i = MMD_OUT_AX; i <= MMD_OUT_AY; i++) {
                double tol = ACCEL_RTOL * (fabs(p->y[i]) + 1e-3 * MMD_GRAVITY);
                if (!(fabs(y[i] - p->y[i]) <= tol)) {
                    say(r, MMD_CHECK_FAIL, "%s changes by %.3g m/s2 when the "
                        "tether moment changes by %+.0f N.m (at %s): a pure "
                        "moment does not accelerate the CG, so %s must not "
                        "depend on u[MMD_IN_MZ_EXT] (add it only to the yaw "
                        "equation)", mmd_std_output_names[i], y[i] - p->y[i],
                        sgn * MZ_PROBE_CN * c->wl, where(p, at, sizeof at),
                        mmd_std_output_names[i]);
                    free(y);
                    return;
                }
            }
        }
    }
    free(y);
    say(r, MMD_CHECK_PASS, "AX, AY unchanged (to %g) by a tether moment of "
        "+-%.0f N.m at %d points", ACCEL_RTOL, MZ_PROBE_CN * c->wl, N_SAMPLE);
}

void mmd_plugin_check_initial_state(struct check_ctx *c,
                                    struct mmd_check_result *r)
{
    double far = 0.0;
    const struct check_sample *at_far = NULL;
    size_t i_far = 0;
    int steady = 0;
    char at[96];

    for (int k = 0; k < N_SAMPLE; k++) {
        const struct check_sample *p = &c->pt[k];
        if (p->init_rc != 0) {
            say(r, MMD_CHECK_FAIL, "initial_state() returned %d at %s (70 "
                "km/h): give a state for every point of the grid",
                p->init_rc, where(p, at, sizeof at));
            return;
        }
        for (size_t i = 0; i < c->nx; i++)
            if (!isfinite(p->x0[i])) {
                say(r, MMD_CHECK_FAIL, "initial_state() gives %s = %g at %s",
                    c->m->states[i].name, p->x0[i], where(p, at, sizeof at));
                return;
            }
        if (!p->steady)
            continue;
        steady++;
        for (size_t i = 0; i < c->nx; i++) {
            double d = fabs(p->x0[i] - p->x[i]) / c->m->states[i].nominal;
            if (d > far) {
                far = d;
                at_far = p;
                i_far = i;
            }
        }
    }
    if (steady == 0) {
        say(r, MMD_CHECK_WARN, "the host's steady solver converged at none "
            "of the %d sample points from initial_state(): check that it "
            "gives the speed and sideslip asked for", N_SAMPLE);
    } else if (far > INITIAL_FAR) {
        say(r, MMD_CHECK_WARN, "at %s, initial_state() gives %s = %g, the "
            "steady state has %g: %.0f nominals away (more than %g); a "
            "closer guess saves the host most of each point's transient",
            where(at_far, at, sizeof at), c->m->states[i_far].name,
            at_far->x0[i_far], at_far->x[i_far], far, INITIAL_FAR);
    } else {
        say(r, MMD_CHECK_PASS, "finite at %d points; within %.2g nominals of "
            "the steady state at the %d where it was found", N_SAMPLE, far,
            steady);
    }
}

/* The largest |v| of a variable over the sample, states or outputs. */
void mmd_plugin_check_nominals(struct check_ctx *c, struct mmd_check_result *r)
{
    char list[1024] = "";
    size_t used = 0, n = 0;

    for (size_t v = 0; v < c->nx + c->m->n_extra_outputs; v++) {
        int is_state = v < c->nx;
        const struct mmd_var *d = is_state
            ? &c->m->states[v] : &c->m->extra_outputs[v - c->nx];
        double most = 0.0, ratio;
        for (int k = 0; k < N_SAMPLE; k++) {
            const struct check_sample *p = &c->pt[k];
            if (!p->usable)
                continue;
            double a = is_state ? fabs(p->x[v])
                                : fabs(p->y[MMD_NUM_STD_OUTPUTS + v - c->nx]);
            if (a > most)
                most = a;
        }
        /* A state at rest in every steady turn (a vertical velocity, a
         * roll rate) shows only rounding here: nothing to compare. */
        if (most <= STILL * d->nominal)
            continue;
        ratio = most / d->nominal;
        if (ratio > NOMINAL_FACTOR || ratio < 1.0 / NOMINAL_FACTOR) {
            int w = snprintf(list + used, sizeof list - used,
                             "%s%s %s: nominal %g, magnitudes up to %g",
                             n ? "; " : "", is_state ? "state" : "output",
                             d->name, d->nominal, most);
            if (w > 0 && (size_t)w < sizeof list - used)
                used += (size_t)w;
            n++;
        }
    }
    if (n)
        say(r, MMD_CHECK_WARN, "%s (over %d points of the default grid): "
            "set each nominal to a typical magnitude; the host's absolute "
            "tolerances and convergence scales come from it", list,
            N_SAMPLE);
    else
        say(r, MMD_CHECK_PASS, "every nominal within a factor %g of the "
            "largest magnitude seen over %d points", NOMINAL_FACTOR,
            N_SAMPLE);
}
