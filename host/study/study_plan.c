/*
 * study_plan.c -- a study's cases from what its file says (see
 * study_file.c): the base settings under every case, the product of the
 * varied values, the cases of each sensitivity key and the cases' ids
 * (see study.h); study_planfile.c writes them into study-plan.json and
 * reads them back.
 */
#include "study/study.h"
#include "study/study_plan.h"
#include "base/log.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/atomic.h"
#include "base/infile.h"
#include "base/json.h"
#include "base/num.h"
#include "base/mem.h"

void mmd_study_free(struct mmd_study *s)
{
    for (size_t k = 0; k < s->n_keys; k++)
        free(s->keys[k].values);
    for (size_t i = 0; i < s->n_cases; i++)
        mmd_study_case_free(&s->cases[i]);
    free(s->cases);
    free(s->by_id);
    mmd_settings_free(&s->over);
    memset(s, 0, sizeof *s);
}

/* ---- a case's own values ---------------------------------------------- */

const char **mmd_study_pack(size_t n, const char *const *keys,
                            const char *const *values)
{
    size_t bytes = 2 * n * sizeof(char *);
    const char **kv;
    char *p;

    for (size_t i = 0; i < n; i++)
        bytes += strlen(keys[i]) + strlen(values[i]) + 2;
    kv = mmd_xmalloc(bytes ? bytes : 1);
    if (!kv)
        return NULL;
    p = (char *)(kv + 2 * n);
    for (size_t i = 0; i < n; i++) {
        size_t a = strlen(keys[i]) + 1, b = strlen(values[i]) + 1;
        kv[2 * i] = memcpy(p, keys[i], a);
        kv[2 * i + 1] = memcpy(p + a, values[i], b);
        p += a + b;
    }
    return kv;
}

int mmd_study_case_set(struct mmd_study_case *c, const struct mmd_settings *own)
{
    const char **keys = mmd_xmalloc((own->n + 1) * sizeof *keys),
               **values = mmd_xmalloc((own->n + 1) * sizeof *values), **kv;

    if (!keys || !values) {
        free(keys);
        free(values);
        return -1;
    }
    for (size_t i = 0; i < own->n; i++) {
        keys[i] = own->v[i].key;
        values[i] = own->v[i].value;
    }
    kv = mmd_study_pack(own->n, keys, values);
    free(keys);
    free(values);
    if (!kv)
        return -1;
    free((void *)c->kv);
    c->kv = kv;
    c->n = own->n;
    return 0;
}

void mmd_study_case_free(struct mmd_study_case *c)
{
    free((void *)c->kv);
    c->kv = NULL;
    c->n = 0;
}

const char *mmd_study_case_value(const struct mmd_study_case *c,
                                 const char *key)
{
    for (size_t i = 0; i < c->n; i++)
        if (strcmp(c->kv[2 * i], key) == 0)
            return c->kv[2 * i + 1];
    return NULL;
}

void mmd_study_case_setting(const struct mmd_study *s,
                            const struct mmd_study_case *c, size_t k,
                            struct mmd_setting *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->key, sizeof out->key, "%s", c->kv[2 * k]);
    snprintf(out->value, sizeof out->value, "%s", c->kv[2 * k + 1]);
    snprintf(out->file, sizeof out->file, "%.1023s",
             s->cases_from_plan ? "" : s->file);
}

void mmd_study_canonical(const char *value, char *out, size_t len)
{
    double x;

    if (mmd_num_parse(value, &x) == 0)
        snprintf(out, len, "%.12g", x == 0 ? 0.0 : x);
    else
        snprintf(out, len, "%s", value);
}

double mmd_study_case_number(const struct mmd_study_case *c, const char *key)
{
    const char *v = mmd_study_case_value(c, key);
    double x;

    return v && mmd_num_parse(v, &x) == 0 ? x : (double)NAN;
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
    const struct mmd_setting **v = mmd_xmalloc((full->n + 1) * sizeof *v);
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

/* The slot of id in the study's table of cases by id: its case's, or
 * the empty one where it would go. */
static size_t id_slot(const struct mmd_study *s, const char *id)
{
    size_t i = (size_t)strtoull(id + 8, NULL, 16) & (s->by_id_cap - 1);

    while (s->by_id[i] && strcmp(s->cases[s->by_id[i] - 1].id, id) != 0)
        i = (i + 1) & (s->by_id_cap - 1);
    return i;
}

/* Room for one more case in the table by id, kept at most half full. */
static int id_room(struct mmd_study *s)
{
    size_t cap = s->by_id_cap ? s->by_id_cap : 256;
    size_t *old = s->by_id, old_cap = s->by_id_cap;

    if (2 * (s->n_cases + 1) <= s->by_id_cap)
        return 0;
    while (2 * (s->n_cases + 1) > cap)
        cap *= 2;
    s->by_id = mmd_xcalloc(cap, sizeof *s->by_id);
    if (!s->by_id) {
        s->by_id = old;
        return -1;
    }
    s->by_id_cap = cap;
    for (size_t i = 0; i < old_cap; i++)
        if (old[i])
            s->by_id[id_slot(s, s->cases[old[i] - 1].id)] = old[i];
    free(old);
    return 0;
}

int mmd_study_case_room(struct mmd_study *s)
{
    size_t n = s->n_cases;
    struct mmd_study_case *c;

    if (n >= 64 ? (n & (n - 1)) != 0 : n != 0)
        return 0;
    c = mmd_xrealloc(s->cases, (n ? 2 * n : 64) * sizeof *c);
    if (!c)
        return -1;
    s->cases = c;
    return 0;
}

/* Add a case (or find the same one, by its id in a hash table: a study of
 * N cases costs N look-ups, not N^2 / 2 comparisons); returns its index or
 * (size_t)-1.  `own` is freed. */
static size_t add_case(struct mmd_study *s, const struct mmd_settings *base,
                       struct mmd_settings *own, int in_table)
{
    struct mmd_settings full = {0};
    char id[17];
    size_t slot;

    if (put_all(&full, base) < 0 || put_all(&full, own) < 0) {
        mmd_settings_free(&full);
        mmd_settings_free(own);
        return (size_t)-1;
    }
    mmd_study_id(&full, id);
    mmd_settings_free(&full);
    if (id_room(s) < 0) {
        mmd_settings_free(own);
        return (size_t)-1;
    }
    slot = id_slot(s, id);
    if (s->by_id[slot]) {
        s->cases[s->by_id[slot] - 1].in_table |= in_table;
        mmd_settings_free(own);
        return s->by_id[slot] - 1;
    }
    if (mmd_study_case_room(s) < 0) {
        mmd_settings_free(own);
        return (size_t)-1;
    }
    memset(&s->cases[s->n_cases], 0, sizeof s->cases[0]);
    memcpy(s->cases[s->n_cases].id, id, 17);
    s->cases[s->n_cases].in_table = in_table;
    if (mmd_study_case_set(&s->cases[s->n_cases], own) < 0) {
        mmd_settings_free(own);
        return (size_t)-1;
    }
    mmd_settings_free(own);
    s->by_id[slot] = s->n_cases + 1;
    return s->n_cases++;
}

/* The layers under every case's own values: vehicle < scenario <
 * overrides. */
int mmd_study_plan_base(struct mmd_study *s, struct mmd_settings *base,
                        char *err, size_t errlen)
{
    struct mmd_settings scen = {0};
    const struct mmd_setting *st;
    char vehicle[4096] = "";
    int rc = -1;

    if (mmd_settings_read_kind(&scen, s->scenario, "scenario", err, errlen) < 0)
        goto out; /* what it read before the error is freed too */
    if ((st = mmd_settings_find(&s->over, "scenario.vehicle")) ||
        (st = mmd_settings_find(&scen, "scenario.vehicle")))
        mmd_setting_path(st, vehicle, sizeof vehicle);
    if (vehicle[0] && mmd_settings_read_kind(base, vehicle, "vehicle", err, errlen) < 0)
        goto out;
    if (put_all(base, &scen) < 0 || put_all(base, &s->over) < 0) {
        mmd_nomem_printf(err, errlen, "out of memory");
        goto out;
    }
    rc = 0;
out:
    mmd_settings_free(&scen);
    return rc;
}

int mmd_study_plan_product(struct mmd_study *s,
                           const struct mmd_settings *base, char *err,
                           size_t errlen)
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

int mmd_study_plan_sens(struct mmd_study *s, const struct mmd_settings *base,
                        struct mmd_study_sens *z)
{
    struct mmd_settings none = {0};
    char v[64];

    if ((z->i_base = add_case(s, base, &none, 0)) == (size_t)-1)
        return -1;
    for (int sign = -1; sign <= 1; sign += 2) {
        struct mmd_settings own = {0};
        size_t i;
        snprintf(v, sizeof v, "%.12g", z->base * (1.0 + sign * z->rel_step));
        if (mmd_settings_put(&own, z->key, v, s->file, 0) < 0 ||
            (i = add_case(s, base, &own, 0)) == (size_t)-1) {
            mmd_settings_free(&own);
            return -1;
        }
        if (sign < 0)
            z->i_minus = i;
        else
            z->i_plus = i;
    }
    return 0;
}
