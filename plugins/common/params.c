/*
 * params.c -- set/get plugin parameters by name (see params.h).
 */
#include "params.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void param_errf(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;

    if (!err || errlen == 0)
        return;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

int param_find(const struct param_table *t, const char *name)
{
    for (size_t i = 0; i < t->n; i++)
        if (strcmp(t->params[i].name, name) == 0)
            return (int)i;
    return -1;
}

/* Index of `word` among the '|'-separated `choices`, or -1. */
static int choice_index(const char *choices, const char *word)
{
    size_t wl = strlen(word);
    int idx = 0;
    const char *p = choices;

    while (p && *p) {
        const char *bar = strchr(p, '|');
        size_t len = bar ? (size_t)(bar - p) : strlen(p);
        if (len == wl && strncmp(p, word, len) == 0)
            return idx;
        idx++;
        p = bar ? bar + 1 : NULL;
    }
    return -1;
}

/* 0 if snprintf's result n fit in buflen bytes, else -1 (plugin-api.h:
 * get_param never truncates). */
static int fits(int n, size_t buflen)
{
    return n >= 0 && (size_t)n < buflen ? 0 : -1;
}

/* Copy choice number idx into buf. */
static int choice_word(const char *choices, int idx, char *buf, size_t buflen)
{
    const char *p = choices;

    for (int i = 0; p && *p; i++) {
        const char *bar = strchr(p, '|');
        size_t len = bar ? (size_t)(bar - p) : strlen(p);
        if (i == idx)
            return fits(snprintf(buf, buflen, "%.*s", (int)len, p), buflen);
        p = bar ? bar + 1 : NULL;
    }
    return -1;
}

int param_set(const struct param_table *t, void *base, const char *name,
              const char *value, char *err, size_t errlen)
{
    int i = param_find(t, name);
    const struct mmd_param *p;
    char *field;

    if (i < 0) {
        param_errf(err, errlen, "unknown parameter '%s'", name);
        return -1;
    }
    p = &t->params[i];
    field = (char *)base + t->offsets[i];

    switch (p->kind) {
    case MMD_PARAM_REAL: {
        char *end;
        double v;
        errno = 0;
        v = strtod(value, &end);
        if (end != value) /* blanks alone are not a number */
            while (*end == ' ' || *end == '\t')
                end++;
        if (end == value || *end != '\0' || errno == ERANGE || !isfinite(v)) {
            param_errf(err, errlen, "%s: '%s' is not a number (%s)", name,
                       value, p->unit[0] ? p->unit : "dimensionless");
            return -1;
        }
        if (v < p->min || v > p->max) {
            /* The value as given: %g would round 2.0000001 to 2. */
            param_errf(err, errlen, "%s = %s%s%s is outside [%.15g, %.15g]",
                       name, value, p->unit[0] ? " " : "", p->unit, p->min,
                       p->max);
            return -1;
        }
        memcpy(field, &v, sizeof v);
        return 0;
    }
    case MMD_PARAM_CHOICE: {
        int c = choice_index(p->choices, value);
        if (c < 0) {
            param_errf(err, errlen, "%s: '%s' is not one of %s", name, value,
                       p->choices);
            return -1;
        }
        memcpy(field, &c, sizeof c);
        return 0;
    }
    case MMD_PARAM_PATH:
        if (strlen(value) >= PARAM_PATH_MAX) {
            param_errf(err, errlen, "%s: path longer than %d characters",
                       name, PARAM_PATH_MAX - 1);
            return -1;
        }
        strcpy(field, value);
        return 0;
    default:
        param_errf(err, errlen, "%s: parameter of unknown kind %d", name,
                   p->kind);
        return -1;
    }
}

int param_get(const struct param_table *t, const void *base,
              const char *name, char *buf, size_t buflen)
{
    int i = param_find(t, name);
    const char *field;

    if (i < 0 || buflen == 0)
        return -1;
    field = (const char *)base + t->offsets[i];
    switch (t->params[i].kind) {
    case MMD_PARAM_REAL: {
        double v;
        memcpy(&v, field, sizeof v);
        return fits(snprintf(buf, buflen, "%.17g", v), buflen);
    }
    case MMD_PARAM_CHOICE: {
        int c;
        memcpy(&c, field, sizeof c);
        return choice_word(t->params[i].choices, c, buf, buflen);
    }
    case MMD_PARAM_PATH:
        return fits(snprintf(buf, buflen, "%s", field), buflen);
    default:
        return -1;
    }
}

int param_defaults(const struct param_table *t, void *base, char *err,
                   size_t errlen)
{
    for (size_t i = 0; i < t->n; i++)
        if (param_set(t, base, t->params[i].name, t->params[i].default_value,
                      err, errlen) < 0)
            return -1;
    return 0;
}
