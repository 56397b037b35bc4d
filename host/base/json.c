/*
 * json.c -- atomic JSON files (see json.h).
 */
#include "base/json.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/atomic.h"
#include "base/log.h"
#include "base/mem.h"
#include "base/num.h"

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

/* Every number of the tree in the shortest form that reads back exactly
 * (mmd_json_number): cJSON prints its own numbers with 15 digits where
 * they compare equal within an epsilon, which loses the last bits of a
 * value read from a file and written again. */
static void exact_numbers(cJSON *node)
{
    for (cJSON *c = node ? node->child : NULL, *next; c; c = next) {
        next = c->next;
        if (cJSON_IsNumber(c)) {
            cJSON *x = mmd_json_number(c->valuedouble);

            if (x) {
                /* the key moves with the value */
                x->string = c->string;
                x->type |= c->type & cJSON_StringIsConst;
                c->string = NULL;
                cJSON_ReplaceItemViaPointer(node, c, x);
            }
        } else {
            exact_numbers(c);
        }
    }
}

int mmd_json_write(cJSON *root, const char *path, char *err, size_t errlen)
{
    struct mmd_atomic_file af;
    char *text;

    exact_numbers(root);
    text = root && !mmd_nomem_seen() ? cJSON_Print(root) : NULL;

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

char *mmd_json_print(cJSON *root)
{
    char *text;

    exact_numbers(root);
    text = root && !mmd_nomem_seen() ? cJSON_PrintUnformatted(root) : NULL;
    cJSON_Delete(root);
    return text;
}

cJSON *mmd_json_number(double v)
{
    char buf[40];

    if (!isfinite(v))
        return cJSON_CreateNull();
    /* the fewest digits that read back as v (at most 17 do) */
    for (int prec = 1; prec <= 17; prec++) {
        double back;
        const char *e;
        long exp10;
        snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (mmd_num_parse(buf, &back) < 0 || back != v)
            continue;
        /* 70 rather than 7e+01: an exponent below 17 is written out */
        e = strchr(buf, 'e');
        if (e && mmd_num_parse_long(e + 1, -400, 400, &exp10) == 0 &&
            exp10 > 0 && exp10 < 17)
            snprintf(buf, sizeof buf, "%.*g", (int)exp10 + 1, v);
        break;
    }
    return cJSON_CreateRaw(buf);
}

void mmd_json_num(cJSON *o, const char *key, double v)
{
    cJSON_AddItemToObject(o, key, mmd_json_number(v));
}
