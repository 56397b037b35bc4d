/*
 * sundials_compat.h -- the SUNDIALS calls that differ between major
 * versions, in one place: context creation, where CVODE's and KINSOL's own
 * messages go, and the names of their return flags.
 *
 * SUNDIALS 6 (Debian 12) hands messages to a handler set per solver object
 * (CVodeSetErrHandlerFn, KINSetErrHandlerFn); SUNDIALS 7 replaced those by
 * a stack of handlers on the context (SUNContext_PushErrHandler) and gave
 * SUNContext_Create a communicator argument.  Either way the messages reach
 * the host's debug log (mmd -v), prefixed with the solver and the model, in
 * place of SUNDIALS' own printing to stderr.
 */
#ifndef MMD_SUNDIALS_COMPAT_H
#define MMD_SUNDIALS_COMPAT_H

#include <stddef.h>

#include <sundials/sundials_context.h>

/* A context for one solver object (one thread).  Returns 0, or -1 with
 * "SUNContext_Create: flag N" in err (SUNDIALS 6 fails only when out of
 * memory). */
int mmd_sun_context(SUNContext *ctx, char *err, size_t errlen);

/* Where a solver object's messages are said to come from: filled in by
 * the calls below, and owned by the caller for as long as the object (and
 * its context) lives. */
struct mmd_sun_source {
    const char *solver;   /* "CVODE" or "KINSOL"                 */
    const char *who;      /* e.g. the model's name               */
};

/* Forward the messages of a CVODE or KINSOL object made on ctx to the
 * debug log as "CVODE (who): function: message".  Returns 0, or -1 with
 * the failing call and its flag's name in err. */
int mmd_sun_cvode_messages(void *cvode_mem, SUNContext ctx,
                           struct mmd_sun_source *src, const char *who,
                           char *err, size_t errlen);
int mmd_sun_kinsol_messages(void *kinsol_mem, SUNContext ctx,
                            struct mmd_sun_source *src, const char *who,
                            char *err, size_t errlen);

/* "CALL: FLAG_NAME" (e.g. "CVodeInit: CV_MEM_FAIL") into err for a flag a
 * CVODE or KINSOL function returned.  SUNDIALS allocates the name; when
 * that fails the number is shown. */
void mmd_cvode_error(char *err, size_t errlen, const char *call, int flag);
void mmd_kinsol_error(char *err, size_t errlen, const char *call, int flag);
/* The same for the linear-solver interfaces' calls (CVodeSetLinearSolver,
 * KINSetLinearSolver, ...), whose CVLS_/KINLS_ flags have names of their
 * own (CVodeGetLinReturnFlagName, KINGetLinReturnFlagName). */
void mmd_cvode_ls_error(char *err, size_t errlen, const char *call, int flag);
void mmd_kinsol_ls_error(char *err, size_t errlen, const char *call,
                         int flag);

#endif
