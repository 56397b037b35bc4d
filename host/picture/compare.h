/*
 * compare.h -- several computed MMDs compared (the paper's Figs. 9 and 10):
 * OUT/compare.{svg,png} (all diagrams), OUT/compare-zoom.{svg,png} (the
 * maximum-AY region), and their Table 1 metrics side by side with the
 * differences from the first, OUT/compare.md and OUT/compare.csv.
 */
#ifndef MMD_COMPARE_H
#define MMD_COMPARE_H

#include <stddef.h>

/* At most this many diagrams on one picture (each gets a colour of its
 * own). */
#define MMD_COMPARE_MAX 8

/* Compare the diagrams in dirs[0..n-1] (each holds mmd.csv and run.json,
 * and metrics.json, whose values the tables show: metrics_json.h's
 * mmd_analysis_read) into out, whole (written aside and switched in, outdir.h; exit
 * MMD_EXIT_IO when another run holds it); plots = 0 writes the tables only.  Diagrams at different
 * speeds are refused (MMD_EXIT_MISMATCH) unless allow_speed_mismatch: an
 * MMD describes one speed.  Returns an enum mmd_exit code, the message
 * logged; n outside 2..MMD_COMPARE_MAX is MMD_EXIT_USAGE.  finish (may
 * be NULL) writes more files into the new set (its folder `aside`) before
 * it is switched in: it returns MMD_EXIT_OK, or an exit code (its message
 * logged) that leaves out as it was. */
int mmd_compare(const char *const *dirs, size_t n, const char *out,
                int allow_speed_mismatch, int plots,
                int (*finish)(const char *aside, void *ctx), void *ctx);

/* The same into write_dir, an open output folder's aside folder (outdir.h)
 * whose name is `out` (for messages); shown[k] is how dirs[k] is named in
 * the tables.  mmd_compare() is this inside its own mmd_outdir. */
int mmd_compare_into(const char *const *dirs, const char *const *shown,
                     size_t n, const char *out, const char *write_dir,
                     int allow_speed_mismatch, int plots);

#endif
