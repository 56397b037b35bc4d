/*
 * metrics_json.h -- an analysis (analysis.h) as DIR/metrics.json.
 */
#ifndef MMD_METRICS_JSON_H
#define MMD_METRICS_JSON_H

#include <stddef.h>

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
 * force_N}. */
int mmd_analysis_write_json(const struct mmd_diagram *d,
                            const struct mmd_analysis *a, const char *path,
                            char *err, size_t errlen);

#endif
