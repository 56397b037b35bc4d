/*
 * study.h -- studies at scale (`mmd sweep`): many diagrams of one scenario
 * with some settings varied, each case in its own folder, then one table.
 *
 * A study file (INI, read with inih through settings.c) names a scenario
 * and the values to vary:
 *
 *   [sweep]
 *   name = bigcar-speed             ; default: the file's name
 *   scenario = paper-70kph.ini      ; relative to the study file
 *   vary = speed_kph model          ; the varied keys, outermost first
 *   speed_kph = 40:160:10           ; FROM:TO:STEP, or a list of values
 *   model = bicycle3dof multibody14
 *   zip = a b                       ; these keys move together (same count)
 *   sensitivity = suspension.cg_height tire.rear.mu_scale
 *   sensitivity_step = 0.02         ; relative central-difference step
 *   pictures = no                   ; each case's mmd.svg/png (default no)
 *   min_converged = 0.9
 *   [sensitivity_step]
 *   suspension.cg_height = 0.05     ; per-key step
 *   [grid]                          ; any other section overrides the
 *   beta = -4:4:0.5                 ; scenario, as a scenario overrides
 *                                   ; the vehicle file
 *
 * `speed_kph` and `model` stand for scenario.speed_kph and scenario.model;
 * every other name is a model key (section.key) or a host key.  The cases
 * are the product of the varied keys, a zip group counting as one key.
 * Sensitivities add, at the base point (the scenario with the study's
 * overrides, nothing varied), two cases per key: the value times 1 +- h.
 *
 * Each case has an id: 16 hex digits of a 64-bit FNV-1a hash of the
 * canonical list of every setting that defines it (vehicle file <
 * scenario < study overrides < the case's values, sorted by key, numbers
 * in %.12g), so the id does not depend on the case's position and a
 * changed scenario changes every id.  Its folder is DIR/cases/ID.
 *
 * Files in DIR: study-plan.json (the cases, written by every run, the same
 * for every shard), cases/ID/{mmd.csv,run.json,metrics.json,case.json}
 * (case.json last: a folder without it is half-written), study.csv,
 * study.json, sensitivity.csv, plots/.
 */
#ifndef MMD_STUDY_H
#define MMD_STUDY_H

#include <stddef.h>

#include "core/limits.h" /* MMD_STUDY_MAX_KEYS */
#include "core/settings.h"

/* Largest study-plan.json: up to a million cases, each with its settings. */
#define MMD_STUDY_PLAN_MAX_BYTES (1u << 30)

/* One varied key (a column of study.csv). */
struct mmd_study_key {
    char name[128];     /* as in the study file: speed_kph, suspension.x */
    char key[128];      /* the setting: scenario.speed_kph, ...          */
    char header[192];   /* the column: name with the unit                */
    char unit[64];      /* SI unit ("" if none); km/h for speed_kph      */
    int numeric;        /* every value is a number                       */
    size_t n;           /* values                                        */
    char (*values)[64]; /* canonical strings                             */
    int group;          /* zip group, or -1                              */
};

/* One sensitivity key. */
struct mmd_study_sens {
    char name[128], key[128], header[192], unit[64];
    double base;        /* the value at the base point                   */
    double rel_step;    /* h: the cases are base * (1 -+ h)              */
    size_t i_base, i_minus, i_plus; /* cases                             */
};

struct mmd_study;
struct mmd_study_product;

/* A case holds its own values only (the base under every case is the
 * study's).  A case of the product (one combination of the varied keys'
 * values) holds none: its values are the varied keys' at its index into
 * the product, read through `product`, so a study of N product cases
 * holds N of these (56 bytes each), not N lists of settings.  Any other
 * case (a sensitivity case, or a case of a plan read back that is not a
 * combination of its columns) packs its own values in one allocation:
 * kv[2k] is the k-th key, kv[2k + 1] its value, the strings following the
 * pointers.  Read a case's values with mmd_study_case_own() and
 * mmd_study_case_value(), never through kv. */
struct mmd_study_case {
    char id[17];
    int in_table;            /* a row of study.csv (a product case)      */
    size_t n;                /* its own values                           */
    const char **kv;         /* key, value, ... (NULL: a product case)   */
    const struct mmd_study_product *product; /* a product case's values  */
    size_t index;            /* ... at this index into the product       */
};

/* Case c's k-th own value (k < c->n): its key and value. */
void mmd_study_case_own(const struct mmd_study_case *c, size_t k,
                        const char **key, const char **value);

/* Set case c's own values to those of `own` (what was there is freed).
 * Returns 0, or -1 out of memory (c unchanged). */
int mmd_study_case_set(struct mmd_study_case *c, const struct mmd_settings *own);
void mmd_study_case_free(struct mmd_study_case *c);

/* Case c's value of `key`, or NULL where it does not set it. */
const char *mmd_study_case_value(const struct mmd_study_case *c,
                                 const char *key);

/* Case c's k-th own value as a setting, set where the study file (or, for
 * a plan read back, nowhere: file "") sets it. */
void mmd_study_case_setting(const struct mmd_study *s,
                            const struct mmd_study_case *c, size_t k,
                            struct mmd_setting *out);

struct mmd_study {
    char file[4096];         /* the study file                            */
    char name[256];
    char scenario[4096];     /* resolved path                             */
    char model[4096];        /* the base point's model (name or path)     */
    struct mmd_settings over;/* the study's overrides of the scenario     */
    double min_converged;
    int pictures;
    size_t n_keys;
    struct mmd_study_key keys[MMD_STUDY_MAX_KEYS];
    size_t n_sens;
    struct mmd_study_sens sens[MMD_STUDY_MAX_KEYS];
    size_t n_cases;
    struct mmd_study_case *cases;
    int cases_from_plan;     /* read back from study-plan.json            */
    struct mmd_study_product *product; /* the varied keys' values by index */
    unsigned *by_id;         /* case indices + 1 by id (duplicates)       */
    size_t by_id_cap;        /* slots (a power of two), 0 for none        */
};

/* Read a study file and build its cases.  Returns 0, or -1 with
 * "file:line: reason" (an enum mmd_exit code goes to *code: usually
 * MMD_EXIT_CONFIG; MMD_EXIT_PLUGIN when the scenario's model cannot be
 * loaded for a parameter's unit or default). */
int mmd_study_load(struct mmd_study *s, const char *path, int *code,
                   char *err, size_t errlen);
void mmd_study_free(struct mmd_study *s);

/* The canonical form of a value: a number as %.12g, anything else as
 * written. */
void mmd_study_canonical(const char *value, char *out, size_t len);

/* Case c's value of `key` as a number (mmd_num_parse), NaN where the
 * case does not set it or sets it to something else. */
double mmd_study_case_number(const struct mmd_study_case *c, const char *key);

/* The 16-hex-digit id of a full setting list (see above); keys that only
 * label a run (scenario.name, scenario.description) are left out. */
void mmd_study_id(const struct mmd_settings *full, char id[17]);

/* DIR/study-plan.json and back (collect reads it; every run writes it).
 * Returns 0, or -1 with a message. */
int mmd_study_write_plan(const struct mmd_study *s, const char *dir,
                         char *err, size_t errlen);
int mmd_study_read_plan(struct mmd_study *s, const char *dir, char *err,
                        size_t errlen);

/* ---- one case ------------------------------------------------------- */

enum mmd_study_metric {
    MMD_SM_STEER_GRADIENT, MMD_SM_UNDERSTEER_GRADIENT, MMD_SM_STABILITY,
    MMD_SM_CONTROL, MMD_SM_MAX_AY_TRIM, MMD_SM_MAX_AY, MMD_SM_CN_AT_MAX_AY,
    MMD_SM_COUNT
};
/* metrics.json's names for them (headline values). */
extern const char *const mmd_study_metric_names[MMD_SM_COUNT];
/* The sides' max AY beside them in case.json, study.json and study.csv
 * ([enum mmd_side]: "negative.max_ay_g", "positive.max_ay_g"). */
extern const char *const mmd_study_side_max_ay_names[2];

struct mmd_study_result {
    int found;                 /* the case folder has a case.json        */
    char status[32];           /* ok, few_converged, model_error,
                                  bad_value, plugin_error, io_error,
                                  no_metrics, missing                   */
    int exit_code;             /* of the diagram job                     */
    double points, converged;  /* counts (NaN if unknown)                */
    double metric[MMD_SM_COUNT];
    double max_ay_side[2];     /* metrics.json's positive.max_ay_g and
                                  negative.max_ay_g (g, signed): [0] AY < 0,
                                  [1] AY > 0, as enum mmd_side           */
    double ackermann_deg_per_g;
    char limit_balance[16];    /* understeer, oversteer or ""            */
    double time_s;             /* wall time of the case                  */
    double cpu_s;              /* its CPU time (its process and the
                                  the workers it reaped)                 */
};
/* Its first error message is not here but in its case.json
 * (mmd_study_read_case_message), so that the table of a million cases'
 * results holds numbers and words, 168 bytes a case, not 680. */

/* The longest message a case keeps (its first error). */
#define MMD_STUDY_MESSAGE_MAX 512

/* Run case i into DIR/cases/ID: the diagram job on one thread in a
 * process of its own, the model called there (--isolate off); if the
 * model crashes, exits or hangs, the case again with every model call in
 * worker processes (--isolate process), so a misbehaving model costs its
 * own points as in `mmd diagram`, never the study.  Pictures only if the
 * study asks.  The case's folder ends with case.json, written last.
 * Thread-safe.  Returns the case's exit code (enum mmd_exit); *r holds the
 * outcome.  A case that did not end ok is told (a warning: its id, status
 * and first error). */
int mmd_study_run_case(const struct mmd_study *s, size_t i, const char *dir,
                       struct mmd_study_result *r);

/* DIR/cases/ID/case.json, if complete: returns 1 and fills *r; 0 when
 * there is none (or it is unreadable, of another id, or lacks the id,
 * the status or an exit code in [0, 255]: its schema). */
int mmd_study_read_case(const char *dir, const char *id,
                        struct mmd_study_result *r);
/* The same, and its first error ("" if none) into message (len bytes,
 * at most MMD_STUDY_MESSAGE_MAX are kept). */
int mmd_study_read_case_message(const char *dir, const char *id,
                                struct mmd_study_result *r, char *message,
                                size_t len);

/* Whether --resume keeps case `id`: it has a case.json and did not end
 * in an output error (which a second try may not meet). */
int mmd_study_case_done(const char *dir, const char *id);

/* ---- the study's outputs --------------------------------------------- */

/* From the plan and every case.json in DIR: study.csv, study.json,
 * sensitivity.csv and (plots != 0) the plots in DIR/plots/.  *missing
 * counts cases without a case.json (listed on stderr, rows with status
 * "missing"), *failed cases whose status is not ok.  Returns 0, or -1 with
 * a message (an output not written). */
int mmd_study_finish(const struct mmd_study *s, const char *dir, int plots,
                     size_t *missing, size_t *failed, char *err,
                     size_t errlen);

/* Reading the table along its keys (study_series.c), for the tables and
 * the plots. */

/* d(metric m)/d(sensitivity key k) at the base point by central
 * differences, and the elasticity d ln(metric) / d ln(key) (NaN where
 * the metric is 0 or missing).  Returns 0. */
int mmd_study_sensitivity(const struct mmd_study *s,
                          const struct mmd_study_result *r, size_t k, int m,
                          double *deriv, double *elasticity);

/* The table's cases along varied key kx, in increasing value of kx, with
 * key ky (-1: none) at its value yv and every other key at its first
 * value (keys zipped with kx or ky move with them).  Writes up to
 * s->n_cases indices into idx; returns how many. */
size_t mmd_study_series(const struct mmd_study *s, size_t kx, int ky,
                        size_t yv, size_t *idx);
/* The varied key that makes the lines of a plot against kx: the first
 * other one not zipped with it, or -1. */
int mmd_study_series_key(const struct mmd_study *s, size_t kx);

/* The characteristic (K > 0) or critical (K < 0) speed, km/h, along a
 * speed sweep: where |K(V)| = l g / V^2 (the Ackermann gradient at V),
 * linearly interpolated between the speeds around the crossing.  n points
 * in increasing speed.  Returns 1 (understeer: characteristic), -1
 * (oversteer: critical) with *v_kph set, or 0 if |K| stays on one side of
 * l g / V^2 in the range (then *v_kph is the estimate sqrt(l g / |K|) at
 * the first speed with a finite K, or NaN). */
int mmd_study_char_speed(size_t n, const double *v_kph, const double *k_deg_g,
                         const double *ack_deg_g, double *v_out);

/* Plots (study_plot.c): every metric against every numeric varied key
 * (one line per value of the next varied key), the speed plot with the
 * characteristic or critical speed, and a tornado per metric.  r[i] is
 * the result of case i.  Returns 0, or -1 with a message. */
int mmd_study_plot(const struct mmd_study *s,
                   const struct mmd_study_result *r, const char *dir,
                   char *err, size_t errlen);

/* ---- running many cases ------------------------------------------------ */

struct mmd_study_run_opts {
    int jobs;          /* case workers                                    */
    int resume;        /* keep cases whose folder has a case.json         */
    int shard, shards; /* run case i when i % shards == shard             */
    int progress;      /* a progress line on a terminal                   */
};

/* Run this process's cases (study_local.c).  Returns 0, or -1 if a case
 * could not even be attempted (message in err).  *ran and *kept count. */
int mmd_study_run_local(const struct mmd_study *s, const char *dir,
                        const struct mmd_study_run_opts *o, size_t *ran,
                        size_t *kept, char *err, size_t errlen);

#endif
