/*
 * sdk_files.h -- the plugin kit's files compiled into mmd (the template
 * source), so `mmd plugin new` works from any directory and needs no
 * installed data.  The table is generated from plugins/template/ by
 * tools/embed-files.sh (Makefile: $(BUILD)/gen/sdk_files.c).
 */
#ifndef MMD_SDK_FILES_H
#define MMD_SDK_FILES_H

#include <stddef.h>

struct mmd_sdk_file {
    const char *name; /* base name, e.g. "template.c"   */
    const char *data; /* contents, NUL-terminated       */
    size_t size;      /* bytes, without the NUL         */
};

/* Terminated by an entry with name == NULL. */
extern const struct mmd_sdk_file mmd_sdk_files[];

/* The file of that base name, or NULL. */
const struct mmd_sdk_file *mmd_sdk_file(const char *name);

#endif
