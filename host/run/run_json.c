/*
 * run_json.c -- DIR/run.json: what ran (mmd's version, when and where,
 * the model and its file's hash, every parameter value, controller, grid,
 * outputs, counts, wall time), for every job.  Numbers are JSON numbers
 * in their shortest exact form (base/json.h); units are those of the
 * CSV files beside it (docs/outputs.md, docs/schema/run.schema.json).
 */
#include "run/run.h"

#include <cjson/cJSON.h>
#include <time.h>
#include <unistd.h>

#include "base/json.h"
#include "base/log.h"
#include "base/num.h"
#include "base/sha256.h"
#include "base/version.h"
#include "core/limits.h"
#include "model/call.h"

static cJSON *range_json(const struct mmd_range *r)
{
    cJSON *o = cJSON_CreateObject();

    mmd_json_num(o, "from", r->from);
    mmd_json_num(o, "to", r->to);
    mmd_json_num(o, "step", r->step);
    mmd_json_num(o, "count", (double)mmd_range_count(r));
    return o;
}

/* A parameter's value: a number for a real parameter (as the model reads
 * it back), else the string. */
static void add_param(cJSON *o, const struct mmd_param *p, const char *value)
{
    double v;

    if (p->kind == MMD_PARAM_REAL && mmd_num_parse(value, &v) == 0)
        mmd_json_num(o, p->name, v);
    else
        cJSON_AddStringToObject(o, p->name, value);
}

/* What this build is, when the run began and on which machine. */
static void add_provenance(cJSON *root, const struct mmd_run *run)
{
    char when[32] = "", host[256] = "";
    struct tm tm;

    cJSON_AddStringToObject(root, "mmd_version", mmd_version());
    if (gmtime_r(&run->started, &tm))
        strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    cJSON_AddStringToObject(root, "start_time_utc", when);
    if (gethostname(host, sizeof host - 1) < 0)
        host[0] = '\0';
    host[sizeof host - 1] = '\0';
    cJSON_AddStringToObject(root, "host", host);
}

int mmd_run_write_json(const struct mmd_run *run, const char *method,
                       const struct mmd_diagram *d,
                       const struct mmd_sweep_stats *stats, const char *path,
                       char *err, size_t errlen)
{
    const struct mmd_instance *mi = &run->inst[0];
    const struct mmd_model *m = mi->m;
    cJSON *root = cJSON_CreateObject(), *o, *arr;
    char buf[4096], hex[MMD_SHA256_HEX], herr[4400];

    add_provenance(root, run);
    o = cJSON_AddObjectToObject(root, "model");
    cJSON_AddStringToObject(o, "name", m->name);
    cJSON_AddStringToObject(o, "id", m->id);
    cJSON_AddStringToObject(o, "version", m->version);
    cJSON_AddStringToObject(o, "path", run->plugin.path);
    if (mmd_sha256_file(run->plugin.path, (size_t)MMD_MODEL_FILE_MAX_BYTES,
                        hex, herr, sizeof herr) == 0) {
        cJSON_AddStringToObject(o, "sha256", hex);
    } else {
        mmd_log(MMD_LOG_WARNING, "run.json: no hash of the model file: %s",
                herr);
        cJSON_AddNullToObject(o, "sha256");
    }
    mmd_json_num(o, "abi_major", m->abi_major);
    mmd_json_num(o, "abi_minor", m->abi_minor);
    arr = cJSON_AddArrayToObject(root, "command_line");
    for (int k = 1; k < run->opt.argc; k++)
        cJSON_AddItemToArray(arr, cJSON_CreateString(run->opt.argv[k]));
    cJSON_AddStringToObject(root, "scenario",
                            run->opt.scenario ? run->opt.scenario : "");
    cJSON_AddStringToObject(root, "name", run->name);
    cJSON_AddStringToObject(root, "vehicle", run->vehicle);
    cJSON_AddStringToObject(root, "vehicle_file", run->vehicle_file);
    cJSON_AddStringToObject(root, "method", method);
    mmd_json_num(root, "speed_m_s", run->speed);
    mmd_json_num(root, "speed_kph", run->speed / MMD_MPS_PER_KPH);
    o = cJSON_AddObjectToObject(root, "parameters");
    for (uint32_t i = 0; i < m->n_params; i++)
        if (mmd_model_get_param(m, mi->inst, m->params[i].name, buf,
                                sizeof buf) == 0)
            add_param(o, &m->params[i], buf);
    o = cJSON_AddObjectToObject(root, "constants");
    mmd_json_num(o, "mass_kg", mi->k.mass);
    mmd_json_num(o, "wheelbase_m", mi->k.wheelbase);
    mmd_json_num(o, "cg_to_front_m", mi->k.cg_to_front);
    mmd_json_num(o, "yaw_inertia_kg_m2", mi->k.yaw_inertia);
    mmd_json_num(o, "steering_ratio", mi->k.steering_ratio);
    mmd_json_num(o, "wheel_radius_m", mi->k.wheel_radius);
    mmd_json_num(o, "track_m", mi->k.track);
    mmd_json_num(o, "width_m", mi->k.width);
    o = cJSON_AddObjectToObject(root, "controller");
    mmd_json_num(o, "bandwidth_1_s", run->solver.tuning.bandwidth);
    mmd_json_num(o, "filter_ratio", run->solver.tuning.filter_ratio);
    mmd_json_num(o, "speed_bandwidth_1_s", run->solver.tuning.speed_bandwidth);
    mmd_json_num(o, "tol_beta_deg", run->solver.converge.tol_beta / MMD_RAD_PER_DEG);
    mmd_json_num(o, "tol_rate_1_s", run->solver.converge.tol_rate);
    mmd_json_num(o, "tol_cn", run->solver.converge.tol_cn);
    mmd_json_num(o, "t_max_s", run->solver.converge.t_max);
    mmd_json_num(o, "rtol", run->solver.rtol);
    mmd_json_num(o, "rtol_transient", run->solver.rtol_transient);
    /* a model that steps itself: the communication step it ran at */
    if (mmd_model_steps(mi->m))
        mmd_json_num(o, "comm_step_s",
                     mmd_stepping_comm_step(mi->m, run->solver.comm_step));
    if (d) {
        o = cJSON_AddObjectToObject(root, "grid");
        cJSON_AddItemToObject(o, "steer_deg", range_json(&run->steer_deg));
        cJSON_AddItemToObject(o, "beta_deg", range_json(&run->beta_deg));
        mmd_json_num(o, "points", (double)(d->n_steer * d->n_beta));
        /* each output as mmd.csv has it: its column and the unit of the
         * numbers there, and the unit the model reports it in */
        arr = cJSON_AddArrayToObject(root, "outputs");
        for (size_t k = 0; k < d->n_out; k++) {
            cJSON *e = cJSON_CreateObject();
            char column[96];
            mmd_column_name(d->out_name[k], d->out_unit[k], column,
                            sizeof column);
            cJSON_AddStringToObject(e, "name", d->out_name[k]);
            cJSON_AddStringToObject(e, "column", column);
            cJSON_AddStringToObject(e, "unit",
                                    mmd_column_unit(d->out_unit[k], NULL));
            cJSON_AddStringToObject(e, "model_unit", d->out_unit[k]);
            cJSON_AddItemToArray(arr, e);
        }
    }
    if (stats) {
        o = cJSON_AddObjectToObject(root, "counts");
        mmd_json_num(o, "converged", (double)stats->converged);
        mmd_json_num(o, "failed", (double)stats->failed);
        mmd_json_num(o, "rhs_evals", (double)stats->rhs_evals);
        mmd_json_num(o, "steps", (double)stats->steps);
        mmd_json_num(root, "wall_time_s", stats->wall_time);
        mmd_json_num(root, "cpu_time_s", stats->cpu_time);
        /* the sweep's after-job: the analysis' dedicated solves */
        mmd_json_num(root, "dedicated_solves_wall_time_s", stats->after_time);
        mmd_json_num(root, "threads", run->jobs);
    }
    return mmd_json_write(root, path, err, errlen);
}
