/*
 * report.c -- report.html from an output folder's own files (see
 * report.h).
 *
 * The page is four parts: the style (picture/style.h's CSS custom
 * properties, then report.css), one JSON document of the folder's
 * numbers, and report.js, which draws them.  The JSON files go in as they
 * are (checked to parse: the bytes the run wrote), the CSV files as
 * columns (a number as the double the cell reads as, in its shortest
 * exact form; an empty, nan or inf cell as null; any other cell, and
 * every cell of a column "id", as its text).  Nothing is computed here: every number the page shows is one
 * of the files'.
 */
#include "report/report.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "base/atomic.h"
#include "base/infile.h"
#include "base/json.h"
#include "base/log.h"
#include "base/mem.h"
#include "base/num.h"
#include "base/version.h"
#include "picture/style.h"
#include "report/report_assets.h"

/* Largest CSV embedded: a paper-grid mmd.csv is about 3 MB, a study of a
 * few thousand cases about as much. */
#define REPORT_CSV_MAX_BYTES (256u << 20)
/* Files listed from a folder (links): more are left out. */
#define REPORT_MAX_FILES 400
/* Largest study.csv or study.json read (a line at a time): a million
 * cases are some 300 MB and 1 GB. */
#define REPORT_STUDY_CSV_MAX_BYTES ((size_t)4 << 30)
/* Diagrams of one comparison (picture/compare.h's MMD_COMPARE_MAX). */
#define MAX_COMPARED 16

/* The columns of mmd.csv the page uses (the rest are in the file). */
static const char *const diagram_columns[] = {
    "delta_deg", "handwheel_deg", "beta_deg", "ay_g", "cn", "converged",
    "status", NULL};

static void path_of(char *buf, size_t len, const char *dir, const char *name)
{
    snprintf(buf, len, "%.4000s/%.390s", dir, name);
}

static int exists(const char *dir, const char *name)
{
    char path[4400];
    struct stat st;

    path_of(path, sizeof path, dir, name);
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* dir/name as the file's own JSON text (checked to parse), or JSON null
 * when the file is not there and not required. */
static cJSON *json_file(const char *dir, const char *name, int required,
                        char *err, size_t errlen)
{
    char path[4400];
    char *text;
    cJSON *parsed, *raw;

    path_of(path, sizeof path, dir, name);
    if (!required && !exists(dir, name))
        return cJSON_CreateNull();
    if (!(text = mmd_infile_read(path, MMD_JSON_MAX_BYTES, NULL, err,
                                 errlen)))
        return NULL;
    if (!(parsed = cJSON_Parse(text))) {
        mmd_errf(err, errlen, "%s: not JSON", path);
        free(text);
        return NULL;
    }
    cJSON_Delete(parsed);
    raw = cJSON_CreateRaw(text);
    free(text);
    if (!raw)
        mmd_nomem_printf(err, errlen, "out of memory reading %s", path);
    return raw;
}

/* Whether t[0..n) is a number as JSON writes one (RFC 8259: -? int frac?
 * exp?), so that a CSV cell in that form goes into the page as it is. */
static int json_number(const char *t, size_t n)
{
    size_t i = 0, d;

    if (i < n && t[i] == '-')
        i++;
    if (i < n && t[i] == '0')
        i++;
    else if (i < n && t[i] >= '1' && t[i] <= '9')
        while (i < n && t[i] >= '0' && t[i] <= '9')
            i++;
    else
        return 0;
    if (i < n && t[i] == '.') {
        for (d = ++i; i < n && t[i] >= '0' && t[i] <= '9'; i++)
            ;
        if (i == d)
            return 0;
    }
    if (i < n && (t[i] == 'e' || t[i] == 'E')) {
        i++;
        if (i < n && (t[i] == '+' || t[i] == '-'))
            i++;
        for (d = i; i < n && t[i] >= '0' && t[i] <= '9'; i++)
            ;
        if (i == d)
            return 0;
    }
    return i == n;
}

/* One CSV cell (text[0..n)) as a JSON value; as_text keeps a number's
 * text (a study case's id is 16 hex digits, some all decimal).  A number
 * already in JSON's form goes in as its text (the CSV's digits, read back
 * exactly), without printing it again; others (nan, inf) are null. */
static cJSON *cell(const char *text, size_t n, int as_text)
{
    char buf[128];
    double v;

    if (n == 0)
        return cJSON_CreateNull();
    if (n < sizeof buf) {
        memcpy(buf, text, n);
        buf[n] = '\0';
        if (!as_text && json_number(buf, n)) {
            /* finite unless it overflows a double (1e999): then null */
            if (mmd_num_parse_as(buf, MMD_NUM_NONFINITE, &v) == 0 &&
                isfinite(v))
                return cJSON_CreateRaw(buf);
            return cJSON_CreateNull();
        }
        if (!as_text && mmd_num_parse_as(buf, MMD_NUM_NONFINITE, &v) == 0)
            return isfinite(v) ? mmd_json_number(v) : cJSON_CreateNull();
        return cJSON_CreateString(buf);
    }
    {
        char *s = mmd_xstrndup(text, n);
        cJSON *c = s ? cJSON_CreateString(s) : NULL;
        free(s);
        return c;
    }
}

/* The next field of a CSV line at *p (RFC 4180 quotes allowed), into
 * buf (len bytes, NUL-terminated); *p moves past it and its comma.
 * Returns the field's length, or (size_t)-1 at the end of the line. */
static size_t next_field(const char **p, char *buf, size_t len, int *more)
{
    const char *s = *p;
    size_t n = 0;

    if (!*more)
        return (size_t)-1;
    if (*s == '"') {
        for (s++; *s && !(*s == '"' && s[1] != '"'); s++) {
            if (*s == '"')
                s++;
            if (n + 1 < len)
                buf[n++] = *s;
        }
        if (*s == '"')
            s++;
    }
    for (; *s && *s != ',' && *s != '\n' && *s != '\r'; s++)
        if (n + 1 < len)
            buf[n++] = *s;
    buf[n] = '\0';
    *more = *s == ',';
    *p = *s == ',' ? s + 1 : s;
    return n;
}

static int wanted(const char *name, const char *const *keep)
{
    if (!keep)
        return 1;
    for (; *keep; keep++)
        if (strcmp(*keep, name) == 0)
            return 1;
    return 0;
}

/* dir/name as {"columns": [header...], "rows": n, "data": {header:
 * [cell...]}}, only the columns in keep (NULL-terminated; NULL: all), or
 * JSON null when the file is not there and not required. */
static cJSON *csv_file(const char *dir, const char *name,
                       const char *const *keep, int required, char *err,
                       size_t errlen)
{
    enum { MAX_COLS = 512 };
    char path[4400], field[4096];
    cJSON *cols[MAX_COLS] = {0};
    unsigned char text_col[MAX_COLS] = {0};
    char *text;
    const char *p;
    cJSON *out, *names, *data;
    size_t n_cols = 0, rows = 0;
    int more = 1;

    path_of(path, sizeof path, dir, name);
    if (!required && !exists(dir, name))
        return cJSON_CreateNull();
    if (!(text = mmd_infile_read(path, REPORT_CSV_MAX_BYTES, NULL, err,
                                 errlen)))
        return NULL;
    out = cJSON_CreateObject();
    names = cJSON_AddArrayToObject(out, "columns");
    data = cJSON_AddObjectToObject(out, "data");
    p = text;
    while (n_cols < MAX_COLS && next_field(&p, field, sizeof field, &more) !=
                                    (size_t)-1) {
        if (wanted(field, keep)) {
            cJSON_AddItemToArray(names, cJSON_CreateString(field));
            cols[n_cols] = cJSON_AddArrayToObject(data, field);
            text_col[n_cols] = strcmp(field, "id") == 0;
        }
        n_cols++;
    }
    if (!n_cols) {
        mmd_errf(err, errlen, "%s: no header row", path);
        free(text);
        cJSON_Delete(out);
        return NULL;
    }
    while (*p && *p != '\n')
        p++;
    while (*p == '\n' || *p == '\r') {
        while (*p == '\n' || *p == '\r')
            p++;
        if (!*p)
            break;
        more = 1;
        for (size_t k = 0; k < n_cols; k++) {
            size_t n = next_field(&p, field, sizeof field, &more);
            if (cols[k])
                cJSON_AddItemToArray(cols[k], n == (size_t)-1
                                                  ? cJSON_CreateNull()
                                                  : cell(field, n,
                                                         text_col[k]));
        }
        while (*p && *p != '\n')
            p++;
        rows++;
    }
    free(text);
    cJSON_AddNumberToObject(out, "rows", (double)rows);
    return out;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The files a user may open from the page: dir's .csv, .json, .md, .svg
 * and .png files and those of its folders one level down (plots/, mmd/,
 * a comparison's model folders; not a study's cases/), sorted. */
static cJSON *file_list(const char *dir)
{
    static const char *const kinds[] = {".csv", ".json", ".md", ".svg",
                                        ".png"};
    char *names[REPORT_MAX_FILES];
    size_t n = 0;
    cJSON *arr = cJSON_CreateArray();

    for (int depth = 0; depth < 2; depth++) {
        DIR *top = opendir(dir);
        struct dirent *e;

        if (!top)
            break;
        while ((e = readdir(top)) && n < REPORT_MAX_FILES) {
            char sub[4400];
            struct stat st;

            if (e->d_name[0] == '.')
                continue;
            path_of(sub, sizeof sub, dir, e->d_name);
            if (stat(sub, &st) < 0)
                continue;
            if (depth == 0 && S_ISREG(st.st_mode)) {
                const char *dot = strrchr(e->d_name, '.');
                for (size_t k = 0; dot && k < sizeof kinds / sizeof *kinds;
                     k++)
                    if (strcmp(dot, kinds[k]) == 0) {
                        if ((names[n] = mmd_xstrdup(e->d_name)))
                            n++;
                        break;
                    }
            } else if (depth == 1 && S_ISDIR(st.st_mode) &&
                       strcmp(e->d_name, "cases") != 0) {
                DIR *in = opendir(sub);
                struct dirent *f;

                while (in && (f = readdir(in)) && n < REPORT_MAX_FILES) {
                    const char *dot = strrchr(f->d_name, '.');
                    char both[600];

                    if (f->d_name[0] == '.' || !dot)
                        continue;
                    for (size_t k = 0; k < sizeof kinds / sizeof *kinds; k++)
                        if (strcmp(dot, kinds[k]) == 0) {
                            snprintf(both, sizeof both, "%.250s/%.250s",
                                     e->d_name, f->d_name);
                            if ((names[n] = mmd_xstrdup(both)))
                                n++;
                            break;
                        }
                }
                if (in)
                    closedir(in);
            }
        }
        closedir(top);
    }
    qsort(names, n, sizeof *names, by_name);
    for (size_t k = 0; k < n; k++) {
        cJSON_AddItemToArray(arr, cJSON_CreateString(names[k]));
        free(names[k]);
    }
    return arr;
}

/* The words of style.h the page writes on axes and legends. */
static cJSON *words(void)
{
    cJSON *w = cJSON_CreateObject();

    cJSON_AddStringToObject(w, "ay", MMD_WORD_AY);
    cJSON_AddStringToObject(w, "ax", MMD_WORD_AX);
    cJSON_AddStringToObject(w, "cn", MMD_WORD_CN);
    cJSON_AddStringToObject(w, "delta_lines", MMD_WORD_DELTA_LINES);
    cJSON_AddStringToObject(w, "beta_lines", MMD_WORD_BETA_LINES);
    cJSON_AddStringToObject(w, "trim", MMD_WORD_TRIM);
    cJSON_AddStringToObject(w, "front", MMD_WORD_FRONT);
    cJSON_AddStringToObject(w, "rear", MMD_WORD_REAR);
    cJSON_AddStringToObject(w, "maxay", MMD_WORD_MAXAY);
    cJSON_AddStringToObject(w, "maneuver", MMD_WORD_MANEUVER);
    cJSON_AddStringToObject(w, "time", MMD_WORD_TIME);
    cJSON_AddStringToObject(w, "x", MMD_WORD_X);
    cJSON_AddStringToObject(w, "y", MMD_WORD_Y);
    return w;
}

/* A diagram as the page draws it: run.json, metrics.json (null where a
 * folder has none: a maneuver's mmd/, a run where no point converged)
 * and mmd.csv's columns. */
static cJSON *diagram_object(const char *dir, char *err, size_t errlen)
{
    cJSON *o = cJSON_CreateObject(), *x;

    if (!(x = json_file(dir, "run.json", 1, err, errlen)))
        goto fail;
    cJSON_AddItemToObject(o, "run", x);
    if (!(x = json_file(dir, "metrics.json", 0, err, errlen)))
        goto fail;
    cJSON_AddItemToObject(o, "metrics", x);
    if (!(x = csv_file(dir, "mmd.csv", diagram_columns, 1, err, errlen)))
        goto fail;
    cJSON_AddItemToObject(o, "points", x);
    return o;
fail:
    cJSON_Delete(o);
    return NULL;
}

static int compare_names(const char *dir, char names[][256], int max,
                         char *err, size_t errlen);

/* Text into the page, with what would end a <script> element or start a
 * tag made harmless: '<' as \u003c (inside a JSON string, where alone it
 * can be) or, in HTML text, &lt;, with '&' as &amp;. */
static void put_json(struct mmd_atomic_file *af, const char *s)
{
    for (const char *p = s; *p; p++) {
        const char *q = strchr(p, '<');
        if (!q) {
            mmd_atomic_printf(af, "%s", p);
            return;
        }
        mmd_atomic_printf(af, "%.*s\\u003c", (int)(q - p), p);
        p = q;
    }
}

static void put_html(struct mmd_atomic_file *af, const char *s)
{
    for (; *s; s++)
        switch (*s) {
        case '<': mmd_atomic_printf(af, "&lt;"); break;
        case '>': mmd_atomic_printf(af, "&gt;"); break;
        case '&': mmd_atomic_printf(af, "&amp;"); break;
        case '"': mmd_atomic_printf(af, "&quot;"); break;
        default: mmd_atomic_printf(af, "%c", *s);
        }
}

static const char *asset(const char *name)
{
    for (const struct mmd_report_asset *a = mmd_report_assets; a->name; a++)
        if (strcmp(a->name, name) == 0)
            return a->data;
    return "";
}

/* doc (which this deletes) into dir/report.html with the page around
 * it. */
/* A member of the page's data written straight into the page (a large
 * table, streamed from its file): called after `"name":`; returns 0, or
 * -1 with a message. */
struct streamed {
    const char *name;
    int (*put)(struct mmd_atomic_file *af, const char *dir, char *err,
               size_t errlen);
};

static int write_page(const char *dir, const char *kind, const char *shown,
                      cJSON *doc, const struct streamed *more, char *err,
                      size_t errlen)
{
    struct mmd_atomic_file af;
    char path[4400], *css, *text;
    size_t n;

    cJSON_AddItemToObject(doc, "kind", cJSON_CreateString(kind));
    cJSON_AddItemToObject(doc, "title", cJSON_CreateString(shown));
    cJSON_AddItemToObject(doc, "mmd_version",
                          cJSON_CreateString(mmd_version()));
    cJSON_AddItemToObject(doc, "words", words());
    cJSON_AddItemToObject(doc, "files", file_list(dir));
    text = mmd_nomem_seen() ? NULL : cJSON_PrintUnformatted(doc);
    cJSON_Delete(doc);
    n = mmd_style_css(NULL, 0);
    css = mmd_xmalloc(n + 1);
    if (!text || !css) {
        cJSON_free(text);
        free(css);
        mmd_nomem_printf(err, errlen, "out of memory writing %s/%s", dir,
                         MMD_REPORT_FILE);
        return -1;
    }
    mmd_style_css(css, n + 1);
    path_of(path, sizeof path, dir, MMD_REPORT_FILE);
    if (mmd_atomic_open(&af, path, err, errlen) < 0) {
        cJSON_free(text);
        free(css);
        return -1;
    }
    mmd_atomic_printf(&af,
                      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n"
                      "<meta charset=\"utf-8\">\n"
                      "<meta name=\"viewport\" content=\"width=device-width, "
                      "initial-scale=1\">\n"
                      "<meta name=\"generator\" content=\"mmd %s\">\n"
                      "<title>mmd %s: ",
                      mmd_version(), kind);
    put_html(&af, shown);
    mmd_atomic_printf(&af, "</title>\n<style>\n:root{%s}\n%s</style>\n"
                      "</head>\n<body>\n<main id=\"app\"><noscript>This "
                      "report draws with JavaScript; its numbers are in the "
                      "CSV and JSON files beside it.</noscript></main>\n"
                      "<script type=\"application/json\" id=\"mmd-data\">",
                      css, asset("report.css"));
    if (more) {
        /* the object without its closing brace, then the streamed member */
        size_t len = strlen(text);
        if (len && text[len - 1] == '}')
            text[len - 1] = '\0';
        put_json(&af, text);
        mmd_atomic_printf(&af, "%s\"%s\":", len > 2 ? "," : "", more->name);
        if (more->put(&af, dir, err, errlen) < 0) {
            mmd_atomic_abort(&af);
            cJSON_free(text);
            free(css);
            return -1;
        }
        mmd_atomic_printf(&af, "}");
    } else {
        put_json(&af, text);
    }
    mmd_atomic_printf(&af, "</script>\n<script>\n%s</script>\n</body>\n"
                      "</html>\n", asset("report.js"));
    cJSON_free(text);
    free(css);
    return mmd_atomic_commit(&af, err, errlen);
}

int mmd_report_diagram(const char *dir, const char *shown, char *err,
                       size_t errlen)
{
    cJSON *doc = cJSON_CreateObject(), *d;

    /* metrics.json is missing where no point converged */
    if (!(d = diagram_object(dir, err, errlen))) {
        cJSON_Delete(doc);
        return -1;
    }
    cJSON_AddItemToObject(doc, "diagram", d);
    return write_page(dir, "diagram", shown, doc, NULL, err, errlen);
}

int mmd_report_compare(const char *dir, const char *shown,
                       const char *const *dirs, size_t n, char *err,
                       size_t errlen)
{
    char names[MAX_COMPARED][256];
    cJSON *doc, *list, *x;
    int named = compare_names(dir, names, MAX_COMPARED, err, errlen);

    if (named < 0)
        return -1;
    if ((size_t)named != n) {
        mmd_errf(err, errlen, "%s/compare.csv: %d diagrams, not %zu", dir,
                 named, n);
        return -1;
    }
    doc = cJSON_CreateObject();

    if (!(x = csv_file(dir, "compare.csv", NULL, 1, err, errlen))) {
        cJSON_Delete(doc);
        return -1;
    }
    cJSON_AddItemToObject(doc, "compare", x);
    list = cJSON_AddArrayToObject(doc, "diagrams");
    for (size_t k = 0; k < n; k++) {
        cJSON *d = diagram_object(dirs[k], err, errlen);
        if (!d) {
            cJSON_Delete(doc);
            return -1;
        }
        cJSON_AddStringToObject(d, "name", names[k]);
        cJSON_AddItemToArray(list, d);
    }
    return write_page(dir, "compare", shown, doc, NULL, err, errlen);
}

int mmd_report_maneuver(const char *dir, const char *shown,
                        const char *mmd_dir, char *err, size_t errlen)
{
    static const char *const json[] = {"run.json", "maneuver.json",
                                       "ssab.json"};
    char own[4200];
    cJSON *doc = cJSON_CreateObject(), *x;

    for (size_t k = 0; k < sizeof json / sizeof *json; k++) {
        char key[32];
        if (!(x = json_file(dir, json[k], 1, err, errlen)))
            goto fail;
        snprintf(key, sizeof key, "%.*s", (int)(strlen(json[k]) - 5),
                 json[k]);
        cJSON_AddItemToObject(doc, key, x);
    }
    if (!(x = csv_file(dir, "trajectory.csv", NULL, 1, err, errlen)))
        goto fail;
    cJSON_AddItemToObject(doc, "trajectory", x);
    if (!mmd_dir) {
        path_of(own, sizeof own, dir, "mmd");
        mmd_dir = own;
    }
    if (!(x = diagram_object(mmd_dir, err, errlen)))
        goto fail;
    cJSON_AddItemToObject(doc, "diagram", x);
    return write_page(dir, "maneuver", shown, doc, NULL, err, errlen);
fail:
    cJSON_Delete(doc);
    return -1;
}

/* A JSON string for s (n bytes), '<' escaped so that no text ends the
 * page's <script>. */
static void put_json_string(struct mmd_atomic_file *af, const char *t,
                            size_t n)
{
    mmd_atomic_printf(af, "\"");
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)t[i];
        if (c == '"' || c == '\\')
            mmd_atomic_printf(af, "\\%c", c);
        else if (c < 0x20 || c == '<')
            mmd_atomic_printf(af, "\\u%04x", c);
        else
            mmd_atomic_printf(af, "%c", c);
    }
    mmd_atomic_printf(af, "\"");
}

/* One CSV cell as JSON, as cell() makes it, written into the page. */
static void put_cell(struct mmd_atomic_file *af, const char *text, size_t n,
                     int as_text)
{
    cJSON *c = cell(text, n, as_text);
    char *j = c && !cJSON_IsString(c) ? cJSON_PrintUnformatted(c) : NULL;

    if (j)
        mmd_atomic_printf(af, "%s", j);
    else
        put_json_string(af, text, n);
    cJSON_free(j);
    cJSON_Delete(c);
}

/* study.csv as csv_file() gives it ({"columns", "data", "rows"}), written
 * into the page a column at a time, each a pass over the file: a study's
 * report holds one line of it at a time, whatever the number of cases. */
static int put_cases(struct mmd_atomic_file *af, const char *dir, char *err,
                     size_t errlen)
{
    enum { MAX_COLS = 512 };
    char path[4400], field[4096], *line = NULL;
    size_t cap = 0, n_cols = 0, rows = 0;
    int text_col[MAX_COLS] = {0}, more = 1;
    const char *p;
    FILE *f;
    long body;

    path_of(path, sizeof path, dir, "study.csv");
    if (!(f = mmd_infile_open(path, REPORT_STUDY_CSV_MAX_BYTES, NULL, err,
                              errlen)))
        return -1;
    if (getline(&line, &cap, f) < 0) {
        mmd_errf(err, errlen, "%s: no header row", path);
        goto fail;
    }
    mmd_atomic_printf(af, "{\"columns\":[");
    for (p = line; n_cols < MAX_COLS &&
                   next_field(&p, field, sizeof field, &more) != (size_t)-1;
         n_cols++) {
        mmd_atomic_printf(af, n_cols ? "," : "");
        put_json_string(af, field, strlen(field));
        text_col[n_cols] = strcmp(field, "id") == 0;
    }
    mmd_atomic_printf(af, "],\"data\":{");
    body = ftell(f);
    for (size_t k = 0; k < n_cols; k++) {
        more = 1;
        p = line;
        for (size_t i = 0; i <= k; i++)
            next_field(&p, field, sizeof field, &more);
        if (fseek(f, body, SEEK_SET) != 0) {
            mmd_errf(err, errlen, "%s: %s", path, strerror(errno));
            goto fail;
        }
        mmd_atomic_printf(af, k ? "," : "");
        put_json_string(af, field, strlen(field));
        mmd_atomic_printf(af, ":[");
        {
            char *row = NULL;
            size_t rcap = 0, r = 0;
            while (getline(&row, &rcap, f) > 0) {
                size_t n = 0;
                if (row[0] == '\n' || row[0] == '\r')
                    continue;
                more = 1;
                p = row;
                for (size_t i = 0; i <= k; i++)
                    n = next_field(&p, field, sizeof field, &more);
                mmd_atomic_printf(af, r ? "," : "");
                if (n == (size_t)-1)
                    mmd_atomic_printf(af, "null");
                else
                    put_cell(af, field, n, text_col[k]);
                r++;
            }
            free(row);
            rows = r;
        }
        mmd_atomic_printf(af, "]");
    }
    mmd_atomic_printf(af, "},\"rows\":%zu}", rows);
    if (ferror(f)) {
        mmd_errf(err, errlen, "%s: read error", path);
        goto fail;
    }
    free(line);
    fclose(f);
    return 0;
fail:
    free(line);
    fclose(f);
    return -1;
}

/* study.json without its cases, and their count: mmd writes it as its
 * head up to `"cases":[`, one case a line, then `],` and the rest.  Read
 * a line at a time, so that a study of a million cases is not parsed (or
 * embedded) whole. */
static cJSON *study_head(const char *dir, char *err, size_t errlen)
{
    static const char mark[] = "\"cases\":[";
    char path[4400], *line = NULL, *text = NULL;
    size_t cap = 0, n_cases = 0, head_len;
    ssize_t len;
    cJSON *out = NULL;
    FILE *f;
    int in_cases = 1;

    path_of(path, sizeof path, dir, "study.json");
    if (!(f = mmd_infile_open(path, REPORT_STUDY_CSV_MAX_BYTES, NULL, err,
                              errlen)))
        return NULL;
    len = getline(&line, &cap, f);
    if (len < (ssize_t)sizeof mark || !strstr(line, mark)) {
        mmd_errf(err, errlen, "%s: not a study.json as mmd writes it (its "
                 "cases a line each after \"cases\":[)", path);
        goto done;
    }
    head_len = (size_t)(strstr(line, mark) - line);
    text = mmd_xmalloc(head_len + 64);
    if (!text) {
        mmd_nomem_printf(err, errlen, "out of memory reading %s", path);
        goto done;
    }
    memcpy(text, line, head_len);
    while ((len = getline(&line, &cap, f)) > 0 && in_cases) {
        if (line[0] == ']')
            in_cases = 0;
        else if (line[0] == '{')
            n_cases++;
    }
    snprintf(text + head_len, 64, "\"case_count\":%zu}", n_cases);
    if (!(out = cJSON_Parse(text)))
        mmd_errf(err, errlen, "%s: not JSON", path);
done:
    free(text);
    free(line);
    fclose(f);
    return out;
}

int mmd_report_study(const char *dir, const char *shown, char *err,
                     size_t errlen)
{
    static const struct streamed cases = {"cases", put_cases};
    cJSON *doc = cJSON_CreateObject(), *x;

    if (!(x = study_head(dir, err, errlen)))
        goto fail;
    cJSON_AddItemToObject(doc, "study", x);
    if (!(x = csv_file(dir, "sensitivity.csv", NULL, 0, err, errlen)))
        goto fail;
    cJSON_AddItemToObject(doc, "sensitivity", x);
    return write_page(dir, "study", shown, doc, &cases, err, errlen);
fail:
    cJSON_Delete(doc);
    return -1;
}

/* The diagrams' names in compare.csv's header (metric, unit, the n
 * diagrams, the n - 1 differences from the first): how many, at most
 * max, or -1 with a message. */
static int compare_names(const char *dir, char names[][256], int max,
                         char *err, size_t errlen)
{
    char path[4400], line[8192], field[256], all[2 * MAX_COMPARED + 1][256];
    const char *p = line;
    FILE *f;
    int n = 0, cols = 0, more = 1;

    path_of(path, sizeof path, dir, "compare.csv");
    if (!(f = mmd_infile_open(path, REPORT_CSV_MAX_BYTES, NULL, err, errlen)))
        return -1;
    if (!fgets(line, sizeof line, f))
        line[0] = '\0';
    fclose(f);
    while (cols < 2 * MAX_COMPARED + 1 &&
           next_field(&p, field, sizeof field, &more) != (size_t)-1)
        snprintf(all[cols++], 256, "%s", field);
    for (int k = 2; k < 2 + (cols - 1) / 2 && n < max; k++)
        snprintf(names[n++], 256, "%s", all[k]);
    if (n < 2) {
        mmd_errf(err, errlen, "%s: compare.csv names fewer than two "
                 "diagrams", path);
        return -1;
    }
    return n;
}

/* The folders of a comparison in dir: dir/NAME for each diagram NAME of
 * compare.csv where that holds mmd.csv (a multi-model scenario's
 * folder), else the path compare.md lists for it ("- **NAME**: PATH
 * (...").  Returns how many, or -1 with a message. */
static int compare_inputs(const char *dir, char paths[][4096], int max,
                          char *err, size_t errlen)
{
    char names[MAX_COMPARED][256], path[4400], *md;
    int n = compare_names(dir, names, max, err, errlen);

    if (n < 0)
        return -1;
    path_of(path, sizeof path, dir, "compare.md");
    md = mmd_infile_read(path, MMD_JSON_MAX_BYTES, NULL, err, errlen);
    for (int k = 0; k < n; k++) {
        char own[4400], key[300];
        const char *at;

        path_of(own, sizeof own, dir, names[k]);
        snprintf(paths[k], 4096, "%.4095s", own);
        if (exists(own, "mmd.csv"))
            continue;
        snprintf(key, sizeof key, "- **%.255s**: ", names[k]);
        if (md && (at = strstr(md, key))) {
            const char *end;
            at += strlen(key);
            end = strstr(at, " (");
            if (end && (size_t)(end - at) < 4096)
                snprintf(paths[k], 4096, "%.*s", (int)(end - at), at);
        }
    }
    free(md);
    return n;
}

int mmd_report_folder(const char *dir, char *err, size_t errlen)
{
    if (exists(dir, "study.json"))
        return mmd_report_study(dir, dir, err, errlen);
    if (exists(dir, "maneuver.json")) {
        /* the MMD the margins were read off: dir/mmd when built, else
         * the folder ssab.json names, if it is still there */
        char path[4400], *text, given[4096] = "";
        cJSON *ssab, *src;

        path_of(path, sizeof path, dir, "ssab.json");
        text = mmd_infile_read(path, MMD_JSON_MAX_BYTES, NULL, err, errlen);
        ssab = text ? cJSON_Parse(text) : NULL;
        src = cJSON_GetObjectItem(cJSON_GetObjectItem(ssab, "mmd"), "source");
        if (cJSON_IsString(src) && strcmp(src->valuestring, "built") != 0)
            snprintf(given, sizeof given, "%s", src->valuestring);
        cJSON_Delete(ssab);
        free(text);
        return mmd_report_maneuver(dir, dir,
                                   given[0] && exists(given, "mmd.csv")
                                       ? given
                                       : NULL,
                                   err, errlen);
    }
    if (exists(dir, "compare.csv")) {
        static char paths[MAX_COMPARED][4096];
        const char *pp[MAX_COMPARED];
        int n = compare_inputs(dir, paths, MAX_COMPARED, err, errlen);

        if (n < 0)
            return -1;
        for (int k = 0; k < n; k++)
            pp[k] = paths[k];
        return mmd_report_compare(dir, dir, pp, (size_t)n, err, errlen);
    }
    if (exists(dir, "mmd.csv"))
        return mmd_report_diagram(dir, dir, err, errlen);
    mmd_errf(err, errlen,
             "%s: no mmd output here (mmd.csv, compare.csv, maneuver.json or "
             "study.json)",
             dir);
    return -1;
}
