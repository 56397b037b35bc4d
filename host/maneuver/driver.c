/*
 * driver.c -- single-point preview steering and PI speed control (see
 * driver.h).
 */
#include "maneuver/driver.h"

#include <math.h>


void mmd_driver_default(struct mmd_driver_config *c)
{
    c->preview_time = 0.4;
    c->curvature_gain = NAN;
    c->lag = 0.1;
    c->handwheel_max = 540.0 * MMD_RAD_PER_DEG;
    c->handwheel_rate = 0.0;
    c->speed_bandwidth = 4.0;
}

void mmd_driver_init(struct mmd_driver *d, const struct mmd_driver_config *c,
                     const struct mmd_constants *k, double speed,
                     const struct mmd_course *course)
{
    double mr = k->mass * k->wheel_radius, wv = c->speed_bandwidth;

    d->course = course;
    d->speed = speed;
    d->preview = c->preview_time * speed;
    d->ky = 2.0 *
            (isnan(c->curvature_gain) ? k->wheelbase : c->curvature_gain) /
            (d->preview * d->preview);
    d->lag = c->lag;
    d->steer_max = c->handwheel_max / k->steering_ratio;
    d->rate_max = c->handwheel_rate / k->steering_ratio;
    d->kpv = 2.0 * wv * mr;
    d->kiv = wv * wv * mr;
}

double mmd_driver_steer_command(const struct mmd_driver *d, double x,
                                double y, double chi, double kappa,
                                double delta)
{
    double lp = d->preview, cc = cos(chi), e, cmd;

    if (!d->course)
        return 0.0;
    e = (mmd_course_path(d->course, x + lp * cc, NULL) -
         (y + lp * sin(chi) + 0.5 * lp * lp * kappa)) * cc;
    cmd = delta + d->ky * e;
    return fmax(-d->steer_max, fmin(d->steer_max, cmd));
}

double mmd_driver_steer_rate(const struct mmd_driver *d, double command,
                             double delta)
{
    double rate = (command - delta) / d->lag;

    if (d->rate_max > 0.0)
        rate = fmax(-d->rate_max, fmin(d->rate_max, rate));
    return rate;
}

double mmd_driver_drive(const struct mmd_driver *d, double speed, double z_v)
{
    return d->kpv * (d->speed - speed) + d->kiv * z_v;
}
