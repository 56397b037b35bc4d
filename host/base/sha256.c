/*
 * sha256.c -- SHA-256 of a buffer or a file (see sha256.h).
 */
#include "base/sha256.h"

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <nettle/sha2.h>

#include "base/infile.h"
#include "base/log.h"

static void to_hex(struct sha256_ctx *ctx, char *hex)
{
    static const char digit[] = "0123456789abcdef";
    uint8_t d[SHA256_DIGEST_SIZE];

    sha256_digest(ctx, sizeof d, d);
    for (size_t i = 0; i < sizeof d; i++) {
        hex[2 * i] = digit[d[i] >> 4];
        hex[2 * i + 1] = digit[d[i] & 15];
    }
    hex[2 * sizeof d] = '\0';
}

void mmd_sha256_hex(const void *buf, size_t len, char hex[MMD_SHA256_HEX])
{
    struct sha256_ctx ctx;

    sha256_init(&ctx);
    sha256_update(&ctx, len, buf);
    to_hex(&ctx, hex);
}

int mmd_sha256_file(const char *path, size_t max_bytes,
                    char hex[MMD_SHA256_HEX], char *err, size_t errlen)
{
    struct sha256_ctx ctx;
    unsigned char buf[65536];
    size_t total = 0;
    ssize_t n;
    /* a descriptor and read(): nothing here allocates */
    int fd = mmd_infile_fd(AT_FDCWD, path, path, max_bytes, NULL, err, errlen);

    if (fd < 0)
        return -1;
    sha256_init(&ctx);
    while ((n = read(fd, buf, sizeof buf)) != 0) {
        if (n < 0) {
            if (errno == EINTR)
                continue;
            mmd_errf(err, errlen, "%s: %s", path, strerror(errno));
            close(fd);
            return -1;
        }
        total += (size_t)n;
        if (total > max_bytes) {
            close(fd);
            mmd_errf(err, errlen, "%s: larger than %zu bytes", path, max_bytes);
            return -1;
        }
        sha256_update(&ctx, (size_t)n, buf);
    }
    close(fd);
    to_hex(&ctx, hex);
    return 0;
}
