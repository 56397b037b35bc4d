/*
 * reserved.c -- the names the host keeps for itself (see reserved.h).
 */
#include "core/reserved.h"

#include <math.h>
#include <stdio.h>
#include <string.h>


const char *const mmd_std_output_names[MMD_NUM_STD_OUTPUTS] = {
    "vx", "vy", "r", "ax", "ay", "mz_tire", "fy_front", "fy_rear", "roll"};
const char *const mmd_std_output_units[MMD_NUM_STD_OUTPUTS] = {
    "m/s", "m/s", "rad/s", "m/s2", "m/s2", "N.m", "N", "N", "rad"};

const char *const mmd_host_sections[] = {"scenario", "grid", "controller",
                                         "maneuver", "driver", "course",
                                         NULL};

const char *const mmd_csv_lead_columns[] = {
    "delta_deg", "handwheel_deg", "beta_deg", "ay_g", "cn", "converged",
    NULL};
const char *const mmd_csv_host_columns[] = {
    "mz_ext_N_m", "drive_torque_N_m", "sim_time_s", "rhs_evals", "status",
    NULL};

const char *mmd_column_unit(const char *unit, double *factor)
{
    double f = 1.0;

    if (strcmp(unit, "rad") == 0) {
        unit = "deg";
        f = MMD_DEG_PER_RAD;
    } else if (strcmp(unit, "rad/s") == 0) {
        unit = "deg/s";
        f = MMD_DEG_PER_RAD;
    }
    if (factor)
        *factor = f;
    return unit;
}

double mmd_column_name(const char *name, const char *unit, char *buf,
                       size_t len)
{
    char u[32];
    double f;
    size_t k = 0;

    unit = mmd_column_unit(unit, &f);
    for (const char *p = unit; *p && k + 1 < sizeof u; p++)
        u[k++] = (*p == '/' || *p == '.' || *p == ' ') ? '_' : *p;
    u[k] = '\0';
    if (u[0])
        snprintf(buf, len, "%s_%s", name, u);
    else
        snprintf(buf, len, "%s", name);
    return f;
}

/* The stems of the host's columns: the name before the unit suffix. */
static const struct {
    const char *stem, *column;
} host_stems[] = {
    {"delta", "delta_deg"}, {"handwheel", "handwheel_deg"},
    {"beta", "beta_deg"}, {"ay", "ay_g"}, {"cn", "cn"},
    {"converged", "converged"}, {"mz_ext", "mz_ext_N_m"},
    {"drive_torque", "drive_torque_N_m"}, {"sim_time", "sim_time_s"},
    {"rhs_evals", "rhs_evals"}, {"status", "status"}};

/* The host column that `name` (with CSV column `column`) collides with, or
 * is the stem of ("beta" of "beta_deg"), or NULL. */
static const char *host_column(const char *name, const char *column)
{
    const char *const *lists[] = {mmd_csv_lead_columns, mmd_csv_host_columns};

    for (int l = 0; l < 2; l++)
        for (const char *const *c = lists[l]; *c; c++)
            if (strcmp(column, *c) == 0)
                return *c;
    for (size_t k = 0; k < sizeof host_stems / sizeof *host_stems; k++)
        if (strcmp(name, host_stems[k].stem) == 0)
            return host_stems[k].column;
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++) {
        char c[96];
        mmd_column_name(mmd_std_output_names[k], mmd_std_output_units[k], c,
                        sizeof c);
        if (strcmp(column, c) == 0)
            return mmd_std_output_names[k];
    }
    return NULL;
}

int mmd_check_output_names(const struct mmd_model *m, char *err,
                           size_t errlen)
{
    char col[96], other[96];

    for (uint32_t i = 0; i < m->n_extra_outputs; i++) {
        const struct mmd_var *v = &m->extra_outputs[i];
        const char *host;

        for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
            if (strcmp(v->name, mmd_std_output_names[k]) == 0) {
                snprintf(err, errlen,
                         "extra_outputs[%u].name '%s' clashes with the "
                         "standard output of that name: rename it",
                         (unsigned)i, v->name);
                return -1;
            }
        mmd_column_name(v->name, v->unit, col, sizeof col);
        if ((host = host_column(v->name, col))) {
            snprintf(err, errlen,
                     "extra_outputs[%u].name '%s' is reserved: the host "
                     "writes '%s' into mmd.csv itself (this output's column "
                     "would be '%s'); rename it (e.g. 'model_%s')",
                     (unsigned)i, v->name, host, col, v->name);
            return -1;
        }
        for (uint32_t j = 0; j < i; j++) {
            mmd_column_name(m->extra_outputs[j].name,
                            m->extra_outputs[j].unit, other, sizeof other);
            if (strcmp(col, other) == 0) {
                snprintf(err, errlen,
                         "extra_outputs[%u] '%s' and extra_outputs[%u] '%s' "
                         "both become mmd.csv column '%s': rename one",
                         (unsigned)j, m->extra_outputs[j].name, (unsigned)i,
                         v->name, col);
                return -1;
            }
        }
    }
    return 0;
}

int mmd_check_param_names(const struct mmd_model *m, char *err,
                          size_t errlen)
{
    for (uint32_t i = 0; i < m->n_params; i++) {
        const char *name = m->params[i].name;

        if (mmd_is_host_key(name, mmd_host_sections)) {
            snprintf(err, errlen,
                     "params[%u].name '%s' is in the host's [%.*s] section: "
                     "scenario files give that section to the host, so the "
                     "model could never be given a value; use a section of "
                     "its own (e.g. 'model.%s')",
                     (unsigned)i, name, (int)strcspn(name, "."), name,
                     name + strcspn(name, ".") + 1);
            return -1;
        }
    }
    return 0;
}

int mmd_is_host_key(const char *key, const char *const *host_sections)
{
    for (size_t i = 0; host_sections && host_sections[i]; i++) {
        size_t n = strlen(host_sections[i]);
        if (strncmp(key, host_sections[i], n) == 0 && key[n] == '.')
            return 1;
    }
    return 0;
}
