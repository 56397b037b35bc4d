/*
 * fmu_map.c -- linear expressions and the FMU mapping file (see
 * fmu_map.h).  The file is read by the same inih reader as every other
 * settings file; only the expression syntax is ours (a sum of scaled
 * names, which no Debian library parses more simply than these lines).
 */
#include "model/fmu/fmu_map.h"
#include "base/num.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Characters of a variable name in an expression: FMU names may be
 * hierarchical and indexed ("chassis.wheel[1].Fy", "der(x)"). */
static int name_char(int c)
{
    return isalnum(c) || c == '_' || c == '.' || c == '[' || c == ']' ||
           c == '(' || c == ')' || c == '$' || c == ',' || c == ':' ||
           c == '\'';
}

static const char *skip(const char *p)
{
    while (*p == ' ' || *p == '\t')
        p++;
    return p;
}

/* One factor: a number into *num, or a name into name[]. */
static const char *factor(const char *p, double *num, char *name,
                          size_t namelen, int *is_name)
{
    p = skip(p);
    if (isdigit((unsigned char)*p) || *p == '.') {
        const char *end = mmd_num_scan(p, num);
        if (!end)
            return NULL;
        *is_name = 0;
        return end;
    }
    if (!name_char((unsigned char)*p))
        return NULL;
    size_t n = 0;
    while (name_char((unsigned char)p[n]))
        n++;
    if (n >= namelen)
        return NULL;
    memcpy(name, p, n);
    name[n] = '\0';
    *is_name = 1;
    return p + n;
}

int mmd_map_expr_parse(struct mmd_map_expr *e, const char *text,
                       mmd_map_resolve_fn fn, void *ctx, char *err,
                       size_t errlen)
{
    const char *p = skip(text);
    double sign = 1.0;

    memset(e, 0, sizeof *e);
    if (!*p) {
        snprintf(err, errlen, "empty expression");
        return -1;
    }
    if (*p == '-' || *p == '+') {
        sign = *p == '-' ? -1.0 : 1.0;
        p++;
    }
    for (;;) {
        double c = sign, num;
        char name[256], term_name[256] = "";
        int is_name, div = 0;

        for (;;) {
            const char *q = factor(p, &num, name, sizeof name, &is_name);
            if (!q) {
                snprintf(err, errlen, "expected a number or a name at '%s'",
                         skip(p));
                return -1;
            }
            if (is_name) {
                if (term_name[0] || div) {
                    snprintf(err, errlen,
                             "'%s': a term may hold one name, multiplied or "
                             "divided by numbers",
                             name);
                    return -1;
                }
                snprintf(term_name, sizeof term_name, "%s", name);
            } else if (div) {
                if (num == 0) {
                    snprintf(err, errlen, "division by zero");
                    return -1;
                }
                c /= num;
            } else {
                c *= num;
            }
            if (!isfinite(c)) {
                snprintf(err, errlen, "a coefficient beyond the largest "
                                      "number (%g) at '%.40s'",
                         DBL_MAX, skip(text));
                return -1;
            }
            p = skip(q);
            if (*p != '*' && *p != '/')
                break;
            div = *p == '/';
            p++;
        }
        if (term_name[0]) {
            long ref = fn(ctx, term_name);
            if (ref < 0) {
                snprintf(err, errlen, "unknown name '%s'", term_name);
                return -1;
            }
            if (e->n == MMD_MAP_EXPR_MAX_TERMS) {
                snprintf(err, errlen, "more than %d terms",
                         MMD_MAP_EXPR_MAX_TERMS);
                return -1;
            }
            e->c[e->n] = c;
            e->ref[e->n++] = ref;
        } else {
            e->offset += c;
            if (!isfinite(e->offset)) {
                snprintf(err, errlen, "a constant beyond the largest number "
                                      "(%g) at '%.40s'",
                         DBL_MAX, skip(text));
                return -1;
            }
        }
        if (!*p)
            return 0;
        if (*p != '+' && *p != '-') {
            snprintf(err, errlen, "expected '+', '-', '*' or '/' at '%s'", p);
            return -1;
        }
        sign = *p == '-' ? -1.0 : 1.0;
        p++;
    }
}

/* ------------------------------------------------------------------ */

static const char *const sections[] = {"fmu", "inputs", "outputs",
                                       "constants", "parameters", "states"};

int mmd_fmu_map_read(struct mmd_fmu_map *map, const char *path, char *err,
                     size_t errlen)
{
    struct mmd_settings *s = &map->lines;
    char where[1100];

    memset(map, 0, sizeof *map);
    snprintf(map->path, sizeof map->path, "%s", path);
    if (mmd_settings_read_ini(s, path, err, errlen) < 0)
        return -1;
    for (size_t i = 0; i < s->n; i++) {
        struct mmd_setting *st = &s->v[i];
        const char *dot = strchr(st->key, '.');
        size_t len = dot ? (size_t)(dot - st->key) : 0;
        int known = 0;

        for (size_t k = 0; k < sizeof sections / sizeof sections[0]; k++)
            known |= dot && strlen(sections[k]) == len &&
                     strncmp(st->key, sections[k], len) == 0;
        mmd_setting_where(st, where, sizeof where);
        if (!known) {
            snprintf(err, errlen,
                     "%s'%s' is not in a mapping section ([fmu], [inputs], "
                     "[outputs], [constants], [parameters], [states])",
                     where, st->key);
            return -1;
        }
        if (strncmp(st->key, "fmu.", 4) != 0)
            continue;
        st->used = 1;
        if (strcmp(st->key, "fmu.file") == 0) {
            mmd_setting_path(st, map->fmu, sizeof map->fmu);
        } else if (strcmp(st->key, "fmu.events") == 0) {
            if (strcmp(st->value, "ignore") && strcmp(st->value, "refuse")) {
                snprintf(err, errlen, "%sevents = %s: expected ignore or "
                                      "refuse",
                         where, st->value);
                return -1;
            }
            map->events_ignore = strcmp(st->value, "ignore") == 0;
        } else if (strcmp(st->key, "fmu.name") == 0) {
            snprintf(map->name, sizeof map->name, "%.63s", st->value);
        } else {
            snprintf(err, errlen, "%sunknown key '%s' (expected file, events "
                                  "or name)",
                     where, st->key + 4);
            return -1;
        }
    }
    if (!map->fmu[0]) {
        snprintf(err, errlen, "%s: no [fmu] file = ...: a mapping file names "
                              "its FMU",
                 path);
        return -1;
    }
    return 0;
}

void mmd_fmu_map_free(struct mmd_fmu_map *map)
{
    mmd_settings_free(&map->lines);
    memset(map, 0, sizeof *map);
}
