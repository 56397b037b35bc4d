/*
 * study_table.c -- a study's outputs from its plan and its cases' folders:
 * study.csv, study.json, sensitivity.csv, then the plots (see study.h).  Every way of
 * running a study (threads, shards, MPI) ends here, so their tables are
 * the same by construction.
 */
#include "study/study.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/atomic.h"
#include "base/json.h"
#include "base/log.h"
#include "base/mem.h"

/* The unit each headline metric is in (its name says it). */
static const char *const metric_unit[MMD_SM_COUNT] = {
    "deg/g", "deg/g", "1/g", "1/deg", "g", "g", ""};

static const char *value_of(const struct mmd_study_case *c, const char *key)
{
    const char *v = mmd_study_case_value(c, key);
    return v ? v : "";
}

/* A CSV field: quoted if it holds a comma or a quote. */
static void csv_field(FILE *fp, const char *v)
{
    if (!strpbrk(v, ",\"\n")) {
        fputs(v, fp);
        return;
    }
    fputc('"', fp);
    for (; *v; v++) {
        if (*v == '"')
            fputc('"', fp);
        fputc(*v, fp);
    }
    fputc('"', fp);
}

static double converged_fraction(const struct mmd_study_result *r)
{
    return r->points > 0 ? r->converged / r->points : (double)NAN;
}

/* study.csv's header: the time last, so that comparing runs can drop it
 * (`cut -d, -f-N`). */
static void csv_header(struct mmd_atomic_file *af, const struct mmd_study *s)
{
    fputs("id", af->fp);
    for (size_t k = 0; k < s->n_keys; k++) {
        fputc(',', af->fp);
        csv_field(af->fp, s->keys[k].header);
    }
    for (int m = 0; m < MMD_SM_COUNT; m++)
        mmd_atomic_printf(af, ",%s", mmd_study_metric_names[m]);
    mmd_atomic_printf(af, ",%s,%s", mmd_study_side_max_ay_names[1],
                      mmd_study_side_max_ay_names[0]);
    fputs(",limit_balance,converged_fraction,status,time_s\n", af->fp);
}

/* study.csv's row of case i (a product case). */
static void csv_row(struct mmd_atomic_file *af, const struct mmd_study *s,
                    const struct mmd_study_result *r, size_t i)
{
    const struct mmd_study_case *c = &s->cases[i];

    fputs(c->id, af->fp);
    for (size_t k = 0; k < s->n_keys; k++) {
        fputc(',', af->fp);
        csv_field(af->fp, value_of(c, s->keys[k].key));
    }
    for (int m = 0; m < MMD_SM_COUNT; m++)
        mmd_atomic_printf(af, ",%.10g", r->metric[m]);
    mmd_atomic_printf(af, ",%.10g,%.10g", r->max_ay_side[1],
                      r->max_ay_side[0]);
    mmd_atomic_printf(af, ",%s,%.10g,%s,%.3f\n", r->limit_balance,
                      converged_fraction(r), r->status, r->time_s);
}

struct sens_value {
    double f0, fm, fp, deriv, elast;
};

/* Sensitivity key k's metric m: its values at the base, minus and plus
 * cases, and the derivative and elasticity (study_series.c). */
static void sens_compute(const struct mmd_study *s,
                         const struct mmd_study_result *r, size_t k, int m,
                         struct sens_value *v)
{
    const struct mmd_study_sens *z = &s->sens[k];

    v->f0 = r[z->i_base].metric[m];
    v->fm = r[z->i_minus].metric[m];
    v->fp = r[z->i_plus].metric[m];
    mmd_study_sensitivity(s, r, k, m, &v->deriv, &v->elast);
}

static int write_sensitivity(const struct mmd_study *s,
                             const struct mmd_study_result *r,
                             const char *path, char *err, size_t errlen)
{
    struct mmd_atomic_file af;

    if (mmd_atomic_open(&af, path, err, errlen) < 0)
        return -1;
    fputs("key,key_unit,base_value,relative_step,metric,metric_unit,"
          "metric_base,metric_minus,metric_plus,derivative,derivative_unit,"
          "elasticity\n", af.fp);
    for (size_t k = 0; k < s->n_sens; k++)
        for (int m = 0; m < MMD_SM_COUNT; m++) {
            struct sens_value v;
            const char *ku = s->sens[k].unit[0] ? s->sens[k].unit
                             : strcmp(s->sens[k].name, "speed_kph") == 0 ? "km/h"
                                                                        : "1";
            char du[160];
            sens_compute(s, r, k, m, &v);
            snprintf(du, sizeof du, "(%s)/(%s)",
                     metric_unit[m][0] ? metric_unit[m] : "1", ku);
            csv_field(af.fp, s->sens[k].name);
            fputc(',', af.fp);
            csv_field(af.fp, ku);
            mmd_atomic_printf(&af, ",%.10g,%.6g,%s,%s,%.10g,%.10g,%.10g,%.10g,",
                    s->sens[k].base, s->sens[k].rel_step,
                    mmd_study_metric_names[m],
                    metric_unit[m][0] ? metric_unit[m] : "1", v.f0, v.fm, v.fp,
                    v.deriv);
            csv_field(af.fp, du);
            mmd_atomic_printf(&af, ",%.10g\n", v.elast);
        }
    return mmd_atomic_commit(&af, err, errlen);
}

/* Case i's element of study.json, r its result, msg its first error. */
static cJSON *case_json(const struct mmd_study *s,
                        const struct mmd_study_result *r, size_t i,
                        const char *msg)
{
    cJSON *o = cJSON_CreateObject(), *v;
    char folder[64];

    snprintf(folder, sizeof folder, "cases/%s", s->cases[i].id);
    cJSON_AddStringToObject(o, "id", s->cases[i].id);
    cJSON_AddStringToObject(o, "folder", folder);
    v = cJSON_AddObjectToObject(o, "settings");
    for (size_t k = 0; v && k < s->cases[i].n; k++) {
        const char *key, *val;
        mmd_study_case_own(&s->cases[i], k, &key, &val);
        cJSON_AddStringToObject(v, key, val);
    }
    v = cJSON_AddObjectToObject(o, "metrics");
    for (int m = 0; v && m < MMD_SM_COUNT; m++)
        cJSON_AddNumberToObject(v, mmd_study_metric_names[m], r->metric[m]);
    for (int k = 0; v && k < 2; k++)
        cJSON_AddNumberToObject(v, mmd_study_side_max_ay_names[k],
                                r->max_ay_side[k]);
    cJSON_AddStringToObject(o, "limit_balance", r->limit_balance);
    cJSON_AddNumberToObject(o, "ackermann_deg_per_g", r->ackermann_deg_per_g);
    cJSON_AddNumberToObject(o, "converged_fraction", converged_fraction(r));
    cJSON_AddStringToObject(o, "status", r->status);
    if (msg[0])
        cJSON_AddStringToObject(o, "message", msg);
    cJSON_AddNumberToObject(o, "time_s", r->time_s);
    return o;
}

/* Case i's element of study.json with its message read again from its
 * case.json (for the few cases the sensitivities name). */
static cJSON *case_json_again(const struct mmd_study *s, const char *dir,
                              const struct mmd_study_result *r, size_t i)
{
    struct mmd_study_result again;
    char msg[MMD_STUDY_MESSAGE_MAX];

    if (!mmd_study_read_case_message(dir, s->cases[i].id, &again, msg,
                                     sizeof msg))
        msg[0] = '\0';
    return case_json(s, r, i, msg);
}

/* study.json but its cases: name, scenario, columns (the head, its closing
 * brace left off), then, after the cases, the sensitivities and the
 * characteristic speed (the tail, each member's text after a comma). */
static char *json_head(const struct mmd_study *s)
{
    cJSON *root = cJSON_CreateObject(), *a, *o;
    char *text;

    if (!root)
        return NULL;
    cJSON_AddStringToObject(root, "name", s->name);
    cJSON_AddStringToObject(root, "scenario", s->scenario);
    a = cJSON_AddArrayToObject(root, "columns");
    for (size_t k = 0; a && k < s->n_keys; k++) {
        o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "name", s->keys[k].name);
        cJSON_AddStringToObject(o, "key", s->keys[k].key);
        cJSON_AddStringToObject(o, "header", s->keys[k].header);
        cJSON_AddNumberToObject(o, "values", (double)s->keys[k].n);
        cJSON_AddItemToArray(a, o);
    }
    if ((text = mmd_json_print(root)))
        text[strlen(text) - 1] = '\0';
    return text;
}

static char *json_tail(const struct mmd_study *s, const char *dir,
                       const struct mmd_study_result *r)
{
    cJSON *root = cJSON_CreateObject(), *a, *o;
    int speed = -1;
    char *text;

    if (!root)
        return NULL;
    for (size_t k = 0; k < s->n_keys; k++)
        if (strcmp(s->keys[k].name, "speed_kph") == 0)
            speed = (int)k;
    a = cJSON_AddArrayToObject(root, "sensitivity");
    for (size_t k = 0; a && k < s->n_sens; k++) {
        const struct mmd_study_sens *z = &s->sens[k];
        cJSON *mo, *e;
        o = cJSON_CreateObject();
        cJSON_AddItemToArray(a, o);
        cJSON_AddStringToObject(o, "key", z->name);
        cJSON_AddNumberToObject(o, "base_value", z->base);
        cJSON_AddNumberToObject(o, "relative_step", z->rel_step);
        cJSON_AddItemToObject(o, "base_case",
                              case_json_again(s, dir, &r[z->i_base], z->i_base));
        cJSON_AddItemToObject(o, "minus_case",
                              case_json_again(s, dir, &r[z->i_minus], z->i_minus));
        cJSON_AddItemToObject(o, "plus_case",
                              case_json_again(s, dir, &r[z->i_plus], z->i_plus));
        mo = cJSON_AddObjectToObject(o, "metrics");
        for (int m = 0; mo && m < MMD_SM_COUNT; m++) {
            struct sens_value v;
            sens_compute(s, r, k, m, &v);
            e = cJSON_AddObjectToObject(mo, mmd_study_metric_names[m]);
            cJSON_AddNumberToObject(e, "derivative", v.deriv);
            cJSON_AddNumberToObject(e, "elasticity", v.elast);
        }
    }
    if (speed >= 0) {
        int ky = mmd_study_series_key(s, (size_t)speed);
        size_t ny = ky >= 0 ? s->keys[ky].n : 1;
        size_t *idx = mmd_xmalloc(s->n_cases * sizeof *idx);
        double *v = mmd_xmalloc(3 * s->n_cases * sizeof *v);
        a = cJSON_AddArrayToObject(root, "characteristic_speed");
        for (size_t y = 0; idx && v && a && y < ny; y++) {
            size_t n = mmd_study_series(s, (size_t)speed, ky, y, idx);
            double *k = v + s->n_cases, *ack = k + s->n_cases, vc;
            int kind;
            for (size_t j = 0; j < n; j++) {
                v[j] = mmd_study_case_number(&s->cases[idx[j]],
                                             "scenario.speed_kph");
                k[j] = r[idx[j]].metric[MMD_SM_UNDERSTEER_GRADIENT];
                ack[j] = r[idx[j]].ackermann_deg_per_g;
            }
            kind = mmd_study_char_speed(n, v, k, ack, &vc);
            o = cJSON_CreateObject();
            cJSON_AddItemToArray(a, o);
            if (ky >= 0)
                cJSON_AddStringToObject(o, s->keys[ky].name,
                                        s->keys[ky].values[y]);
            cJSON_AddStringToObject(o, "kind", kind > 0 ? "characteristic"
                                               : kind < 0 ? "critical"
                                                          : "outside the range");
            cJSON_AddNumberToObject(o, "speed_kph", vc);
        }
        if (!idx || !v)
            mmd_nomem_log("out of memory");
        free(idx);
        free(v);
    }
    if ((text = mmd_json_print(root))) /* its members, without the braces */
        text[strlen(text) - 1] = '\0';
    return text;
}

/* The results of every case (r[i] for case i, read from its case.json),
 * study.csv and study.json written as they are read, a case at a time:
 * neither table is ever whole in memory, nor any case's message. */
static int write_tables(const struct mmd_study *s, const char *dir,
                        struct mmd_study_result *r, size_t *missing,
                        size_t *failed, char *err, size_t errlen)
{
    struct mmd_atomic_file csv, json;
    char path[4200], msg[MMD_STUDY_MESSAGE_MAX], *text;
    int first = 1;

    snprintf(path, sizeof path, "%s/study.csv", dir);
    if (mmd_atomic_open(&csv, path, err, errlen) < 0)
        return -1;
    snprintf(path, sizeof path, "%s/study.json", dir);
    if (mmd_atomic_open(&json, path, err, errlen) < 0) {
        mmd_atomic_abort(&csv);
        return -1;
    }
    if (!(text = json_head(s)))
        goto oom;
    mmd_atomic_printf(&json, "%s,\"cases\":[", text);
    cJSON_free(text);
    csv_header(&csv, s);
    for (size_t i = 0; i < s->n_cases; i++) {
        if (!mmd_study_read_case_message(dir, s->cases[i].id, &r[i], msg,
                                         sizeof msg)) {
            snprintf(r[i].status, sizeof r[i].status, "missing");
            if (*missing < 20)
                mmd_log(MMD_LOG_WARNING, "case %s is missing (no %s/cases/%s/"
                        "case.json)", s->cases[i].id, dir, s->cases[i].id);
            (*missing)++;
        } else if (strcmp(r[i].status, "ok") != 0) {
            (*failed)++;
        }
        if (!s->cases[i].in_table)
            continue;
        csv_row(&csv, s, &r[i], i);
        if (!(text = mmd_json_print(case_json(s, &r[i], i, msg))))
            goto oom;
        mmd_atomic_printf(&json, "%s\n%s", first ? "" : ",", text);
        cJSON_free(text);
        first = 0;
    }
    if (*missing > 20)
        mmd_log(MMD_LOG_WARNING, "... %zu cases missing in all", *missing);
    if (!(text = json_tail(s, dir, r)))
        goto oom;
    mmd_atomic_printf(&json, "\n],%s}\n", text + 1);
    cJSON_free(text);
    if (mmd_atomic_commit(&csv, err, errlen) < 0) {
        mmd_atomic_abort(&json);
        return -1;
    }
    return mmd_atomic_commit(&json, err, errlen);
oom:
    mmd_atomic_abort(&csv);
    mmd_atomic_abort(&json);
    mmd_nomem_printf(err, errlen, "out of memory writing %s/study.json", dir);
    return -1;
}

int mmd_study_finish(const struct mmd_study *s, const char *dir, int plots,
                     size_t *missing, size_t *failed, char *err,
                     size_t errlen)
{
    struct mmd_study_result *r = mmd_xcalloc(s->n_cases ? s->n_cases : 1, sizeof *r);
    char path[4200];
    int rc = 0;

    *missing = *failed = 0;
    if (!r) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    if (write_tables(s, dir, r, missing, failed, err, errlen) < 0)
        rc = -1;
    snprintf(path, sizeof path, "%s/sensitivity.csv", dir);
    if (rc == 0 && s->n_sens > 0 &&
        write_sensitivity(s, r, path, err, errlen) < 0)
        rc = -1;
    if (rc == 0 && plots && mmd_study_plot(s, r, dir, err, errlen) < 0)
        rc = -1;
    free(r);
    return rc;
}
