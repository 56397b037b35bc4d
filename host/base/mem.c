/*
 * mem.c -- allocation that marks the run out of memory on failure (see
 * mem.h).
 */
#include "base/mem.h"

#include <stdlib.h>
#include <string.h>

#include "base/log.h"

/* A request of 0 bytes may return NULL without failing. */
static void *checked(void *p, size_t size)
{
    if (!p && size)
        mmd_nomem_mark();
    return p;
}

void *mmd_xmalloc(size_t size)
{
    return checked(malloc(size), size);
}

void *mmd_xcalloc(size_t n, size_t size)
{
    return checked(calloc(n, size), n && size);
}

void *mmd_xrealloc(void *p, size_t size)
{
    return checked(realloc(p, size), size);
}

char *mmd_xstrdup(const char *s)
{
    return checked(strdup(s), 1);
}

char *mmd_xstrndup(const char *s, size_t n)
{
    return checked(strndup(s, n), 1);
}
