/*
 * run_json.c -- DIR/run.json: what ran (model, every parameter value,
 * controller, grid, outputs, counts, wall time), for every job.
 */
#include "run/run.h"

#include <cjson/cJSON.h>

#include "base/json.h"
#include "model/call.h"

static cJSON *range_json(const struct mmd_range *r)
{
    cJSON *o = cJSON_CreateObject();

    cJSON_AddNumberToObject(o, "from", r->from);
    cJSON_AddNumberToObject(o, "to", r->to);
    cJSON_AddNumberToObject(o, "step", r->step);
    cJSON_AddNumberToObject(o, "count", (double)mmd_range_count(r));
    return o;
}

int mmd_run_write_json(const struct mmd_run *run, const char *method,
                       const struct mmd_diagram *d,
                       const struct mmd_sweep_stats *stats, const char *path,
                       char *err, size_t errlen)
{
    const struct mmd_instance *mi = &run->inst[0];
    const struct mmd_model *m = mi->m;
    cJSON *root = cJSON_CreateObject(), *o, *arr;
    char buf[4096];

    o = cJSON_AddObjectToObject(root, "model");
    cJSON_AddStringToObject(o, "name", m->name);
    cJSON_AddStringToObject(o, "id", m->id);
    cJSON_AddStringToObject(o, "version", m->version);
    cJSON_AddStringToObject(o, "path", run->plugin.path);
    cJSON_AddNumberToObject(o, "abi_major", m->abi_major);
    cJSON_AddNumberToObject(o, "abi_minor", m->abi_minor);
    arr = cJSON_AddArrayToObject(root, "command_line");
    for (int k = 1; k < run->opt.argc; k++)
        cJSON_AddItemToArray(arr, cJSON_CreateString(run->opt.argv[k]));
    cJSON_AddStringToObject(root, "scenario",
                            run->opt.scenario ? run->opt.scenario : "");
    cJSON_AddStringToObject(root, "name", run->name);
    cJSON_AddStringToObject(root, "vehicle", run->vehicle);
    cJSON_AddStringToObject(root, "vehicle_file", run->vehicle_file);
    cJSON_AddStringToObject(root, "method", method);
    cJSON_AddNumberToObject(root, "speed_m_s", run->speed);
    cJSON_AddNumberToObject(root, "speed_kph", run->speed / MMD_MPS_PER_KPH);
    o = cJSON_AddObjectToObject(root, "parameters");
    for (uint32_t i = 0; i < m->n_params; i++)
        if (mmd_model_get_param(m, mi->inst, m->params[i].name, buf,
                                sizeof buf) == 0)
            cJSON_AddStringToObject(o, m->params[i].name, buf);
    o = cJSON_AddObjectToObject(root, "constants");
    cJSON_AddNumberToObject(o, "mass_kg", mi->k.mass);
    cJSON_AddNumberToObject(o, "wheelbase_m", mi->k.wheelbase);
    cJSON_AddNumberToObject(o, "cg_to_front_m", mi->k.cg_to_front);
    cJSON_AddNumberToObject(o, "yaw_inertia_kg_m2", mi->k.yaw_inertia);
    cJSON_AddNumberToObject(o, "steering_ratio", mi->k.steering_ratio);
    cJSON_AddNumberToObject(o, "wheel_radius_m", mi->k.wheel_radius);
    cJSON_AddNumberToObject(o, "track_m", mi->k.track);
    cJSON_AddNumberToObject(o, "width_m", mi->k.width);
    o = cJSON_AddObjectToObject(root, "controller");
    cJSON_AddNumberToObject(o, "bandwidth_1_s", run->solver.tuning.bandwidth);
    cJSON_AddNumberToObject(o, "filter_ratio", run->solver.tuning.filter_ratio);
    cJSON_AddNumberToObject(o, "speed_bandwidth_1_s", run->solver.tuning.speed_bandwidth);
    cJSON_AddNumberToObject(o, "tol_beta_deg", run->solver.converge.tol_beta / MMD_RAD_PER_DEG);
    cJSON_AddNumberToObject(o, "tol_rate_1_s", run->solver.converge.tol_rate);
    cJSON_AddNumberToObject(o, "tol_cn", run->solver.converge.tol_cn);
    cJSON_AddNumberToObject(o, "t_max_s", run->solver.converge.t_max);
    cJSON_AddNumberToObject(o, "rtol", run->solver.rtol);
    cJSON_AddNumberToObject(o, "rtol_transient", run->solver.rtol_transient);
    /* a model that steps itself: the communication step it ran at */
    if (mmd_model_steps(mi->m))
        cJSON_AddNumberToObject(o, "comm_step_s",
                                mmd_stepping_comm_step(mi->m,
                                                       run->solver.comm_step));
    if (d) {
        o = cJSON_AddObjectToObject(root, "grid");
        cJSON_AddItemToObject(o, "steer_deg", range_json(&run->steer_deg));
        cJSON_AddItemToObject(o, "beta_deg", range_json(&run->beta_deg));
        cJSON_AddNumberToObject(o, "points", (double)(d->n_steer * d->n_beta));
        arr = cJSON_AddArrayToObject(root, "outputs");
        for (size_t k = 0; k < d->n_out; k++) {
            cJSON *e = cJSON_CreateObject();
            cJSON_AddStringToObject(e, "name", d->out_name[k]);
            cJSON_AddStringToObject(e, "unit", d->out_unit[k]);
            cJSON_AddItemToArray(arr, e);
        }
    }
    if (stats) {
        o = cJSON_AddObjectToObject(root, "counts");
        cJSON_AddNumberToObject(o, "converged", (double)stats->converged);
        cJSON_AddNumberToObject(o, "failed", (double)stats->failed);
        cJSON_AddNumberToObject(o, "rhs_evals", (double)stats->rhs_evals);
        cJSON_AddNumberToObject(o, "steps", (double)stats->steps);
        cJSON_AddNumberToObject(root, "wall_time_s", stats->wall_time);
        cJSON_AddNumberToObject(root, "cpu_time_s", stats->cpu_time);
        /* the sweep's after-job: the analysis' dedicated solves */
        cJSON_AddNumberToObject(root, "dedicated_solves_wall_time_s",
                                stats->after_time);
        cJSON_AddNumberToObject(root, "threads", run->jobs);
    }
    return mmd_json_write(root, path, err, errlen);
}

