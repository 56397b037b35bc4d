/*
 * sha256.h -- SHA-256 (nettle) of a buffer or of a file, as 64 lowercase
 * hex digits.
 */
#ifndef MMD_SHA256_H
#define MMD_SHA256_H

#include <stddef.h>

/* Hex digits and their NUL. */
#define MMD_SHA256_HEX (2 * 32 + 1)

void mmd_sha256_hex(const void *buf, size_t len, char hex[MMD_SHA256_HEX]);

/* The hash of the regular file at path (read in pieces, at most max_bytes:
 * infile.h; nothing is allocated).  Returns 0, or -1 with "path: reason"
 * in err. */
int mmd_sha256_file(const char *path, size_t max_bytes,
                    char hex[MMD_SHA256_HEX], char *err, size_t errlen);

#endif
