/*
 * sundials_compat.c -- SUNDIALS 6 and 7 behind one interface (see
 * sundials_compat.h).
 */
#include "solve/sundials_compat.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <kinsol/kinsol.h>
#include <cvode/cvode_ls.h>
#include <kinsol/kinsol_ls.h>
#include <sundials/sundials_config.h>

#include "base/log.h"

int mmd_sun_context(SUNContext *ctx, char *err, size_t errlen)
{
#if SUNDIALS_VERSION_MAJOR >= 7
    int flag = SUNContext_Create(SUN_COMM_NULL, ctx);
#else
    int flag = SUNContext_Create(NULL, ctx);
#endif

    if (flag != 0) {
        *ctx = NULL;
        snprintf(err, errlen, "SUNContext_Create: flag %d", flag);
        return -1;
    }
    return 0;
}

static void name_error(char *err, size_t errlen, const char *call, int flag,
                       char *name)
{
    /* SUNDIALS 6 names some flags "NONE" (KIN_SYSFUNC_FAIL, -13). */
    if (name && strcmp(name, "NONE") != 0)
        snprintf(err, errlen, "%s: %s", call, name);
    else
        snprintf(err, errlen, "%s: flag %d", call, flag);
    free(name);
}

void mmd_cvode_error(char *err, size_t errlen, const char *call, int flag)
{
    name_error(err, errlen, call, flag, CVodeGetReturnFlagName(flag));
}

void mmd_cvode_ls_error(char *err, size_t errlen, const char *call, int flag)
{
    name_error(err, errlen, call, flag, CVodeGetLinReturnFlagName(flag));
}

void mmd_kinsol_ls_error(char *err, size_t errlen, const char *call,
                         int flag)
{
    name_error(err, errlen, call, flag, KINGetLinReturnFlagName(flag));
}

void mmd_kinsol_error(char *err, size_t errlen, const char *call, int flag)
{
    name_error(err, errlen, call, flag, KINGetReturnFlagName(flag));
}

static void say(const struct mmd_sun_source *src, const char *function,
                const char *msg, int code)
{
    mmd_log(MMD_LOG_DEBUG, "%s (%s): %s: %s (%d)", src->solver,
            src->who ? src->who : "?", function ? function : "?",
            msg ? msg : "", code);
}

#if SUNDIALS_VERSION_MAJOR >= 7

static void forward(int line, const char *function, const char *file,
                    const char *msg, SUNErrCode code, void *data,
                    SUNContext ctx)
{
    (void)line; (void)file; (void)ctx;
    say(data, function, msg, (int)code);
}

/* The context serves this one solver object: its handler is ours alone,
 * in place of SUNDIALS' default that prints to stderr. */
static int push(SUNContext ctx, struct mmd_sun_source *src, char *err,
                size_t errlen)
{
    int flag = SUNContext_ClearErrHandlers(ctx);

    if (flag == 0)
        flag = SUNContext_PushErrHandler(ctx, forward, src);
    if (flag != 0) {
        snprintf(err, errlen, "SUNContext_PushErrHandler: flag %d", flag);
        return -1;
    }
    return 0;
}

int mmd_sun_cvode_messages(void *cvode_mem, SUNContext ctx,
                           struct mmd_sun_source *src, const char *who,
                           char *err, size_t errlen)
{
    (void)cvode_mem;
    src->solver = "CVODE";
    src->who = who;
    return push(ctx, src, err, errlen);
}

int mmd_sun_kinsol_messages(void *kinsol_mem, SUNContext ctx,
                            struct mmd_sun_source *src, const char *who,
                            char *err, size_t errlen)
{
    (void)kinsol_mem;
    src->solver = "KINSOL";
    src->who = who;
    return push(ctx, src, err, errlen);
}

#else /* SUNDIALS 6 */

static void forward(int code, const char *module, const char *function,
                    char *msg, void *data)
{
    (void)module;
    say(data, function, msg, code);
}

int mmd_sun_cvode_messages(void *cvode_mem, SUNContext ctx,
                           struct mmd_sun_source *src, const char *who,
                           char *err, size_t errlen)
{
    int flag;

    (void)ctx;
    src->solver = "CVODE";
    src->who = who;
    flag = CVodeSetErrHandlerFn(cvode_mem, forward, src);
    if (flag != CV_SUCCESS) {
        mmd_cvode_error(err, errlen, "CVodeSetErrHandlerFn", flag);
        return -1;
    }
    return 0;
}

int mmd_sun_kinsol_messages(void *kinsol_mem, SUNContext ctx,
                            struct mmd_sun_source *src, const char *who,
                            char *err, size_t errlen)
{
    int flag;

    (void)ctx;
    src->solver = "KINSOL";
    src->who = who;
    flag = KINSetErrHandlerFn(kinsol_mem, forward, src);
    if (flag != KIN_SUCCESS) {
        mmd_kinsol_error(err, errlen, "KINSetErrHandlerFn", flag);
        return -1;
    }
    return 0;
}

#endif
