/*
 * maneuver_out.c -- trajectory.csv, maneuver.json and ssab.json (see
 * maneuver_out.h).
 */
#include "maneuver/maneuver_out.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>

#include "base/atomic.h"
#include "base/json.h"

int mmd_maneuver_write_csv(const struct mmd_trajectory *tr,
                           const struct mmd_margins *m, const char *path,
                           char *err, size_t errlen)
{
    struct mmd_atomic_file af;

    if (mmd_atomic_open(&af, path, err, errlen) < 0)
        return -1;
    mmd_atomic_printf(&af,
            "t_s,x_m,y_m,heading_deg,vx_m_s,beta_deg,r_deg_s,delta_deg,"
            "handwheel_deg,ay_g,cn,fy_front_N,fy_rear_N,speed_m_s,"
            "drive_torque_N_m,margin_side,stability_margin_deg,"
            "stability_status,control_margin_deg,control_status\n");
    for (size_t k = 0; k < tr->n; k++) {
        const struct mmd_sample *s = &tr->s[k];
        mmd_atomic_printf(&af,
                "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.5f,%.6f,%.7f,"
                "%.3f,%.3f,%.6f,%.4f",
                s->t, s->x, s->y, s->psi / MMD_RAD_PER_DEG, s->vx, s->beta / MMD_RAD_PER_DEG,
                s->r / MMD_RAD_PER_DEG, s->delta / MMD_RAD_PER_DEG, s->handwheel / MMD_RAD_PER_DEG,
                s->ay / MMD_GRAVITY, s->cn, s->fy_front, s->fy_rear, s->speed,
                s->drive);
        if (m)
            mmd_atomic_printf(&af, ",%s,%.5f,%s,%.5f,%s\n",
                    m[k].side == MMD_SIDE_POS ? "pos" : "neg",
                    m[k].stability / MMD_RAD_PER_DEG,
                    mmd_margin_status_name(m[k].stability_status),
                    m[k].control / MMD_RAD_PER_DEG,
                    mmd_margin_status_name(m[k].control_status));
        else
            mmd_atomic_printf(&af, ",,nan,,nan,\n");
    }
    return mmd_atomic_commit(&af, err, errlen);
}

static void put_course(cJSON *root, const struct mmd_course *c,
                       const struct mmd_footprint *fp)
{
    cJSON *o = cJSON_AddObjectToObject(root, "course"), *arr, *e;

    cJSON_AddStringToObject(o, "standard", "ISO 3888-1 double lane change");
    cJSON_AddNumberToObject(o, "vehicle_width_m", c->width);
    cJSON_AddNumberToObject(o, "offset_m", c->offset);
    cJSON_AddStringToObject(o, "offset_datum", mmd_course_datum_name(c->datum));
    cJSON_AddNumberToObject(o, "length_m", c->x_end);
    arr = cJSON_AddArrayToObject(o, "lanes");
    for (int k = 0; k < MMD_COURSE_LANES; k++) {
        const struct mmd_lane *l = &c->lane[k];
        e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "section", 2 * k + 1);
        cJSON_AddNumberToObject(e, "x_start_m", l->x0);
        cJSON_AddNumberToObject(e, "x_end_m", l->x1);
        cJSON_AddNumberToObject(e, "y_right_m", l->y_right);
        cJSON_AddNumberToObject(e, "y_left_m", l->y_left);
        cJSON_AddNumberToObject(e, "width_m", l->y_left - l->y_right);
        cJSON_AddItemToArray(arr, e);
    }
    e = cJSON_AddObjectToObject(o, "footprint");
    cJSON_AddNumberToObject(e, "cg_to_front_axle_m", fp->front);
    cJSON_AddNumberToObject(e, "cg_to_rear_axle_m", fp->rear);
    cJSON_AddNumberToObject(e, "width_m", 2.0 * fp->half_width);
}

static void put_gates(cJSON *root, const struct mmd_course *c,
                      const struct mmd_gate_result *res)
{
    cJSON *arr = cJSON_AddArrayToObject(root, "gates");
    double least = INFINITY;
    int passed = 0;

    for (size_t g = 0; g < c->n_gates; g++) {
        cJSON *e = cJSON_CreateObject();
        int ok = mmd_gate_passed(&res[g]);
        cJSON_AddNumberToObject(e, "x_m", c->gate[g].x);
        cJSON_AddNumberToObject(e, "section", c->gate[g].lane);
        cJSON_AddNumberToObject(e, "y_right_cone_m", c->gate[g].y_right);
        cJSON_AddNumberToObject(e, "y_left_cone_m", c->gate[g].y_left);
        cJSON_AddBoolToObject(e, "reached", res[g].crossed);
        cJSON_AddBoolToObject(e, "passed", ok);
        mmd_json_num(e, "min_clearance_m", res[g].clearance);
        mmd_json_num(e, "t_min_clearance_s", res[g].t_min);
        cJSON_AddItemToArray(arr, e);
        passed += ok;
        if (!res[g].crossed)
            least = -INFINITY;
        else if (res[g].clearance < least)
            least = res[g].clearance;
    }
    cJSON_AddNumberToObject(root, "gates_passed", passed);
    cJSON_AddNumberToObject(root, "gates_failed", (double)c->n_gates - passed);
    cJSON_AddBoolToObject(root, "all_gates_passed",
                          (size_t)passed == c->n_gates);
    mmd_json_num(root, "min_clearance_m", least);
}

static void put_driver(cJSON *root, const struct mmd_maneuver_config *c,
                       const struct mmd_instance *mi)
{
    struct mmd_driver d;
    cJSON *o = cJSON_AddObjectToObject(root, "driver");

    mmd_driver_init(&d, &c->driver, &mi->k, c->speed, &c->course);
    cJSON_AddStringToObject(o, "model",
                            "MacAdam single-point preview, steady-state "
                            "internal model, first-order lag");
    cJSON_AddNumberToObject(o, "preview_time_s", c->driver.preview_time);
    cJSON_AddNumberToObject(o, "preview_distance_m", d.preview);
    mmd_json_num(o, "curvature_gain_m", c->driver.curvature_gain);
    cJSON_AddNumberToObject(o, "lateral_gain_deg_m", d.ky / MMD_RAD_PER_DEG);
    cJSON_AddNumberToObject(o, "lag_s", d.lag);
    cJSON_AddNumberToObject(o, "handwheel_max_deg",
                            c->driver.handwheel_max / MMD_RAD_PER_DEG);
    cJSON_AddNumberToObject(o, "handwheel_rate_deg_s",
                            c->driver.handwheel_rate / MMD_RAD_PER_DEG);
}

int mmd_maneuver_write_json(const struct mmd_maneuver_config *c,
                            const struct mmd_instance *mi,
                            const struct mmd_trajectory *tr,
                            const struct mmd_gate_result *res,
                            const struct mmd_footprint *fp, const char *path,
                            char *err, size_t errlen)
{
    cJSON *root = cJSON_CreateObject(), *o;
    double dev = mmd_trajectory_speed_deviation(tr, c->speed);

    cJSON_AddStringToObject(root, "type", mmd_maneuver_type_name(c->type));
    cJSON_AddStringToObject(root, "model", mi->m->name);
    cJSON_AddNumberToObject(root, "speed_target_m_s", c->speed);
    cJSON_AddNumberToObject(root, "speed_target_kph", c->speed * MMD_KPH_PER_MPS);
    cJSON_AddNumberToObject(root, "speed_deviation_max_pct", dev);
    cJSON_AddBoolToObject(root, "speed_within_0_3_pct", dev <= 0.3);
    cJSON_AddNumberToObject(root, "duration_s", c->duration);
    cJSON_AddNumberToObject(root, "sample_s", c->sample);
    cJSON_AddNumberToObject(root, "settle_s", c->settle);
    cJSON_AddNumberToObject(root, "rtol", c->rtol);
    cJSON_AddNumberToObject(root, "samples", (double)tr->n);
    cJSON_AddBoolToObject(root, "completed", tr->failure[0] == '\0');
    cJSON_AddStringToObject(root, "failure", tr->failure);
    if (c->type == MMD_MAN_LANE_CHANGE) {
        cJSON_AddNumberToObject(root, "run_in_m", c->run_in);
        cJSON_AddNumberToObject(root, "run_out_m", c->run_out);
        put_driver(root, c, mi);
        put_course(root, &c->course, fp);
        put_gates(root, &c->course, res);
    } else {
        o = cJSON_AddObjectToObject(root, "open_loop");
        cJSON_AddNumberToObject(o, "handwheel_deg", c->handwheel / MMD_RAD_PER_DEG);
        cJSON_AddNumberToObject(o, "start_s", c->start);
        if (c->type == MMD_MAN_STEP_STEER) {
            cJSON_AddNumberToObject(o, "ramp_s", c->ramp);
        } else {
            cJSON_AddNumberToObject(o, "frequency_hz", c->frequency);
            cJSON_AddNumberToObject(o, "cycles", c->cycles);
        }
    }
    if (tr->n > 0) {
        const struct mmd_sample *s = &tr->s[tr->n - 1];
        o = cJSON_AddObjectToObject(root, "end");
        cJSON_AddNumberToObject(o, "t_s", s->t);
        cJSON_AddNumberToObject(o, "x_m", s->x);
        cJSON_AddNumberToObject(o, "y_m", s->y);
        cJSON_AddNumberToObject(o, "ay_g", s->ay / MMD_GRAVITY);
        cJSON_AddNumberToObject(o, "beta_deg", s->beta / MMD_RAD_PER_DEG);
        cJSON_AddNumberToObject(o, "r_deg_s", s->r / MMD_RAD_PER_DEG);
        cJSON_AddNumberToObject(o, "delta_deg", s->delta / MMD_RAD_PER_DEG);
        cJSON_AddNumberToObject(o, "cn", s->cn);
    }
    return mmd_json_write(root, path, err, errlen);
}

static void put_range(cJSON *o, const char *key, const double *v, size_t n)
{
    cJSON *e = cJSON_AddObjectToObject(o, key);

    cJSON_AddNumberToObject(e, "from", n ? v[0] / MMD_RAD_PER_DEG : (double)NAN);
    cJSON_AddNumberToObject(e, "to", n ? v[n - 1] / MMD_RAD_PER_DEG : (double)NAN);
    cJSON_AddNumberToObject(e, "count", (double)n);
}

static void put_min(cJSON *root, const char *key, const char *definition,
                    const struct mmd_margin_min *mm,
                    const struct mmd_trajectory *tr,
                    const struct mmd_margins *m)
{
    cJSON *o = cJSON_AddObjectToObject(root, key), *c;

    cJSON_AddStringToObject(o, "definition", definition);
    if (mm->found) {
        const struct mmd_sample *s = &tr->s[mm->index];
        cJSON_AddNumberToObject(o, "min_deg", mm->value / MMD_RAD_PER_DEG);
        cJSON_AddNumberToObject(o, "t_s", s->t);
        cJSON_AddNumberToObject(o, "x_m", s->x);
        cJSON_AddNumberToObject(o, "beta_deg", s->beta / MMD_RAD_PER_DEG);
        cJSON_AddNumberToObject(o, "delta_deg", s->delta / MMD_RAD_PER_DEG);
        cJSON_AddNumberToObject(o, "ay_g", s->ay / MMD_GRAVITY);
        cJSON_AddStringToObject(o, "side", m[mm->index].side == MMD_SIDE_POS
                                               ? "pos" : "neg");
    } else {
        cJSON_AddNullToObject(o, "min_deg");
    }
    c = cJSON_AddObjectToObject(o, "samples");
    for (int k = 0; k < MMD_MARGIN_NUM_STATUS; k++)
        cJSON_AddNumberToObject(c, mmd_margin_status_name(k),
                                (double)mm->count[k]);
}

int mmd_ssab_write_json(const struct mmd_diagram *d, const char *source,
                        int forced, const struct mmd_trajectory *tr,
                        const struct mmd_margins *m,
                        const struct mmd_ssab_summary *s, const char *path,
                        char *err, size_t errlen)
{
    cJSON *root = cJSON_CreateObject(), *o;
    size_t conv = 0, n = d->n_steer * d->n_beta;

    for (size_t p = 0; p < n; p++)
        conv += d->pt[p].converged != 0;
    o = cJSON_AddObjectToObject(root, "mmd");
    cJSON_AddStringToObject(o, "source", source);
    cJSON_AddBoolToObject(o, "forced", forced);
    cJSON_AddStringToObject(o, "model", d->model);
    cJSON_AddStringToObject(o, "method", d->method);
    cJSON_AddNumberToObject(o, "speed_m_s", d->speed);
    put_range(o, "steer_deg", d->steer, d->n_steer);
    put_range(o, "beta_deg", d->beta, d->n_beta);
    cJSON_AddNumberToObject(o, "points", (double)n);
    cJSON_AddNumberToObject(o, "converged", (double)conv);
    cJSON_AddStringToObject(
        root, "side_rule",
        "boundaries of the turn the car is in: pos (left) when AY >= 0, "
        "else neg; sigma = +1 on pos, -1 on neg");
    put_min(root, "stability_margin",
            "sigma (beta - beta_rear(delta)): sideslip to the rear-saturation "
            "boundary along the current delta-line, deg",
            &s->stability, tr, m);
    put_min(root, "control_margin",
            "sigma (delta_front(beta) - delta): road-wheel steer to the "
            "front-saturation boundary along the current beta-line, deg",
            &s->control, tr, m);
    return mmd_json_write(root, path, err, errlen);
}
