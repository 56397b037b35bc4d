/*
 * plugin_new.h -- `mmd plugin new`: write a ready plugin folder from the
 * template compiled into mmd (sdk_files.h).
 */
#ifndef MMD_PLUGIN_NEW_H
#define MMD_PLUGIN_NEW_H

#include <stddef.h>

/* Write DIR/NAME.c (the template, with its id, name and version made
 * NAME's: "org.example.NAME", "NAME", "0.1.0") and DIR/Makefile (builds
 * NAME.so with `pkg-config mmd-plugin`; targets all, check, install,
 * clean).  DIR defaults to NAME and is created if missing (with its parents); existing files
 * are never overwritten.  NAME matches [a-z_][a-z0-9_]*.  Returns 0 or -1
 * with a message. */
int mmd_plugin_new(const char *name, const char *dir, char *err,
                   size_t errlen);

#endif
