/*
 * metrics_json.h -- an analysis (analysis.h) as DIR/metrics.json, and
 * back.  metrics.json is written once, by the run that had the model
 * (mmd diagram, a study's case); the tools without a model (mmd plot,
 * mmd compare, a study's pictures) read its values back rather than
 * fitting the grid again, so every command shows the same numbers.
 */
#ifndef MMD_METRICS_JSON_H
#define MMD_METRICS_JSON_H

#include <stddef.h>

#include <cjson/cJSON.h>

#include "analysis/analysis.h"
#include "core/diagram.h"

/* Write the metrics, trim line and boundaries to path (metrics.json)
 * atomically.  Returns 0, or -1 with a message.  Angles in deg; NaN as
 * null.  Keys: vehicle, model, method, speed_m_s, speed_kph, points,
 * converged, ackermann_deg_per_g, slope_fit{method, beta_half_width_deg,
 * delta_half_width_deg}; the headline struct mmd_metrics at top level
 * (steer_gradient_deg_per_g, understeer_gradient_deg_per_g,
 * stability_index_per_g, control_per_deg, max_ay_trim_g, max_ay_g,
 * cn_at_max_ay, limit_balance "understeer"/"oversteer", slope_fit_points);
 * "positive" and "negative": the same keys for that side plus trim_line,
 * columns ay_g, delta_deg, beta_deg and the four local metrics along the
 * curve outward from its start; trim_other_roots[{delta_deg, beta_deg,
 * ay_g}]; front_saturation[{beta_deg, positive, negative}] and
 * rear_saturation[{delta_deg, positive, negative}], each side
 * {reached: false} or {reached: true, delta_deg or beta_deg, ay_g, cn,
 * force_N}.  With the dedicated solves (dedicated.h) each side also holds
 * trim_solves and max_ay_solve.  "source" is "model" when the dedicated solves ran (their
 * methods, and how each value was found, under "methods"), "grid" when
 * the values are the grid's alone (methods then says "grid" for each). */
int mmd_analysis_write_json(const struct mmd_diagram *d,
                            const struct mmd_analysis *a, const char *path,
                            char *err, size_t errlen);

/* The diagram in folder dir (mmd.csv, run.json) and its analysis: the
 * grid's (its trim contour, which pictures draw), with the headline and
 * side metrics and the saturation boundaries replaced by the values of
 * dir/metrics.json when there is one (all read through one handle on the
 * folder).  *json gets metrics.json's document (NULL when there is none;
 * the caller deletes it) and may be NULL.  a->from_model says whether the
 * values are the model's.  Returns MMD_EXIT_OK; MMD_EXIT_CONFIG with a
 * message when the folder, a table or metrics.json cannot be read or
 * metrics.json belongs to another diagram; MMD_EXIT_MODEL when the
 * diagram has no converged point. */
int mmd_analysis_read(const char *dir, struct mmd_diagram *d,
                      struct mmd_analysis *a, cJSON **json, char *err,
                      size_t errlen);

/* The grid's own values (the analysis g of mmd_analyze(), without
 * dedicated solves) as root's "grid_fit" (replacing any), for mmd plot
 * --refit: they never replace the model's. */
void mmd_analysis_put_grid_fit(cJSON *root, const struct mmd_analysis *g);

#endif
