/*
 * test_picture_files.c -- the PNG the picture code encodes itself: it
 * decodes (libpng) to 1200 x 900 RGB on a white page with the grid-line
 * colours in it; every band of rows it is drawn in holds its own part of
 * the picture; and a picture drawn on a thread after mmd_plot_warm_up()
 * (as `mmd diagram` does) has exactly the pixels of one drawn cold.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <png.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/analysis.h"
#include "picture/plot.h"
#include "synth_bicycle.h"
#include "json_check.h"

#define W 1200
#define H 900

static char dir[64];

static void make_dir(void)
{
    snprintf(dir, sizeof dir, "/tmp/mmd-test-pic-XXXXXX");
    cr_assert(mkdtemp(dir));
}

static void remove_dir(void)
{
    char cmd[128];
    json_check_teardown(dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    cr_expect_eq(system(cmd), 0);
}

TestSuite(picture, .init = make_dir, .fini = remove_dir);

struct picture {
    struct mmd_diagram d;
    struct mmd_analysis a;
    char stem[128];
    int rc;
    char err[512];
};

static void prepare(struct picture *p, const char *name)
{
    struct synth_car c = synth_bigcar(1);

    cr_assert_eq(synth_diagram(&p->d, &c, -10, 10, 0.5, -10, 10, 0.5), 0);
    cr_assert_eq(mmd_analyze(&p->d, &p->a, p->err, sizeof p->err), 0, "%s",
                 p->err);
    snprintf(p->stem, sizeof p->stem, "%s/%s", dir, name);
}

static void release(struct picture *p)
{
    mmd_analysis_free(&p->a);
    mmd_diagram_free(&p->d);
}

/* The PNG as 8-bit RGB, W x H, or a failed assertion. */
static unsigned char *decode(const char *stem)
{
    char path[160];
    png_image im;
    unsigned char *rgb;

    snprintf(path, sizeof path, "%s.png", stem);
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    cr_assert(png_image_begin_read_from_file(&im, path), "%s: %s", path,
              im.message);
    cr_assert_eq(im.width, W);
    cr_assert_eq(im.height, H);
    im.format = PNG_FORMAT_RGB;
    rgb = malloc(PNG_IMAGE_SIZE(im));
    cr_assert(rgb);
    cr_assert(png_image_finish_read(&im, NULL, rgb, 0, NULL), "%s: %s", path,
              im.message);
    return rgb;
}

static int near(const unsigned char *px, int r, int g, int b)
{
    return abs(px[0] - r) + abs(px[1] - g) + abs(px[2] - b) < 30;
}

/* A pixel at least half covered by a line of colour c on white: on the
 * segment from white to c, at t >= 0.5, to within rounding. */
static int on_line(const unsigned char *px, const int c[3])
{
    double t = 0, n = 0;

    for (int k = 0; k < 3; k++) { /* least-squares t along white -> c */
        t += (255.0 - px[k]) * (255.0 - c[k]);
        n += (255.0 - c[k]) * (255.0 - c[k]);
    }
    t /= n;
    if (t < 0.5 || t > 1.02)
        return 0;
    for (int k = 0; k < 3; k++)
        if (fabs(255.0 - t * (255.0 - c[k]) - px[k]) > 12)
            return 0;
    return 1;
}

Test(picture, png_decodes_white_page_with_the_line_colours)
{
    struct picture p;
    unsigned char *rgb;
    size_t delta = 0, beta = 0;

    prepare(&p, "mmd");
    cr_assert_eq(mmd_plot_diagram(&p.d, &p.a, p.stem, p.err, sizeof p.err), 0,
                 "%s", p.err);
    rgb = decode(p.stem);
    for (int y = 0; y < H; y += H - 1)
        for (int x = 0; x < W; x += W - 1)
            cr_expect(near(rgb + 3 * ((size_t)y * W + x), 255, 255, 255),
                      "corner %d,%d not white", x, y);
    static const int delta_rgb[3] = {0, 114, 178}, beta_rgb[3] = {213, 94, 0};
    for (size_t k = 0; k < (size_t)W * H; k++) {
        delta += on_line(rgb + 3 * k, delta_rgb);
        beta += on_line(rgb + 3 * k, beta_rgb);
    }
    /* 41 lines of each family, each well over 100 pixels long, and a
     * 1-pixel line covers at least half of one pixel per pixel of length
     * (plot.c's colours). */
    cr_expect_gt(delta, 41 * 100, "%zu delta-line pixels", delta);
    cr_expect_gt(beta, 41 * 100, "%zu beta-line pixels", beta);
    free(rgb);
    release(&p);
}

Test(picture, every_band_of_rows_is_its_own)
{
    struct picture p;
    unsigned char *rgb;
    const size_t row = 3 * (size_t)W;

    prepare(&p, "mmd");
    cr_assert_eq(mmd_plot_diagram(&p.d, &p.a, p.stem, p.err, sizeof p.err), 0,
                 "%s", p.err);
    rgb = decode(p.stem);
    /* Inside the frame (rows 130..780 of 900) no 50 rows repeat other
     * rows 50 to 400 lower, and each 50 hold something besides white: a
     * band of rows drawn at the wrong offset, or not at all, repeats or
     * blanks part of the picture. */
    for (int y = 130; y + 50 <= 780; y += 50) {
        size_t ink = 0;
        for (int off = 50; off <= 400 && y + off + 50 <= 780; off += 50)
            cr_expect_neq(memcmp(rgb + (size_t)y * row,
                                 rgb + (size_t)(y + off) * row, 50 * row), 0,
                          "rows %d.. repeat at %d..", y, y + off);
        for (size_t k = (size_t)y * W; k < (size_t)(y + 50) * W; k++)
            ink += !near(rgb + 3 * k, 255, 255, 255);
        cr_expect_gt(ink, 200, "rows %d..%d nearly blank", y, y + 49);
    }
    free(rgb);
    release(&p);
}

static void *warm_then_draw(void *arg)
{
    struct picture *p = arg;

    mmd_plot_warm_up();
    p->rc = mmd_plot_diagram(&p->d, &p->a, p->stem, p->err, sizeof p->err);
    return NULL;
}

Test(picture, warmed_up_thread_draws_the_same_pixels)
{
    struct picture cold, warm;
    unsigned char *a, *b;
    pthread_t t;

    prepare(&cold, "cold");
    prepare(&warm, "warm");
    cr_assert_eq(mmd_plot_diagram(&cold.d, &cold.a, cold.stem, cold.err,
                                  sizeof cold.err), 0, "%s", cold.err);
    cr_assert_eq(pthread_create(&t, NULL, warm_then_draw, &warm), 0);
    pthread_join(t, NULL);
    cr_assert_eq(warm.rc, 0, "%s", warm.err);
    a = decode(cold.stem);
    b = decode(warm.stem);
    cr_expect_eq(memcmp(a, b, 3 * (size_t)W * H), 0, "pixels differ");
    free(a);
    free(b);
    release(&cold);
    release(&warm);
}
