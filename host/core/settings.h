/*
 * settings.h -- key/value settings gathered from INI files and the command
 * line, each remembering where it came from (file:line), so that every
 * error about a value can point at the line that set it.
 *
 * Keys are "section.key" (INI [tire.front] model = mf -> "tire.front.model").
 * A later setting of the same key replaces the earlier one: model defaults
 * < vehicle file < scenario file < --set on the command line.
 */
#ifndef MMD_SETTINGS_H
#define MMD_SETTINGS_H

#include <stddef.h>

struct mmd_setting {
    char key[128];
    char value[1024];
    char file[1024];   /* "" for the command line                */
    int line;          /* 0 for the command line                 */
    int used;          /* set once something consumed the value  */
    int vehicle;       /* from a vehicle file (mmd_settings_mark_vehicle),
                          which several models share: its keys may be
                          ones this model does not use              */
};

struct mmd_settings {
    struct mmd_setting *v;
    size_t n, cap;
};

void mmd_settings_free(struct mmd_settings *s);

/* Add or replace.  Returns 0 or -1 (too long, out of memory). */
int mmd_settings_put(struct mmd_settings *s, const char *key,
                     const char *value, const char *file, int line);

/* Mark every setting now in s as a vehicle file's (a later put of the
 * same key clears the mark). */
void mmd_settings_mark_vehicle(struct mmd_settings *s);

/* Drop a key if present. */
void mmd_settings_remove(struct mmd_settings *s, const char *key);

/* Read every key of an INI file.  Returns 0, or -1 with "file:line: reason"
 * (syntax error, line too long, a NUL byte, a key given twice, an indented
 * line after a key, which INI would take as a continuation of its value)
 * or "file: reason" (cannot open, not a regular file, too large).  Lines
 * end at LF, CR LF or CR. */
int mmd_settings_read_ini(struct mmd_settings *s, const char *path,
                          char *err, size_t errlen);

/* mmd_settings_read_ini() for a file of a kind ("scenario", "vehicle",
 * "study"): a file whose name does not end in .ini and fails on a line is
 * told as "PATH: not a KIND file (an INI file of [section] and key = value
 * lines; line N: reason)", since it is most likely another file given in
 * its place (mmd diagram README.md). */
int mmd_settings_read_kind(struct mmd_settings *s, const char *path,
                           const char *kind, char *err, size_t errlen);

/* Parse "KEY=VALUE" from the command line. */
int mmd_settings_put_arg(struct mmd_settings *s, const char *arg, char *err,
                         size_t errlen);

struct mmd_setting *mmd_settings_find(const struct mmd_settings *s,
                                      const char *key);

/* "file:line: " or "command line: " for messages about a setting. */
void mmd_setting_where(const struct mmd_setting *st, char *buf, size_t len);

/* A message about a setting into err: its "file:line: " and then fmt.
 * Returns -1, so that a reader can `return mmd_setting_fail(...)`. */
int mmd_setting_fail(const struct mmd_setting *st, char *err, size_t errlen,
                     const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Resolve a path value relative to the directory of the file that set it
 * (absolute paths and command-line values are left as they are, except
 * that "builtin:" names pass unchanged). */
void mmd_setting_path(const struct mmd_setting *st, char *buf, size_t len);

/* The candidate nearest to `word` by edit distance, or NULL if none is
 * reasonably close (for "did you mean ...?"). */
const char *mmd_nearest(const char *word, const char *const *candidates,
                        size_t n);

/* A numeric range "FROM:TO:STEP" in user units (degrees). */
struct mmd_range {
    double from, to, step;
};
int mmd_range_parse(const char *text, struct mmd_range *r, char *err,
                    size_t errlen);
size_t mmd_range_count(const struct mmd_range *r);
double mmd_range_value(const struct mmd_range *r, size_t i);

/* A number, with the setting's origin in the message on failure. */
int mmd_setting_number(const struct mmd_setting *st, double min, double max,
                       double *out, char *err, size_t errlen);

#endif
