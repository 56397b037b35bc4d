/*
 * report.h -- report.html: one self-contained page (inline SVG and plain
 * JavaScript, no network) beside a run's outputs, for a browser.
 *
 * The report is made from the folder's own files after the run wrote them
 * (mmd.csv, run.json, metrics.json; compare.csv; trajectory.csv,
 * maneuver.json, ssab.json; study.csv, study.json), so it shows the same
 * numbers as the console, the CSV and the JSON files.  They are embedded
 * as one JSON document in a <script type="application/json"> (a file://
 * page cannot fetch the files beside it), with the words and colours of
 * picture/style.h; the page's script (report.js, compiled in) draws it.
 * The file is written atomically: a temporary beside it, renamed.
 */
#ifndef MMD_REPORT_H
#define MMD_REPORT_H

#include <stddef.h>

/* The name of the file in its folder. */
#define MMD_REPORT_FILE "report.html"

/* A diagram's folder (mmd.csv, run.json, metrics.json): dir is where the
 * files are and where report.html goes (an open output folder's aside
 * folder, outdir.h); shown is the folder as users name it (the title).
 * Returns 0, or -1 with a message. */
int mmd_report_diagram(const char *dir, const char *shown, char *err,
                       size_t errlen);

/* A comparison (compare.csv in dir) of the diagrams in dirs[0..n-1], in
 * compare.csv's order (they are named by its columns). */
int mmd_report_compare(const char *dir, const char *shown,
                       const char *const *dirs, size_t n, char *err,
                       size_t errlen);

/* A maneuver's folder (trajectory.csv, maneuver.json, ssab.json,
 * run.json) with the MMD its margins were read off in mmd_dir (NULL:
 * dir/mmd). */
int mmd_report_maneuver(const char *dir, const char *shown,
                        const char *mmd_dir, char *err, size_t errlen);

/* A study's folder (study.csv, study.json). */
int mmd_report_study(const char *dir, const char *shown, char *err,
                     size_t errlen);

/* `mmd report DIR`: the kind told from the files in dir (study.json,
 * maneuver.json, compare.csv, mmd.csv, in that order), the report
 * written by the one of the above.  A comparison's diagrams are dir's
 * folders named by compare.csv's columns, else the folders compare.md
 * lists.  Returns 0, or -1 with a message. */
int mmd_report_folder(const char *dir, char *err, size_t errlen);

#endif
