/*
 * test_sundials.c -- the host's SUNDIALS calls say what failed: CVODE's own
 * message reaches the debug log with the model's name, and the failing
 * call's return flag is named (sundials_compat.c, integrator.c).
 */
#include <criterion/criterion.h>
#include <criterion/redirect.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "solve/integrator.h"
#include "base/log.h"
#include "solve/sundials_compat.h"

#include <cvode/cvode.h>
#include <kinsol/kinsol.h>

/* A one-state model dx/dt = -x whose derivatives fail fatally once x
 * drops below 0.5 (x(t) = exp(-t): at t = ln 2). */
static const struct mmd_var states[] = {{.name = "x", .unit = "", .nominal = 1.0, .description = "decaying state"}};

static int derivatives(void *inst, double t, const double *x, const double *u,
                       double *xdot)
{
    (void)inst; (void)t; (void)u;
    if (x[0] < 0.5)
        return -1;
    xdot[0] = -x[0];
    return 0;
}

static int outputs(void *inst, double t, const double *x, const double *u,
                   double *y)
{
    (void)inst; (void)t; (void)x; (void)u;
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
        y[k] = 0.0;
    return 0;
}

static const struct mmd_model model = {
    .abi_major = MMD_ABI_VERSION_MAJOR,
    .abi_minor = 0,
    .struct_size = offsetof(struct mmd_model, outputs) + sizeof model.outputs,
    .id = "org.mmd.test.decay",
    .name = "decay",
    .version = "1",
    .description = "",
    .n_states = 1,
    .states = states,
    .derivatives = derivatives,
    .outputs = outputs,
};

static void no_inputs(void *ctx, double t, const double *xh, const double *y,
                      double *u)
{
    (void)ctx; (void)t; (void)xh; (void)y;
    for (int k = 0; k < MMD_NUM_INPUTS; k++)
        u[k] = 0.0;
}

static void no_derivs(void *ctx, double t, const double *xh, const double *y,
                      const double *u, double *xh_dot)
{
    (void)ctx; (void)t; (void)xh; (void)y; (void)u; (void)xh_dot;
}

static void redirect(void)
{
    cr_redirect_stderr();
}

/* Everything written to the redirected stderr. */
static void read_stderr(char *buf, size_t len)
{
    FILE *f = cr_get_redirected_stderr();
    size_t n;

    fflush(stderr);
    n = fread(buf, 1, len - 1, f);
    buf[n] = '\0';
}

Test(sundials, model_failure_reaches_the_debug_log_with_the_flag,
     .init = redirect)
{
    struct mmd_instance mi = {.m = &model, .nx = 1,
                              .ny = MMD_NUM_STD_OUTPUTS};
    struct mmd_law law = {0, NULL, NULL, no_inputs, no_derivs};
    char err[256], text[8192];
    double x0 = 1.0, t = 0.0;
    struct mmd_integrator *in;
    int rc = 0;

    mmd_log_set_verbosity(MMD_LOG_DEBUG);
    in = mmd_integrator_create(&mi, &law, 1e-6, err, sizeof err);
    cr_assert_not_null(in, "%s", err);
    cr_assert_eq(mmd_integrator_reset(in, 0.0, &x0, 0, 0.0), 0);
    for (int k = 0; k < 10000 && rc == 0 && t < 5.0; k++)
        rc = mmd_integrator_step(in, 5.0, &t);
    cr_expect_eq(rc, -1, "the model's fatal error must stop the integration");
    cr_expect_eq(mmd_integrator_failure(in), MMD_POINT_MODEL_ERROR);
    cr_expect_lt(t, log(2.0) + 1e-3, "stopped at t = %g", t);
    mmd_integrator_free(in);
    read_stderr(text, sizeof text);
    /* CVODE's own message, from the handler, with the model's name ... */
    cr_expect(strstr(text, "CVODE (decay): CVode: ") != NULL, "log: %s", text);
    /* ... and the failing call with its flag's name. */
    cr_expect(strstr(text, "decay: CVode: CV_UNREC_RHSFUNC_ERR") != NULL ||
                  strstr(text, "decay: CVode: CV_RHSFUNC_FAIL") != NULL,
              "log: %s", text);
}

Test(sundials, flag_names)
{
    char err[128];

    mmd_cvode_error(err, sizeof err, "CVodeInit", CV_MEM_FAIL);
    cr_expect_str_eq(err, "CVodeInit: CV_MEM_FAIL");
    mmd_kinsol_error(err, sizeof err, "KINInit", KIN_MEM_FAIL);
    cr_expect_str_eq(err, "KINInit: KIN_MEM_FAIL");
    /* A flag SUNDIALS has no name for keeps its number. */
    mmd_kinsol_error(err, sizeof err, "KINSol", -9999);
    cr_expect_str_eq(err, "KINSol: flag -9999");
}
