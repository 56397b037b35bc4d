/*
 * style.c -- the one visual language (see style.h).
 */
#include "picture/style.h"

#include <stdio.h>

/* Okabe-Ito: black, orange, sky blue, bluish green, yellow, blue,
 * vermillion, reddish purple. */
static const struct mmd_style_rgb roles[MMD_STYLE_N_ROLES] = {
    [MMD_STYLE_INK] = {0, 0, 0},
    [MMD_STYLE_NOTE] = {70, 70, 70},
    [MMD_STYLE_WARN] = {213, 94, 0},
    [MMD_STYLE_GRID] = {225, 225, 225},
    [MMD_STYLE_AXIS] = {150, 150, 150},
    [MMD_STYLE_DELTA] = {0, 114, 178},
    [MMD_STYLE_BETA] = {213, 94, 0},
    [MMD_STYLE_TRIM] = {0, 0, 0},
    [MMD_STYLE_FRONT] = {0, 158, 115},
    [MMD_STYLE_REAR] = {204, 121, 167},
    [MMD_STYLE_MAXAY] = {230, 159, 0},
    [MMD_STYLE_PATH] = {230, 159, 0},
    [MMD_STYLE_CONE] = {0, 0, 0},
};

static const char *const role_names[MMD_STYLE_N_ROLES] = {
    [MMD_STYLE_INK] = "ink",     [MMD_STYLE_NOTE] = "note",
    [MMD_STYLE_WARN] = "warn",   [MMD_STYLE_GRID] = "grid",
    [MMD_STYLE_AXIS] = "axis",   [MMD_STYLE_DELTA] = "delta",
    [MMD_STYLE_BETA] = "beta",   [MMD_STYLE_TRIM] = "trim",
    [MMD_STYLE_FRONT] = "front", [MMD_STYLE_REAR] = "rear",
    [MMD_STYLE_MAXAY] = "maxay", [MMD_STYLE_PATH] = "path",
    [MMD_STYLE_CONE] = "cone",
};

static const struct mmd_style_rgb series[MMD_STYLE_N_SERIES] = {
    {0, 114, 178}, {213, 94, 0}, {0, 158, 115}, {204, 121, 167},
    {230, 159, 0}, {86, 180, 233}, {0, 0, 0},   {120, 120, 120}};

struct mmd_style_rgb mmd_style_colour(enum mmd_style_role role)
{
    return (unsigned)role < MMD_STYLE_N_ROLES ? roles[role] : roles[MMD_STYLE_INK];
}

struct mmd_style_rgb mmd_style_series(size_t k)
{
    return series[k % MMD_STYLE_N_SERIES];
}

static unsigned char lighten(unsigned char v, double f)
{
    double x = v + (255.0 - v) * f;
    return (unsigned char)(x < 0 ? 0 : x > 255 ? 255 : x); /* truncated */
}

struct mmd_style_rgb mmd_style_light(struct mmd_style_rgb c, double f)
{
    return (struct mmd_style_rgb){lighten(c.r, f), lighten(c.g, f), lighten(c.b, f)};
}

size_t mmd_style_css(char *buf, size_t n)
{
    size_t len = 0;
    char dummy[1];
    for (int k = 0; k < MMD_STYLE_N_ROLES + MMD_STYLE_N_SERIES; k++) {
        struct mmd_style_rgb c = k < MMD_STYLE_N_ROLES ? roles[k]
                                                       : series[k - MMD_STYLE_N_ROLES];
        char *at = len < n ? buf + len : dummy;
        size_t room = len < n ? n - len : sizeof dummy;
        int w = k < MMD_STYLE_N_ROLES
                    ? snprintf(at, room, "--mmd-%s:#%02x%02x%02x;", role_names[k], c.r, c.g, c.b)
                    : snprintf(at, room, "--mmd-series-%d:#%02x%02x%02x;",
                               k - MMD_STYLE_N_ROLES, c.r, c.g, c.b);
        if (w > 0)
            len += (size_t)w;
    }
    if (n > 0 && len >= n)
        buf[n - 1] = '\0';
    return len;
}
