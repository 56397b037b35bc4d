/*
 * vehicle_model.c -- the entry points every model of the shared vehicle
 * description has in common (see vehicle_model.h).
 */
#include "vehicle_model.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params.h"
#include "tire.h"

void *vehicle_model_create(size_t size, const struct mmd_host *host,
                           const char *name, enum vehicle_user user,
                           int pure_slip_only, char *err, size_t errlen)
{
    struct vehicle_model *v = calloc(1, size);

    if (!v) {
        param_errf(err, errlen, "%s: out of memory", name);
        return NULL;
    }
    v->host = host;
    v->name = name;
    v->user = user;
    v->pure_slip_only = pure_slip_only;
    if (param_defaults(vehicle_param_table(user), &v->pending, err,
                       errlen) < 0) {
        free(v);
        return NULL;
    }
    return v;
}

void vehicle_model_destroy(void *instance)
{
    free(instance);
}

int vehicle_model_set_param(void *instance, const char *name,
                            const char *value, char *err, size_t errlen)
{
    struct vehicle_model *v = instance;

    return param_set(vehicle_param_table(v->user), &v->pending, name, value,
                     err, errlen);
}

int vehicle_model_get_param(void *instance, const char *name, char *buf,
                            size_t buflen)
{
    const struct vehicle_model *v = instance;

    return param_get(vehicle_param_table(v->user), &v->pending, name, buf,
                     buflen);
}

void vehicle_model_log(const struct vehicle_model *v, int level,
                       const char *fmt, ...)
{
    char msg[1600];
    va_list ap;

    if (!v->host || !v->host->log)
        return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    v->host->log(v->host->host_data, level, msg);
}

/* Where tire_setup() warnings go: kept per axle, then told once each,
 * naming both axles when they say the same (one file on both). */
struct warn_ctx {
    char msg[2][1400];
    int n;
};

static void tire_warning(void *ctx, const char *msg)
{
    struct warn_ctx *w = ctx;

    if (w->n < 2)
        snprintf(w->msg[w->n++], sizeof w->msg[0], "%s", msg);
}

int vehicle_model_prepare(const struct vehicle_model *v,
                          struct vehicle_params *p, struct vehicle_derived *d,
                          char *err, size_t errlen)
{
    static const char *const section[2] = {"tire.front", "tire.rear"};

    *p = v->pending;
    if (vehicle_derive(p, d, err, errlen) < 0)
        return -1;
    struct warn_ctx w[2];
    int same;

    memset(w, 0, sizeof w);

    for (int i = 0; i < 2; i++) {
        char msg[1400];

        if (v->pure_slip_only)
            p->tire[i].pure_slip_only = 1;
        if (tire_setup(&p->tire[i], msg, sizeof msg, tire_warning, &w[i]) <
            0) {
            param_errf(err, errlen, "%s: %s", section[i], msg);
            return -1;
        }
    }
    same = w[0].n == w[1].n;
    for (int k = 0; same && k < w[0].n; k++)
        same = strcmp(w[0].msg[k], w[1].msg[k]) == 0;
    for (int i = 0; i < (same ? 1 : 2); i++)
        for (int k = 0; k < w[i].n; k++)
            vehicle_model_log(v, MMD_LOG_WARNING, "%s: %s",
                              same ? "tire.front and tire.rear" : section[i],
                              w[i].msg[k]);
    return 0;
}

void vehicle_model_accept(struct vehicle_model *v,
                          const struct vehicle_params *p,
                          const struct vehicle_derived *d)
{
    v->p = *p;
    v->d = *d;
    v->ready = 1;
}

int vehicle_model_param_inert(void *instance, const char *name, char *why,
                              size_t whylen)
{
    static const char *const section[2] = {"tire.front", "tire.rear"};
    static const char *const model_name[3] = {"linear", "pacejka89", "mf"};
    const struct vehicle_model *v = instance;
    const struct tire_params *t = NULL;
    const char *key = NULL, *sec = NULL;
    size_t n;
    int model;

    if (param_find(vehicle_param_table(v->user), name) < 0)
        return -1;
    if (!v->ready)
        return 0;
    for (int i = 0; i < 2 && !key; i++) {
        n = strlen(section[i]);
        if (strncmp(name, section[i], n) == 0 && name[n] == '.') {
            key = name + n + 1;
            sec = section[i];
            t = &v->p.tire[i];
        }
    }
    if (!key || !t)
        return 0;
    model = t->model;
    if (model != TIRE_MF && (strcmp(key, "file") == 0 ||
                             strcmp(key, "pressure") == 0 ||
                             strncmp(key, "scale.", 6) == 0)) {
        param_errf(why, whylen, "only the MF tire reads it, and %s.model is "
                   "%s: set %s.model = mf to use it", sec, model_name[model],
                   sec);
        return 1;
    }
    if (model == TIRE_MF && strcmp(key, "cornering_stiffness") == 0) {
        param_errf(why, whylen, "the MF tire takes its cornering stiffness "
                   "from the .tir file; scale it with %s.scale.lky (or set "
                   "%s.model = linear)", sec, sec);
        return 1;
    }
    if (model == TIRE_MF && strcmp(key, "longitudinal_stiffness") == 0) {
        param_errf(why, whylen, "the MF tire takes its slip stiffness from "
                   "the .tir file; scale it with %s.scale.lkx (or set "
                   "%s.model = linear)", sec, sec);
        return 1;
    }
    if (model == TIRE_PACEJKA89 &&
        (strcmp(key, "cornering_stiffness") == 0 ||
         strcmp(key, "longitudinal_stiffness") == 0)) {
        param_errf(why, whylen, "the pacejka89 tire has its own stiffnesses "
                   "(docs/models.md §1.1): set %s.model = linear to use it, "
                   "or mf with %s.scale.lky and scale.lkx to scale a .tir "
                   "file's", sec, sec);
        return 1;
    }
    if (model == TIRE_LINEAR && strcmp(key, "mu_scale") == 0) {
        param_errf(why, whylen, "the linear tire has no friction limit: set "
                   "%s.model = pacejka89 or mf to use it", sec);
        return 1;
    }
    if (model == TIRE_MF && strcmp(key, "pressure") == 0 &&
        t->mf.fittyp < 61) {
        param_errf(why, whylen, "%s is MF 5.2, which has no pressure terms: "
                   "pressure needs an MF 6.1 file (%s.file)", t->file, sec);
        return 1;
    }
    return 0;
}

int vehicle_model_get_constants(void *instance, struct mmd_constants *c)
{
    const struct vehicle_model *v = instance;

    if (!v->ready)
        return -1;
    c->mass = v->d.mass;
    c->wheelbase = v->p.wheelbase;
    c->cg_to_front = v->d.a;
    c->yaw_inertia = v->p.yaw_inertia;
    c->steering_ratio = v->p.steering_ratio;
    c->wheel_radius = v->p.wheel_radius;
    c->track = 0.5 * (v->p.track_front + v->p.track_rear);
    c->width = v->p.width;
    return 0;
}
