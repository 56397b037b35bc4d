/*
 * log.h -- the host's messages: one place that decides what reaches stderr.
 *
 * Errors and warnings always print ("mmd: error: ..."); info prints unless
 * quiet; debug only when verbose.  Plugins log through mmd_log_plugin,
 * which prefixes the plugin's name, so a misbehaving model is named.
 */
#ifndef MMD_LOG_H
#define MMD_LOG_H

#include "plugin-api.h"

void mmd_log_set_verbosity(int level); /* highest enum mmd_log_level shown */
int mmd_log_verbosity(void);
void mmd_log(int level, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Keep the calling thread's first error message (its text without the
 * "mmd: error: " prefix) in buf from now on, as well as printing it;
 * NULL stops.  For a job that reports why it failed (a study's case). */
void mmd_log_capture(char *buf, size_t len);

/* The callback handed to plugins in struct mmd_host; host_data is the
 * model name (const char *). */
void mmd_log_plugin(void *host_data, int level, const char *message);

#endif
