/*
 * log.c -- host messages (see log.h).
 */
#include "base/log.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "base/proc.h"

static int verbosity = MMD_LOG_INFO;

void mmd_log_set_verbosity(int level)
{
    verbosity = level;
}

int mmd_log_verbosity(void)
{
    return verbosity;
}

static const char *level_word(int level)
{
    switch (level) {
    case MMD_LOG_ERROR: return "error: ";
    case MMD_LOG_WARNING: return "warning: ";
    case MMD_LOG_DEBUG: return "debug: ";
    default: return "";
    }
}

/* The calling thread's first error, when it asked (mmd_log_capture). */
static _Thread_local char *capture;
static _Thread_local size_t capture_len;

void mmd_log_capture(char *buf, size_t len)
{
    capture = buf;
    capture_len = buf ? len : 0;
    if (buf && len)
        buf[0] = '\0';
}

/* One write(2) per message: whole lines from threads and worker
 * processes alike, and no stdio lock a forked worker could inherit held. */
void mmd_log(int level, const char *fmt, ...)
{
    char line[4096];
    va_list ap;
    int n, m;
    ssize_t w;

    if (level == MMD_LOG_ERROR && capture && capture_len && !capture[0]) {
        va_start(ap, fmt);
        vsnprintf(capture, capture_len, fmt, ap);
        va_end(ap);
    }
    if (level > verbosity && level > MMD_LOG_WARNING)
        return;
    n = snprintf(line, sizeof line, "mmd: %s", level_word(level));
    va_start(ap, fmt);
    m = vsnprintf(line + n, sizeof line - (size_t)n - 1, fmt, ap);
    va_end(ap);
    if (m < 0)
        m = 0;
    n += m;
    if (n > (int)sizeof line - 2)
        n = (int)sizeof line - 2;
    line[n++] = '\n';
    /* stderr is unbuffered: nothing of stdio's is pending before this */
    w = write(STDERR_FILENO, line, (size_t)n);
    (void)w;
}

static int nomem; /* set once, from any thread, read at exit */
static int *nomem_shared;

void mmd_nomem_mark(void)
{
    int *flag = __atomic_load_n(&nomem_shared, __ATOMIC_RELAXED);

    __atomic_store_n(&nomem, 1, __ATOMIC_RELAXED);
    if (flag)
        __atomic_store_n(flag, 1, __ATOMIC_RELAXED);
}

void mmd_nomem_share(int *flag)
{
    __atomic_store_n(&nomem_shared, flag, __ATOMIC_RELAXED);
}

int mmd_nomem_seen(void)
{
    return __atomic_load_n(&nomem, __ATOMIC_RELAXED);
}

void mmd_nomem_printf(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;

    mmd_nomem_mark();
    if (!err || errlen == 0)
        return;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

void mmd_nomem_log(const char *fmt, ...)
{
    va_list ap;

    mmd_nomem_mark();
    fprintf(stderr, "mmd: error: ");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

/* Every instance of a model says the same things at setup (one per
 * worker): show each distinct message once, across worker processes too
 * once mmd_log_share() moved the table into shared memory. */
#define N_SEEN 256
static _Atomic uint64_t own_seen[N_SEEN];
static _Atomic uint64_t *seen = own_seen;

static void share_seen(void)
{
    _Atomic uint64_t *s = mmd_shared_alloc(N_SEEN * sizeof *s);

    if (!s)
        return;
    for (size_t i = 0; i < N_SEEN; i++)
        atomic_store(&s[i], atomic_load(&own_seen[i]));
    seen = s;
}

void mmd_log_share(void)
{
    static pthread_once_t once = PTHREAD_ONCE_INIT;

    pthread_once(&once, share_seen);
}

static int first_time(const char *a, const char *b)
{
    uint64_t h = 1469598103934665603ull;
    int fresh = 1;

    for (const char *p = a; *p; p++)
        h = (h ^ (unsigned char)*p) * 1099511628211ull;
    for (const char *p = b; *p; p++)
        h = (h ^ (unsigned char)*p) * 1099511628211ull;
    if (h == 0)
        h = 1;
    /* Lock-free insert: a worker that dies holding no lock cannot stop
     * the others. */
    for (size_t i = 0; i < N_SEEN; i++) {
        uint64_t cur = atomic_load(&seen[i]);
        if (cur == h)
            return 0;
        if (cur == 0) {
            if (atomic_compare_exchange_strong(&seen[i], &cur, h))
                return fresh;
            if (cur == h)
                return 0;
        }
    }
    return fresh;
}

static _Thread_local char model_last[MMD_LOG_MODEL_LAST_MAX];

const char *mmd_log_model_last(void)
{
    return model_last;
}

void mmd_log_model_clear(void)
{
    model_last[0] = '\0';
}

void mmd_log_plugin(void *host_data, int level, const char *message)
{
    const char *who = host_data ? (const char *)host_data : "plugin";

    if (!message)
        message = "(null)";
    /* what stderr does not show already (a debug message without -v) */
    if (level > MMD_LOG_WARNING && level > verbosity)
        snprintf(model_last, sizeof model_last, "%s", message);
    if (first_time(who, message))
        mmd_log(level, "%s: %s", who, message);
}

void mmd_errf(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;

    if (!err || errlen == 0)
        return;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}
