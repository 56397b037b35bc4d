/*
 * json.c -- atomic JSON files (see json.h).
 */
#include "base/json.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "base/atomic.h"
#include "base/log.h"
#include "base/mem.h"

/* cJSON drops an item whose allocation failed (cJSON_Add* return NULL),
 * so a document built call by call would be written with keys missing:
 * its allocations are watched instead, and any failure is out of memory
 * for the whole run (log.h). */
static void *json_malloc(size_t n)
{
    void *p = mmd_xmalloc(n);

    if (!p)
        mmd_nomem_log("out of memory building a JSON document");
    return p;
}

void mmd_json_init(void)
{
    cJSON_Hooks hooks = {json_malloc, free};

    cJSON_InitHooks(&hooks);
}

int mmd_json_write(cJSON *root, const char *path, char *err, size_t errlen)
{
    struct mmd_atomic_file af;
    char *text = root && !mmd_nomem_seen() ? cJSON_Print(root) : NULL;

    cJSON_Delete(root);
    /* After a failed allocation the tree may lack items: not written. */
    if (!text) {
        mmd_nomem_printf(err, errlen, "out of memory writing %s", path);
        return -1;
    }
    if (mmd_atomic_open(&af, path, err, errlen) < 0) {
        cJSON_free(text);
        return -1;
    }
    fputs(text, af.fp);
    fputc('\n', af.fp);
    cJSON_free(text);
    return mmd_atomic_commit(&af, err, errlen);
}

void mmd_json_num(cJSON *o, const char *key, double v)
{
    if (isfinite(v))
        cJSON_AddNumberToObject(o, key, v);
    else
        cJSON_AddNullToObject(o, key);
}
