/*
 * study_planfile.c -- study-plan.json (see study.h): the plan written into
 * the study's folder as a stream, one case a line, and read back by
 * --resume, `sweep collect` and the farms, each case checked against the
 * plan's schema before it is used; a case of the product is kept as its
 * index into it, as when the study was planned (study.h).
 */
#include "study/study.h"
#include "study/study_plan.h"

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
#include "base/log.h"
#include "base/mem.h"
#include "base/num.h"

/* ---- study-plan.json ------------------------------------------------- */

int mmd_study_write_plan(const struct mmd_study *s, const char *dir,
                         char *err, size_t errlen)
{
    cJSON *root = cJSON_CreateObject(), *a, *o, *v;
    struct mmd_atomic_file af;
    char path[4200], *text;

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
    /* The cases are written as a stream, one line each, each made and
     * printed alone: the plan of a million cases is never one tree (a
     * tree and its text took about 1 kB a case). */
    snprintf(path, sizeof path, "%s/study-plan.json", dir);
    text = !mmd_nomem_seen() ? cJSON_PrintUnformatted(root) : NULL;
    cJSON_Delete(root);
    if (!text)
        goto oom;
    if (mmd_atomic_open(&af, path, err, errlen) < 0) {
        cJSON_free(text);
        return -1;
    }
    text[strlen(text) - 1] = '\0'; /* the closing brace, written last */
    mmd_atomic_printf(&af, "%s,\"cases\":[", text);
    cJSON_free(text);
    for (size_t i = 0; i < s->n_cases; i++) {
        const struct mmd_study_case *c = &s->cases[i];
        o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "id", c->id);
        cJSON_AddBoolToObject(o, "in_table", c->in_table);
        v = cJSON_AddObjectToObject(o, "settings");
        for (size_t k = 0; v && k < c->n; k++) {
            const char *key, *val;
            mmd_study_case_own(c, k, &key, &val);
            cJSON_AddStringToObject(v, key, val);
        }
        text = o && !mmd_nomem_seen() ? cJSON_PrintUnformatted(o) : NULL;
        cJSON_Delete(o);
        if (!text) {
            mmd_atomic_abort(&af);
            goto oom;
        }
        mmd_atomic_printf(&af, "%s\n%s", i ? "," : "", text);
        cJSON_free(text);
    }
    mmd_atomic_printf(&af, "\n]}\n");
    return mmd_atomic_commit(&af, err, errlen);
oom:
    mmd_nomem_printf(err, errlen, "out of memory writing %s/study-plan.json",
                     dir);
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

/* ---- study-plan.json's schema ---------------------------------------- */

/* Member `name` of object o is of the kind `is` tells; *what says where
 * it fails otherwise. */
static int member_is(const cJSON *o, const char *name,
                     cJSON_bool (*is)(const cJSON *), const char *kind,
                     const char *at, char *what, size_t len)
{
    if (is(cJSON_GetObjectItemCaseSensitive(o, name)))
        return 0;
    snprintf(what, len, "%s%s%s is missing or not %s", at, *at ? "." : "",
             name, kind);
    return -1;
}

static cJSON_bool is_bool(const cJSON *v)
{
    return cJSON_IsBool(v);
}

/* A number that is an integer in [lo, hi]. */
static int integer_in(const cJSON *o, const char *name, double lo, double hi,
                      const char *at, char *what, size_t len)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, name);

    if (cJSON_IsNumber(v) && v->valuedouble >= lo && v->valuedouble <= hi &&
        v->valuedouble == floor(v->valuedouble))
        return 0;
    snprintf(what, len, "%s.%s is missing or not an integer in [%g, %g]", at,
             name, lo, hi);
    return -1;
}

/* Every member of `o` is a string of fewer than `max` bytes, named by
 * fewer than `key_max` bytes. */
static int strings_only(const cJSON *o, size_t key_max, size_t max,
                        const char *at, char *what, size_t len)
{
    const cJSON *v;

    cJSON_ArrayForEach(v, o) {
        if (!cJSON_IsString(v) || (key_max && (!v->string ||
                                               strlen(v->string) >= key_max)) ||
            strlen(v->valuestring) >= max) {
            snprintf(what, len, "%s holds %s", at,
                     !cJSON_IsString(v) ? "a value that is not a string"
                                        : "a name or value too long");
            return -1;
        }
    }
    return 0;
}

/* One element of the plan's cases, cases[i]: 0, or -1 with what is
 * wrong. */
static int check_case(const cJSON *e, size_t i, char *what, size_t len)
{
    const struct mmd_setting *none = NULL;
    const cJSON *id = cJSON_GetObjectItemCaseSensitive(e, "id");
    char at[64];

    snprintf(at, sizeof at, "cases[%zu]", i);
    if (!cJSON_IsObject(e)) {
        snprintf(what, len, "%s is not an object", at);
        return -1;
    }
    if (!cJSON_IsString(id) || strlen(id->valuestring) != 16 ||
        strspn(id->valuestring, "0123456789abcdef") != 16) {
        snprintf(what, len, "%s.id is missing or not 16 hex digits", at);
        return -1;
    }
    if (member_is(e, "in_table", is_bool, "true or false", at, what, len) ||
        member_is(e, "settings", cJSON_IsObject, "an object", at, what, len))
        return -1;
    snprintf(at + strlen(at), sizeof at - strlen(at), ".settings");
    return strings_only(cJSON_GetObjectItemCaseSensitive(e, "settings"),
                        sizeof none->key, sizeof none->value, at, what, len);
}

/* The plan as mmd_study_write_plan() writes it but its cases (each
 * checked by check_case() as it is read), checked before any of it is
 * used; 0, or -1 with what is wrong in `what`. */
static int check_plan(const cJSON *root, char *what, size_t len)
{
    const struct mmd_study_key *no_key = NULL;
    const cJSON *a, *e;
    char at[64];
    size_t i;

    if (!cJSON_IsObject(root)) {
        snprintf(what, len, "not a JSON object");
        return -1;
    }
    if (member_is(root, "name", cJSON_IsString, "a string", "", what, len) ||
        member_is(root, "scenario", cJSON_IsString, "a string", "", what,
                  len) ||
        member_is(root, "columns", cJSON_IsArray, "an array", "", what, len) ||
        member_is(root, "sensitivity", cJSON_IsArray, "an array", "", what,
                  len))
        return -1;
    e = cJSON_GetObjectItemCaseSensitive(root, "min_converged");
    if (!cJSON_IsNumber(e) || !(e->valuedouble >= 0 && e->valuedouble <= 1)) {
        snprintf(what, len, "min_converged is missing or not a number in "
                            "[0, 1]");
        return -1;
    }
    i = 0;
    a = cJSON_GetObjectItemCaseSensitive(root, "columns");
    if (cJSON_GetArraySize(a) > MMD_STUDY_MAX_KEYS) {
        snprintf(what, len, "more than %d columns", MMD_STUDY_MAX_KEYS);
        return -1;
    }
    cJSON_ArrayForEach(e, a) {
        snprintf(at, sizeof at, "columns[%zu]", i++);
        if (!cJSON_IsObject(e)) {
            snprintf(what, len, "%s is not an object", at);
            return -1;
        }
        if (member_is(e, "name", cJSON_IsString, "a string", at, what, len) ||
            member_is(e, "key", cJSON_IsString, "a string", at, what, len) ||
            member_is(e, "header", cJSON_IsString, "a string", at, what,
                      len) ||
            member_is(e, "unit", cJSON_IsString, "a string", at, what, len) ||
            member_is(e, "numeric", is_bool, "true or false", at, what,
                      len) ||
            integer_in(e, "zip_group", -1, MMD_STUDY_MAX_KEYS, at, what,
                       len) ||
            member_is(e, "values", cJSON_IsArray, "an array", at, what, len))
            return -1;
        snprintf(at + strlen(at), sizeof at - strlen(at), ".values");
        if (strings_only(cJSON_GetObjectItemCaseSensitive(e, "values"), 0,
                         sizeof no_key->values[0], at, what, len) < 0)
            return -1;
    }
    i = 0;
    a = cJSON_GetObjectItemCaseSensitive(root, "sensitivity");
    if (cJSON_GetArraySize(a) > MMD_STUDY_MAX_KEYS) {
        snprintf(what, len, "more than %d sensitivity entries",
                 MMD_STUDY_MAX_KEYS);
        return -1;
    }
    cJSON_ArrayForEach(e, a) {
        static const char *const text[] = {"name", "key", "header", "unit",
                                           "base_case", "minus_case",
                                           "plus_case"};
        snprintf(at, sizeof at, "sensitivity[%zu]", i++);
        if (!cJSON_IsObject(e)) {
            snprintf(what, len, "%s is not an object", at);
            return -1;
        }
        for (size_t t = 0; t < sizeof text / sizeof text[0]; t++)
            if (member_is(e, text[t], cJSON_IsString, "a string", at, what,
                          len))
                return -1;
        if (member_is(e, "base", cJSON_IsNumber, "a number", at, what, len) ||
            member_is(e, "relative_step", cJSON_IsNumber, "a number", at,
                      what, len))
            return -1;
    }
    return 0;
}

/* Looking up a column's values while the cases are read, so that a case
 * which is a combination of the columns' values is kept as its index into
 * the product (struct mmd_study_case), not as its own settings. */
struct lookup {
    int ready;                          /* s->product is the columns'     */
    size_t *order[MMD_STUDY_MAX_KEYS];  /* value indices, sorted by value */
};

static const char (*sort_values)[64];

static int by_value(const void *a, const void *b)
{
    return strcmp(sort_values[*(const size_t *)a],
                  sort_values[*(const size_t *)b]);
}

static void lookup_free(struct lookup *l)
{
    for (size_t k = 0; k < MMD_STUDY_MAX_KEYS; k++)
        free(l->order[k]);
    memset(l, 0, sizeof *l);
}

/* The lookup for s->product (made from the plan's columns); 0, or -1 out
 * of memory.  Single-threaded. */
static int lookup_make(const struct mmd_study *s, struct lookup *l)
{
    const struct mmd_study_product *p = s->product;

    memset(l, 0, sizeof *l);
    for (size_t k = 0; k < p->n_keys; k++) {
        size_t n = s->keys[k].n;
        if (!(l->order[k] = mmd_xmalloc((n ? n : 1) * sizeof *l->order[k]))) {
            lookup_free(l);
            return -1;
        }
        for (size_t i = 0; i < n; i++)
            l->order[k][i] = i;
        sort_values = p->values[k];
        qsort(l->order[k], n, sizeof *l->order[k], by_value);
    }
    l->ready = 1;
    return 0;
}

/* The index into the product of a case whose settings (n of them, in
 * order) are a combination of the columns' values, or (size_t)-1. */
static size_t product_index(const struct mmd_study *s, const struct lookup *l,
                            size_t n, const char *const *keys,
                            const char *const *values)
{
    const struct mmd_study_product *p = s->product;
    size_t digit[MMD_STUDY_MAX_KEYS], index = 0;

    if (!l->ready || n != p->n_keys)
        return (size_t)-1;
    for (size_t d = 0; d < p->n_dim; d++)
        digit[d] = (size_t)-1;
    for (size_t k = 0; k < n; k++) {
        size_t lo = 0, hi = s->keys[k].n, d = p->dim[k];
        if (strcmp(keys[k], p->key[k]) != 0)
            return (size_t)-1;
        while (lo < hi) { /* the first value >= values[k] */
            size_t mid = lo + (hi - lo) / 2;
            if (strcmp(p->values[k][l->order[k][mid]], values[k]) < 0)
                lo = mid + 1;
            else
                hi = mid;
        }
        if (lo == s->keys[k].n ||
            strcmp(p->values[k][l->order[k][lo]], values[k]) != 0)
            return (size_t)-1;
        /* keys zipped together are at the same position */
        if (digit[d] != (size_t)-1 && digit[d] != l->order[k][lo])
            return (size_t)-1;
        digit[d] = l->order[k][lo];
    }
    for (size_t d = 0; d < p->n_dim; d++)
        index += digit[d] * p->stride[d];
    return index;
}

/* Case e (checked) as the study's next case: 0, or -1 out of memory. */
static int plan_case(struct mmd_study *s, const struct lookup *l,
                     const cJSON *e)
{
    const cJSON *set = cJSON_GetObjectItemCaseSensitive(e, "settings"), *kv;
    size_t n = (size_t)cJSON_GetArraySize(set), k = 0, index;
    const char **keys = mmd_xmalloc((n + 1) * sizeof *keys),
               **values = mmd_xmalloc((n + 1) * sizeof *values);
    struct mmd_study_case *c = NULL;
    int rc = -1;

    if (!keys || !values)
        goto out;
    cJSON_ArrayForEach(kv, set) {
        keys[k] = kv->string;
        values[k++] = kv->valuestring;
    }
    if (mmd_study_case_room(s) < 0)
        goto out;
    c = &s->cases[s->n_cases];
    memset(c, 0, sizeof *c);
    snprintf(c->id, sizeof c->id, "%s", str_of(e, "id"));
    c->in_table = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(e, "in_table"));
    c->n = k;
    if ((index = product_index(s, l, k, keys, values)) != (size_t)-1) {
        c->product = s->product;
        c->index = index;
        s->n_cases++;
        rc = 0;
    } else if ((c->kv = mmd_study_pack(k, keys, values))) {
        s->n_cases++;
        rc = 0;
    }
out:
    free(keys);
    free(values);
    return rc;
}

/* The plan's columns (checked by check_plan) into s->keys: 0, or -1 out
 * of memory. */
static int read_columns(struct mmd_study *s, const cJSON *root)
{
    const cJSON *a, *e;

    a = cJSON_GetObjectItemCaseSensitive(root, "columns");
    cJSON_ArrayForEach(e, a) {
        struct mmd_study_key *k = &s->keys[s->n_keys];
        const cJSON *vals = cJSON_GetObjectItemCaseSensitive(e, "values"), *v;
        size_t i = 0;
        if (s->n_keys == MMD_STUDY_MAX_KEYS)
            return -1;
        s->n_keys++;
        snprintf(k->name, sizeof k->name, "%s", str_of(e, "name"));
        snprintf(k->key, sizeof k->key, "%s", str_of(e, "key"));
        snprintf(k->header, sizeof k->header, "%s", str_of(e, "header"));
        snprintf(k->unit, sizeof k->unit, "%s", str_of(e, "unit"));
        k->numeric = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(e, "numeric"));
        k->group = (int)num_of(e, "zip_group");
        k->n = (size_t)cJSON_GetArraySize(vals);
        k->values = mmd_xcalloc(k->n ? k->n : 1, sizeof *k->values);
        if (!k->values)
            return -1;
        cJSON_ArrayForEach(v, vals)
            snprintf(k->values[i++], sizeof k->values[0], "%s",
                     cJSON_IsString(v) ? v->valuestring : "");
    }
    return 0;
}

/* The plan read through a window: buf[0..len) holds the file from byte
 * off on, a value at a time, so that reading a plan of a million cases
 * holds one case's text, not the plan's (about 140 bytes a case). */
struct win {
    FILE *fp;
    char *buf;
    size_t cap, len, off;
    size_t left;        /* bytes the plan may still have */
    int eof, nomem;
};

#define WIN_START (1u << 16)

/* More of the file after buf[*at..len) (what is before *at is dropped;
 * *at becomes 0): 0, or -1 at the end of the file (w->eof) or out of
 * memory (w->nomem). */
static int win_more(struct win *w, size_t *at)
{
    size_t n;

    if (w->eof)
        return -1;
    memmove(w->buf, w->buf + *at, w->len - *at);
    w->len -= *at;
    w->off += *at;
    *at = 0;
    if (w->cap - w->len < WIN_START / 2) {
        char *b = mmd_xrealloc(w->buf, 2 * w->cap);
        if (!b) {
            w->nomem = 1;
            return -1;
        }
        w->buf = b;
        w->cap *= 2;
    }
    n = w->cap - 1 - w->len;
    n = fread(w->buf + w->len, 1, n < w->left ? n : w->left, w->fp);
    w->len += n;
    w->left -= n;
    w->buf[w->len] = '\0';
    if (n == 0) {
        w->eof = 1;
        return -1;
    }
    return 0;
}

/* The first byte at or after *at that is not a blank (*at moved to it),
 * reading on as needed; -1 at the end of the plan. */
static int win_peek(struct win *w, size_t *at)
{
    for (;;) {
        while (*at < w->len && (w->buf[*at] == ' ' || w->buf[*at] == '\t' ||
                                w->buf[*at] == '\n' || w->buf[*at] == '\r'))
            (*at)++;
        if (*at < w->len)
            return (unsigned char)w->buf[*at];
        if (win_more(w, at) < 0)
            return -1;
    }
}

/* The JSON value at *at, whole (read on until it parses and ends before
 * the window does, or the file ends), *at moved past it; NULL where it is
 * not JSON (or out of memory: w->nomem). */
static cJSON *win_value(struct win *w, size_t *at)
{
    for (;;) {
        int last = w->eof;
        const char *q = NULL;
        cJSON *v = cJSON_ParseWithLengthOpts(w->buf + *at, w->len - *at, &q,
                                             0);
        if (v && (q < w->buf + w->len || last)) {
            *at = (size_t)(q - w->buf);
            return v;
        }
        cJSON_Delete(v);
        if (last || (win_more(w, at) < 0 && w->nomem))
            return NULL;
    }
}

/* The plan's text: its members but "cases" into a tree (small), its cases
 * one at a time, each checked and kept as a case of s, its tree freed
 * (the whole plan as one tree took about 1 kB a case).  Where the columns
 * come before the cases (as mmd_study_write_plan writes them), a case that
 * is a combination of their values is kept as its index into their
 * product, without its settings.  Returns the tree of the other members,
 * or NULL with what is wrong in `what`. */
static cJSON *parse_plan(struct mmd_study *s, struct win *w, char *what,
                         size_t wlen)
{
    cJSON *head = cJSON_CreateObject(), *key = NULL, *v;
    struct lookup l = {0};
    int seen_cases = 0, c;
    size_t at = 0;

    if (!head) {
        snprintf(what, wlen, "out of memory");
        return NULL;
    }
    if (win_peek(w, &at) != '{') {
        snprintf(what, wlen, "not a JSON object");
        goto bad;
    }
    at++;
    while ((c = win_peek(w, &at)) >= 0 && c != '}') {
        key = win_value(w, &at);
        if (!cJSON_IsString(key))
            goto not_json;
        if (win_peek(w, &at) != ':')
            goto not_json;
        at++;
        c = win_peek(w, &at);
        if (strcmp(key->valuestring, "cases") == 0) {
            size_t i = 0;
            char ignored[200];
            /* The columns, if they came first (as written), so that the
             * cases that are their combinations keep no settings. */
            if (!seen_cases && check_plan(head, ignored, sizeof ignored) == 0) {
                if (read_columns(s, head) < 0)
                    goto nomem;
                if (mmd_study_product_make(s, ignored, sizeof ignored) == 0 &&
                    s->product->total > 0 && lookup_make(s, &l) < 0)
                    goto nomem;
            }
            if (seen_cases++ || c != '[') {
                snprintf(what, wlen, seen_cases > 1 ? "cases given twice"
                                                    : "cases is not an array");
                goto bad;
            }
            at++;
            while ((c = win_peek(w, &at)) >= 0 && c != ']') {
                cJSON *e = win_value(w, &at);
                if (!e)
                    goto not_json;
                if (check_case(e, i++, what, wlen) < 0 ||
                    plan_case(s, &l, e) < 0) {
                    if (mmd_nomem_seen())
                        snprintf(what, wlen, "out of memory");
                    cJSON_Delete(e);
                    goto bad;
                }
                cJSON_Delete(e);
                c = win_peek(w, &at);
                if (c == ',')
                    at++;
                else if (c != ']')
                    goto not_json;
            }
            if (c < 0)
                goto not_json;
            at++;
        } else {
            if (c < 0 || !(v = win_value(w, &at)))
                goto not_json;
            cJSON_AddItemToObject(head, key->valuestring, v);
        }
        cJSON_Delete(key);
        key = NULL;
        c = win_peek(w, &at);
        if (c == ',')
            at++;
        else if (c != '}')
            goto not_json;
    }
    if (c < 0)
        goto not_json;
    at++;
    if (win_peek(w, &at) >= 0)
        goto not_json;
    if (!seen_cases) {
        snprintf(what, wlen, "cases is missing or not an array");
        goto bad;
    }
    lookup_free(&l);
    return head;
nomem:
    snprintf(what, wlen, "out of memory");
    goto bad;
not_json:
    if (w->nomem)
        snprintf(what, wlen, "out of memory");
    else
        snprintf(what, wlen, "not JSON (at byte %zu)", w->off + at);
bad:
    lookup_free(&l);
    cJSON_Delete(key);
    cJSON_Delete(head);
    return NULL;
}

int mmd_study_read_plan(struct mmd_study *s, const char *dir, char *err,
                        size_t errlen)
{
    char path[4200], what[200];
    struct win w = {0};
    cJSON *root, *e;
    const cJSON *a;

    memset(s, 0, sizeof *s);
    snprintf(path, sizeof path, "%s/study-plan.json", dir);
    if (!(w.fp = mmd_infile_open(path, MMD_STUDY_PLAN_MAX_BYTES, &w.left, err,
                                 errlen))) {
        if (errno == ENOENT) {
            size_t n = strlen(err);
            snprintf(err + n, errlen - n, " (not a study folder?)");
        }
        return -1;
    }
    if (!(w.buf = mmd_xmalloc(WIN_START))) {
        fclose(w.fp);
        mmd_nomem_printf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    w.cap = WIN_START;
    w.buf[0] = '\0';
    s->cases_from_plan = 1;
    root = parse_plan(s, &w, what, sizeof what);
    fclose(w.fp);
    free(w.buf);
    if (!root || check_plan(root, what, sizeof what) < 0) {
        if (mmd_nomem_seen())
            mmd_nomem_printf(err, errlen, "%s: out of memory", path);
        else
            snprintf(err, errlen, "%s: not a study plan: %s", path, what);
        cJSON_Delete(root);
        mmd_study_free(s);
        return -1;
    }
    snprintf(s->file, sizeof s->file, "%.4095s", path);
    snprintf(s->name, sizeof s->name, "%s", str_of(root, "name"));
    snprintf(s->scenario, sizeof s->scenario, "%s", str_of(root, "scenario"));
    s->min_converged = num_of(root, "min_converged");
    if (s->n_keys == 0 && read_columns(s, root) < 0)
        goto bad;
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
