/*
 * log.h -- the host's messages: one place that decides what reaches stderr.
 *
 * Errors and warnings always print ("mmd: error: ..."); info prints unless
 * quiet; debug only when verbose.  Plugins log through mmd_log_plugin,
 * which prefixes the plugin's name, so a misbehaving model is named.
 */
#ifndef MMD_LOG_H
#define MMD_LOG_H

#include <stddef.h>

#include "plugin-api.h"

void mmd_log_set_verbosity(int level); /* highest enum mmd_log_level shown */
int mmd_log_verbosity(void);
void mmd_log(int level, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Out of memory, said as snprintf() into err or as an error in the log,
 * and remembered: mmd then exits MMD_EXIT_NOMEM whatever the command
 * returns (main.c), since some output is missing or incomplete. */
void mmd_nomem_printf(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
void mmd_nomem_log(const char *fmt, ...)
    __attribute__((format(printf, 1, 2)));
/* Remember it without a message (one was given already). */
void mmd_nomem_mark(void);
int mmd_nomem_seen(void);
/* An int that mmd_nomem_mark() sets to 1 as well from now on, or NULL:
 * a worker's mark in memory shared with its parent (model/watch.h). */
void mmd_nomem_share(int *flag);

/* Keep the calling thread's first error message (its text without the
 * "mmd: error: " prefix) in buf from now on, as well as printing it;
 * NULL stops.  For a job that reports why it failed (a study's case). */
void mmd_log_capture(char *buf, size_t len);

/* The callback handed to plugins in struct mmd_host; host_data is the
 * model name (const char *). */
void mmd_log_plugin(void *host_data, int level, const char *message);

/* Share the once-only table of mmd_log_plugin() with processes forked
 * from now on (a study's cases, a sweep's workers).  Thread-safe; the
 * first call does it. */
void mmd_log_share(void);

/* Write a message into a caller's buffer err[errlen], the host's way of
 * handing an error up ("-1 with a message"); nothing when err is NULL or
 * errlen 0. */
#define MMD_LOG_MODEL_LAST_MAX 320

/* The last message a model logged (mmd_log_plugin) on this thread since
 * mmd_log_model_clear() at a level the verbosity does not print (info,
 * debug), or "": the sweep keeps it with the point that failed and says
 * it once in its report.  Errors and warnings are printed as they come. */
const char *mmd_log_model_last(void);
void mmd_log_model_clear(void);

void mmd_errf(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
