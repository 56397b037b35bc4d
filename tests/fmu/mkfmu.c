/*
 * mkfmu.c -- build a zip archive (an FMU, or a deliberately hostile one)
 * for the tests, on libzip:
 *
 *     mkfmu OUT.fmu ENTRY...
 *
 *   NAME=FILE    the file FILE, stored under NAME (any name: "../x",
 *                "/abs", "a\\b" and "C:/x" are written as given)
 *   NAME/        a directory entry
 *   NAME@TARGET  a symbolic link to TARGET (Unix attributes S_IFLNK)
 *   NAME%BYTES   BYTES zero bytes, deflated (a "zip bomb": a few hundred
 *                KB that claim hundreds of MB)
 *
 * Exit 0, or 1 with the failing libzip call on stderr.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <zip.h>

/* A source of `left` zero bytes, so a large entry needs no large buffer. */
struct zeros {
    zip_uint64_t size, left;
};

static zip_int64_t zeros_cb(void *ud, void *data, zip_uint64_t len,
                            zip_source_cmd_t cmd)
{
    struct zeros *z = ud;

    switch (cmd) {
    case ZIP_SOURCE_OPEN:
        z->left = z->size;
        return 0;
    case ZIP_SOURCE_READ:
        if (len > z->left)
            len = z->left;
        memset(data, 0, len);
        z->left -= len;
        return (zip_int64_t)len;
    case ZIP_SOURCE_CLOSE:
        return 0;
    case ZIP_SOURCE_STAT: {
        zip_stat_t *st = data;
        zip_stat_init(st);
        st->size = z->size;
        st->valid |= ZIP_STAT_SIZE;
        return sizeof *st;
    }
    case ZIP_SOURCE_ERROR:
        return 2 * sizeof(int);
    case ZIP_SOURCE_FREE:
        free(z);
        return 0;
    case ZIP_SOURCE_SUPPORTS:
        return zip_source_make_command_bitmap(
            ZIP_SOURCE_OPEN, ZIP_SOURCE_READ, ZIP_SOURCE_CLOSE,
            ZIP_SOURCE_STAT, ZIP_SOURCE_ERROR, ZIP_SOURCE_FREE, -1);
    default:
        return -1;
    }
}

static int fail(zip_t *za, const char *call, const char *what)
{
    fprintf(stderr, "mkfmu: %s %s: %s\n", call, what, zip_strerror(za));
    zip_discard(za);
    return 1;
}

int main(int argc, char **argv)
{
    zip_t *za;
    int ze;

    if (argc < 2) {
        fprintf(stderr, "usage: mkfmu OUT.fmu NAME=FILE|NAME/|NAME@TARGET|"
                        "NAME%%BYTES...\n");
        return 1;
    }
    za = zip_open(argv[1], ZIP_CREATE | ZIP_TRUNCATE, &ze);
    if (!za) {
        zip_error_t e;
        zip_error_init_with_code(&e, ze);
        fprintf(stderr, "mkfmu: zip_open %s: %s\n", argv[1],
                zip_error_strerror(&e));
        zip_error_fini(&e);
        return 1;
    }
    for (int i = 2; i < argc; i++) {
        char name[4096], *sep;
        size_t n = strlen(argv[i]);
        zip_source_t *src;
        zip_int64_t idx;

        if (n >= sizeof name)
            return fail(za, "argument", "too long");
        memcpy(name, argv[i], n + 1);
        if (name[n - 1] == '/' && !strpbrk(name, "=@%")) {
            if (zip_dir_add(za, name, ZIP_FL_ENC_RAW) < 0)
                return fail(za, "zip_dir_add", name);
            continue;
        }
        sep = strpbrk(name, "=@%");
        if (!sep)
            return fail(za, "argument", name);
        char kind = *sep;
        *sep = '\0';
        if (kind == '=') {
            src = zip_source_file(za, sep + 1, 0, -1);
        } else if (kind == '@') {
            /* libzip reads the buffer at zip_close: the target in argv,
             * which lives that long, not the loop's copy */
            const char *target = argv[i] + (sep + 1 - name);
            src = zip_source_buffer(za, target, strlen(target), 0);
        } else {
            struct zeros *z = calloc(1, sizeof *z);
            if (!z)
                return fail(za, "calloc", name);
            z->size = strtoull(sep + 1, NULL, 10);
            src = zip_source_function(za, zeros_cb, z);
        }
        if (!src)
            return fail(za, "zip_source", sep + 1);
        idx = zip_file_add(za, name, src, ZIP_FL_ENC_RAW | ZIP_FL_OVERWRITE);
        if (idx < 0) {
            zip_source_free(src);
            return fail(za, "zip_file_add", name);
        }
        if (kind == '@' &&
            zip_file_set_external_attributes(za, (zip_uint64_t)idx, 0,
                                             ZIP_OPSYS_UNIX,
                                             (zip_uint32_t)(S_IFLNK | 0777)
                                                 << 16) < 0)
            return fail(za, "zip_file_set_external_attributes", name);
        if (kind == '%' &&
            zip_set_file_compression(za, (zip_uint64_t)idx, ZIP_CM_DEFLATE,
                                     9) < 0)
            return fail(za, "zip_set_file_compression", name);
    }
    if (zip_close(za) < 0)
        return fail(za, "zip_close", argv[1]);
    return 0;
}
