/*
 * plugin_new.c -- `mmd plugin new NAME [-o DIR]`: a ready plugin folder,
 * DIR/NAME.c (the template compiled into mmd, renamed) and DIR/Makefile
 * (built against the installed kit through `pkg-config mmd-plugin`).
 */
#include "plugin/plugin_new.h"
#include "base/log.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "base/atomic.h"
#include "plugin/sdk_files.h"
#include "base/mem.h"

const struct mmd_sdk_file *mmd_sdk_file(const char *name)
{
    for (const struct mmd_sdk_file *f = mmd_sdk_files; f->name; f++)
        if (strcmp(f->name, name) == 0)
            return f;
    return NULL;
}

/* A plugin name becomes a C file name, a descriptor name and a make
 * target: [a-z_][a-z0-9_]*, at most 64 characters. */
static int valid_name(const char *s)
{
    size_t n = strlen(s);

    if (n == 0 || n > 64 || !((s[0] >= 'a' && s[0] <= 'z') || s[0] == '_'))
        return 0;
    return strspn(s, "abcdefghijklmnopqrstuvwxyz0123456789_") == n;
}

/* The template's identity lines and what they become; each must occur in
 * the template exactly as written (a test creates a plugin and checks its
 * name), so an edit of the template cannot silently break this. */
struct edit {
    const char *from;
    char to[160];
};

/* The edit that matches at p, or -1. */
static int edit_at(const char *p, const struct edit *e, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (strncmp(p, e[k].from, strlen(e[k].from)) == 0)
            return (int)k;
    return -1;
}

/* text with every edit applied, malloc'ed; NULL with a message if an edit's
 * text is missing from the template. */
static char *rename_template(const char *text, const struct edit *e,
                             size_t n, char *err, size_t errlen)
{
    size_t len = 1;
    char *out, *q;
    int k;

    for (size_t j = 0; j < n; j++)
        if (!strstr(text, e[j].from)) {
            snprintf(err, errlen, "the template compiled into mmd has no "
                     "'%s' (mmd was built with an edited template)",
                     e[j].from);
            return NULL;
        }
    /* two passes: the length, then the text */
    for (const char *p = text; *p;)
        if ((k = edit_at(p, e, n)) >= 0) {
            len += strlen(e[k].to);
            p += strlen(e[k].from);
        } else {
            len++;
            p++;
        }
    out = q = mmd_xmalloc(len);
    if (!out) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return NULL;
    }
    for (const char *p = text; *p;)
        if ((k = edit_at(p, e, n)) >= 0) {
            q = stpcpy(q, e[k].to);
            p += strlen(e[k].from);
        } else {
            *q++ = *p++;
        }
    *q = '\0';
    return out;
}

static const char makefile_fmt[] =
    "# Makefile -- build the mmd vehicle-model plugin %1$s.so against the\n"
    "# installed mmd plugin kit (`make install` of mmd puts plugin-api.h and\n"
    "# mmd-plugin.pc under its PREFIX; with another PREFIX than /usr/local,\n"
    "# set PKG_CONFIG_PATH=PREFIX/lib/pkgconfig).\n"
    "#\n"
    "#   make            build %1$s.so\n"
    "#   make check      run `mmd plugin check` on it\n"
    "#   make install    copy it where mmd finds models by name\n"
    "\n"
    "ifeq ($(shell pkg-config --exists mmd-plugin && echo yes),)\n"
    "$(error pkg-config finds no mmd-plugin: install mmd (make install) or "
    "set PKG_CONFIG_PATH to its PREFIX/lib/pkgconfig)\n"
    "endif\n"
    "\n"
    "CC        ?= cc\n"
    "CFLAGS    ?= -O2 -g\n"
    "MMD       ?= mmd\n"
    "# -fvisibility=hidden: mmd_model_get (MMD_EXPORT) is the only export\n"
    "MMD_FLAGS := -std=c11 -Wall -Wextra -fPIC -fvisibility=hidden \\\n"
    "             $(shell pkg-config --cflags mmd-plugin)\n"
    "PLUGINDIR := $(shell pkg-config --variable=plugindir mmd-plugin)\n"
    "\n"
    ".PHONY: all check install clean\n"
    "all: %1$s.so\n"
    "\n"
    "%1$s.so: %1$s.c\n"
    "\t$(CC) $(MMD_FLAGS) $(CFLAGS) -shared $< -o $@ -lm\n"
    "\n"
    "check: %1$s.so\n"
    "\t$(MMD) plugin check ./%1$s.so\n"
    "\n"
    "install: %1$s.so\n"
    "\tinstall -D -m 644 %1$s.so $(DESTDIR)$(PLUGINDIR)/%1$s.so\n"
    "\n"
    "clean:\n"
    "\trm -f %1$s.so\n";

int mmd_plugin_new(const char *name, const char *dir, char *err,
                   size_t errlen)
{
    const struct mmd_sdk_file *t = mmd_sdk_file("template.c");
    char path[4096], src[4096], mk[4096], *text, *make;
    struct edit e[4] = {
        {"template.c", ""},
        {"\"org.mmd.template\"", ""},
        {".name = \"template\"", ""},
        {".version = \"1.2.0\"", ".version = \"0.1.0\""},
    };
    struct stat st;
    int rc;

    if (!valid_name(name)) {
        snprintf(err, errlen, "plugin name '%s' must match [a-z_][a-z0-9_]* "
                 "(at most 64 characters): it names the C file, the model "
                 "and the .so", name);
        return -1;
    }
    if (!t) {
        snprintf(err, errlen, "no template compiled into mmd");
        return -1;
    }
    snprintf(path, sizeof path, "%s", dir ? dir : name);
    if (snprintf(src, sizeof src, "%s/%s.c", path, name) >= (int)sizeof src ||
        snprintf(mk, sizeof mk, "%s/Makefile", path) >= (int)sizeof mk) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    if (stat(src, &st) == 0 || stat(mk, &st) == 0) {
        snprintf(err, errlen, "%s already holds %s.c or a Makefile: not "
                 "overwritten", path, name);
        return -1;
    }
    if (mmd_make_dirs(path, err, errlen) < 0)
        return -1;
    snprintf(e[0].to, sizeof e[0].to, "%s.c", name);
    snprintf(e[1].to, sizeof e[1].to, "\"org.example.%s\"", name);
    snprintf(e[2].to, sizeof e[2].to, ".name = \"%s\"", name);
    text = rename_template(t->data, e, 4, err, errlen);
    if (!text)
        return -1;
    make = mmd_xmalloc(sizeof makefile_fmt + 16 * 64);
    if (!make) {
        free(text);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    snprintf(make, sizeof makefile_fmt + 16 * 64, makefile_fmt, name);
    rc = mmd_atomic_write_string(src, text, err, errlen) < 0 ||
                 mmd_atomic_write_string(mk, make, err, errlen) < 0
             ? -1
             : 0;
    free(text);
    free(make);
    return rc;
}
