/*
 * synth_bicycle.h -- in-memory MMDs of a bicycle model on the constant-speed
 * MMD manifold, for the analysis and plot tests (no simulation involved).
 *
 * Steady state with beta held and r = ay/V (docs/models.md §3.1), ISO
 * signs: alpha_f = beta + a r/V - delta, alpha_r = beta - b r/V, axle force
 * Fy = F(alpha); m ay = Fy_f + Fy_r, N = a Fy_f - b Fy_r, CN = N/(m g l).
 * F is linear (Fy = -C alpha) or a peaked Magic-Formula-like curve
 * Fy = -D sin(E atan(B alpha)), B = C/(E D), whose peak |Fy| = D lies at
 * |alpha| = tan(pi/(2E))/B.  Big Car numbers: docs/models.md §4.
 */
#ifndef SYNTH_BICYCLE_H
#define SYNTH_BICYCLE_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/diagram.h"

struct synth_car {
    double m, a, b, cf, cr, v;   /* kg, m, m, N/rad (axle), N/rad, m/s     */
    int peaked;                  /* 0: linear axles, 1: peaked curves     */
    double df, dr, shape;        /* peak forces (N) and E, when peaked    */
};

static inline struct synth_car synth_bigcar(int peaked)
{
    struct synth_car c = {.m = 1707, .a = 1.014, .b = 2.69 - 1.014,
                          .cf = 2 * 79345.0, .cr = 2 * 59545.0,
                          .v = 70 / MMD_KPH_PER_MPS, .peaked = peaked};
    double w = c.m * MMD_GRAVITY, l = c.a + c.b;

    /* mu = 0.9 on the static axle loads; E = 1.6 puts the peaks near
     * 8 deg (front) and 6.5 deg (rear) of slip. */
    c.df = 0.9 * w * c.b / l;
    c.dr = 0.9 * w * c.a / l;
    c.shape = 1.6;
    return c;
}

static inline double synth_force(const struct synth_car *c, int front,
                                 double alpha)
{
    double C = front ? c->cf : c->cr, D = front ? c->df : c->dr;

    if (!c->peaked)
        return -C * alpha;
    return -D * sin(c->shape * atan(C / (c->shape * D) * alpha));
}

/* |alpha| where the axle force peaks. */
static inline double synth_peak_slip(const struct synth_car *c, int front)
{
    double C = front ? c->cf : c->cr, D = front ? c->df : c->dr;
    return tan(M_PI / (2 * c->shape)) * c->shape * D / C;
}

/* The linear MMD's slopes (per rad, AY in g) from the stability
 * derivatives, and the steady-state steer gradient from K (deg/g):
 * stability dCN/dAY at constant delta, control dCN/d(delta) at constant
 * beta (per deg), steer gradient d(delta)/dAY on CN = 0, k_deg the
 * understeer gradient. */
struct synth_closed {
    double dayb, dayd, dcnb, dcnd;
    double stability, control_deg, steer_deg, k_deg;
};

static inline struct synth_closed synth_closed_form(const struct synth_car *c)
{
    struct synth_closed r;
    double g = MMD_GRAVITY, l = c->a + c->b, w = c->m * g, v = c->v;
    double yb = -(c->cf + c->cr), yd = c->cf, yr = (c->b * c->cr - c->a * c->cf) / v;
    double nb = c->b * c->cr - c->a * c->cf, nd = c->a * c->cf;
    double nr = -(c->a * c->a * c->cf + c->b * c->b * c->cr) / v;
    double meff = c->m - yr / v, deg = MMD_DEG_PER_RAD;

    r.dayb = yb / (meff * g);
    r.dayd = yd / (meff * g);
    r.dcnb = (nb + nr / v * yb / meff) / (w * l);
    r.dcnd = (nd + nr / v * yd / meff) / (w * l);
    r.stability = r.dcnb / r.dayb;
    r.control_deg = r.dcnd / deg;
    r.k_deg = deg * (w * c->b / l / c->cf - w * c->a / l / c->cr);
    r.steer_deg = r.k_deg + deg * l * g / (v * v);
    return r;
}

/* m ay - Fy_f - Fy_r for a trial ay; increasing in ay for these cars
 * (m exceeds (a C_f + b C_r)/V^2), so bisection finds the one root. */
static inline double synth_residual(const struct synth_car *c, double beta,
                                    double delta, double ay)
{
    double r = ay / c->v;
    return c->m * ay - synth_force(c, 1, beta + c->a * r / c->v - delta) -
           synth_force(c, 0, beta - c->b * r / c->v);
}

static inline double synth_ay(const struct synth_car *c, double beta,
                              double delta)
{
    if (!c->peaked) {
        double yr = (c->b * c->cr - c->a * c->cf) / c->v;
        return (-(c->cf + c->cr) * beta + c->cf * delta) / (c->m - yr / c->v);
    }
    double lo = -50, hi = 50;
    for (int k = 0; k < 200 && hi - lo > 1e-13; k++) {
        double mid = 0.5 * (lo + hi);
        if (synth_residual(c, beta, delta, mid) > 0)
            hi = mid;
        else
            lo = mid;
    }
    return 0.5 * (lo + hi);
}

/* Bisection for a root of an increasing function on [lo, hi]. */
static inline double synth_bisect(double (*f)(const struct synth_car *, double,
                                              double),
                                  const struct synth_car *c, double p,
                                  double lo, double hi)
{
    for (int k = 0; k < 200 && hi - lo > 1e-13; k++) {
        double mid = 0.5 * (lo + hi);
        if (f(c, p, mid) > 0)
            hi = mid;
        else
            lo = mid;
    }
    return 0.5 * (lo + hi);
}

static inline void synth_point(const struct mmd_diagram *d,
                               const struct synth_car *c, size_t i, size_t j)
{
    struct mmd_point *p = mmd_diagram_at(d, i, j);
    double beta = d->beta[j], delta = d->steer[i];
    double ay = synth_ay(c, beta, delta), r = ay / c->v;
    double ff = synth_force(c, 1, beta + c->a * r / c->v - delta);
    double fr = synth_force(c, 0, beta - c->b * r / c->v);
    double n = c->a * ff - c->b * fr;

    p->converged = 1;
    p->status = MMD_POINT_OK;
    p->ay_g = ay / MMD_GRAVITY;
    p->cn = n / (c->m * MMD_GRAVITY * (c->a + c->b));
    p->mz_ext = -n;
    p->sim_time = 1.0;
    p->rhs_evals = 100;
    p->y[MMD_OUT_VX] = c->v * cos(beta);
    p->y[MMD_OUT_VY] = c->v * sin(beta);
    p->y[MMD_OUT_R] = r;
    p->y[MMD_OUT_AY] = ay;
    p->y[MMD_OUT_MZ_TIRE] = n;
    p->y[MMD_OUT_FY_FRONT] = ff;
    p->y[MMD_OUT_FY_REAR] = fr;
}

/* A diagram on delta = d0..d1, beta = b0..b1 (deg, inclusive, steps in
 * deg).  Returns 0 or -1 (out of memory). */
static inline int synth_diagram(struct mmd_diagram *d,
                                const struct synth_car *c, double d0,
                                double d1, double dstep, double b0, double b1,
                                double bstep)
{
    static const char *const names[MMD_NUM_STD_OUTPUTS] = {
        "vx", "vy", "r", "ax", "ay", "mz_tire", "fy_front", "fy_rear", "roll"};
    static const char *const units[MMD_NUM_STD_OUTPUTS] = {
        "m/s", "m/s", "rad/s", "m/s2", "m/s2", "N.m", "N", "N", "rad"};
    size_t ns = (size_t)lround((d1 - d0) / dstep) + 1;
    size_t nb = (size_t)lround((b1 - b0) / bstep) + 1;

    if (mmd_diagram_alloc(d, ns, nb, MMD_NUM_STD_OUTPUTS) < 0)
        return -1;
    snprintf(d->model, sizeof d->model, "%s", c->peaked ? "peaked" : "linear");
    snprintf(d->vehicle, sizeof d->vehicle, "bigcar");
    snprintf(d->method, sizeof d->method, "steady");
    d->speed = c->v;
    d->k.mass = c->m;
    d->k.wheelbase = c->a + c->b;
    d->k.cg_to_front = c->a;
    d->k.yaw_inertia = 2901;
    d->k.steering_ratio = 16;
    d->k.wheel_radius = 0.33;
    d->k.track = 1.54;
    d->k.width = 1.85;
    for (size_t k = 0; k < MMD_NUM_STD_OUTPUTS; k++) {
        snprintf(d->out_name[k], sizeof d->out_name[k], "%s", names[k]);
        snprintf(d->out_unit[k], sizeof d->out_unit[k], "%s", units[k]);
    }
    for (size_t i = 0; i < ns; i++)
        d->steer[i] = (d0 + dstep * (double)i) * MMD_RAD_PER_DEG;
    for (size_t j = 0; j < nb; j++)
        d->beta[j] = (b0 + bstep * (double)j) * MMD_RAD_PER_DEG;
    for (size_t i = 0; i < ns; i++)
        for (size_t j = 0; j < nb; j++)
            synth_point(d, c, i, j);
    return 0;
}

/* DIR/mmd.csv (the host's writer) and a DIR/run.json with the keys
 * diagram.h documents, as `mmd diagram` leaves them.  Returns 0 or -1. */
static inline int synth_write_dir(const struct mmd_diagram *d, const char *dir)
{
    static const char *const kname[] = {
        "mass_kg", "wheelbase_m", "cg_to_front_m", "yaw_inertia_kg_m2",
        "steering_ratio", "wheel_radius_m", "track_m", "width_m"};
    const double kval[] = {d->k.mass, d->k.wheelbase, d->k.cg_to_front,
                           d->k.yaw_inertia, d->k.steering_ratio,
                           d->k.wheel_radius, d->k.track, d->k.width};
    char path[512], err[256];
    cJSON *root = cJSON_CreateObject(), *o;
    char *text;
    FILE *fp;

    snprintf(path, sizeof path, "%s/mmd.csv", dir);
    if (mmd_diagram_write_csv(d, path, err, sizeof err) < 0)
        return -1;
    o = cJSON_AddObjectToObject(root, "model");
    cJSON_AddStringToObject(o, "name", d->model);
    cJSON_AddStringToObject(o, "id", "org.mmd.test");
    cJSON_AddStringToObject(o, "version", "1");
    cJSON_AddStringToObject(o, "path", "none");
    cJSON_AddStringToObject(root, "vehicle", d->vehicle);
    cJSON_AddStringToObject(root, "method", d->method);
    cJSON_AddNumberToObject(root, "speed_m_s", d->speed);
    cJSON_AddNumberToObject(root, "speed_kph", d->speed * MMD_KPH_PER_MPS);
    o = cJSON_AddObjectToObject(root, "grid");
    cJSON_AddNumberToObject(o, "points", (double)(d->n_steer * d->n_beta));
    o = cJSON_AddObjectToObject(root, "constants");
    for (size_t k = 0; k < sizeof kname / sizeof kname[0]; k++)
        cJSON_AddNumberToObject(o, kname[k], kval[k]);
    o = cJSON_AddArrayToObject(root, "outputs");
    for (size_t k = 0; k < d->n_out; k++) {
        cJSON *e = cJSON_CreateObject();
        cJSON_AddStringToObject(e, "name", d->out_name[k]);
        cJSON_AddStringToObject(e, "unit", d->out_unit[k]);
        cJSON_AddItemToArray(o, e);
    }
    text = cJSON_Print(root);
    cJSON_Delete(root);
    snprintf(path, sizeof path, "%s/run.json", dir);
    fp = fopen(path, "w");
    if (!fp || !text) {
        if (fp)
            fclose(fp);
        cJSON_free(text);
        return -1;
    }
    fputs(text, fp);
    cJSON_free(text);
    return fclose(fp) == 0 ? 0 : -1;
}

#endif
