/*
 * json.c -- atomic JSON files (see json.h).
 */
#include "json.h"

#include <stdio.h>

#include "atomic.h"

int mmd_json_write(cJSON *root, const char *path, char *err, size_t errlen)
{
    struct mmd_atomic_file af;
    char *text = root ? cJSON_Print(root) : NULL;

    cJSON_Delete(root);
    if (!text) {
        snprintf(err, errlen, "out of memory writing %s", path);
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
