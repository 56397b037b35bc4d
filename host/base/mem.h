/*
 * mem.h -- the host's one allocation path.  Every allocation of host code
 * goes through these (test_layers checks that no other file calls malloc,
 * calloc, realloc or strdup): each behaves as the C library's, and a
 * failure also marks the run out of memory (log.h), so however the caller
 * carries on, the run ends with exit 7 (MMD_EXIT_NOMEM) and says so.
 */
#ifndef MMD_MEM_H
#define MMD_MEM_H

#include <stddef.h>

void *mmd_xmalloc(size_t size);
void *mmd_xcalloc(size_t n, size_t size);
void *mmd_xrealloc(void *p, size_t size);
char *mmd_xstrdup(const char *s);
char *mmd_xstrndup(const char *s, size_t n);

#endif
