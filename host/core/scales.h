/*
 * scales.h -- the scales the host measures a vehicle's moments and torques
 * by, from the model's constants, defined once.
 *
 *   W   = m g   weight, N
 *   W l         yaw moment scale, N.m: CN = N / (W l) (Kang et al., the
 *               MMD's yaw-moment coefficient)
 *   W R         drive torque scale, N.m: the torque whose tire force equals
 *               the car's weight
 */
#ifndef MMD_SCALES_H
#define MMD_SCALES_H

#include "plugin-api.h"

static inline double mmd_weight(const struct mmd_constants *k)
{
    return k->mass * MMD_GRAVITY;
}

static inline double mmd_moment_scale(const struct mmd_constants *k)
{
    return mmd_weight(k) * k->wheelbase;
}

static inline double mmd_torque_scale(const struct mmd_constants *k)
{
    return mmd_weight(k) * k->wheel_radius;
}

#endif
