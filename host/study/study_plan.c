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
    free(s->product);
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
    c->product = NULL;
    return 0;
}

void mmd_study_case_free(struct mmd_study_case *c)
{
    free((void *)c->kv);
    c->kv = NULL;
    c->product = NULL;
    c->n = 0;
}

const char *mmd_study_product_value(const struct mmd_study_product *p,
                                    size_t k, size_t index)
{
    size_t d = p->dim[k];

    return p->values[k][index / p->stride[d] % p->count[d]];
}

void mmd_study_case_own(const struct mmd_study_case *c, size_t k,
                        const char **key, const char **value)
{
    if (c->product) {
        *key = c->product->key[k];
        *value = mmd_study_product_value(c->product, k, c->index);
    } else {
        *key = c->kv[2 * k];
        *value = c->kv[2 * k + 1];
    }
}

const char *mmd_study_case_value(const struct mmd_study_case *c,
                                 const char *key)
{
    const char *k, *v;

    for (size_t i = 0; i < c->n; i++) {
        mmd_study_case_own(c, i, &k, &v);
        if (strcmp(k, key) == 0)
            return v;
    }
    return NULL;
}

void mmd_study_case_setting(const struct mmd_study *s,
                            const struct mmd_study_case *c, size_t k,
                            struct mmd_setting *out)
{
    const char *key, *value;

    mmd_study_case_own(c, k, &key, &value);
    memset(out, 0, sizeof *out);
    snprintf(out->key, sizeof out->key, "%s", key);
    snprintf(out->value, sizeof out->value, "%s", value);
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

/* ---- ids without a settings list per case ---------------------------- */

/* The base under every case as mmd_study_id() reads it, made once: its
 * keys but the labels, sorted, each value in canonical form.  A case's id
 * is then a merge of these with its own few values (ids_of_own), the same
 * hash as mmd_study_id() of the whole list, without copying the base's
 * settings (2.2 kB each) for every case. */
struct id_base {
    size_t n;
    const char **key;   /* into the base settings                      */
    char (*canon)[1100];
};

static const struct mmd_settings *sort_base;

static int by_base_key(const void *a, const void *b)
{
    return strcmp(sort_base->v[*(const size_t *)a].key,
                  sort_base->v[*(const size_t *)b].key);
}

static void id_base_free(struct id_base *b)
{
    free(b->key);
    free(b->canon);
    memset(b, 0, sizeof *b);
}

/* Single-threaded, as planning is. */
static int id_base_make(const struct mmd_settings *base, struct id_base *b)
{
    size_t *order = mmd_xmalloc((base->n + 1) * sizeof *order);

    memset(b, 0, sizeof *b);
    b->key = mmd_xmalloc((base->n + 1) * sizeof *b->key);
    b->canon = mmd_xmalloc((base->n + 1) * sizeof *b->canon);
    if (!order || !b->key || !b->canon) {
        free(order);
        id_base_free(b);
        return -1;
    }
    for (size_t i = 0; i < base->n; i++)
        if (!label_key(base->v[i].key))
            order[b->n++] = i;
    sort_base = base;
    qsort(order, b->n, sizeof *order, by_base_key);
    for (size_t i = 0; i < b->n; i++) {
        b->key[i] = base->v[order[i]].key;
        mmd_study_canonical(base->v[order[i]].value, b->canon[i],
                            sizeof b->canon[i]);
    }
    free(order);
    return 0;
}

/* grid.steer and grid.handwheel replace each other (put_layer). */
static int replaces(const char *a, const char *b)
{
    return (strcmp(a, "grid.steer") == 0 && strcmp(b, "grid.handwheel") == 0) ||
           (strcmp(a, "grid.handwheel") == 0 && strcmp(b, "grid.steer") == 0);
}

static uint64_t fnv_setting(uint64_t h, const char *key, const char *canon)
{
    h = fnv1a(h, key);
    h = fnv1a(h, "=");
    h = fnv1a(h, canon);
    return fnv1a(h, "\n");
}

/* The id of the base with n own values (n <= MMD_STUDY_MAX_KEYS) put over
 * it in order, as put_all() would (a later value of a key, or of the key
 * it replaces, wins): mmd_study_id() of that list. */
static void ids_of_own(const struct id_base *b, size_t n,
                       const char *const *keys, const char *const *vals,
                       char id[17])
{
    const char *ok[MMD_STUDY_MAX_KEYS], *ov[MMD_STUDY_MAX_KEYS];
    uint64_t h = fnv1a(1469598103934665603ull, "mmd study case 1\n");
    size_t m = 0, j = 0;
    char canon[1100];

    for (size_t i = 0; i < n; i++) {
        int later = 0;
        for (size_t k = i + 1; k < n && !later; k++)
            later = strcmp(keys[k], keys[i]) == 0 || replaces(keys[k], keys[i]);
        if (later || label_key(keys[i]))
            continue;
        /* insertion in key order */
        size_t at = m++;
        while (at > 0 && strcmp(ok[at - 1], keys[i]) > 0) {
            ok[at] = ok[at - 1];
            ov[at] = ov[at - 1];
            at--;
        }
        ok[at] = keys[i];
        ov[at] = vals[i];
    }
    for (size_t i = 0; i < b->n; i++) {
        int gone = 0;
        for (size_t k = 0; k < n && !gone; k++)
            gone = strcmp(keys[k], b->key[i]) == 0 || replaces(keys[k], b->key[i]);
        if (gone)
            continue;
        for (; j < m && strcmp(ok[j], b->key[i]) < 0; j++) {
            mmd_study_canonical(ov[j], canon, sizeof canon);
            h = fnv_setting(h, ok[j], canon);
        }
        h = fnv_setting(h, b->key[i], b->canon[i]);
    }
    for (; j < m; j++) {
        mmd_study_canonical(ov[j], canon, sizeof canon);
        h = fnv_setting(h, ok[j], canon);
    }
    snprintf(id, 17, "%016llx", (unsigned long long)h);
}

/* ---- the cases by id ---------------------------------------------------- */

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
    unsigned *old = s->by_id;
    size_t old_cap = s->by_id_cap;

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

/* Add a case of n own values (or find the same one, by its id in a hash
 * table: a study of N cases costs N look-ups, not N^2 / 2 comparisons);
 * `index` is its combination of s->product, or (size_t)-1 for a case
 * outside the product, whose values are packed.  Returns its index or
 * (size_t)-1 (out of memory). */
static size_t add_case(struct mmd_study *s, const struct id_base *b,
                       size_t n, const char *const *keys,
                       const char *const *vals, int in_table, size_t index)
{
    struct mmd_study_case *c;
    char id[17];
    size_t slot;

    ids_of_own(b, n, keys, vals, id);
    if (id_room(s) < 0)
        return (size_t)-1;
    slot = id_slot(s, id);
    if (s->by_id[slot]) {
        s->cases[s->by_id[slot] - 1].in_table |= in_table;
        return s->by_id[slot] - 1;
    }
    if (mmd_study_case_room(s) < 0)
        return (size_t)-1;
    c = &s->cases[s->n_cases];
    memset(c, 0, sizeof *c);
    memcpy(c->id, id, 17);
    c->in_table = in_table;
    c->n = n;
    if (index != (size_t)-1) {
        c->product = s->product;
        c->index = index;
    } else if (!(c->kv = mmd_study_pack(n, keys, vals))) {
        return (size_t)-1;
    }
    s->by_id[slot] = (unsigned)(s->n_cases + 1);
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

int mmd_study_product_make(struct mmd_study *s, char *err, size_t errlen)
{
    struct mmd_study_product *p = mmd_xcalloc(1, sizeof *p);
    size_t dim_key[MMD_STUDY_MAX_KEYS];

    if (!p) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    /* One dimension per key, a zip group at its first member. */
    p->n_keys = s->n_keys;
    for (size_t k = 0; k < s->n_keys; k++) {
        size_t d = 0;
        while (d < p->n_dim &&
               !(s->keys[k].group >= 0 &&
                 s->keys[dim_key[d]].group == s->keys[k].group))
            d++;
        if (d == p->n_dim) {
            dim_key[p->n_dim] = k;
            p->count[p->n_dim++] = s->keys[k].n;
        }
        p->dim[k] = d;
        snprintf(p->key[k], sizeof p->key[k], "%s", s->keys[k].key);
        p->values[k] = (const char (*)[64])s->keys[k].values;
    }
    p->total = 1;
    for (size_t d = p->n_dim; d-- > 0;) {
        p->stride[d] = p->total;
        p->total *= p->count[d];
        if (p->total > 1000000) {
            snprintf(err, errlen, "%s: more than a million cases", s->file);
            free(p);
            return -1;
        }
    }
    free(s->product);
    s->product = p;
    return 0;
}

int mmd_study_plan_product(struct mmd_study *s,
                           const struct mmd_settings *base, char *err,
                           size_t errlen)
{
    const char *keys[MMD_STUDY_MAX_KEYS], *vals[MMD_STUDY_MAX_KEYS];
    struct id_base b;
    const struct mmd_study_product *p;

    if (mmd_study_product_make(s, err, errlen) < 0)
        return -1;
    p = s->product;
    if (id_base_make(base, &b) < 0)
        goto oom;
    for (size_t k = 0; k < p->n_keys; k++)
        keys[k] = p->key[k];
    /* Last dimension fastest (the stride of the last is 1). */
    for (size_t c = 0; c < p->total; c++) {
        for (size_t k = 0; k < p->n_keys; k++)
            vals[k] = mmd_study_product_value(p, k, c);
        if (add_case(s, &b, p->n_keys, keys, vals, 1, c) == (size_t)-1) {
            id_base_free(&b);
            goto oom;
        }
    }
    id_base_free(&b);
    return 0;
oom:
    mmd_nomem_printf(err, errlen, "out of memory");
    return -1;
}

int mmd_study_plan_sens(struct mmd_study *s, const struct mmd_settings *base,
                        struct mmd_study_sens *z)
{
    const char *key = z->key, *val;
    struct id_base b;
    char v[64];
    int rc = -1;

    if (id_base_make(base, &b) < 0)
        return -1;
    if ((z->i_base = add_case(s, &b, 0, NULL, NULL, 0, (size_t)-1)) ==
        (size_t)-1)
        goto out;
    for (int sign = -1; sign <= 1; sign += 2) {
        size_t i;
        snprintf(v, sizeof v, "%.12g", z->base * (1.0 + sign * z->rel_step));
        val = v;
        if ((i = add_case(s, &b, 1, &key, &val, 0, (size_t)-1)) == (size_t)-1)
            goto out;
        if (sign < 0)
            z->i_minus = i;
        else
            z->i_plus = i;
    }
    rc = 0;
out:
    id_base_free(&b);
    return rc;
}
