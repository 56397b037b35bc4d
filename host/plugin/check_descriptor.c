/*
 * check_descriptor.c -- `mmd plugin check`: the loader's checks (check.h):
 * the descriptor's layout and its names against the host's.
 */
#include "plugin/check.h"

void mmd_plugin_check_descriptor(struct check_ctx *c,
                                 struct mmd_check_result *r)
{
    char err[1024];

    if (mmd_model_validate_layout(c->m, err, sizeof err) < 0) {
        say(r, MMD_CHECK_FAIL, "%s", err);
        return;
    }
    c->layout_ok = 1;
    say(r, MMD_CHECK_PASS, "%u states, %u parameters, %u extra outputs; "
        "names, units, nominals, ranges, defaults and functions as "
        "plugin-api.h requires", (unsigned)c->m->n_states,
        (unsigned)c->m->n_params, (unsigned)c->m->n_extra_outputs);
}

void mmd_plugin_check_output_names(struct check_ctx *c,
                                   struct mmd_check_result *r)
{
    char err[1024];

    if (mmd_check_output_names(c->m, err, sizeof err) < 0)
        say(r, MMD_CHECK_FAIL, "%s", err);
    else
        say(r, MMD_CHECK_PASS, "no extra output collides with a column of "
            "mmd.csv");
}

void mmd_plugin_check_param_names(struct check_ctx *c,
                                  struct mmd_check_result *r)
{
    char err[1024];

    if (mmd_check_param_names(c->m, err, sizeof err) < 0)
        say(r, MMD_CHECK_FAIL, "%s", err);
    else
        say(r, MMD_CHECK_PASS, "no parameter in a host section (%s, ...)",
            mmd_host_sections[0]);
}
