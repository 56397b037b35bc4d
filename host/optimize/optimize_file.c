/*
 * optimize_file.c -- reading an optimisation file (see optimize.h): its
 * [optimize] keys, the variables and their bounds, the objective and the
 * constraints, each checked at its file:line against the scenario's model.
 */
#include "optimize/optimize.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/dedicated.h"
#include "base/log.h"
#include "base/num.h"
#include "core/status.h"
#include "model/loader.h"
#include "core/limits.h"

const char *const mmd_opt_metric_names[MMD_OM_COUNT] = {
    "steer_gradient_deg_per_g", "understeer_gradient_deg_per_g",
    "stability_index_per_g",    "control_per_deg",
    "max_ay_trim_g",            "max_ay_g",
    "cn_at_max_ay",             "positive.max_ay_g",
    "negative.max_ay_g"};

const char *const mmd_opt_method_names[5] = {"bobyqa", "cobyla", "slsqp",
                                             "isres", "multistart"};

static const char *const short_names[] = {"K", "SI", "control", "max_ay_trim",
                                          "max_ay"};
static const int short_metric[] = {MMD_OM_UNDERSTEER_GRADIENT,
                                   MMD_OM_STABILITY, MMD_OM_CONTROL,
                                   MMD_OM_MAX_AY_TRIM, MMD_OM_MAX_AY};

static const char *const opt_keys[] = {
    "optimize.name", "optimize.scenario", "optimize.speed_kph",
    "optimize.objective", "optimize.method", "optimize.local",
    "optimize.starts", "optimize.seed", "optimize.max_evaluations",
    "optimize.xtol_rel", "optimize.ftol_abs", "optimize.fd_step",
    "optimize.penalty"};
#define N_OPT_KEYS (sizeof opt_keys / sizeof opt_keys[0])

static const char *const own_sections[] = {"optimize", "variables", "start",
                                           "target", "weight", "constraint",
                                           "tolerance"};
#define N_OWN (sizeof own_sections / sizeof own_sections[0])

/* The section of a key ("target" of "target.max_ay_g"), -1 if not own. */
static int own_section(const char *key, const char **rest)
{
    for (size_t k = 0; k < N_OWN; k++) {
        size_t n = strlen(own_sections[k]);
        if (strncmp(key, own_sections[k], n) == 0 && key[n] == '.') {
            *rest = key + n + 1;
            return (int)k;
        }
    }
    return -1;
}

/* METRIC or METRIC@KPH: the metric and the speeds (-1: all). */
static int parse_metric(const struct mmd_opt *o, const struct mmd_setting *st,
                        const char *text, int *metric, int *speed, char *err,
                        size_t errlen)
{
    char name[128];
    const char *at = strchr(text, '@');
    size_t n = at ? (size_t)(at - text) : strlen(text);
    const char *cands[MMD_OM_COUNT + 5];

    snprintf(name, sizeof name, "%.*s", (int)n, text);
    *metric = -1;
    for (int k = 0; k < MMD_OM_COUNT; k++)
        if (strcmp(name, mmd_opt_metric_names[k]) == 0)
            *metric = k;
    for (size_t k = 0; k < 5; k++)
        if (strcmp(name, short_names[k]) == 0)
            *metric = short_metric[k];
    if (*metric < 0) {
        for (int k = 0; k < MMD_OM_COUNT; k++)
            cands[k] = mmd_opt_metric_names[k];
        for (size_t k = 0; k < 5; k++)
            cands[MMD_OM_COUNT + k] = short_names[k];
        const char *near = mmd_nearest(name, cands, MMD_OM_COUNT + 5);
        mmd_setting_fail(st, err, errlen, "'%s' is no metric (one of metrics.json's "
                "headline names, positive.max_ay_g, negative.max_ay_g, or K, "
                "SI, control, max_ay_trim, max_ay)%s%s%s", name,
                near ? "; did you mean '" : "", near ? near : "",
                near ? "'?" : "");
        return -1;
    }
    *speed = -1;
    if (at) {
        double v;
        if (mmd_num_parse(at + 1, &v) < 0) {
            mmd_setting_fail(st, err, errlen, "'%s': expected METRIC@KPH", text);
            return -1;
        }
        for (size_t s = 0; s < o->n_speed; s++)
            if (fabs(o->speed_kph[s] - v) <= 1e-9 * v)
                *speed = (int)s;
        if (*speed < 0) {
            mmd_setting_fail(st, err, errlen, "'%s': %g km/h is not one of "
                    "[optimize] speed_kph", text, v);
            return -1;
        }
    }
    return 0;
}

static unsigned solves_of(int metric)
{
    switch (metric) {
    case MMD_OM_MAX_AY_TRIM:
        return MMD_DED_TRIM;
    case MMD_OM_MAX_AY:
    case MMD_OM_CN_AT_MAX_AY:
    case MMD_OM_MAX_AY_POS:
    case MMD_OM_MAX_AY_NEG:
        return MMD_DED_MAXAY;
    default:
        return MMD_DED_ORIGIN;
    }
}

static void term_name(const struct mmd_opt *o, struct mmd_opt_term *t,
                      const char *prefix)
{
    snprintf(t->name, sizeof t->name, "%s%s_at_%g_kph", prefix,
             mmd_opt_metric_names[t->metric], o->speed_kph[t->speed]);
}

/* Add a term (target or constraint) at its speed or at each. */
static int add_terms(struct mmd_opt *o, const struct mmd_setting *st,
                     int metric, int speed, int con, double value, int sense,
                     char *err, size_t errlen)
{
    for (size_t s = 0; s < o->n_speed; s++) {
        if (speed >= 0 && (size_t)speed != s)
            continue;
        size_t *n = con ? &o->n_con : &o->n_term;
        struct mmd_opt_term *t = con ? &o->con[*n] : &o->term[*n];
        if (*n >= MMD_OPT_MAX_TERMS)
            return mmd_setting_fail(st, err, errlen, "more than %d %s", MMD_OPT_MAX_TERMS,
                           con ? "constraints" : "targets");
        memset(t, 0, sizeof *t);
        t->metric = metric;
        t->speed = (int)s;
        t->value = value;
        t->weight = 1;
        t->sense = sense;
        t->tol = 1e-6;
        term_name(o, t, con ? "constraint_" : "");
        (*n)++;
        o->what |= solves_of(metric);
    }
    return 0;
}

static int number_at(const struct mmd_setting *st, const char *text,
                     double *v, char *err, size_t errlen)
{
    if (mmd_num_parse(text, v) < 0 || !isfinite(*v))
        return mmd_setting_fail(st, err, errlen, "'%s' is not a number", text);
    return 0;
}

/* The unit of a model parameter, "" if none or not the model's. */
static void unit_of(const struct mmd_plugin *pl, const char *key, char *unit,
                    size_t len)
{
    unit[0] = '\0';
    for (uint32_t i = 0; pl->model && i < pl->model->n_params; i++)
        if (strcmp(pl->model->params[i].name, key) == 0 &&
            pl->model->params[i].unit)
            snprintf(unit, len, "%s", pl->model->params[i].unit);
}

static int read_optimize_keys(struct mmd_opt *o, const struct mmd_settings *all,
                              char *err, size_t errlen)
{
    const struct mmd_setting *st;
    double v;

    if ((st = mmd_settings_find(all, "optimize.name"))) {
        snprintf(o->name, sizeof o->name, "%.255s", st->value);
    } else {
        const char *b = strrchr(o->file, '/');
        b = b ? b + 1 : o->file;
        snprintf(o->name, sizeof o->name, "%.*s", (int)strcspn(b, "."), b);
    }
    if (!(st = mmd_settings_find(all, "optimize.scenario"))) {
        snprintf(err, errlen, "%s: [optimize] needs scenario = FILE (the "
                 "scenario whose model and settings are optimised)", o->file);
        return -1;
    }
    mmd_setting_path(st, o->scenario, sizeof o->scenario);
    if ((st = mmd_settings_find(all, "optimize.speed_kph"))) {
        char buf[1024], *save = NULL;
        snprintf(buf, sizeof buf, "%s", st->value);
        for (char *w = strtok_r(buf, ", \t", &save); w;
             w = strtok_r(NULL, ", \t", &save)) {
            if (o->n_speed == MMD_OPT_MAX_SPEEDS)
                return mmd_setting_fail(st, err, errlen, "more than %d speeds",
                               MMD_OPT_MAX_SPEEDS);
            if (number_at(st, w, &v, err, errlen) < 0)
                return -1;
            if (!(v > 0))
                return mmd_setting_fail(st, err, errlen, "speed %g km/h: must be > 0",
                               v);
            o->speed_kph[o->n_speed++] = v;
        }
    }
    if (!o->n_speed)
        return mmd_setting_fail(st ? st : mmd_settings_find(all, "optimize.scenario"),
                       err, errlen, "[optimize] needs speed_kph = KPH ... "
                       "(the operating points of every evaluation)");
    o->method = -1;
    o->local = MMD_OPT_BOBYQA;
    for (int pass = 0; pass < 2; pass++) {
        const char *key = pass ? "optimize.local" : "optimize.method";
        if (!(st = mmd_settings_find(all, key)))
            continue;
        int m = -1;
        for (int k = 0; k < 5; k++)
            if (strcmp(st->value, mmd_opt_method_names[k]) == 0)
                m = k;
        if (m < 0 || (pass && m > MMD_OPT_SLSQP)) {
            const char *near = mmd_nearest(st->value, mmd_opt_method_names,
                                           pass ? 3 : 5);
            return mmd_setting_fail(st, err, errlen, "%s '%s': expected %s%s%s%s", key + 9,
                           st->value,
                           pass ? "bobyqa, cobyla or slsqp"
                                : "bobyqa, cobyla, slsqp, isres or multistart",
                           near ? " (did you mean '" : "", near ? near : "",
                           near ? "'?)" : "");
        }
        if (pass)
            o->local = m;
        else
            o->method = m;
    }
    o->starts = 4;
    o->seed = 1;
    o->max_eval = 200;
    o->xtol_rel = 1e-6;
    o->ftol_abs = 1e-12;
    o->fd_step = 1e-6;
    o->penalty = 1e6;
    if ((st = mmd_settings_find(all, "optimize.starts"))) {
        if (mmd_setting_number(st, 1, 1000, &v, err, errlen) < 0)
            return -1;
        o->starts = (int)v;
    }
    if ((st = mmd_settings_find(all, "optimize.seed"))) {
        if (mmd_setting_number(st, 0, 4294967295.0, &v, err, errlen) < 0)
            return -1;
        o->seed = (unsigned long)v;
    }
    if ((st = mmd_settings_find(all, "optimize.max_evaluations"))) {
        if (mmd_setting_number(st, 1, 1e7, &v, err, errlen) < 0)
            return -1;
        o->max_eval = (long)v;
    }
    if ((st = mmd_settings_find(all, "optimize.xtol_rel")) &&
        mmd_setting_number(st, 0, 1, &o->xtol_rel, err, errlen) < 0)
        return -1;
    if ((st = mmd_settings_find(all, "optimize.ftol_abs")) &&
        mmd_setting_number(st, 0, 1e300, &o->ftol_abs, err, errlen) < 0)
        return -1;
    if ((st = mmd_settings_find(all, "optimize.fd_step")) &&
        mmd_setting_number(st, 1e-12, 0.1, &o->fd_step, err, errlen) < 0)
        return -1;
    if ((st = mmd_settings_find(all, "optimize.penalty")) &&
        mmd_setting_number(st, 0, 1e300, &o->penalty, err, errlen) < 0)
        return -1;
    return 0;
}

/* A setting that would do nothing is refused. */
static int refuse_unused(const struct mmd_opt *o,
                         const struct mmd_settings *all, char *err,
                         size_t errlen)
{
    const struct mmd_setting *st;
    int ms = o->method == MMD_OPT_MULTISTART;
    int rnd = ms || o->method == MMD_OPT_ISRES;

    if ((st = mmd_settings_find(all, "optimize.local")) && !ms)
        return mmd_setting_fail(st, err, errlen, "local is multistart's local method: "
                       "with method = %s it would do nothing",
                       mmd_opt_method_names[o->method]);
    if ((st = mmd_settings_find(all, "optimize.starts")) && !ms)
        return mmd_setting_fail(st, err, errlen, "starts is multistart's: with method "
                       "= %s it would do nothing",
                       mmd_opt_method_names[o->method]);
    if ((st = mmd_settings_find(all, "optimize.seed")) && !rnd)
        return mmd_setting_fail(st, err, errlen, "seed is for isres and multistart: "
                       "method = %s is deterministic",
                       mmd_opt_method_names[o->method]);
    if ((st = mmd_settings_find(all, "optimize.fd_step")) &&
        !(o->method == MMD_OPT_SLSQP || (ms && o->local == MMD_OPT_SLSQP)))
        return mmd_setting_fail(st, err, errlen, "fd_step is slsqp's gradient step: "
                       "method = %s uses no gradient",
                       mmd_opt_method_names[o->method]);
    return 0;
}

static int read_variables(struct mmd_opt *o, const struct mmd_settings *all,
                          const struct mmd_plugin *pl, char *err,
                          size_t errlen)
{
    for (size_t i = 0; i < all->n; i++) {
        const struct mmd_setting *st = &all->v[i];
        const char *rest;
        if (own_section(st->key, &rest) != 1)
            continue;
        if (o->n_var == MMD_OPT_MAX_VARS)
            return mmd_setting_fail(st, err, errlen, "more than %d variables",
                           MMD_OPT_MAX_VARS);
        struct mmd_opt_var *v = &o->var[o->n_var];
        char lo[64], hi[64];
        const char *colon = strchr(st->value, ':');
        if (!colon || strchr(colon + 1, ':'))
            return mmd_setting_fail(st, err, errlen, "%s = '%s': expected LO:HI (its "
                           "bounds)", rest, st->value);
        snprintf(lo, sizeof lo, "%.*s", (int)(colon - st->value), st->value);
        snprintf(hi, sizeof hi, "%s", colon + 1);
        if (number_at(st, lo, &v->lo, err, errlen) < 0 ||
            number_at(st, hi, &v->hi, err, errlen) < 0)
            return -1;
        if (!(v->lo < v->hi))
            return mmd_setting_fail(st, err, errlen, "%s: the bounds %g:%g are empty "
                           "(LO must be below HI)", rest, v->lo, v->hi);
        if (strncmp(rest, "scenario.", 9) == 0 &&
            strcmp(rest, "scenario.speed_kph") == 0)
            return mmd_setting_fail(st, err, errlen, "the speed is an operating point, "
                           "not a design variable: list speeds in [optimize] "
                           "speed_kph");
        snprintf(v->key, sizeof v->key, "%s", rest);
        snprintf(v->file, sizeof v->file, "%s", st->file);
        v->line = st->line;
        unit_of(pl, rest, v->unit, sizeof v->unit);
        if (strncmp(rest, "scenario.", 9) != 0 && pl->model) {
            int known = 0;
            for (uint32_t k = 0; k < pl->model->n_params && !known; k++)
                known = strcmp(pl->model->params[k].name, rest) == 0;
            if (!known) {
                const char *cands[1024];
                uint32_t n = pl->model->n_params < 1024 ? pl->model->n_params
                                                        : 1024;
                for (uint32_t k = 0; k < n; k++)
                    cands[k] = pl->model->params[k].name;
                const char *near = mmd_nearest(rest, cands, n);
                return mmd_setting_fail(st, err, errlen, "'%s' is not a parameter of "
                               "model %s%s%s%s (mmd plugin info %s lists them)",
                               rest, pl->model->name,
                               near ? "; did you mean '" : "",
                               near ? near : "", near ? "'?" : "",
                               pl->model->name);
            }
        }
        v->x0 = 0.5 * (v->lo + v->hi);
        o->n_var++;
    }
    if (!o->n_var) {
        snprintf(err, errlen, "%s: no design variable: add [variables] with "
                 "KEY = LO:HI lines", o->file);
        return -1;
    }
    return 0;
}

static int read_terms(struct mmd_opt *o, const struct mmd_settings *all,
                      char *err, size_t errlen)
{
    const struct mmd_setting *st;
    int metric, speed;

    for (size_t i = 0; i < all->n; i++) {
        const char *rest;
        double v;
        st = &all->v[i];
        int sec = own_section(st->key, &rest);
        if (sec == 2) { /* start */
            size_t k = 0;
            while (k < o->n_var && strcmp(o->var[k].key, rest) != 0)
                k++;
            if (k == o->n_var)
                return mmd_setting_fail(st, err, errlen, "start of '%s', which is not "
                               "in [variables]", rest);
            if (number_at(st, st->value, &v, err, errlen) < 0)
                return -1;
            if (!(v >= o->var[k].lo && v <= o->var[k].hi))
                return mmd_setting_fail(st, err, errlen, "start %g of %s lies outside "
                               "its bounds %g:%g", v, rest, o->var[k].lo,
                               o->var[k].hi);
            o->var[k].x0 = v;
        } else if (sec == 3) { /* target */
            if (parse_metric(o, st, rest, &metric, &speed, err, errlen) < 0 ||
                number_at(st, st->value, &v, err, errlen) < 0 ||
                add_terms(o, st, metric, speed, 0, v, 0, err, errlen) < 0)
                return -1;
        } else if (sec == 5) { /* constraint */
            const char *t = st->value;
            int sense = 0;
            while (*t == ' ')
                t++;
            if (strncmp(t, ">=", 2) == 0)
                sense = 1;
            else if (strncmp(t, "<=", 2) == 0)
                sense = -1;
            if (!sense)
                return mmd_setting_fail(st, err, errlen, "%s = '%s': expected '>= "
                               "VALUE' or '<= VALUE'", rest, st->value);
            t += 2;
            while (*t == ' ')
                t++;
            if (parse_metric(o, st, rest, &metric, &speed, err, errlen) < 0 ||
                number_at(st, t, &v, err, errlen) < 0 ||
                add_terms(o, st, metric, speed, 1, v, sense, err, errlen) < 0)
                return -1;
        }
    }
    /* weights and tolerances, onto the terms they name */
    for (size_t i = 0; i < all->n; i++) {
        const char *rest;
        double v;
        st = &all->v[i];
        int sec = own_section(st->key, &rest);
        if (sec != 4 && sec != 6)
            continue;
        if (parse_metric(o, st, rest, &metric, &speed, err, errlen) < 0 ||
            number_at(st, st->value, &v, err, errlen) < 0)
            return -1;
        if (!(v > 0))
            return mmd_setting_fail(st, err, errlen, "%s must be > 0",
                           sec == 4 ? "a weight" : "a tolerance");
        int hit = 0;
        size_t n = sec == 4 ? o->n_term : o->n_con;
        struct mmd_opt_term *t = sec == 4 ? o->term : o->con;
        for (size_t k = 0; k < n; k++)
            if (t[k].metric == metric && (speed < 0 || t[k].speed == speed)) {
                if (sec == 4)
                    t[k].weight = v;
                else
                    t[k].tol = v;
                hit = 1;
            }
        if (!hit)
            return mmd_setting_fail(st, err, errlen, "%s of '%s', which has no %s: it "
                           "would do nothing", sec == 4 ? "weight" : "tolerance",
                           rest, sec == 4 ? "[target]" : "[constraint]");
    }
    return 0;
}

static int read_objective(struct mmd_opt *o, const struct mmd_settings *all,
                          char *err, size_t errlen)
{
    const struct mmd_setting *st = mmd_settings_find(all, "optimize.objective");
    char word[32], metric_s[128];
    int metric, speed;

    o->objective = MMD_OPT_TARGETS;
    if (st && strcmp(st->value, "targets") != 0) {
        if (sscanf(st->value, "%31s %127s", word, metric_s) != 2 ||
            (strcmp(word, "maximise") != 0 && strcmp(word, "minimise") != 0 &&
             strcmp(word, "maximize") != 0 && strcmp(word, "minimize") != 0))
            return mmd_setting_fail(st, err, errlen, "objective = '%s': expected "
                           "targets, maximise METRIC or minimise METRIC",
                           st->value);
        if (parse_metric(o, st, metric_s, &metric, &speed, err, errlen) < 0)
            return -1;
        if (speed >= 0)
            return mmd_setting_fail(st, err, errlen, "objective: %s is summed over the "
                           "speeds; give the metric without @KPH (or one "
                           "speed)", metric_s);
        o->objective = word[3] == 'i' ? MMD_OPT_MAXIMISE : MMD_OPT_MINIMISE;
        o->obj_metric = metric;
        o->what |= solves_of(metric);
        if (o->n_term) {
            const char *rest;
            for (size_t i = 0; i < all->n; i++)
                if (own_section(all->v[i].key, &rest) == 3)
                    return mmd_setting_fail(&all->v[i], err, errlen, "a target with "
                                   "objective = %s would do nothing (objective "
                                   "= targets uses them)", st->value);
        }
    } else if (!o->n_term) {
        snprintf(err, errlen, "%s: objective = targets needs a [target] "
                 "section (METRIC = VALUE), or give objective = maximise "
                 "METRIC", o->file);
        return -1;
    }
    if (o->method < 0)
        o->method = o->n_con ? MMD_OPT_COBYLA : MMD_OPT_BOBYQA;
    if (o->n_con && (o->method == MMD_OPT_BOBYQA ||
                     (o->method == MMD_OPT_MULTISTART &&
                      o->local == MMD_OPT_BOBYQA))) {
        st = mmd_settings_find(all, o->method == MMD_OPT_BOBYQA
                                        ? "optimize.method"
                                        : "optimize.local");
        snprintf(err, errlen, "%s: bobyqa takes bounds only, and there are "
                 "constraints: use cobyla (derivative-free) or slsqp "
                 "(gradients)", o->file);
        if (st)
            mmd_setting_fail(st, err, errlen, "bobyqa takes bounds only, and there are "
                    "constraints: use cobyla (derivative-free) or slsqp "
                    "(gradients)");
        return -1;
    }
    return 0;
}

int mmd_opt_load(struct mmd_opt *o, const char *path, int *code, char *err,
                 size_t errlen)
{
    struct mmd_settings all = {0};
    struct mmd_plugin pl = {0};
    int rc = -1;

    memset(o, 0, sizeof *o);
    *code = MMD_EXIT_CONFIG;
    snprintf(o->file, sizeof o->file, "%s", path);
    if (mmd_settings_read_kind(&all, path, "optimisation", err, errlen) < 0)
        goto out;
    for (size_t i = 0; i < all.n; i++) {
        const struct mmd_setting *a = &all.v[i];
        const char *rest;
        int sec = own_section(a->key, &rest);
        if (sec < 0) {
            if (mmd_settings_put(&o->over, a->key, a->value, a->file,
                                 a->line) < 0) {
                mmd_nomem_printf(err, errlen, "out of memory");
                *code = MMD_EXIT_NOMEM;
                goto out;
            }
            continue;
        }
        if (sec == 0) {
            int known = 0;
            for (size_t k = 0; k < N_OPT_KEYS && !known; k++)
                known = strcmp(a->key, opt_keys[k]) == 0;
            if (!known) {
                const char *near = mmd_nearest(a->key, opt_keys, N_OPT_KEYS);
                mmd_setting_fail(a, err, errlen, "'%s' is not an [optimize] key%s%s%s",
                        a->key, near ? " (did you mean '" : "",
                        near ? near + 9 : "", near ? "'?)" : "");
                goto out;
            }
        }
    }
    if (read_optimize_keys(o, &all, err, errlen) < 0)
        goto out;
    /* the scenario's model, for the variables' names and units */
    {
        struct mmd_settings scen = {0};
        const struct mmd_setting *m;
        snprintf(o->model, sizeof o->model, "%s", MMD_DEFAULT_MODEL);
        if (mmd_settings_read_kind(&scen, o->scenario, "scenario", err,
                                   errlen) < 0) {
            mmd_settings_free(&scen);
            goto out;
        }
        m = mmd_settings_find(&o->over, "scenario.model");
        if (!m)
            m = mmd_settings_find(&scen, "scenario.model");
        if (m) {
            if (strchr(m->value, '/'))
                mmd_setting_path(m, o->model, sizeof o->model);
            else
                snprintf(o->model, sizeof o->model, "%s", m->value);
        }
        mmd_settings_free(&scen);
    }
    if (mmd_plugin_open(&pl, o->model, err, errlen) < 0) {
        *code = MMD_EXIT_PLUGIN;
        goto out;
    }
    if (read_variables(o, &all, &pl, err, errlen) < 0 ||
        read_terms(o, &all, err, errlen) < 0 ||
        read_objective(o, &all, err, errlen) < 0 ||
        refuse_unused(o, &all, err, errlen) < 0)
        goto out;
    rc = 0;
out:
    if (pl.handle)
        mmd_plugin_close(&pl);
    mmd_settings_free(&all);
    if (rc < 0)
        mmd_settings_free(&o->over);
    return rc;
}

void mmd_opt_free(struct mmd_opt *o)
{
    mmd_settings_free(&o->over);
}
