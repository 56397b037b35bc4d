/*
 * style.h -- the one visual language of every picture and report: colours,
 * line styles, marker shapes, page size and the words on axes and legends.
 *
 * Colours are Okabe-Ito (colour-blind safe); each family also differs in
 * line style or marker shape, so a grey-scale print stays readable.  A
 * picture or report takes its colours and words from here and nowhere else.
 */
#ifndef MMD_STYLE_H
#define MMD_STYLE_H

#include <stddef.h>

/* What a mark on a picture stands for. */
enum mmd_style_role {
    MMD_STYLE_INK,        /* axes, tick labels, titles */
    MMD_STYLE_NOTE,       /* subtitles and notes */
    MMD_STYLE_WARN,       /* failed points, warnings */
    MMD_STYLE_GRID,       /* grid lines */
    MMD_STYLE_AXIS,       /* the AY = 0 and CN = 0 axes */
    MMD_STYLE_DELTA,      /* delta-lines (road-wheel steer), solid, heavier */
    MMD_STYLE_BETA,       /* beta-lines (sideslip), solid, thinner */
    MMD_STYLE_TRIM,       /* the trim line (CN = 0), solid, heavy */
    MMD_STYLE_FRONT,      /* front saturation: triangles, long dashes */
    MMD_STYLE_REAR,       /* rear saturation: squares, long-short dashes */
    MMD_STYLE_MAXAY,      /* the maximum-AY point: ring */
    MMD_STYLE_PATH,       /* a maneuver's trajectory or the vehicle's track */
    MMD_STYLE_CONE,       /* ISO 3888 cones */
    MMD_STYLE_N_ROLES
};

struct mmd_style_rgb {
    unsigned char r, g, b;
};

/* The colour of a role. */
struct mmd_style_rgb mmd_style_colour(enum mmd_style_role role);

/* The k-th colour of a series (compare, study curves), k >= 0; it cycles
 * after MMD_STYLE_N_SERIES. */
#define MMD_STYLE_N_SERIES 8
struct mmd_style_rgb mmd_style_series(size_t k);

/* c lightened a fraction f (0..1) of the way to white. */
struct mmd_style_rgb mmd_style_light(struct mmd_style_rgb c, double f);

/* Every picture's size: pixels (PNG), points (SVG, PDF). */
#define MMD_STYLE_PAGE_W 1200
#define MMD_STYLE_PAGE_H 900

/* The words.  One spelling each: "maneuver", as ISO 3888 writes it. */
#define MMD_WORD_AY "AY [g]"
#define MMD_WORD_AX "AX [g]"
#define MMD_WORD_CN "CN = N/(W·l)"
#define MMD_WORD_DELTA_LINES "δ-lines (road-wheel steer)"
#define MMD_WORD_BETA_LINES "β-lines (sideslip)"
#define MMD_WORD_TRIM "trim (CN = 0)"
#define MMD_WORD_FRONT "front saturation"
#define MMD_WORD_REAR "rear saturation"
#define MMD_WORD_MAXAY "max AY"
#define MMD_WORD_MANEUVER "maneuver"
#define MMD_WORD_TIME "t [s]"
#define MMD_WORD_X "x [m]"
#define MMD_WORD_Y "y [m]"

/* CSS custom properties (--mmd-ink, --mmd-delta, ..., --mmd-series-0 ...)
 * for an HTML report, NUL-terminated in buf.  Returns the length, or the
 * length it would need (as snprintf). */
size_t mmd_style_css(char *buf, size_t n);

#endif
