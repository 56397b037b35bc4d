/*
 * maneuver_config.c -- a manoeuvre's settings: the defaults of each type
 * and the scenario's [maneuver], [driver] and [course] keys over them (see
 * maneuver.h), and the list of those keys.
 */
#include <stdio.h>
#include <string.h>

#include "maneuver/maneuver.h"
#include "core/settings.h"

const char *const mmd_maneuver_keys[] = {
    "maneuver.type",           /* lane_change | step_steer | sine_steer   */
    "maneuver.duration_s",     /* simulated time after the settling run, s */
    "maneuver.sample_s",       /* output interval, s                      */
    "maneuver.settle_s",       /* straight run before t = 0, s            */
    "maneuver.rtol",           /* integrator relative tolerance           */
    "maneuver.handwheel_deg",  /* open loop: steering-wheel amplitude     */
    "maneuver.start_s",        /* open loop: when the input starts, s     */
    "maneuver.ramp_s",         /* step steer: time to full amplitude, s   */
    "maneuver.frequency_hz",   /* sine steer: frequency, Hz               */
    "maneuver.cycles",         /* sine steer: number of periods           */
    "driver.preview_time_s",   /* preview distance = time x speed, s      */
    "driver.curvature_gain_m", /* steer per path curvature (MMD's)       */
    "driver.lag_s",            /* first-order steering lag, s             */
    "driver.handwheel_max_deg", /* steering-wheel angle limit, deg        */
    "driver.handwheel_rate_deg_s", /* steering-wheel rate limit, 0 = none */
    "driver.speed_bandwidth",  /* speed loop double pole, 1/s             */
    "course.width_m",          /* vehicle width for the cones (model's)   */
    "course.offset_m",         /* ISO 3888-1 lateral offset, m (3.5)      */
    "course.offset_datum",     /* right_edges | lane1_centre              */
    "course.run_in_m",         /* straight approach before the first gate */
    "course.run_out_m",        /* straight run after the course's end, m  */
    "course.gate_spacing_m",   /* largest distance between cone gates, m  */
    NULL,
};

/* Long enough to settle after a step (yaw and sideslip time constants are
 * a few tenths of a second), to see the free response after a sine, and to
 * drive the course at the target speed with a second to spare. */
static double default_duration(const struct mmd_maneuver_config *c)
{
    if (c->type == MMD_MAN_STEP_STEER)
        return c->start + c->ramp + 5.0;
    if (c->type == MMD_MAN_SINE_STEER)
        return c->start + c->cycles / c->frequency + 3.0;
    return (c->run_in + c->course.x_end + c->run_out) / c->speed + 1.0;
}

int mmd_maneuver_default(struct mmd_maneuver_config *c, int type,
                         double speed, double width, char *err,
                         size_t errlen)
{
    memset(c, 0, sizeof *c);
    c->type = type;
    c->speed = speed;
    c->sample = 0.01;
    c->settle = 2.0;
    c->rtol = 1e-6;
    c->handwheel = 30.0 * MMD_RAD_PER_DEG;
    c->start = 0.5;
    c->ramp = 0.1;      /* ISO 7401 asks for a ramp of at most 0.15 s */
    c->frequency = 0.5;
    c->cycles = 1.0;
    c->run_in = 20.0;
    c->run_out = 15.0;
    mmd_driver_default(&c->driver);
    if (mmd_course_iso3888_1(&c->course, width, 3.5, MMD_DATUM_RIGHT_EDGES,
                             5.0, err, errlen) < 0)
        return -1;
    c->duration = default_duration(c);
    return 0;
}

/* The setting `key`, marked used, or NULL. */
static const struct mmd_setting *take(const struct mmd_settings *s,
                                      const char *key)
{
    struct mmd_setting *st = mmd_settings_find(s, key);

    if (st)
        st->used = 1;
    return st;
}

static int number(const struct mmd_settings *run, const char *key,
                  double min, double max, double scale, double *v,
                  int *given, char *err, size_t errlen)
{
    const struct mmd_setting *st = take(run, key);
    double x;

    if (given)
        *given = st != NULL;
    if (!st)
        return 0;
    if (mmd_setting_number(st, min, max, &x, err, errlen) < 0)
        return -1;
    *v = x * scale;
    return 0;
}

static int word(const struct mmd_settings *run, const char *key,
                int (*parse)(const char *), const char *choices, int *v,
                char *err, size_t errlen)
{
    const struct mmd_setting *st = take(run, key);
    char where[1100];

    if (!st)
        return 0;
    *v = parse(st->value);
    if (*v < 0) {
        mmd_setting_where(st, where, sizeof where);
        snprintf(err, errlen, "%s%s = '%s' is not one of %s", where, key,
                 st->value, choices);
        return -1;
    }
    return 0;
}

int mmd_maneuver_configure(const struct mmd_settings *run, double width,
                           double speed, double rtol,
                           struct mmd_maneuver_config *c, char *err,
                           size_t errlen)
{
    struct mmd_driver_config *d = &c->driver;
    int type = MMD_MAN_LANE_CHANGE, datum = MMD_DATUM_RIGHT_EDGES;
    int have_duration;
    double offset = 3.5, spacing = 5.0;

    if (word(run, "maneuver.type", mmd_maneuver_type_parse,
             "lane_change, step_steer, sine_steer", &type, err, errlen) < 0)
        return -1;
    if (number(run, "course.width_m", 0.3, 5.0, 1.0, &width, NULL, err,
               errlen) < 0)
        return -1;
    if (mmd_maneuver_default(c, type, speed, width, err, errlen) < 0)
        return -1;
    c->rtol = rtol;
    if (number(run, "maneuver.duration_s", 0.01, 1e4, 1.0, &c->duration,
               &have_duration, err, errlen) < 0 ||
        number(run, "maneuver.sample_s", 1e-4, 1.0, 1.0, &c->sample, NULL,
               err, errlen) < 0 ||
        number(run, "maneuver.settle_s", 0.0, 100.0, 1.0, &c->settle, NULL,
               err, errlen) < 0 ||
        number(run, "maneuver.rtol", 1e-12, 1e-2, 1.0, &c->rtol, NULL, err,
               errlen) < 0 ||
        number(run, "maneuver.handwheel_deg", -1080.0, 1080.0, MMD_RAD_PER_DEG,
               &c->handwheel, NULL, err, errlen) < 0 ||
        number(run, "maneuver.start_s", 0.0, 1e3, 1.0, &c->start, NULL, err,
               errlen) < 0 ||
        number(run, "maneuver.ramp_s", 1e-3, 100.0, 1.0, &c->ramp, NULL, err,
               errlen) < 0 ||
        number(run, "maneuver.frequency_hz", 1e-3, 100.0, 1.0, &c->frequency,
               NULL, err, errlen) < 0 ||
        number(run, "maneuver.cycles", 0.01, 1e3, 1.0, &c->cycles, NULL, err,
               errlen) < 0)
        return -1;
    if (number(run, "driver.preview_time_s", 0.01, 10.0, 1.0,
               &d->preview_time, NULL, err, errlen) < 0 ||
        number(run, "driver.curvature_gain_m", 0.1, 100.0, 1.0,
               &d->curvature_gain, NULL, err, errlen) < 0 ||
        number(run, "driver.lag_s", 0.005, 5.0, 1.0, &d->lag, NULL, err,
               errlen) < 0 ||
        number(run, "driver.handwheel_max_deg", 1.0, 1440.0, MMD_RAD_PER_DEG,
               &d->handwheel_max, NULL, err, errlen) < 0 ||
        number(run, "driver.handwheel_rate_deg_s", 0.0, 1e5, MMD_RAD_PER_DEG,
               &d->handwheel_rate, NULL, err, errlen) < 0 ||
        number(run, "driver.speed_bandwidth", 0.01, 100.0, 1.0,
               &d->speed_bandwidth, NULL, err, errlen) < 0)
        return -1;
    if (number(run, "course.offset_m", 0.1, 20.0, 1.0, &offset, NULL, err,
               errlen) < 0 ||
        word(run, "course.offset_datum", mmd_course_datum_parse,
             "right_edges, lane1_centre", &datum, err, errlen) < 0 ||
        number(run, "course.gate_spacing_m", 0.5, 100.0, 1.0, &spacing, NULL,
               err, errlen) < 0 ||
        number(run, "course.run_in_m", 0.0, 1e4, 1.0, &c->run_in, NULL, err,
               errlen) < 0 ||
        number(run, "course.run_out_m", 0.0, 1e4, 1.0, &c->run_out, NULL, err,
               errlen) < 0)
        return -1;
    if (mmd_course_iso3888_1(&c->course, width, offset, datum, spacing, err,
                             errlen) < 0)
        return -1;
    if (!have_duration)
        c->duration = default_duration(c);
    return 0;
}
