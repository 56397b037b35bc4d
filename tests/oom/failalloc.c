/*
 * failalloc.c -- an LD_PRELOAD library for the out-of-memory test
 * (test_oom.c): makes the Nth malloc, calloc or realloc after main() has
 * started fail as an exhausted heap would (NULL, errno ENOMEM).
 *
 *   MMD_FAIL_ALLOC=N        fail the Nth call (1-based); 0 or unset: none
 *   MMD_FAIL_ALLOC_COUNT=F  at exit, write the number of calls counted to F
 *   MMD_FAIL_ALLOC_WORKERS=1  count and fail only in the processes mmd
 *                           forks (its workers), each from its fork on:
 *                           the Nth call of every worker fails; the count
 *                           written is the most calls one worker made
 *
 * Calls before main (the dynamic loader, library constructors) are neither
 * counted nor failed: a program cannot handle those.  Nor are those made
 * by SUNDIALS or by the dynamic loader (the caller's object is a
 * libsundials_* or ld-linux*): SUNDIALS 6.4 dereferences its own failed
 * allocations (N_VClone, SUNMatClone, SUNLogger_Create), and glibc's
 * dlopen reports some as "No such file or directory" -- a crash or a
 * wrong reason no caller can prevent.  The real allocator
 * is the next one in the lookup order (the C library's, or the sanitizer's
 * in the ASan build, which then still checks every access); while dlsym
 * looks it up, a small static arena serves.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

static void *(*real_malloc)(size_t);
static void *(*real_calloc)(size_t, size_t);
static void *(*real_realloc)(void *, size_t);
static void (*real_free)(void *);

static long target;          /* the call to fail, 0: none             */
static long calls;           /* counted calls so far                  */
static int armed;            /* main() has started                    */
static int workers_only;     /* MMD_FAIL_ALLOC_WORKERS                */
static long *worker_most;    /* shared: the most calls of one worker  */
static int resolving;

static _Alignas(16) char arena[1 << 16];
static size_t arena_used;

static int in_arena(const void *p)
{
    return (const char *)p >= arena && (const char *)p < arena + sizeof arena;
}

static void *arena_alloc(size_t n)
{
    void *p;

    n = (n + 15) & ~(size_t)15;
    if (arena_used + n > sizeof arena)
        return NULL;
    p = arena + arena_used;
    arena_used += n;
    return p;
}

static void resolve(void)
{
    if (real_malloc || resolving)
        return;
    resolving = 1;
    real_malloc = (void *(*)(size_t))dlsym(RTLD_NEXT, "malloc");
    real_calloc = (void *(*)(size_t, size_t))dlsym(RTLD_NEXT, "calloc");
    real_realloc = (void *(*)(void *, size_t))dlsym(RTLD_NEXT, "realloc");
    real_free = (void (*)(void *))dlsym(RTLD_NEXT, "free");
    resolving = 0;
}

/* Whether the code at `caller` is SUNDIALS' or the dynamic loader's. */
static int exempt(const void *caller)
{
    Dl_info info;

    return dladdr(caller, &info) && info.dli_fname &&
           (strstr(info.dli_fname, "libsundials_") != NULL ||
            strstr(info.dli_fname, "ld-linux") != NULL);
}

/* Whether this call is the one to fail. */
static int fail_now(const void *caller)
{
    long k;

    if (!armed || exempt(caller))
        return 0;
    k = __atomic_add_fetch(&calls, 1, __ATOMIC_RELAXED);
    if (worker_most && __atomic_load_n(worker_most, __ATOMIC_RELAXED) < k)
        __atomic_store_n(worker_most, k, __ATOMIC_RELAXED);
    if (k == target) {
        errno = ENOMEM;
        return 1;
    }
    return 0;
}

void *malloc(size_t n)
{
    resolve();
    if (!real_malloc)
        return arena_alloc(n);
    return fail_now(__builtin_return_address(0)) ? NULL : real_malloc(n);
}

void *calloc(size_t n, size_t size)
{
    resolve();
    if (!real_calloc) {
        void *p = n && size > (size_t)-1 / n ? NULL : arena_alloc(n * size);
        if (p)
            memset(p, 0, n * size);
        return p;
    }
    return fail_now(__builtin_return_address(0)) ? NULL : real_calloc(n, size);
}

void *realloc(void *p, size_t n)
{
    resolve();
    if (in_arena(p) || !real_realloc) {
        void *q = malloc(n);
        if (q && p)
            memcpy(q, p, n); /* the arena block is at least n long or at
                                the arena's end; only during start-up */
        return q;
    }
    return fail_now(__builtin_return_address(0)) ? NULL : real_realloc(p, n);
}

void free(void *p)
{
    if (!p || in_arena(p))
        return;
    resolve();
    if (real_free)
        real_free(p);
}

static int (*real_main)(int, char **, char **);

/* In a worker (MMD_FAIL_ALLOC_WORKERS): its own count from the fork. */
static void worker_forked(void)
{
    __atomic_store_n(&calls, 0, __ATOMIC_RELAXED);
    armed = 1;
}

static int counted_main(int argc, char **argv, char **env)
{
    const char *t = getenv("MMD_FAIL_ALLOC");
    const char *w = getenv("MMD_FAIL_ALLOC_WORKERS");

    target = t ? atol(t) : 0;
    workers_only = w && atoi(w) == 1;
    if (workers_only) {
        void *m = mmap(NULL, sizeof *worker_most, PROT_READ | PROT_WRITE,
                       MAP_SHARED | MAP_ANONYMOUS, -1, 0);
        worker_most = m == MAP_FAILED ? NULL : m;
        pthread_atfork(NULL, NULL, worker_forked);
    } else {
        armed = 1;
    }
    return real_main(argc, argv, env);
}

static void write_count(void)
{
    const char *path = getenv("MMD_FAIL_ALLOC_COUNT");
    FILE *fp;

    armed = 0;
    if (!path || !(fp = fopen(path, "w")))
        return;
    fprintf(fp, "%ld\n", workers_only ? worker_most ? *worker_most : 0
                                       : calls);
    fclose(fp);
}

/* main() starts here: the C library hands it to __libc_start_main. */
int __libc_start_main(int (*main)(int, char **, char **), int argc,
                      char **argv, void (*init)(void), void (*fini)(void),
                      void (*rtld_fini)(void), void *stack_end)
{
    int (*next)(int (*)(int, char **, char **), int, char **, void (*)(void),
                void (*)(void), void (*)(void), void *);

    next = (int (*)(int (*)(int, char **, char **), int, char **,
                    void (*)(void), void (*)(void), void (*)(void),
                    void *))dlsym(RTLD_NEXT, "__libc_start_main");
    real_main = main;
    atexit(write_count);
    return next(counted_main, argc, argv, init, fini, rtld_fini, stack_end);
}
