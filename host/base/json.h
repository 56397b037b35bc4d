/*
 * json.h -- write a cJSON document to a file whole or not at all.
 */
#ifndef MMD_JSON_H
#define MMD_JSON_H

#include <cjson/cJSON.h>
#include <stddef.h>

/* Watch cJSON's allocations: a failed one makes the run out of memory
 * (log.h).  Call once, before any thread uses cJSON. */
void mmd_json_init(void);

/* Print `root` (which this deletes, also on failure) to `path` atomically,
 * ending with a newline.  Returns 0, or -1 with a message. */
int mmd_json_write(cJSON *root, const char *path, char *err, size_t errlen);

/* The text of `root` (which this deletes) on one line, its numbers as
 * mmd_json_write() writes them, for a document written as a stream an
 * element at a time; free it with cJSON_free.  NULL out of memory. */
char *mmd_json_print(cJSON *root);

/* o[key] = v, or null where v is not finite (NaN, inf: JSON has no
 * such numbers, and a failed value is never written as one).  v is
 * written in its shortest form that reads back as the same double
 * ("0.542", not "0.54200000000000004"). */
void mmd_json_num(cJSON *o, const char *key, double v);

/* The same as an item of its own (for an array); NULL when out of
 * memory, as cJSON's constructors. */
cJSON *mmd_json_number(double v);

#endif
