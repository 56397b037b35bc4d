/*
 * infile.h -- opening an input file the way every reader of mmd must: a
 * regular file (not a directory, a device or a FIFO, which read as empty
 * or without end, or block in open() waiting for a writer) of at most a
 * given size, checked on the open descriptor before reading, with a
 * message naming the file.
 */
#ifndef MMD_INFILE_H
#define MMD_INFILE_H

#include <stddef.h>
#include <stdio.h>

/* Largest INI file (vehicle or scenario): real ones are a few kB. */
#define MMD_INI_MAX_BYTES (1u << 20)
/* Largest run.json: a few kB plus one line per model parameter. */
#define MMD_JSON_MAX_BYTES (16u << 20)

/* The descriptor of `name` (relative to dirfd, AT_FDCWD for none; `path`
 * in messages) open for reading if it is a regular file of at most
 * max_bytes, or -1 with "path: reason" in err ("x: is a FIFO, not a
 * regular file").  Never blocks: a FIFO or a device is refused without
 * waiting for a writer.  *size gets the size (may be NULL). */
int mmd_infile_fd(int dirfd, const char *name, const char *path,
                  size_t max_bytes, size_t *size, char *err, size_t errlen);

/* Open `path` for reading if it is a regular file of at most max_bytes.
 * Returns the stream, or NULL with "path: reason" in err. *size gets the
 * size (may be NULL). */
FILE *mmd_infile_open(const char *path, size_t max_bytes, size_t *size,
                      char *err, size_t errlen);

/* The whole file as a NUL-terminated string (malloc'd), read through
 * mmd_infile_open() and never more than max_bytes even if the file grows
 * while it is read.  Returns NULL with a message. */
char *mmd_infile_read(const char *path, size_t max_bytes, size_t *len,
                      char *err, size_t errlen);

/* The same for `name` relative to the open folder dirfd (AT_FDCWD for
 * none), `path` in messages: a reader that takes several files of one
 * output folder through one handle reads one run's set even if the folder
 * is switched meanwhile (outdir.h). */
FILE *mmd_infile_openat(int dirfd, const char *name, const char *path,
                        size_t max_bytes, size_t *size, char *err,
                        size_t errlen);
char *mmd_infile_readat(int dirfd, const char *name, const char *path,
                        size_t max_bytes, size_t *len, char *err,
                        size_t errlen);

#endif
