/*
 * log.c -- host messages (see log.h).
 */
#include "log.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>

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

void mmd_log(int level, const char *fmt, ...)
{
    va_list ap;

    if (level == MMD_LOG_ERROR && capture && capture_len && !capture[0]) {
        va_start(ap, fmt);
        vsnprintf(capture, capture_len, fmt, ap);
        va_end(ap);
    }
    if (level > verbosity && level > MMD_LOG_WARNING)
        return;
    fprintf(stderr, "mmd: %s", level_word(level));
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static int nomem; /* set once, from any thread, read at exit */

void mmd_nomem_mark(void)
{
    __atomic_store_n(&nomem, 1, __ATOMIC_RELAXED);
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
 * thread): show each distinct message once. */
static pthread_mutex_t seen_lock = PTHREAD_MUTEX_INITIALIZER;
static uint64_t seen[256];
static size_t n_seen;

static int first_time(const char *a, const char *b)
{
    uint64_t h = 1469598103934665603ull;
    int fresh = 1;

    for (const char *p = a; *p; p++)
        h = (h ^ (unsigned char)*p) * 1099511628211ull;
    for (const char *p = b; *p; p++)
        h = (h ^ (unsigned char)*p) * 1099511628211ull;
    pthread_mutex_lock(&seen_lock);
    for (size_t i = 0; i < n_seen && fresh; i++)
        fresh = seen[i] != h;
    if (fresh && n_seen < sizeof seen / sizeof seen[0])
        seen[n_seen++] = h;
    pthread_mutex_unlock(&seen_lock);
    return fresh;
}

void mmd_log_plugin(void *host_data, int level, const char *message)
{
    const char *who = host_data ? (const char *)host_data : "plugin";

    if (!message)
        message = "(null)";
    if (first_time(who, message))
        mmd_log(level, "%s: %s", who, message);
}
