/*
 * plot_maneuver.h -- pictures of a maneuver (PLplot, cairo driver), each
 * written as STEM.svg and STEM.png, each atomically (drawn to a temporary
 * name, then renamed):
 *
 *   the maneuver laid on the MMD (after SAE 2005-01-0417 Fig. 11): the
 *   diagram's delta- and beta-lines, trim line and saturation boundaries,
 *   and the trajectory's (AY, CN) with its start, end and the samples of
 *   least margin;
 *   both margins against time (after Fig. 12), with zero marked.
 *
 * PLplot keeps global state: call these from the main thread only.
 */
#ifndef MMD_PLOT_MANEUVER_H
#define MMD_PLOT_MANEUVER_H

#include <stddef.h>

#include "analysis/analysis.h"
#include "core/diagram.h"
#include "maneuver/course.h"
#include "maneuver/maneuver.h"
#include "analysis/ssab.h"

int mmd_plot_maneuver_mmd(const struct mmd_diagram *d,
                          const struct mmd_analysis *a,
                          const struct mmd_trajectory *tr,
                          const struct mmd_ssab_summary *s, const char *title,
                          const char *stem, char *err, size_t errlen);

/* The ISO 3888-1 course seen from above (x-y, m): the cones of every gate
 * (those of a gate the footprint did not pass in the warning colour), the
 * lanes' cone lines, the vehicle's CG track and the track of its sides
 * (half the footprint's width either side, turned with the heading). */
int mmd_plot_course(const struct mmd_trajectory *tr,
                    const struct mmd_course *c, const struct mmd_footprint *fp,
                    const struct mmd_gate_result *gates, const char *title,
                    const char *stem, char *err, size_t errlen);

int mmd_plot_margins(const struct mmd_trajectory *tr,
                     const struct mmd_margins *m,
                     const struct mmd_ssab_summary *s, const char *title,
                     const char *stem, char *err, size_t errlen);

#endif
