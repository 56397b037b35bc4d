/*
 * tire_file.c -- read a Magic Formula .tir file into struct tire_mf.
 *
 * tir.c knows the syntax; this file knows which keys mmd uses, in which
 * section each lives, and the defaults MFeval applies to absent keys
 * (coefficients 0, scaling factors 1).  Files come from disk or from the
 * table compiled into the plugin ("builtin:NAME.tir", embedded.h).
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "embedded.h"
#include "params.h"
#include "tir.h"
#include "tire.h"

#define BUILTIN_PREFIX "builtin:"
/* Real property files are tens of kB; refuse anything absurd. */
#define TIR_FILE_MAX (16u << 20)

struct key {
    const char *section, *name;
    size_t offset;  /* of a double in struct tire_mf */
    int scaling;    /* a scaling factor: 1 when absent */
};

#define K(sec, NAME, field) { sec, #NAME, offsetof(struct tire_mf, field), 0 }
#define S(NAME, field)                                                        \
    { "SCALING_COEFFICIENTS", #NAME, offsetof(struct tire_mf, field), 1 }
#define LONG "LONGITUDINAL_COEFFICIENTS"
#define LAT "LATERAL_COEFFICIENTS"

static const struct key keys[] = {
    K("DIMENSION", UNLOADED_RADIUS, unloaded_radius),
    K("OPERATING_CONDITIONS", INFLPRES, inflpres),
    K("OPERATING_CONDITIONS", NOMPRES, nompres),
    K("VERTICAL", FNOMIN, fnomin),
    K("VERTICAL", VERTICAL_STIFFNESS, vertical_stiffness),
    K("VERTICAL", VERTICAL_DAMPING, vertical_damping),
    S(LFZO, lfzo), S(LCX, lcx), S(LMUX, lmux), S(LEX, lex), S(LKX, lkx),
    S(LHX, lhx), S(LVX, lvx), S(LCY, lcy), S(LMUY, lmuy), S(LEY, ley),
    S(LKY, lky), S(LHY, lhy), S(LVY, lvy), S(LXAL, lxal), S(LYKA, lyka),
    S(LVYKA, lvyka), S(LKYC, lkyc), S(LGAY, lgay), S(LGAX, lgax),
    K(LONG, PCX1, pcx1), K(LONG, PDX1, pdx1), K(LONG, PDX2, pdx2),
    K(LONG, PDX3, pdx3), K(LONG, PEX1, pex1), K(LONG, PEX2, pex2),
    K(LONG, PEX3, pex3), K(LONG, PEX4, pex4), K(LONG, PKX1, pkx1),
    K(LONG, PKX2, pkx2), K(LONG, PKX3, pkx3), K(LONG, PHX1, phx1),
    K(LONG, PHX2, phx2), K(LONG, PVX1, pvx1), K(LONG, PVX2, pvx2),
    K(LONG, PPX1, ppx1), K(LONG, PPX2, ppx2), K(LONG, PPX3, ppx3),
    K(LONG, PPX4, ppx4), K(LONG, RBX1, rbx1), K(LONG, RBX2, rbx2),
    K(LONG, RBX3, rbx3), K(LONG, RCX1, rcx1), K(LONG, REX1, rex1),
    K(LONG, REX2, rex2), K(LONG, RHX1, rhx1),
    K(LAT, PCY1, pcy1), K(LAT, PDY1, pdy1), K(LAT, PDY2, pdy2),
    K(LAT, PDY3, pdy3), K(LAT, PEY1, pey1), K(LAT, PEY2, pey2),
    K(LAT, PEY3, pey3), K(LAT, PEY4, pey4), K(LAT, PEY5, pey5),
    K(LAT, PKY1, pky1), K(LAT, PKY2, pky2), K(LAT, PKY3, pky3),
    K(LAT, PKY4, pky4), K(LAT, PKY5, pky5), K(LAT, PKY6, pky6),
    K(LAT, PKY7, pky7), K(LAT, PHY1, phy1), K(LAT, PHY2, phy2),
    K(LAT, PHY3, phy3), K(LAT, PVY1, pvy1), K(LAT, PVY2, pvy2),
    K(LAT, PVY3, pvy3), K(LAT, PVY4, pvy4), K(LAT, PPY1, ppy1),
    K(LAT, PPY2, ppy2), K(LAT, PPY3, ppy3), K(LAT, PPY4, ppy4),
    K(LAT, PPY5, ppy5), K(LAT, RBY1, rby1), K(LAT, RBY2, rby2),
    K(LAT, RBY3, rby3), K(LAT, RBY4, rby4), K(LAT, RCY1, rcy1),
    K(LAT, REY1, rey1), K(LAT, REY2, rey2), K(LAT, RHY1, rhy1),
    K(LAT, RHY2, rhy2), K(LAT, RVY1, rvy1), K(LAT, RVY2, rvy2),
    K(LAT, RVY3, rvy3), K(LAT, RVY4, rvy4), K(LAT, RVY5, rvy5),
    K(LAT, RVY6, rvy6),
    K("ROLLING_COEFFICIENTS", QSY1, qsy1),
};

#undef K
#undef S
#undef LONG
#undef LAT

#define N_KEYS (sizeof keys / sizeof keys[0])

/* [MODEL] keys handled apart from the table. */
enum { M_FITTYP, M_TYRESIDE, M_FORMAT, N_MODEL };
static const char *const model_keys[N_MODEL] = {
    "FITTYP", "TYRESIDE", "PROPERTY_FILE_FORMAT"
};

struct parse_ctx {
    struct tire_mf *mf;
    int key_line[N_KEYS];     /* line a key was read at, 0 = not yet */
    int model_line[N_MODEL];
    double fittyp;
    char format[32];
};

static int parse_number(const char *key, const char *value, int quoted,
                        double *out, char *err, size_t errlen)
{
    char *end;

    if (quoted) {
        param_errf(err, errlen, "%s: expected a number, got '%s'", key,
                   value);
        return -1;
    }
    errno = 0;
    *out = strtod(value, &end);
    if (end == value || *end != '\0' || errno == ERANGE || !isfinite(*out)) {
        param_errf(err, errlen, "%s: '%s' is not a number", key, value);
        return -1;
    }
    return 0;
}

static int repeated(const char *section, const char *key, int first,
                    char *err, size_t errlen)
{
    param_errf(err, errlen, "%s repeated in [%s] (first at line %d)", key,
               section, first);
    return -1;
}

static int model_entry(struct parse_ctx *c, int which, const char *key,
                       const char *value, int quoted, int line, char *err,
                       size_t errlen)
{
    if (c->model_line[which])
        return repeated("MODEL", key, c->model_line[which], err, errlen);
    c->model_line[which] = line;
    switch (which) {
    case M_FITTYP:
        return parse_number(key, value, quoted, &c->fittyp, err, errlen);
    case M_TYRESIDE:
        if (strcasecmp(value, "LEFT") == 0) {
            c->mf->side = TIRE_LEFT;
        } else if (strcasecmp(value, "RIGHT") == 0) {
            c->mf->side = TIRE_RIGHT;
        } else {
            param_errf(err, errlen, "TYRESIDE: '%s' is neither LEFT nor "
                       "RIGHT", value);
            return -1;
        }
        return 0;
    default: /* M_FORMAT */
        snprintf(c->format, sizeof c->format, "%s", value);
        return 0;
    }
}

static int on_entry(void *ctx, const char *section, const char *key,
                    const char *value, int quoted, int line, char *err,
                    size_t errlen)
{
    struct parse_ctx *c = ctx;

    if (strcasecmp(section, "MODEL") == 0) {
        for (int i = 0; i < N_MODEL; i++)
            if (strcasecmp(key, model_keys[i]) == 0)
                return model_entry(c, i, key, value, quoted, line, err,
                                   errlen);
        return 0;
    }
    for (size_t i = 0; i < N_KEYS; i++) {
        if (strcasecmp(key, keys[i].name) != 0 ||
            strcasecmp(section, keys[i].section) != 0)
            continue;
        if (c->key_line[i])
            return repeated(section, key, c->key_line[i], err, errlen);
        c->key_line[i] = line;
        return parse_number(key, value, quoted,
                            (double *)((char *)c->mf + keys[i].offset), err,
                            errlen);
    }
    return 0;
}

static int key_seen(const struct parse_ctx *c, size_t offset)
{
    for (size_t i = 0; i < N_KEYS; i++)
        if (keys[i].offset == offset)
            return c->key_line[i] != 0;
    return 0;
}

/* FITTYP, or PROPERTY_FILE_FORMAT 'PAC2002' when FITTYP is absent. */
static int settle_version(struct parse_ctx *c, const char *name, char *err,
                          size_t errlen)
{
    int v;

    if (!c->model_line[M_FITTYP]) {
        if (strcasecmp(c->format, "PAC2002") == 0) {
            c->mf->fittyp = 6;
            return 0;
        }
        param_errf(err, errlen, "%s: no FITTYP in [MODEL] and "
                   "PROPERTY_FILE_FORMAT is not 'PAC2002': cannot tell the "
                   "Magic Formula version", name);
        return -1;
    }
    v = fabs(c->fittyp) < 1000 ? (int)c->fittyp : 0;
    if ((double)v != c->fittyp ||
        (v != 6 && v != 21 && v != 61 && v != 62)) {
        param_errf(err, errlen, "%s:%d: FITTYP %g is not supported (6 or "
                   "21 = MF 5.2, 61 or 62 = MF 6.1)", name,
                   c->model_line[M_FITTYP], c->fittyp);
        return -1;
    }
    c->mf->fittyp = v;
    return 0;
}

int tire_mf_parse(struct tire_mf *mf, const char *text, size_t len,
                  const char *name, char *err, size_t errlen)
{
    struct parse_ctx c;

    memset(mf, 0, sizeof *mf);
    memset(&c, 0, sizeof c);
    c.mf = mf;
    mf->side = TIRE_LEFT;
    for (size_t i = 0; i < N_KEYS; i++)
        if (keys[i].scaling)
            *(double *)((char *)mf + keys[i].offset) = 1.0;

    if (tir_parse(text, len, name, on_entry, &c, err, errlen) < 0)
        return -1;
    if (settle_version(&c, name, err, errlen) < 0)
        return -1;
    mf->has_combined_y = key_seen(&c, offsetof(struct tire_mf, rby1));
    mf->has_combined_x = key_seen(&c, offsetof(struct tire_mf, rbx1));
    return 0;
}

static int load_builtin(struct tire_mf *mf, const char *path, char *err,
                        size_t errlen)
{
    const char *base = path + strlen(BUILTIN_PREFIX);
    char have[256] = "";
    size_t used = 0;

    for (const struct embedded_file *e = embedded_files; e->name; e++) {
        if (strcmp(e->name, base) == 0) {
            int rc = tire_mf_parse(mf, e->data, e->size, path, err, errlen);
            mf->shipped = 1;
            return rc;
        }
        used += (size_t)snprintf(have + used, sizeof have - used, "%s%s",
                                 used ? ", " : "", e->name);
        if (used >= sizeof have)
            used = sizeof have - 1;
    }
    param_errf(err, errlen, "%s: no such built-in tire file (built in: %s)",
               path, have[0] ? have : "none");
    return -1;
}

/* Read a whole file into a malloc'd buffer. */
static char *read_file(const char *path, size_t *len, char *err,
                       size_t errlen)
{
    /* Opened without blocking: a FIFO with no writer would wait in open()
     * for one, where even SIGTERM cannot end the run. */
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    FILE *f = fd >= 0 ? fdopen(fd, "rb") : NULL;
    char *buf = NULL;
    size_t cap = 0, n = 0;
    struct stat st;

    if (!f) {
        param_errf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        if (fd >= 0)
            close(fd);
        return NULL;
    }
    /* A directory reads as empty, a device or a FIFO without end. */
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        param_errf(err, errlen, "%s: not a regular file", path);
        fclose(f);
        return NULL;
    }
    for (;;) {
        if (n == cap) {
            char *nb;
            if (cap >= TIR_FILE_MAX) {
                param_errf(err, errlen, "%s: larger than %u bytes, not a "
                           "tire property file", path, TIR_FILE_MAX);
                goto fail;
            }
            cap = cap ? 2 * cap : 65536;
            nb = realloc(buf, cap);
            if (!nb) {
                param_errf(err, errlen, "%s: out of memory", path);
                goto fail;
            }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        param_errf(err, errlen, "%s: read error: %s", path, strerror(errno));
        goto fail;
    }
    fclose(f);
    *len = n;
    return buf;

fail:
    free(buf);
    fclose(f);
    return NULL;
}

int tire_mf_load(struct tire_mf *mf, const char *path, char *err,
                 size_t errlen)
{
    size_t len;
    char *text;
    int rc;

    if (strncmp(path, BUILTIN_PREFIX, strlen(BUILTIN_PREFIX)) == 0)
        return load_builtin(mf, path, err, errlen);
    text = read_file(path, &len, err, errlen);
    if (!text)
        return -1;
    rc = tire_mf_parse(mf, text, len, path, err, errlen);
    for (const struct embedded_file *e = embedded_files; e->name; e++)
        if (e->size == len && memcmp(e->data, text, len) == 0)
            mf->shipped = 1;
    free(text);
    return rc;
}
