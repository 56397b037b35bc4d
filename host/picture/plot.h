/*
 * plot.h -- pictures of MMDs (PLplot, cairo driver, through canvas.h): one diagram with its
 * trim line and saturation boundaries, and several diagrams compared.
 *
 * Each picture is written as STEM.svg and STEM.png, each atomically (drawn
 * to a temporary name, then renamed).  PLplot keeps global state, so these
 * functions are not thread-safe: call them from one thread at a time.
 */
#ifndef MMD_PLOT_H
#define MMD_PLOT_H

#include <stddef.h>

#include "analysis/analysis.h"
#include "core/diagram.h"

/* Load PLplot's cairo driver and the fonts now (the first use costs most,
 * each further thread a little; README: Performance), so that the first
 * picture need not: on a thread of its own while the caller computes,
 * joined before any other call here.  Does nothing if the driver is
 * missing (the picture says so). */
void mmd_plot_warm_up(void);

/* The MMD of d: beta- and delta-lines (labelled), trim line, front and rear
 * saturation boundaries; unconverged points are left out and counted in a
 * note.  Returns 0, or -1 with a message. */
int mmd_plot_diagram(const struct mmd_diagram *d, const struct mmd_analysis *a,
                     const char *stem, char *err, size_t errlen);

/* How an MMD is drawn beyond the defaults. */
struct mmd_plot_opts {
    int handwheel_labels; /* delta-lines labelled by steering-wheel angle */
};

/* mmd_plot_diagram() with o (NULL: the defaults). */
int mmd_plot_diagram_opts(const struct mmd_diagram *d,
                          const struct mmd_analysis *a,
                          const struct mmd_plot_opts *o, const char *stem,
                          char *err, size_t errlen);

/* n >= 1 diagrams on one plot in distinct colours with a legend of
 * labels[] (STEM), and a zoom on the maximum-AY region (ZOOM_STEM).
 * Returns 0, or -1 with a message. */
int mmd_plot_compare(size_t n, const struct mmd_diagram *const *d,
                     const struct mmd_analysis *const *a,
                     const char *const *labels, const char *stem,
                     const char *zoom_stem, char *err, size_t errlen);

#endif
