/*
 * fmu_map.h -- the mapping file that adapts an FMU with its own names,
 * units and signs to mmd's standard inputs, outputs and constants
 * (docs/fmu.md has the format and a worked example).
 *
 *     [fmu]          file = car.fmu (relative to the mapping file)
 *                    events = refuse | ignore     name = NAME
 *     [inputs]       FMU_INPUT = expression of steer, mz_ext, drive
 *     [outputs]      vx | vy | r | ax | ay | mz_tire | fy_front | fy_rear |
 *                    roll = expression of FMU variables
 *     [constants]    mass | wheelbase | ... = expression of FMU variables
 *     [parameters]   section.key = FMU_PARAMETER   (a vehicle-file key)
 *     [states]       ignore = FMU_STATE ...
 *                    FMU_STATE = expression of vx, vy, r, speed, beta, steer
 *                    (the initial state at an operating point)
 *
 * An expression is a sum of terms, each a number, a name, or a product or
 * quotient of a name and numbers: "-57.29577951308232 * 16 * steer",
 * "Fy_FL + Fy_FR", "lf + lr", "0".  Parsed with inih, like every other INI
 * file of mmd; every error names file:line.
 */
#ifndef MMD_FMU_MAP_H
#define MMD_FMU_MAP_H

#include <stddef.h>

#include "core/settings.h"

#define MMD_MAP_EXPR_MAX_TERMS 16

/* sum_i c[i] * value(ref[i]) + offset */
struct mmd_map_expr {
    size_t n;
    double c[MMD_MAP_EXPR_MAX_TERMS];
    long ref[MMD_MAP_EXPR_MAX_TERMS];
    double offset;
};

/* Resolve a name to an index >= 0, or -1 if unknown. */
typedef long (*mmd_map_resolve_fn)(void *ctx, const char *name);

/* Parse `text`.  Returns 0, or -1 with the reason (the unknown name, the
 * character where the syntax fails) in err. */
int mmd_map_expr_parse(struct mmd_map_expr *e, const char *text,
                       mmd_map_resolve_fn fn, void *ctx, char *err,
                       size_t errlen);

static inline double mmd_map_expr_eval(const struct mmd_map_expr *e,
                                       const double *v)
{
    double s = e->offset;

    for (size_t i = 0; i < e->n; i++)
        s += e->c[i] * v[e->ref[i]];
    return s;
}

struct mmd_fmu_map {
    char path[4096];          /* the mapping file                     */
    char fmu[4096];           /* the FMU it names, resolved           */
    int events_ignore;        /* events = ignore                      */
    char name[64];            /* model name, "" for the FMU's own     */
    struct mmd_settings lines; /* every key as "section.key", file:line */
};

/* Read the mapping file: check sections and the [fmu] keys (file:line on
 * every error); the other sections are resolved against the FMU later.
 * Returns 0 or -1. */
int mmd_fmu_map_read(struct mmd_fmu_map *map, const char *path, char *err,
                     size_t errlen);
void mmd_fmu_map_free(struct mmd_fmu_map *map);

#endif
