/*
 * reserved.h -- the names the host keeps for itself, in one list shared by
 * the loader (which refuses a descriptor that uses one) and `mmd plugin
 * check` (which reports it), so the two can never disagree.
 *
 *   - INI sections the host reads itself (scenario, grid, controller,
 *     maneuver, driver, course): a parameter named "controller.x" could
 *     never be set, since those sections go to the host.
 *   - The columns of mmd.csv the host writes itself (delta_deg, beta_deg,
 *     ay_g, cn, converged, status, ...) and those of the standard outputs:
 *     an extra output whose column (after the unit naming rule of
 *     diagram.h, e.g. "beta" in rad -> "beta_deg") is one of them, or
 *     whose name is one of their stems ("beta", "status"), would give the
 *     table duplicate or confusing columns.
 */
#ifndef MMD_RESERVED_H
#define MMD_RESERVED_H

#include <stddef.h>

#include "plugin-api.h"

/* The host's INI sections, NULL-terminated. */
extern const char *const mmd_host_sections[];

/* The CSV column of an output (diagram.h's naming rule) into buf; returns
 * the factor from the SI unit to the column's unit (180/pi for rad and
 * rad/s, else 1). */
double mmd_column_name(const char *name, const char *unit, char *buf,
                       size_t len);

/* The unit an output of SI unit `unit` has in the CSV files ("deg" for
 * "rad", "deg/s" for "rad/s", else `unit`), and in *factor (may be NULL)
 * the factor from the one to the other. */
const char *mmd_column_unit(const char *unit, double *factor);

/* The host's own columns of mmd.csv before the standard outputs and after
 * them, each a NULL-terminated list. */
extern const char *const mmd_csv_lead_columns[];
extern const char *const mmd_csv_host_columns[];

/* Extra outputs: no standard output's name, no host column or its stem,
 * no column twice.  Returns 0, or -1 with a message naming the output and
 * what to change. */
int mmd_check_output_names(const struct mmd_model *m, char *err,
                           size_t errlen);

/* Parameters: none in a host section.  Returns 0, or -1 with a message. */
int mmd_check_param_names(const struct mmd_model *m, char *err,
                          size_t errlen);

/* True if `key` belongs to one of the host's sections (NULL-terminated list
 * of section names, e.g. {"scenario", "grid", NULL}). */
int mmd_is_host_key(const char *key, const char *const *host_sections);

/* Names of the standard outputs (enum mmd_output order) and their units,
 * for CSV headers and descriptor checks. */
extern const char *const mmd_std_output_names[MMD_NUM_STD_OUTPUTS];
extern const char *const mmd_std_output_units[MMD_NUM_STD_OUTPUTS];

#endif
