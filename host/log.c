/*
 * log.c -- host messages (see log.h).
 */
#include "log.h"

#include <stdarg.h>
#include <stdio.h>

static int verbosity = MMD_LOG_INFO;

void mmd_log_set_verbosity(int level)
{
    verbosity = level;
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

void mmd_log(int level, const char *fmt, ...)
{
    va_list ap;

    if (level > verbosity && level > MMD_LOG_WARNING)
        return;
    fprintf(stderr, "mmd: %s", level_word(level));
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

void mmd_log_plugin(void *host_data, int level, const char *message)
{
    mmd_log(level, "%s: %s", host_data ? (const char *)host_data : "plugin",
            message ? message : "(null)");
}
