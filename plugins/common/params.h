/*
 * params.h -- parameter tables for plugins: set/get by name into a struct.
 *
 * A plugin describes each parameter once, as a struct mmd_param (what the
 * host sees) plus the offset of its storage in the plugin's own parameter
 * struct.  REAL parameters are stored as double, CHOICE as int (index into
 * the '|'-separated choices), PATH as char[PARAM_PATH_MAX].
 *
 * These helpers are linked into each plugin (static library, PIC); they
 * keep no state of their own.
 */
#ifndef MMD_PARAMS_H
#define MMD_PARAMS_H

#include <stddef.h>

#include "plugin-api.h"

#define PARAM_PATH_MAX 1024

struct param_table {
    const struct mmd_param *params; /* what the descriptor exports     */
    const size_t *offsets;          /* storage offset of each, in base */
    size_t n;
};

/* Index of `name` in the table, or -1. */
int param_find(const struct param_table *t, const char *name);

/* Parse and store one value.  Returns 0, or -1 with a message naming the
 * parameter, the value and what was expected. */
int param_set(const struct param_table *t, void *base, const char *name,
              const char *value, char *err, size_t errlen);

/* Format the stored value so that param_set() reads it back exactly
 * (REAL uses %.17g).  Returns 0, or -1 for an unknown name or a value that
 * does not fit in buflen (never truncated). */
int param_get(const struct param_table *t, const void *base,
              const char *name, char *buf, size_t buflen);

/* Store every default.  Returns 0, or -1 if a default is itself invalid
 * (a bug in the table, reported in err). */
int param_defaults(const struct param_table *t, void *base, char *err,
                   size_t errlen);

/* Write a message into err like snprintf, tolerating err == NULL. */
void param_errf(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
