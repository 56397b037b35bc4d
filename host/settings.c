/*
 * settings.c -- INI and command-line settings with their origins
 * (see settings.h).  Parsing is libinih's; we only count lines, because
 * Debian's inih is built without line numbers in the handler.
 */
#include "settings.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
            size_t cap = s->cap ? 2 * s->cap : 64;
            struct mmd_setting *v = realloc(s->v, cap * sizeof *v);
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
    return 0;
}

struct ini_ctx {
    struct mmd_settings *s;
    FILE *fp;
    const char *path;
    int line;
    int too_long;   /* line number of an over-long line, or 0 */
    int failed;     /* out of memory or value too long        */
};

/* fgets-like reader that counts lines and refuses to split one. */
static char *line_reader(char *str, int num, void *stream)
{
    struct ini_ctx *c = stream;
    int ch, k = 0;

    if (c->too_long)
        return NULL;
    while ((ch = fgetc(c->fp)) != EOF) {
        if (k < num - 2)
            str[k++] = (char)ch;
        else if (ch != '\n' && ch != '\r') {
            c->too_long = c->line + 1;
            return NULL;
        }
        if (ch == '\n')
            break;
    }
    if (k == 0 && ch == EOF)
        return NULL;
    str[k] = '\0';
    c->line++;
    return str;
}

static int on_key(void *user, const char *section, const char *name,
                       const char *value)
{
    struct ini_ctx *c = user;
    char key[160];

    if (section[0])
        snprintf(key, sizeof key, "%s.%s", section, name);
    else
        snprintf(key, sizeof key, "%s", name);
    if (mmd_settings_put(c->s, key, value, c->path, c->line) < 0) {
        c->failed = c->line;
        return 0;
    }
    return 1;
}

int mmd_settings_read_ini(struct mmd_settings *s, const char *path,
                          char *err, size_t errlen)
{
    struct ini_ctx c = {s, NULL, path, 0, 0, 0};
    int rc;

    c.fp = fopen(path, "r");
    if (!c.fp) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    rc = ini_parse_stream(line_reader, &c, on_key, &c);
    fclose(c.fp);
    if (c.too_long) {
        snprintf(err, errlen, "%s:%d: line longer than %d characters", path,
                 c.too_long, INI_MAX_LINE - 3);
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

static int parse_double(const char *s, double *out)
{
    char *end;

    errno = 0;
    *out = strtod(s, &end);
    while (*end == ' ' || *end == '\t')
        end++;
    return end != s && *end == '\0' && errno != ERANGE && isfinite(*out);
}

int mmd_range_parse(const char *text, struct mmd_range *r, char *err,
                    size_t errlen)
{
    char buf[128], *p[3], *save = NULL;
    double v[3];
    int n = 0;

    snprintf(buf, sizeof buf, "%s", text);
    for (char *tok = strtok_r(buf, ":", &save); tok && n < 3;
         tok = strtok_r(NULL, ":", &save))
        p[n++] = tok;
    if (n == 1 && parse_double(p[0], &v[0])) {
        r->from = r->to = v[0];
        r->step = 1.0;
        return 0;
    }
    if (n != 3 || strtok_r(NULL, ":", &save) || !parse_double(p[0], &v[0]) ||
        !parse_double(p[1], &v[1]) || !parse_double(p[2], &v[2])) {
        snprintf(err, errlen, "'%s' is not FROM:TO:STEP (or one value)", text);
        return -1;
    }
    if (!(v[2] > 0) || v[1] < v[0]) {
        snprintf(err, errlen, "'%s': need FROM <= TO and STEP > 0", text);
        return -1;
    }
    if ((v[1] - v[0]) / v[2] > 1e6) {
        snprintf(err, errlen, "'%s': more than a million values", text);
        return -1;
    }
    r->from = v[0];
    r->to = v[1];
    r->step = v[2];
    return 0;
}

size_t mmd_range_count(const struct mmd_range *r)
{
    /* Tolerate rounding: -9:9:0.1 has 181 values. */
    return (size_t)floor((r->to - r->from) / r->step + 1e-9) + 1;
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
    if (!parse_double(st->value, out)) {
        snprintf(err, errlen, "%s%s: '%s' is not a number", where, st->key,
                 st->value);
        return -1;
    }
    if (*out < min || *out > max) {
        snprintf(err, errlen, "%s%s = %g is outside [%g, %g]", where, st->key,
                 *out, min, max);
        return -1;
    }
    return 0;
}
