/*
 * settings.c -- INI and command-line settings with their origins
 * (see settings.h).  Parsing is libinih's; we only count lines, because
 * Debian's inih is built without line numbers in the handler.
 */
#include "core/settings.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "base/infile.h"
#include "base/num.h"
#include "base/mem.h"

void mmd_settings_free(struct mmd_settings *s)
{
    free(s->v);
    s->v = NULL;
    s->n = s->cap = 0;
}

struct mmd_setting *mmd_settings_find(const struct mmd_settings *s,
                                      const char *key)
{
    for (size_t i = 0; i < s->n; i++)
        if (strcmp(s->v[i].key, key) == 0)
            return &s->v[i];
    return NULL;
}

void mmd_settings_remove(struct mmd_settings *s, const char *key)
{
    struct mmd_setting *st = mmd_settings_find(s, key);

    if (!st)
        return;
    memmove(st, st + 1, (size_t)(s->v + s->n - (st + 1)) * sizeof *st);
    s->n--;
}

int mmd_settings_put(struct mmd_settings *s, const char *key,
                     const char *value, const char *file, int line)
{
    struct mmd_setting *st = mmd_settings_find(s, key);

    if (strlen(key) >= sizeof st->key || strlen(value) >= sizeof st->value ||
        strlen(file) >= sizeof st->file)
        return -1;
    if (!st) {
        if (s->n == s->cap) {
            size_t cap = s->cap ? 2 * s->cap : 8;
            struct mmd_setting *v = mmd_xrealloc(s->v, cap * sizeof *v);
            if (!v)
                return -1;
            s->v = v;
            s->cap = cap;
        }
        st = &s->v[s->n++];
        strcpy(st->key, key);
    }
    strcpy(st->value, value);
    strcpy(st->file, file);
    st->line = line;
    st->used = 0;
    st->vehicle = 0;
    return 0;
}

void mmd_settings_mark_vehicle(struct mmd_settings *s)
{
    for (size_t i = 0; i < s->n; i++)
        s->v[i].vehicle = 1;
}

struct ini_ctx {
    struct mmd_settings *s;
    FILE *fp;
    const char *path;
    int line;
    size_t bytes;   /* read so far                             */
    int after_key;  /* a key line since the last [section]     */
    int failed;     /* out of memory or value too long         */
    char err[1400]; /* why the reader stopped, or ""           */
};

/* fgets-like reader for inih that counts lines, ends a line at LF, CR LF
 * or a lone CR (old Mac files would otherwise be one long line), and
 * stops with a message at what inih would take silently: a NUL byte
 * (ends the value there), a line too long to hold (split in two), and an
 * indented line after a key, which inih (built with INI_ALLOW_MULTILINE,
 * as Debian's is) appends to that key's value as a continuation. */
static char *line_reader(char *str, int num, void *stream)
{
    struct ini_ctx *c = stream;
    int ch = EOF, k = 0;
    const char *p;

    if (c->err[0])
        return NULL;
    while ((ch = fgetc(c->fp)) != EOF) {
        if (++c->bytes > MMD_INI_MAX_BYTES) {
            snprintf(c->err, sizeof c->err, "%s: more than %u bytes, not a "
                     "settings file", c->path, MMD_INI_MAX_BYTES);
            return NULL;
        }
        if (ch == '\r') {
            int next = fgetc(c->fp);
            if (next != '\n' && next != EOF)
                ungetc(next, c->fp);
            ch = '\n';
        }
        if (ch == '\0') {
            snprintf(c->err, sizeof c->err, "%s:%d: NUL byte in the line "
                     "(not a text file?)", c->path, c->line + 1);
            return NULL;
        }
        if (ch == '\n')
            break;
        if (k >= num - 2) {
            snprintf(c->err, sizeof c->err, "%s:%d: line longer than %d "
                     "characters", c->path, c->line + 1, num - 2);
            return NULL;
        }
        str[k++] = (char)ch;
    }
    if (ferror(c->fp)) {
        snprintf(c->err, sizeof c->err, "%s: read error: %s", c->path,
                 strerror(errno));
        return NULL;
    }
    if (k == 0 && ch == EOF)
        return NULL;
    str[k++] = '\n';
    str[k] = '\0';
    c->line++;
    /* inih's view of the line: blank or a comment changes nothing; a
     * section header ends the key whose value a continuation would
     * extend; an indented line after a key is such a continuation. */
    p = str;
    if (c->line == 1 && strncmp(p, "\xEF\xBB\xBF", 3) == 0)
        p += 3; /* a UTF-8 byte-order mark, which inih skips */
    for (; *p == ' ' || *p == '\t' || *p == '\f' || *p == '\v'; p++)
        ;
    if (*p == '\n' || *p == ';' || *p == '#')
        return str;
    if (p > str && c->after_key) {
        snprintf(c->err, sizeof c->err, "%s:%d: indented line after a key: "
                 "INI would append it to the value above; remove the "
                 "indentation", c->path, c->line);
        return NULL;
    }
    c->after_key = *p != '[';
    return str;
}

static int on_key(void *user, const char *section, const char *name,
                       const char *value)
{
    struct ini_ctx *c = user;
    const struct mmd_setting *old;
    char key[160];

    if (section[0])
        snprintf(key, sizeof key, "%s.%s", section, name);
    else
        snprintf(key, sizeof key, "%s", name);
    old = mmd_settings_find(c->s, key);
    if (old && strcmp(old->file, c->path) == 0) {
        snprintf(c->err, sizeof c->err, "%s:%d: %s given twice (first at "
                 "line %d)", c->path, c->line, key, old->line);
        return 0;
    }
    if (mmd_settings_put(c->s, key, value, c->path, c->line) < 0) {
        c->failed = c->line;
        return 0;
    }
    return 1;
}

int mmd_settings_read_ini(struct mmd_settings *s, const char *path,
                          char *err, size_t errlen)
{
    struct ini_ctx c = {.s = s, .path = path};
    int rc;

    c.fp = mmd_infile_open(path, MMD_INI_MAX_BYTES, NULL, err, errlen);
    if (!c.fp)
        return -1;
    rc = ini_parse_stream(line_reader, &c, on_key, &c);
    fclose(c.fp);
    if (c.err[0]) {
        snprintf(err, errlen, "%s", c.err);
        return -1;
    }
    if (c.failed) {
        snprintf(err, errlen, "%s:%d: key or value too long", path, c.failed);
        return -1;
    }
    if (rc > 0) {
        snprintf(err, errlen,
                 "%s:%d: syntax error (expected [section] or key = value)",
                 path, rc);
        return -1;
    }
    if (rc < 0) {
        snprintf(err, errlen, "%s: cannot read", path);
        return -1;
    }
    return 0;
}

int mmd_settings_read_kind(struct mmd_settings *s, const char *path,
                           const char *kind, char *err, size_t errlen)
{
    size_t n = strlen(path), lead = strlen(path);
    char *why;
    long line;

    if (mmd_settings_read_ini(s, path, err, errlen) == 0)
        return 0;
    /* "path:LINE: reason" is an error on a line */
    if (strncmp(err, path, n) != 0 || err[n] != ':' ||
        (n >= 4 && strcasecmp(path + n - 4, ".ini") == 0))
        return -1;
    line = strtol(err + lead + 1, &why, 10);
    if (why == err + lead + 1 || strncmp(why, ": ", 2) != 0)
        return -1;
    why = mmd_xstrdup(why + 2);
    if (!why)
        return -1;
    snprintf(err, errlen, "%s: not a %s file (an INI file of [section] and "
             "key = value lines; line %ld: %s)", path, kind, line, why);
    free(why);
    return -1;
}

int mmd_settings_put_arg(struct mmd_settings *s, const char *arg, char *err,
                         size_t errlen)
{
    const char *eq = strchr(arg, '=');
    char key[160];

    if (!eq || eq == arg || (size_t)(eq - arg) >= sizeof key) {
        snprintf(err, errlen, "--set expects KEY=VALUE, got '%s'", arg);
        return -1;
    }
    snprintf(key, sizeof key, "%.*s", (int)(eq - arg), arg);
    if (mmd_settings_put(s, key, eq + 1, "", 0) < 0) {
        snprintf(err, errlen, "--set %s: too long", arg);
        return -1;
    }
    return 0;
}

void mmd_setting_where(const struct mmd_setting *st, char *buf, size_t len)
{
    if (st->file[0])
        snprintf(buf, len, "%s:%d: ", st->file, st->line);
    else
        snprintf(buf, len, "command line: ");
}

int mmd_setting_fail(const struct mmd_setting *st, char *err, size_t errlen,
                     const char *fmt, ...)
{
    char where[1100];
    size_t n;
    va_list ap;

    mmd_setting_where(st, where, sizeof where);
    snprintf(err, errlen, "%s", where);
    n = strlen(err);
    va_start(ap, fmt);
    vsnprintf(err + n, errlen - n, fmt, ap);
    va_end(ap);
    return -1;
}

void mmd_setting_path(const struct mmd_setting *st, char *buf, size_t len)
{
    const char *slash = strrchr(st->file, '/');

    if (st->value[0] == '/' || strncmp(st->value, "builtin:", 8) == 0 ||
        !st->file[0] || !slash) {
        snprintf(buf, len, "%s", st->value);
        return;
    }
    snprintf(buf, len, "%.*s/%s", (int)(slash - st->file), st->file,
             st->value);
}

/* Levenshtein distance, capped for long words. */
static size_t edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b), row[161];

    if (la > 160 || lb > 160)
        return (size_t)-1;
    for (size_t j = 0; j <= lb; j++)
        row[j] = j;
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            size_t best = diag + (a[i - 1] != b[j - 1]);
            if (up + 1 < best)
                best = up + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

const char *mmd_nearest(const char *word, const char *const *candidates,
                        size_t n)
{
    const char *best = NULL;
    size_t bd = (size_t)-1, limit = strlen(word) / 3 + 2;

    for (size_t i = 0; i < n; i++) {
        size_t d = edit_distance(word, candidates[i]);
        if (d < bd) {
            bd = d;
            best = candidates[i];
        }
    }
    return bd <= limit ? best : NULL;
}

/* Does the step divide TO - FROM (to rounding), so that the last value
 * is TO? */
static int range_fits(const struct mmd_range *r)
{
    double q = (r->to - r->from) / r->step, k = round(q);

    return fabs(q - k) <= 1e-9 * fmax(1.0, k);
}

/* The step that divides the range into n steps, in the fewest digits
 * that still fit when read back. */
static void fitting_step(const struct mmd_range *r, double n, char *buf,
                         size_t len)
{
    double step = (r->to - r->from) / n;

    for (int prec = 4; prec <= 17; prec++) {
        struct mmd_range t = *r;

        snprintf(buf, len, "%.*g", prec, step);
        if (mmd_num_parse(buf, &t.step) == 0 && t.step > 0 && range_fits(&t) &&
            fabs((t.to - t.from) / t.step - n) < 0.5)
            return;
    }
}

/* The longest range text: "FROM:TO:STEP" in any sane notation fits. */
#define RANGE_TEXT_MAX 127

int mmd_range_parse(const char *text, struct mmd_range *r, char *err,
                    size_t errlen)
{
    char buf[RANGE_TEXT_MAX + 1], *p[3];
    double v[3];
    int n = 1;

    if (strlen(text) > RANGE_TEXT_MAX) {
        snprintf(err, errlen, "'%.40s...' is longer than %d characters",
                 text, RANGE_TEXT_MAX);
        return -1;
    }
    strcpy(buf, text);
    p[0] = buf;
    for (char *q = buf; *q; q++)
        if (*q == ':') {
            if (n == 3) {
                snprintf(err, errlen, "'%s' has more than three fields (is "
                         "not FROM:TO:STEP)", text);
                return -1;
            }
            *q = '\0';
            p[n++] = q + 1;
        }
    if (n == 2) {
        snprintf(err, errlen, "'%s' is not FROM:TO:STEP (or one value)", text);
        return -1;
    }
    for (int k = 0; k < n; k++)
        if (mmd_num_parse_as(p[k], MMD_NUM_BLANKS, &v[k]) < 0) {
            snprintf(err, errlen, "'%s': '%s' is not a number (expected "
                     "FROM:TO:STEP or one value)", text, p[k]);
            return -1;
        }
    if (n == 1) {
        r->from = r->to = v[0];
        r->step = 1.0;
        return 0;
    }
    if (!(v[2] > 0) || v[1] < v[0]) {
        snprintf(err, errlen, "'%s': need FROM <= TO and STEP > 0", text);
        return -1;
    }
    /* Only the count's own range here; the run caps the grid's points. */
    if ((v[1] - v[0]) / v[2] > 1e15) {
        snprintf(err, errlen, "'%s': more than 10^15 values", text);
        return -1;
    }
    r->from = v[0];
    r->to = v[1];
    r->step = v[2];
    if (!range_fits(r)) {
        char lo[64], hi[64];
        double span = v[1] - v[0], q = span / v[2];
        double n_lo = floor(q), n_hi = n_lo + 1;

        fitting_step(r, n_hi, hi, sizeof hi);
        if (n_lo < 1) {
            snprintf(err, errlen, "'%s': %.15g does not divide %.15g; the "
                     "step that fits: %s (1 step)", text, v[2], span, hi);
        } else {
            fitting_step(r, n_lo, lo, sizeof lo);
            snprintf(err, errlen, "'%s': %.15g does not divide %.15g; steps "
                     "that fit: %s (%.0f steps) or %s (%.0f steps)", text,
                     v[2], span, hi, n_hi, lo, n_lo);
        }
        return -1;
    }
    return 0;
}

size_t mmd_range_count(const struct mmd_range *r)
{
    /* Tolerate rounding as range_fits() does: -9:9:0.1 has 181 values. */
    double q = (r->to - r->from) / r->step;

    return (size_t)floor(q + 1e-9 * fmax(1.0, q)) + 1;
}

double mmd_range_value(const struct mmd_range *r, size_t i)
{
    double v = r->from + (double)i * r->step;
    /* Snap to the step grid so 0 is exactly 0 on symmetric ranges. */
    double k = nearbyint(v / r->step);
    if (fabs(v - k * r->step) < 1e-9 * r->step)
        v = k * r->step;
    return v;
}

int mmd_setting_number(const struct mmd_setting *st, double min, double max,
                       double *out, char *err, size_t errlen)
{
    char where[1100];

    mmd_setting_where(st, where, sizeof where);
    if (mmd_num_parse_as(st->value, MMD_NUM_BLANKS, out) < 0) {
        snprintf(err, errlen, "%s%s: '%s' is not a number", where, st->key,
                 st->value);
        return -1;
    }
    if (*out < min || *out > max) {
        snprintf(err, errlen, "%s%s = %s is outside [%.15g, %.15g]", where,
                 st->key, st->value, min, max);
        return -1;
    }
    return 0;
}
