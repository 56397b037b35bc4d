/*
 * study_plan.c -- a study file into its cases, their ids, and
 * study-plan.json (see study.h).
 */
#include "study/study.h"
#include "base/log.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/infile.h"
#include "base/json.h"
#include "base/num.h"
#include "model/loader.h"
#include "model/model.h"
#include "core/reserved.h"
#include "core/status.h"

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

void mmd_study_free(struct mmd_study *s)
{
    for (size_t k = 0; k < s->n_keys; k++)
        free(s->keys[k].values);
    for (size_t i = 0; i < s->n_cases; i++)
        mmd_settings_free(&s->cases[i].set);
    free(s->cases);
    mmd_settings_free(&s->over);
    memset(s, 0, sizeof *s);
}

void mmd_study_canonical(const char *value, char *out, size_t len)
{
    double x;

    if (mmd_num_parse(value, &x) == 0)
        snprintf(out, len, "%.12g", x == 0 ? 0.0 : x);
    else
        snprintf(out, len, "%s", value);
}

/* Keys that label a run without changing it. */
static int label_key(const char *key)
{
    return strcmp(key, "scenario.name") == 0 ||
           strcmp(key, "scenario.description") == 0 ||
           strcmp(key, "scenario.models") == 0 ||
           strcmp(key, "scenario.vehicle") == 0;
}

static int by_key(const void *a, const void *b)
{
    return strcmp((*(const struct mmd_setting *const *)a)->key,
                  (*(const struct mmd_setting *const *)b)->key);
}

/* FNV-1a, 64 bit: a stable, well-spread hash of short text; the id is a
 * name, not a security measure, so nothing stronger is needed. */
static uint64_t fnv1a(uint64_t h, const char *p)
{
    for (; *p; p++)
        h = (h ^ (unsigned char)*p) * 1099511628211ull;
    return h;
}

void mmd_study_id(const struct mmd_settings *full, char id[17])
{
    const struct mmd_setting **v = malloc((full->n + 1) * sizeof *v);
    uint64_t h = fnv1a(1469598103934665603ull, "mmd study case 1\n");
    size_t n = 0;
    char canon[1100];

    if (!v) {
        snprintf(id, 17, "%016llx", 0ull);
        return;
    }
    for (size_t i = 0; i < full->n; i++)
        if (!label_key(full->v[i].key))
            v[n++] = &full->v[i];
    qsort(v, n, sizeof *v, by_key);
    for (size_t i = 0; i < n; i++) {
        mmd_study_canonical(v[i]->value, canon, sizeof canon);
        h = fnv1a(h, v[i]->key);
        h = fnv1a(h, "=");
        h = fnv1a(h, canon);
        h = fnv1a(h, "\n");
    }
    free(v);
    snprintf(id, 17, "%016llx", (unsigned long long)h);
}

/* speed_kph and model stand for their scenario keys. */
static void setting_key(const char *name, char *key, size_t len)
{
    if (strcmp(name, "speed_kph") == 0 || strcmp(name, "model") == 0 ||
        strcmp(name, "method") == 0)
        snprintf(key, len, "scenario.%s", name);
    else
        snprintf(key, len, "%s", name);
}

/* Put a setting as the command line's options would: grid.steer replaces
 * grid.handwheel and vice versa (as --steer does in run.c). */
static int put_layer(struct mmd_settings *s, const struct mmd_setting *st)
{
    if (strcmp(st->key, "grid.steer") == 0)
        mmd_settings_remove(s, "grid.handwheel");
    else if (strcmp(st->key, "grid.handwheel") == 0)
        mmd_settings_remove(s, "grid.steer");
    return mmd_settings_put(s, st->key, st->value, st->file, st->line);
}

static int put_all(struct mmd_settings *dst, const struct mmd_settings *src)
{
    for (size_t i = 0; i < src->n; i++)
        if (put_layer(dst, &src->v[i]) < 0)
            return -1;
    return 0;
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

static int fail_at(const struct mmd_setting *st, char *err, size_t errlen,
                   const char *fmt, ...) __attribute__((format(printf, 4, 5)));

static int fail_at(const struct mmd_setting *st, char *err, size_t errlen,
                   const char *fmt, ...)
{
    char where[1100];
    va_list ap;

    mmd_setting_where(st, where, sizeof where);
    snprintf(err, errlen, "%s", where);
    va_start(ap, fmt);
    vsnprintf(err + strlen(err), errlen - strlen(err), fmt, ap);
    va_end(ap);
    return -1;
}

/* A key's values: FROM:TO:STEP (numbers) or a list. */
static int read_values(struct mmd_study_key *k, const struct mmd_setting *st,
                       char *err, size_t errlen)
{
    char words[256][128], e[256];
    size_t n;
    double x;

    if (strchr(st->value, ':')) {
        struct mmd_range r;
        if (mmd_range_parse(st->value, &r, e, sizeof e) < 0)
            return fail_at(st, err, errlen, "%s: %s", st->key, e);
        n = mmd_range_count(&r);
        if (n > 100000)
            return fail_at(st, err, errlen, "%s: %s", st->key,
                           "more than 100000 values");
        k->values = calloc(n, sizeof *k->values);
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
    n = split_words(st->value, words, 256);
    if (n == 0)
        return fail_at(st, err, errlen, "%s: %s", st->key, "no values");
    k->values = calloc(n, sizeof *k->values);
    if (!k->values) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    k->numeric = 1;
    for (size_t i = 0; i < n; i++) {
        if (strlen(words[i]) >= sizeof k->values[i])
            return fail_at(st, err, errlen, "%s: value '%s' too long",
                           st->key, words[i]);
        mmd_study_canonical(words[i], k->values[i], sizeof k->values[i]);
        k->numeric &= mmd_num_parse(words[i], &x) == 0;
        for (size_t j = 0; j < i; j++)
            if (strcmp(k->values[j], k->values[i]) == 0)
                return fail_at(st, err, errlen, "%s: '%s' given twice",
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
    names = malloc((m->n_params + 1) * sizeof *names);
    if (names) {
        for (uint32_t i = 0; i < m->n_params; i++)
            names[i] = m->params[i].name;
        near = mmd_nearest(key, names, m->n_params);
        free(names);
    }
    fail_at(st, err, errlen, "unknown key '%s' for model %s", key, m->name);
    if (near)
        snprintf(err + strlen(err), errlen - strlen(err),
                 " (did you mean '%s'?)", near);
    return -1;
}

/* Add a case (or find the same one); returns its index or (size_t)-1. */
static size_t add_case(struct mmd_study *s, const struct mmd_settings *base,
                       struct mmd_settings *own, int in_table)
{
    struct mmd_settings full = {0};
    char id[17];

    if (put_all(&full, base) < 0 || put_all(&full, own) < 0) {
        mmd_settings_free(&full);
        return (size_t)-1;
    }
    mmd_study_id(&full, id);
    mmd_settings_free(&full);
    for (size_t i = 0; i < s->n_cases; i++)
        if (strcmp(s->cases[i].id, id) == 0) {
            s->cases[i].in_table |= in_table;
            mmd_settings_free(own);
            return i;
        }
    if (s->n_cases % 64 == 0) {
        struct mmd_study_case *c =
            realloc(s->cases, (s->n_cases + 64) * sizeof *c);
        if (!c)
            return (size_t)-1;
        s->cases = c;
    }
    memcpy(s->cases[s->n_cases].id, id, 17);
    s->cases[s->n_cases].in_table = in_table;
    s->cases[s->n_cases].set = *own;
    memset(own, 0, sizeof *own);
    return s->n_cases++;
}

/* The layers below the study's values: vehicle < scenario < overrides. */
static int read_base(struct mmd_study *s, struct mmd_settings *base,
                     char *err, size_t errlen)
{
    struct mmd_settings scen = {0};
    const struct mmd_setting *st;
    char vehicle[4096] = "";

    if (mmd_settings_read_ini(&scen, s->scenario, err, errlen) < 0)
        return -1;
    if ((st = mmd_settings_find(&s->over, "scenario.vehicle")) ||
        (st = mmd_settings_find(&scen, "scenario.vehicle")))
        mmd_setting_path(st, vehicle, sizeof vehicle);
    if (vehicle[0] && mmd_settings_read_ini(base, vehicle, err, errlen) < 0) {
        mmd_settings_free(&scen);
        return -1;
    }
    if (put_all(base, &scen) < 0 || put_all(base, &s->over) < 0) {
        mmd_settings_free(&scen);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    mmd_settings_free(&scen);
    return 0;
}

static int product_cases(struct mmd_study *s, const struct mmd_settings *base,
                         char *err, size_t errlen)
{
    size_t dim_key[MMD_STUDY_MAX_KEYS], n_dim = 0, idx[MMD_STUDY_MAX_KEYS];
    size_t total = 1;

    /* One dimension per key, a zip group at its first member. */
    for (size_t k = 0; k < s->n_keys; k++) {
        int seen = 0;
        for (size_t d = 0; d < n_dim && s->keys[k].group >= 0; d++)
            seen |= s->keys[dim_key[d]].group == s->keys[k].group;
        if (!seen)
            dim_key[n_dim++] = k;
    }
    for (size_t d = 0; d < n_dim; d++) {
        total *= s->keys[dim_key[d]].n;
        if (total > 1000000) {
            snprintf(err, errlen, "%s: more than a million cases", s->file);
            return -1;
        }
        idx[d] = 0;
    }
    for (size_t c = 0; c < total; c++) {
        struct mmd_settings own = {0};
        for (size_t k = 0; k < s->n_keys; k++) {
            size_t d = 0;
            while (dim_key[d] != k &&
                   !(s->keys[k].group >= 0 &&
                     s->keys[dim_key[d]].group == s->keys[k].group))
                d++;
            if (mmd_settings_put(&own, s->keys[k].key,
                                 s->keys[k].values[idx[d]], s->file, 0) < 0)
                goto oom;
        }
        if (add_case(s, base, &own, 1) == (size_t)-1)
            goto oom;
        /* Last dimension fastest. */
        for (size_t d = n_dim; d-- > 0;) {
            if (++idx[d] < s->keys[dim_key[d]].n)
                break;
            idx[d] = 0;
        }
        continue;
    oom:
        mmd_settings_free(&own);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    return 0;
}

static int sensitivity_cases(struct mmd_study *s,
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
    struct mmd_settings none = {0};

    if (n > MMD_STUDY_MAX_KEYS)
        return fail_at(list, err, errlen, "more than %s sensitivity keys%s",
                       "16", "");
    if ((st = mmd_settings_find(all, "sweep.sensitivity_step")) &&
        mmd_setting_number(st, 1e-6, 0.5, &h, err, errlen) < 0)
        return -1;
    for (size_t k = 0; k < n; k++) {
        struct mmd_study_sens *z = &s->sens[s->n_sens];
        const struct mmd_setting *bv;
        const struct mmd_param *p;
        char v[64];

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
                return fail_at(list, err, errlen,
                               "sensitivity key %s: its value '%s' is not a "
                               "number", words[k], bv->value);
        } else if (strcmp(z->key, "scenario.speed_kph") == 0) {
            z->base = 70.0; /* run.c's default speed */
        } else if (p && p->kind == MMD_PARAM_REAL && p->default_value) {
            mmd_num_parse_as(p->default_value, MMD_NUM_BLANKS, &z->base);
        } else {
            return fail_at(list, err, errlen,
                           "sensitivity key %s is not a number the scenario "
                           "or the model %s sets",
                           words[k], pl->model ? pl->model->name : "?");
        }
        if (z->base == 0)
            return fail_at(list, err, errlen,
                           "sensitivity key %s is 0 at the base point: a "
                           "relative step is undefined (give it a nonzero "
                           "value in [grid]/[section] of the study)%s",
                           words[k], "");
        if ((z->i_base = add_case(s, base, &none, 0)) == (size_t)-1)
            goto oom;
        for (int sign = -1; sign <= 1; sign += 2) {
            struct mmd_settings own = {0};
            size_t i;
            snprintf(v, sizeof v, "%.12g", z->base * (1.0 + sign * z->rel_step));
            if (mmd_settings_put(&own, z->key, v, s->file, 0) < 0 ||
                (i = add_case(s, base, &own, 0)) == (size_t)-1) {
                mmd_settings_free(&own);
                goto oom;
            }
            if (sign < 0)
                z->i_minus = i;
            else
                z->i_plus = i;
        }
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
    char words[MMD_STUDY_MAX_KEYS + 1][128], model[4096] = "bicycle3dof";
    size_t n;
    int rc = -1;

    memset(s, 0, sizeof *s);
    *code = MMD_EXIT_CONFIG;
    snprintf(s->file, sizeof s->file, "%s", path);
    s->min_converged = 0.9;
    if (mmd_settings_read_ini(&all, path, err, errlen) < 0)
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
            fail_at(a, err, errlen,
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
    if ((st = mmd_settings_find(&all, "sweep.name")))
        snprintf(s->name, sizeof s->name, "%.255s", st->value);
    else {
        const char *b = strrchr(path, '/');
        b = b ? b + 1 : path;
        snprintf(s->name, sizeof s->name, "%.*s", (int)strcspn(b, "."), b);
    }
    if ((st = mmd_settings_find(&all, "sweep.min_converged")) &&
        mmd_setting_number(st, 0, 1, &s->min_converged, err, errlen) < 0)
        goto out;
    if ((st = mmd_settings_find(&all, "sweep.pictures"))) {
        if (strcmp(st->value, "yes") == 0)
            s->pictures = 1;
        else if (strcmp(st->value, "no") != 0) {
            fail_at(st, err, errlen, "pictures = '%s': expected yes or no%s",
                    st->value, "");
            goto out;
        }
    }
    if (read_base(s, &base, err, errlen) < 0)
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
            fail_at(vary, err, errlen, "more than %s varied keys%s", "16", "");
            goto out;
        }
        for (size_t k = 0; k < n; k++) {
            struct mmd_study_key *key = &s->keys[s->n_keys];
            char vk[160];
            for (size_t j = 0; j < k; j++)
                if (strcmp(words[j], words[k]) == 0) {
                    fail_at(vary, err, errlen, "'%s' listed twice%s",
                            words[k], "");
                    goto out;
                }
            snprintf(key->name, sizeof key->name, "%.127s", words[k]);
            name_key(&pl, words[k], key->key, sizeof key->key, key->unit,
                     sizeof key->unit, key->header, sizeof key->header);
            key->group = -1;
            snprintf(vk, sizeof vk, "sweep.%.127s", words[k]);
            if (!(st = mmd_settings_find(&all, vk))) {
                fail_at(vary, err, errlen,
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
                    fail_at(st, err, errlen, "zip: '%s' is not in vary%s",
                            words[w], "");
                    goto out;
                }
                if (s->keys[k].group >= 0) {
                    fail_at(st, err, errlen, "zip: '%s' is in two groups%s",
                            words[w], "");
                    goto out;
                }
                if (first == (size_t)-1)
                    first = k;
                else if (s->keys[k].n != s->keys[first].n) {
                    char msg[64];
                    snprintf(msg, sizeof msg, "%zu and %zu", s->keys[first].n,
                             s->keys[k].n);
                    fail_at(st, err, errlen,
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
    if (product_cases(s, &base, err, errlen) < 0)
        goto out;
    if ((st = mmd_settings_find(&all, "sweep.sensitivity")) &&
        sensitivity_cases(s, &base, &pl, &all, st, err, errlen) < 0)
        goto out;
    for (size_t i = 0; i < all.n; i++)
        if (strncmp(all.v[i].key, "sensitivity_step.", 17) == 0) {
            int named = 0;
            for (size_t k = 0; k < s->n_sens && !named; k++)
                named = strcmp(s->sens[k].name, all.v[i].key + 17) == 0;
            if (!named) {
                fail_at(&all.v[i], err, errlen,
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

/* ---- study-plan.json ------------------------------------------------- */

int mmd_study_write_plan(const struct mmd_study *s, const char *dir,
                         char *err, size_t errlen)
{
    cJSON *root = cJSON_CreateObject(), *a, *o, *v;
    char path[4200];

    if (!root)
        goto oom;
    cJSON_AddStringToObject(root, "name", s->name);
    cJSON_AddStringToObject(root, "scenario", s->scenario);
    cJSON_AddNumberToObject(root, "min_converged", s->min_converged);
    a = cJSON_AddArrayToObject(root, "columns");
    for (size_t k = 0; a && k < s->n_keys; k++) {
        const struct mmd_study_key *key = &s->keys[k];
        o = cJSON_CreateObject();
        cJSON_AddItemToArray(a, o);
        cJSON_AddStringToObject(o, "name", key->name);
        cJSON_AddStringToObject(o, "key", key->key);
        cJSON_AddStringToObject(o, "header", key->header);
        cJSON_AddStringToObject(o, "unit", key->unit);
        cJSON_AddBoolToObject(o, "numeric", key->numeric);
        cJSON_AddNumberToObject(o, "zip_group", key->group);
        v = cJSON_AddArrayToObject(o, "values");
        for (size_t i = 0; v && i < key->n; i++)
            cJSON_AddItemToArray(v, cJSON_CreateString(key->values[i]));
    }
    a = cJSON_AddArrayToObject(root, "sensitivity");
    for (size_t k = 0; a && k < s->n_sens; k++) {
        const struct mmd_study_sens *z = &s->sens[k];
        o = cJSON_CreateObject();
        cJSON_AddItemToArray(a, o);
        cJSON_AddStringToObject(o, "name", z->name);
        cJSON_AddStringToObject(o, "key", z->key);
        cJSON_AddStringToObject(o, "header", z->header);
        cJSON_AddStringToObject(o, "unit", z->unit);
        cJSON_AddNumberToObject(o, "base", z->base);
        cJSON_AddNumberToObject(o, "relative_step", z->rel_step);
        cJSON_AddStringToObject(o, "base_case", s->cases[z->i_base].id);
        cJSON_AddStringToObject(o, "minus_case", s->cases[z->i_minus].id);
        cJSON_AddStringToObject(o, "plus_case", s->cases[z->i_plus].id);
    }
    a = cJSON_AddArrayToObject(root, "cases");
    for (size_t i = 0; a && i < s->n_cases; i++) {
        const struct mmd_study_case *c = &s->cases[i];
        o = cJSON_CreateObject();
        cJSON_AddItemToArray(a, o);
        cJSON_AddStringToObject(o, "id", c->id);
        cJSON_AddBoolToObject(o, "in_table", c->in_table);
        v = cJSON_AddObjectToObject(o, "settings");
        for (size_t k = 0; v && k < c->set.n; k++)
            cJSON_AddStringToObject(v, c->set.v[k].key, c->set.v[k].value);
    }
    snprintf(path, sizeof path, "%s/study-plan.json", dir);
    return mmd_json_write(root, path, err, errlen);
oom:
    mmd_nomem_printf(err, errlen, "out of memory");
    return -1;
}

static const char *str_of(const cJSON *o, const char *name)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, name);
    return cJSON_IsString(v) ? v->valuestring : "";
}

static double num_of(const cJSON *o, const char *name)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, name);
    return cJSON_IsNumber(v) ? v->valuedouble : (double)NAN;
}

static size_t case_of(const struct mmd_study *s, const char *id)
{
    for (size_t i = 0; i < s->n_cases; i++)
        if (strcmp(s->cases[i].id, id) == 0)
            return i;
    return (size_t)-1;
}

int mmd_study_read_plan(struct mmd_study *s, const char *dir, char *err,
                        size_t errlen)
{
    char path[4200], *text;
    cJSON *root, *e;
    const cJSON *a;

    memset(s, 0, sizeof *s);
    snprintf(path, sizeof path, "%s/study-plan.json", dir);
    if (!(text = mmd_infile_read(path, MMD_STUDY_PLAN_MAX_BYTES, NULL, err,
                                 errlen))) {
        if (errno == ENOENT) {
            size_t n = strlen(err);
            snprintf(err + n, errlen - n, " (not a study folder?)");
        }
        return -1;
    }
    root = cJSON_Parse(text);
    free(text);
    if (!root) {
        snprintf(err, errlen, "%s: not JSON", path);
        return -1;
    }
    snprintf(s->file, sizeof s->file, "%.4095s", path);
    snprintf(s->name, sizeof s->name, "%s", str_of(root, "name"));
    snprintf(s->scenario, sizeof s->scenario, "%s", str_of(root, "scenario"));
    s->min_converged = num_of(root, "min_converged");
    a = cJSON_GetObjectItemCaseSensitive(root, "cases");
    cJSON_ArrayForEach(e, a) {
        const cJSON *set = cJSON_GetObjectItemCaseSensitive(e, "settings"), *kv;
        struct mmd_study_case *c;
        if (s->n_cases % 64 == 0) {
            c = realloc(s->cases, (s->n_cases + 64) * sizeof *c);
            if (!c)
                goto bad;
            s->cases = c;
        }
        c = &s->cases[s->n_cases++];
        memset(c, 0, sizeof *c);
        snprintf(c->id, sizeof c->id, "%s", str_of(e, "id"));
        c->in_table = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(e, "in_table"));
        cJSON_ArrayForEach(kv, set)
            if (!cJSON_IsString(kv) ||
                mmd_settings_put(&c->set, kv->string, kv->valuestring, "", 0) < 0)
                goto bad;
    }
    a = cJSON_GetObjectItemCaseSensitive(root, "columns");
    cJSON_ArrayForEach(e, a) {
        struct mmd_study_key *k = &s->keys[s->n_keys];
        const cJSON *vals = cJSON_GetObjectItemCaseSensitive(e, "values"), *v;
        size_t i = 0;
        if (s->n_keys == MMD_STUDY_MAX_KEYS)
            goto bad;
        s->n_keys++;
        snprintf(k->name, sizeof k->name, "%s", str_of(e, "name"));
        snprintf(k->key, sizeof k->key, "%s", str_of(e, "key"));
        snprintf(k->header, sizeof k->header, "%s", str_of(e, "header"));
        snprintf(k->unit, sizeof k->unit, "%s", str_of(e, "unit"));
        k->numeric = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(e, "numeric"));
        k->group = (int)num_of(e, "zip_group");
        k->n = (size_t)cJSON_GetArraySize(vals);
        k->values = calloc(k->n ? k->n : 1, sizeof *k->values);
        if (!k->values)
            goto bad;
        cJSON_ArrayForEach(v, vals)
            snprintf(k->values[i++], sizeof k->values[0], "%s",
                     cJSON_IsString(v) ? v->valuestring : "");
    }
    a = cJSON_GetObjectItemCaseSensitive(root, "sensitivity");
    cJSON_ArrayForEach(e, a) {
        struct mmd_study_sens *z = &s->sens[s->n_sens];
        if (s->n_sens == MMD_STUDY_MAX_KEYS)
            goto bad;
        snprintf(z->name, sizeof z->name, "%s", str_of(e, "name"));
        snprintf(z->key, sizeof z->key, "%s", str_of(e, "key"));
        snprintf(z->header, sizeof z->header, "%s", str_of(e, "header"));
        snprintf(z->unit, sizeof z->unit, "%s", str_of(e, "unit"));
        z->base = num_of(e, "base");
        z->rel_step = num_of(e, "relative_step");
        z->i_base = case_of(s, str_of(e, "base_case"));
        z->i_minus = case_of(s, str_of(e, "minus_case"));
        z->i_plus = case_of(s, str_of(e, "plus_case"));
        if (z->i_base == (size_t)-1 || z->i_minus == (size_t)-1 ||
            z->i_plus == (size_t)-1)
            goto bad;
        s->n_sens++;
    }
    cJSON_Delete(root);
    return 0;
bad:
    cJSON_Delete(root);
    mmd_study_free(s);
    snprintf(err, errlen, "%s: malformed study plan", path);
    return -1;
}
