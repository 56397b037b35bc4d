/*
 * embedded.h -- data files compiled into the plugins (the shipped .tir
 * files), so a model's defaults work without a data directory.  The table
 * is generated from vehicles/tires/ by tools/embed-files.sh.
 */
#ifndef MMD_EMBEDDED_H
#define MMD_EMBEDDED_H

#include <stddef.h>

struct embedded_file {
    const char *name; /* base name, e.g. "Sedan_Pac02Tire.tir" */
    const char *data; /* contents, NUL-terminated              */
    size_t size;      /* bytes, without the NUL                */
};

/* Terminated by an entry with name == NULL. */
extern const struct embedded_file embedded_files[];

#endif
