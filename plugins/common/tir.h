/*
 * tir.h -- the syntax of tyre property (.tir) files, nothing more.
 *
 * A .tir file is a list of [SECTION]s holding `KEY = value $comment`
 * lines; `$` and `!` lines are comments; a section whose first line starts
 * with `{` is a table (e.g. [SHAPE]) and its rows are skipped; string values
 * are quoted '...'; lines may end in CRLF.  tir_parse() walks a buffer and
 * hands each entry to a callback; what the keys mean is the caller's
 * business (tire_file.c maps them onto struct tire_mf).
 */
#ifndef MMD_TIR_H
#define MMD_TIR_H

#include <stddef.h>

/* One `KEY = value` entry.  section and key are as written (no brackets);
 * value has its quotes and comment removed, quoted tells whether it was a
 * '...' string.  Return 0 to go on, or -1 with a reason in err (no file or
 * line: tir_parse() prefixes "name:line: "). */
typedef int (*tir_entry_fn)(void *ctx, const char *section, const char *key,
                            const char *value, int quoted, int line,
                            char *err, size_t errlen);

/* Parse text[0..len) (need not be NUL-terminated).  name is used in
 * messages.  Returns 0, or -1 with "name:line: reason" in err. */
int tir_parse(const char *text, size_t len, const char *name,
              tir_entry_fn entry, void *ctx, char *err, size_t errlen);

#endif
