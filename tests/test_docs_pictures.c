/*
 * test_docs_pictures.c -- the pictures in docs/ are the current code's
 * (make docs draws them, tools/docs-pictures):
 *
 *   docs/mmd-bigcar-70kph.png, the README's first picture, is drawn again
 *   here by the command that drew it and must have the same pixels;
 *   the others take minutes to draw again, so each must at least carry
 *   the placement code's box list (place.h, which pictures drawn before
 *   it lack) and pass its collision check.
 */
#include <criterion/criterion.h>

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "picture/place.h"

TestSuite(docs_pictures, .init = cli_setup, .fini = cli_teardown);

struct image {
    png_uint_32 w, h;
    unsigned char *rgb; /* w * h * 3 */
    char *boxes;        /* the mmd-boxes chunk, or NULL */
};

static void read_png(const char *path, struct image *im)
{
    FILE *f = fopen(path, "rb");
    png_structp png;
    png_infop info;
    png_textp text;
    int n = 0;

    cr_assert_not_null(f, "%s", path);
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    info = png_create_info_struct(png);
    cr_assert(png && info);
    if (setjmp(png_jmpbuf(png)))
        cr_assert_fail("%s: libpng failed", path);
    png_init_io(png, f);
    png_read_info(png, info);
    im->w = png_get_image_width(png, info);
    im->h = png_get_image_height(png, info);
    im->boxes = NULL;
    png_get_text(png, info, &text, &n);
    for (int k = 0; k < n; k++)
        if (strcmp(text[k].key, "mmd-boxes") == 0)
            im->boxes = strdup(text[k].text);
    png_set_strip_alpha(png);
    png_set_strip_16(png);
    png_set_palette_to_rgb(png);
    png_read_update_info(png, info);
    cr_assert_eq(png_get_rowbytes(png, info), 3 * im->w, "%s: not RGB", path);
    im->rgb = malloc((size_t)im->w * im->h * 3);
    cr_assert_not_null(im->rgb);
    for (png_uint_32 y = 0; y < im->h; y++)
        png_read_row(png, im->rgb + (size_t)y * im->w * 3, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    fclose(f);
}

static void free_image(struct image *im)
{
    free(im->rgb);
    free(im->boxes);
}

Test(docs_pictures, the_default_mmd_is_the_current_one, .timeout = 60)
{
    char out[4096], path[512];
    struct image now, doc;

    cr_assert_eq(cli_run("diagram -q -o mmd", out, sizeof out), 0, "%s", out);
    snprintf(path, sizeof path, "%s/mmd/mmd.png", cli_dir);
    read_png(path, &now);
    read_png("docs/mmd-bigcar-70kph.png", &doc);
    cr_assert(now.w == doc.w && now.h == doc.h, "size %ux%u, docs %ux%u",
              (unsigned)now.w, (unsigned)now.h, (unsigned)doc.w, (unsigned)doc.h);
    size_t differ = 0;
    for (size_t k = 0; k < (size_t)now.w * now.h * 3; k++)
        differ += now.rgb[k] != doc.rgb[k];
    cr_expect_eq(differ, 0, "docs/mmd-bigcar-70kph.png is stale (%zu bytes "
                 "of pixels differ): run make docs", differ);
    free_image(&now);
    free_image(&doc);
}

Test(docs_pictures, every_picture_is_drawn_by_the_placement_code)
{
    static const char *const pics[] = {
        "docs/mmd-bigcar-70kph.png", "docs/fidelity-zoom.png",
        "docs/lane-change-on-mmd.png", "docs/lane-change-margins.png",
        "docs/lane-change-course.png", "docs/study-speed-bigcar.png",
        "docs/study-mu-tornado.png"};
    static struct mmd_place_box b[8192];

    for (size_t k = 0; k < sizeof pics / sizeof pics[0]; k++) {
        struct image im;
        size_t n;
        double w, h;
        char msg[512];
        read_png(pics[k], &im);
        cr_expect_not_null(im.boxes, "%s has no box list: drawn by older "
                           "code (run make docs)", pics[k]);
        if (im.boxes) {
            cr_expect_eq(mmd_place_parse(im.boxes, b, 8192, &n, &w, &h), 0,
                         "%s", pics[k]);
            cr_expect_eq(mmd_place_check(n, b, w, h, msg, sizeof msg), 0,
                         "%s: %s", pics[k], msg);
        }
        free_image(&im);
    }
}
