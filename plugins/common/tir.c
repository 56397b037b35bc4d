/*
 * tir.c -- walk the lines of a .tir buffer (see tir.h).
 */
#include "tir.h"

#include <string.h>

#include "params.h"

/* Longest line we accept; real files stay under 200 characters. */
#define TIR_LINE_MAX 1024
#define TIR_NAME_MAX 128

static int is_blank(char c) { return c == ' ' || c == '\t'; }

static int is_name_char(char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
           (c >= '0' && c <= '9') || c == '_';
}

/* Trim blanks on both sides of s[0..*n) in place; returns the new start. */
static char *trim(char *s, size_t *n)
{
    while (*n > 0 && is_blank(*s)) {
        s++;
        (*n)--;
    }
    while (*n > 0 && is_blank(s[*n - 1]))
        (*n)--;
    s[*n] = '\0';
    return s;
}

/* Nonzero if s is a non-empty run of name characters. */
static int valid_name(const char *s)
{
    if (!*s)
        return 0;
    for (; *s; s++)
        if (!is_name_char(*s))
            return 0;
    return 1;
}

/* Nonzero if what follows a value is only blanks or a $comment. */
static int only_comment(const char *s)
{
    while (is_blank(*s))
        s++;
    return *s == '\0' || *s == '$';
}

/* "[NAME]" (optionally followed by a $comment) into section. */
static int parse_section(char *s, char *section, char *why, size_t whylen)
{
    char *close = strchr(s, ']');
    size_t n;
    char *name;

    if (!close || !only_comment(close + 1)) {
        param_errf(why, whylen, "malformed section header (expected [NAME])");
        return -1;
    }
    n = (size_t)(close - (s + 1));
    name = trim(s + 1, &n);
    if (!valid_name(name) || n >= TIR_NAME_MAX) {
        param_errf(why, whylen, "malformed section name '%s'", name);
        return -1;
    }
    memcpy(section, name, n + 1);
    return 0;
}

/* Split "KEY = value $comment" in place. */
static int parse_entry(char *s, char **key, char **value, int *quoted,
                       char *why, size_t whylen)
{
    char *eq = strchr(s, '=');
    char *v;
    size_t n;

    if (!eq) {
        param_errf(why, whylen, "expected KEY = value");
        return -1;
    }
    n = (size_t)(eq - s);
    *key = trim(s, &n);
    if (!valid_name(*key)) {
        param_errf(why, whylen, "malformed key '%s'", *key);
        return -1;
    }
    v = eq + 1;
    while (is_blank(*v))
        v++;
    if (*v == '\'') {
        char *close = strchr(v + 1, '\'');
        if (!close) {
            param_errf(why, whylen, "%s: unterminated string", *key);
            return -1;
        }
        if (!only_comment(close + 1)) {
            param_errf(why, whylen, "%s: text after the closing quote",
                       *key);
            return -1;
        }
        *close = '\0';
        *value = v + 1;
        *quoted = 1;
        return 0;
    }
    n = strcspn(v, "$");
    *value = trim(v, &n);
    *quoted = 0;
    if (n == 0) {
        param_errf(why, whylen, "%s has no value", *key);
        return -1;
    }
    return 0;
}

int tir_parse(const char *text, size_t len, const char *name,
              tir_entry_fn entry, void *ctx, char *err, size_t errlen)
{
    char section[TIR_NAME_MAX] = "";
    char buf[TIR_LINE_MAX];
    char why[256];
    int in_table = 0;
    int line = 0;
    size_t pos = 0;

    while (pos < len) {
        const char *nl = memchr(text + pos, '\n', len - pos);
        size_t n = nl ? (size_t)(nl - (text + pos)) : len - pos;
        char *s;

        line++;
        if (n >= sizeof buf) {
            param_errf(err, errlen, "%s:%d: line longer than %d characters",
                       name, line, TIR_LINE_MAX - 1);
            return -1;
        }
        if (memchr(text + pos, '\0', n)) {
            param_errf(err, errlen, "%s:%d: NUL byte in the line (not a "
                       "text file?)", name, line);
            return -1;
        }
        memcpy(buf, text + pos, n);
        pos += n + (nl != NULL);
        if (n > 0 && buf[n - 1] == '\r')
            n--;
        s = trim(buf, &n);
        why[0] = '\0';

        if (n == 0 || s[0] == '$' || s[0] == '!')
            continue;
        if (s[0] == '[') {
            if (parse_section(s, section, why, sizeof why) < 0)
                goto fail;
            in_table = 0;
            continue;
        }
        /* A '{' line heads a table whose rows run to the next section. */
        if (in_table || s[0] == '{') {
            in_table = 1;
            continue;
        }
        if (!section[0]) {
            param_errf(why, sizeof why, "entry before the first [SECTION]");
            goto fail;
        }
        {
            char *key, *value;
            int quoted;
            if (parse_entry(s, &key, &value, &quoted, why, sizeof why) < 0)
                goto fail;
            if (entry(ctx, section, key, value, quoted, line, why,
                      sizeof why) < 0)
                goto fail;
        }
    }
    return 0;

fail:
    param_errf(err, errlen, "%s:%d: %s", name, line, why);
    return -1;
}
