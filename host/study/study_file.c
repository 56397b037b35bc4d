/*
 * study_file.c -- reading a study file (see study.h): its [sweep] keys,
 * the varied keys' values and zip groups, the sensitivity keys, each
 * checked against the base model at its file:line; study_plan.c turns
 * what it says into cases.
 */
#include "study/study.h"
#include "study/study_plan.h"
#include "base/log.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/num.h"
#include "model/loader.h"
#include "model/model.h"
#include "run/run.h"
#include "core/reserved.h"
#include "core/status.h"
#include "core/limits.h"
#include "base/mem.h"

/* The relative central-difference step when the study gives none: 5% of
 * the value.  The limit metrics move with the grid's points (max AY is
 * the outermost converged point), so a step of a few grid increments'
 * worth of change keeps them smooth; for the slope metrics, smooth in
 * the parameters, the O(h^2) error of 5% is a quarter of a percent. */
#define DEFAULT_REL_STEP 0.05

static const char *const sweep_keys[] = {
    "sweep.name", "sweep.scenario", "sweep.vary", "sweep.zip",
    "sweep.sensitivity", "sweep.sensitivity_step", "sweep.pictures",
    "sweep.min_converged"};
#define N_SWEEP_KEYS (sizeof sweep_keys / sizeof sweep_keys[0])

/* speed_kph and model stand for their scenario keys. */
static void setting_key(const char *name, char *key, size_t len)
{
    if (strcmp(name, "speed_kph") == 0 || strcmp(name, "model") == 0 ||
        strcmp(name, "method") == 0)
        snprintf(key, len, "scenario.%s", name);
    else
        snprintf(key, len, "%s", name);
}

/* Words of a value, split at blanks and commas. */
static size_t split_words(const char *text, char words[][128], size_t max)
{
    char buf[1024], *save = NULL;
    size_t n = 0;

    snprintf(buf, sizeof buf, "%s", text);
    for (char *w = strtok_r(buf, ", \t", &save); w && n < max;
         w = strtok_r(NULL, ", \t", &save))
        snprintf(words[n++], 128, "%s", w);
    return n;
}

/* A key's values: FROM:TO:STEP (numbers) or a list. */
static int read_values(struct mmd_study_key *k, const struct mmd_setting *st,
                       char *err, size_t errlen)
{
    char words[MMD_STUDY_MAX_LISTED_VALUES][128], e[256];
    size_t n;
    double x;

    if (strchr(st->value, ':')) {
        struct mmd_range r;
        if (mmd_range_parse(st->value, &r, e, sizeof e) < 0)
            return mmd_setting_fail(st, err, errlen, "%s: %s", st->key, e);
        n = mmd_range_count(&r);
        if (n > 100000)
            return mmd_setting_fail(st, err, errlen, "%s: %s", st->key,
                           "more than 100000 values");
        k->values = mmd_xcalloc(n, sizeof *k->values);
        if (!k->values) {
            mmd_nomem_printf(err, errlen, "out of memory");
            return -1;
        }
        for (size_t i = 0; i < n; i++) {
            char v[64];
            snprintf(v, sizeof v, "%.12g", mmd_range_value(&r, i));
            mmd_study_canonical(v, k->values[i], sizeof k->values[i]);
        }
        k->n = n;
        k->numeric = 1;
        return 0;
    }
    n = split_words(st->value, words, MMD_STUDY_MAX_LISTED_VALUES);
    if (n == 0)
        return mmd_setting_fail(st, err, errlen, "%s: %s", st->key, "no values");
    k->values = mmd_xcalloc(n, sizeof *k->values);
    if (!k->values) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    k->numeric = 1;
    for (size_t i = 0; i < n; i++) {
        if (strlen(words[i]) >= sizeof k->values[i])
            return mmd_setting_fail(st, err, errlen, "%s: value '%s' too long",
                           st->key, words[i]);
        mmd_study_canonical(words[i], k->values[i], sizeof k->values[i]);
        k->numeric &= mmd_num_parse(words[i], &x) == 0;
        for (size_t j = 0; j < i; j++)
            if (strcmp(k->values[j], k->values[i]) == 0)
                return mmd_setting_fail(st, err, errlen, "%s: '%s' given twice",
                               st->key, words[i]);
    }
    k->n = n;
    return 0;
}

/* "key_unit" for a CSV header ('/' as "_per_", '.' and spaces as '_'). */
static void header_of(const char *name, const char *unit, char *out,
                      size_t len)
{
    char u[96];
    size_t k = 0;

    for (const char *p = unit; *p && k + 6 < sizeof u; p++) {
        if (*p == '/') {
            memcpy(u + k, "_per_", 5);
            k += 5;
        } else {
            u[k++] = (*p == '.' || *p == ' ' || *p == '^') ? '_' : *p;
        }
    }
    u[k] = '\0';
    if (u[0])
        snprintf(out, len, "%s_%s", name, u);
    else
        snprintf(out, len, "%s", name);
}

/* A key's unit and default from the base model (host keys have none). */
static const struct mmd_param *param_of(const struct mmd_plugin *pl,
                                        const char *key)
{
    for (uint32_t i = 0; pl->model && i < pl->model->n_params; i++)
        if (strcmp(pl->model->params[i].name, key) == 0)
            return &pl->model->params[i];
    return NULL;
}

static void name_key(const struct mmd_plugin *pl, const char *name,
                     char *key, size_t klen, char *unit, size_t ulen,
                     char *header, size_t hlen)
{
    const struct mmd_param *p;

    setting_key(name, key, klen);
    p = param_of(pl, key);
    snprintf(unit, ulen, "%s", p && p->unit ? p->unit : "");
    /* Dimensionless ("-", "1") has no unit; speed_kph's name carries it. */
    if (strcmp(name, "speed_kph") == 0 || strcmp(unit, "-") == 0 ||
        strcmp(unit, "1") == 0)
        unit[0] = '\0';
    header_of(name, unit, header, hlen);
}

/* With one model for every case, a model key it does not have is the
 * study file's error, at its line, with the nearest name; host keys are
 * checked by the run itself. */
static int check_model_key(const struct mmd_plugin *pl, const char *key,
                           const struct mmd_setting *st, char *err,
                           size_t errlen)
{
    const struct mmd_model *m = pl->model;
    const char **names;
    const char *near = NULL;

    if (!m || mmd_is_host_key(key, mmd_host_sections) || param_of(pl, key))
        return 0;
    names = mmd_xmalloc((m->n_params + 1) * sizeof *names);
    if (names) {
        for (uint32_t i = 0; i < m->n_params; i++)
            names[i] = m->params[i].name;
        near = mmd_nearest(key, names, m->n_params);
        free(names);
    }
    mmd_setting_fail(st, err, errlen, "unknown key '%s' for model %s", key, m->name);
    if (near)
        snprintf(err + strlen(err), errlen - strlen(err),
                 " (did you mean '%s'?)", near);
    return -1;
}

/* The sensitivity keys of `list`: each one's base value and steps, and
 * its three cases. */
static int sensitivity_keys(struct mmd_study *s,
                            const struct mmd_settings *base,
                            const struct mmd_plugin *pl,
                            const struct mmd_settings *all,
                            const struct mmd_setting *list, char *err,
                            size_t errlen)
{
    char words[MMD_STUDY_MAX_KEYS + 1][128], key[160];
    const struct mmd_setting *st;
    double h = DEFAULT_REL_STEP;
    size_t n = split_words(list->value, words, MMD_STUDY_MAX_KEYS + 1);

    if (n > MMD_STUDY_MAX_KEYS)
        return mmd_setting_fail(list, err, errlen, "more than %d sensitivity keys%s",
                       MMD_STUDY_MAX_KEYS, "");
    if ((st = mmd_settings_find(all, "sweep.sensitivity_step")) &&
        mmd_setting_number(st, 1e-6, 0.5, &h, err, errlen) < 0)
        return -1;
    for (size_t k = 0; k < n; k++) {
        struct mmd_study_sens *z = &s->sens[s->n_sens];
        const struct mmd_setting *bv;
        const struct mmd_param *p;

        name_key(pl, words[k], z->key, sizeof z->key, z->unit, sizeof z->unit,
                 z->header, sizeof z->header);
        snprintf(z->name, sizeof z->name, "%.127s", words[k]);
        z->rel_step = h;
        snprintf(key, sizeof key, "sensitivity_step.%.127s", words[k]);
        if ((st = mmd_settings_find(all, key)) &&
            mmd_setting_number(st, 1e-6, 0.5, &z->rel_step, err, errlen) < 0)
            return -1;
        /* The base value: the files' or the model's default. */
        p = param_of(pl, z->key);
        if ((bv = mmd_settings_find(base, z->key))) {
            if (mmd_num_parse(bv->value, &z->base) < 0)
                return mmd_setting_fail(list, err, errlen,
                               "sensitivity key %s: its value '%s' is not a "
                               "number", words[k], bv->value);
        } else if (strcmp(z->key, "scenario.speed_kph") == 0) {
            z->base = MMD_DEFAULT_SPEED_KPH;
        } else if (p && p->kind == MMD_PARAM_REAL && p->default_value) {
            mmd_num_parse_as(p->default_value, MMD_NUM_BLANKS, &z->base);
        } else {
            return mmd_setting_fail(list, err, errlen,
                           "sensitivity key %s is not a number the scenario "
                           "or the model %s sets",
                           words[k], pl->model ? pl->model->name : "?");
        }
        if (z->base == 0)
            return mmd_setting_fail(list, err, errlen,
                           "sensitivity key %s is 0 at the base point: a "
                           "relative step is undefined (give it a nonzero "
                           "value in [grid]/[section] of the study)%s",
                           words[k], "");
        if (mmd_study_plan_sens(s, base, z) < 0)
            goto oom;
        s->n_sens++;
    }
    return 0;
oom:
    mmd_nomem_printf(err, errlen, "out of memory");
    return -1;
}

int mmd_study_load(struct mmd_study *s, const char *path, int *code,
                   char *err, size_t errlen)
{
    struct mmd_settings all = {0}, base = {0};
    struct mmd_plugin pl = {0};
    const struct mmd_setting *st, *vary;
    char words[MMD_STUDY_MAX_KEYS + 1][128], model[4096] = MMD_DEFAULT_MODEL;
    size_t n;
    int rc = -1;

    memset(s, 0, sizeof *s);
    *code = MMD_EXIT_CONFIG;
    snprintf(s->file, sizeof s->file, "%s", path);
    s->min_converged = MMD_DEFAULT_MIN_CONVERGED;
    if (mmd_settings_read_kind(&all, path, "study", err, errlen) < 0)
        goto out;

    /* [sweep] keys, the values of varied keys, everything else an
     * override of the scenario. */
    vary = mmd_settings_find(&all, "sweep.vary");
    for (size_t i = 0; i < all.n; i++) {
        const struct mmd_setting *a = &all.v[i];
        int known = 0;
        if (strncmp(a->key, "sensitivity_step.", 17) == 0)
            continue;
        if (strncmp(a->key, "sweep.", 6) != 0) {
            if (mmd_settings_put(&s->over, a->key, a->value, a->file,
                                 a->line) < 0)
                goto oom;
            continue;
        }
        for (size_t k = 0; k < N_SWEEP_KEYS && !known; k++)
            known = strcmp(a->key, sweep_keys[k]) == 0;
        if (!known) {
            n = vary ? split_words(vary->value, words, MMD_STUDY_MAX_KEYS) : 0;
            for (size_t k = 0; k < n && !known; k++)
                known = strcmp(a->key + 6, words[k]) == 0;
        }
        if (!known) {
            const char *near = mmd_nearest(a->key, sweep_keys, N_SWEEP_KEYS);
            mmd_setting_fail(a, err, errlen,
                    "'%s' is neither a [sweep] key nor listed in vary%s",
                    a->key, "");
            if (near)
                snprintf(err + strlen(err), errlen - strlen(err),
                         " (did you mean '%s'?)", near);
            goto out;
        }
    }
    if (!(st = mmd_settings_find(&all, "sweep.scenario"))) {
        snprintf(err, errlen, "%s: [sweep] needs scenario = FILE", path);
        goto out;
    }
    mmd_setting_path(st, s->scenario, sizeof s->scenario);
    if ((st = mmd_settings_find(&all, "sweep.name"))) {
        /* it names the folder out/<name>: one plain component */
        if (!mmd_run_name_ok(st->value)) {
            mmd_setting_fail(st, err, errlen, "sweep.name '%s' must be a plain name "
                    "(letters, digits, space, '-_.+', not starting with "
                    "'.'): it names the folder out/<name>", st->value);
            goto out;
        }
        snprintf(s->name, sizeof s->name, "%.255s", st->value);
    } else {
        const char *b = strrchr(path, '/');
        b = b ? b + 1 : path;
        snprintf(s->name, sizeof s->name, "%.*s", (int)strcspn(b, "."), b);
        if (!mmd_run_name_ok(s->name)) {
            snprintf(err, errlen, "%s: the file's name gives no plain "
                     "folder name for out/<name>: give [sweep] name = NAME",
                     path);
            goto out;
        }
    }
    if ((st = mmd_settings_find(&all, "sweep.min_converged")) &&
        mmd_setting_number(st, 0, 1, &s->min_converged, err, errlen) < 0)
        goto out;
    if ((st = mmd_settings_find(&all, "sweep.pictures"))) {
        if (strcmp(st->value, "yes") == 0)
            s->pictures = 1;
        else if (strcmp(st->value, "no") != 0) {
            mmd_setting_fail(st, err, errlen, "pictures = '%s': expected yes or no%s",
                    st->value, "");
            goto out;
        }
    }
    if (mmd_study_plan_base(s, &base, err, errlen) < 0)
        goto out;

    /* The base model, for units and defaults. */
    if ((st = mmd_settings_find(&base, "scenario.model"))) {
        if (strchr(st->value, '/'))
            mmd_setting_path(st, model, sizeof model);
        else
            snprintf(model, sizeof model, "%s", st->value);
    }
    snprintf(s->model, sizeof s->model, "%s", model);
    if (mmd_plugin_open(&pl, model, err, errlen) < 0) {
        *code = MMD_EXIT_PLUGIN;
        goto out;
    }

    if (vary) {
        n = split_words(vary->value, words, MMD_STUDY_MAX_KEYS + 1);
        if (n > MMD_STUDY_MAX_KEYS) {
            mmd_setting_fail(vary, err, errlen, "more than %d varied keys%s",
                    MMD_STUDY_MAX_KEYS, "");
            goto out;
        }
        for (size_t k = 0; k < n; k++) {
            struct mmd_study_key *key = &s->keys[s->n_keys];
            char vk[160];
            for (size_t j = 0; j < k; j++)
                if (strcmp(words[j], words[k]) == 0) {
                    mmd_setting_fail(vary, err, errlen, "'%s' listed twice%s",
                            words[k], "");
                    goto out;
                }
            snprintf(key->name, sizeof key->name, "%.127s", words[k]);
            name_key(&pl, words[k], key->key, sizeof key->key, key->unit,
                     sizeof key->unit, key->header, sizeof key->header);
            key->group = -1;
            snprintf(vk, sizeof vk, "sweep.%.127s", words[k]);
            if (!(st = mmd_settings_find(&all, vk))) {
                mmd_setting_fail(vary, err, errlen,
                        "'%s' is varied but has no values (add %s = ... to "
                        "[sweep])", words[k], words[k]);
                goto out;
            }
            s->n_keys++;
            if (read_values(key, st, err, errlen) < 0)
                goto out;
        }
    }
    if ((st = mmd_settings_find(&all, "sweep.zip"))) {
        char groups[1024], *save = NULL;
        int g = 0;
        snprintf(groups, sizeof groups, "%s", st->value);
        for (char *grp = strtok_r(groups, ";", &save); grp;
             grp = strtok_r(NULL, ";", &save), g++) {
            size_t first = (size_t)-1;
            n = split_words(grp, words, MMD_STUDY_MAX_KEYS);
            for (size_t w = 0; w < n; w++) {
                size_t k = 0;
                while (k < s->n_keys && strcmp(s->keys[k].name, words[w]) != 0)
                    k++;
                if (k == s->n_keys) {
                    mmd_setting_fail(st, err, errlen, "zip: '%s' is not in vary%s",
                            words[w], "");
                    goto out;
                }
                if (s->keys[k].group >= 0) {
                    mmd_setting_fail(st, err, errlen, "zip: '%s' is in two groups%s",
                            words[w], "");
                    goto out;
                }
                if (first == (size_t)-1)
                    first = k;
                else if (s->keys[k].n != s->keys[first].n) {
                    char msg[64];
                    snprintf(msg, sizeof msg, "%zu and %zu", s->keys[first].n,
                             s->keys[k].n);
                    mmd_setting_fail(st, err, errlen,
                            "zip: keys moving together need as many values "
                            "each (%s: %s)", grp, msg);
                    goto out;
                }
                s->keys[k].group = g;
            }
        }
    }
    {
        int one_model = 1;
        for (size_t k = 0; k < s->n_keys; k++)
            one_model &= strcmp(s->keys[k].key, "scenario.model") != 0;
        for (size_t i = 0; one_model && i < s->over.n; i++)
            if (check_model_key(&pl, s->over.v[i].key, &s->over.v[i], err,
                                errlen) < 0)
                goto out;
        for (size_t k = 0; one_model && k < s->n_keys; k++)
            if (check_model_key(&pl, s->keys[k].key, vary, err, errlen) < 0)
                goto out;
        if (one_model && (st = mmd_settings_find(&all, "sweep.sensitivity"))) {
            n = split_words(st->value, words, MMD_STUDY_MAX_KEYS);
            for (size_t k = 0; k < n; k++) {
                char key[160];
                setting_key(words[k], key, sizeof key);
                if (check_model_key(&pl, key, st, err, errlen) < 0)
                    goto out;
            }
        }
    }
    if (mmd_study_plan_product(s, &base, err, errlen) < 0)
        goto out;
    if ((st = mmd_settings_find(&all, "sweep.sensitivity")) &&
        sensitivity_keys(s, &base, &pl, &all, st, err, errlen) < 0)
        goto out;
    for (size_t i = 0; i < all.n; i++)
        if (strncmp(all.v[i].key, "sensitivity_step.", 17) == 0) {
            int named = 0;
            for (size_t k = 0; k < s->n_sens && !named; k++)
                named = strcmp(s->sens[k].name, all.v[i].key + 17) == 0;
            if (!named) {
                mmd_setting_fail(&all.v[i], err, errlen,
                        "'%s' is not a sensitivity key%s", all.v[i].key + 17,
                        "");
                goto out;
            }
        }
    rc = 0;
    goto out;
oom:
    mmd_nomem_printf(err, errlen, "out of memory");
out:
    if (pl.handle)
        mmd_plugin_close(&pl);
    mmd_settings_free(&all);
    mmd_settings_free(&base);
    if (rc < 0)
        mmd_study_free(s);
    return rc;
}
