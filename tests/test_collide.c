/*
 * test_collide.c -- no picture hides a text: every kind of picture, drawn
 * by `mmd` on shipped scenarios (both models, a coarse grid, a grid with
 * failed points, a compare of three folders, a maneuver of each model, a
 * study), reports the boxes its placement code drew (place.h, the PNG's
 * zTXt chunk "mmd-boxes"), and from them no two texts overlap, no text
 * lies on a mark and every text is inside the page; and the check finds
 * an overlap planted into a real picture's boxes.
 */
#include <criterion/criterion.h>

#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "picture/place.h"

#define TP BUILD_DIR "/tests/plugins/"
#define COARSE "--handwheel -320:320:32 --beta -9:9:1"
#define MAX_BOXES 4096

TestSuite(collide, .init = cli_setup, .fini = cli_teardown);

/* The "mmd-boxes" text of a PNG, malloc'ed, or NULL. */
static char *png_boxes(const char *path)
{
    FILE *f = fopen(path, "rb");
    png_structp png;
    png_infop info;
    png_textp text;
    int n = 0;
    char *out = NULL;

    cr_assert_not_null(f, "%s", path);
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    info = png_create_info_struct(png);
    cr_assert(png && info);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        fclose(f);
        cr_assert_fail("%s: libpng failed", path);
    }
    png_init_io(png, f);
    png_read_info(png, info);
    png_get_text(png, info, &text, &n);
    for (int k = 0; k < n && !out; k++)
        if (strcmp(text[k].key, "mmd-boxes") == 0)
            out = strdup(text[k].text);
    png_destroy_read_struct(&png, &info, NULL);
    fclose(f);
    return out;
}

static struct mmd_place_box boxes[MAX_BOXES + 2];

/* Parse the boxes of path; returns how many, the page in *w, *h. */
static size_t read_boxes(const char *path, double *w, double *h)
{
    char *t = png_boxes(path);
    size_t n = 0;

    cr_assert_not_null(t, "%s has no mmd-boxes chunk", path);
    cr_assert_eq(mmd_place_parse(t, boxes, MAX_BOXES, &n, w, h), 0,
                 "%s: malformed mmd-boxes", path);
    free(t);
    return n;
}

/* Check every PNG under the scratch folder; returns how many. */
static size_t check_all(void)
{
    char cmd[512], list[65536], *save = NULL;
    size_t checked = 0;

    snprintf(cmd, sizeof cmd, "find %s -name '*.png' | LC_ALL=C sort", cli_dir);
    cr_assert_eq(cli_pipe(cmd, 0, list, sizeof list), 0);
    for (char *p = strtok_r(list, "\n", &save); p; p = strtok_r(NULL, "\n", &save)) {
        double w, h;
        char msg[512];
        size_t n = read_boxes(p, &w, &h);
        size_t texts = 0;
        for (size_t k = 0; k < n; k++)
            texts += boxes[k].kind == MMD_PLACE_TEXT;
        cr_expect_gt(texts, 3, "%s: only %zu texts reported", p, texts);
        cr_expect_eq(mmd_place_check(n, boxes, w, h, msg, sizeof msg), 0,
                     "%s: %s", p, msg);
        checked++;
    }
    return checked;
}

static void run_ok(const char *args)
{
    char out[16384];
    cr_assert_eq(cli_run(args, out, sizeof out), 0, "mmd %s:\n%s", args, out);
}

Test(collide, every_picture_kind_is_free_of_overlaps, .timeout = 240)
{
    char args[4096], out[128];

    run_ok("diagram " COARSE " -q -o b3");
    run_ok("diagram --model multibody14 " COARSE " -q -o m14");
    /* The paper grid's bicycle3dof diagram: the dense picture. */
    run_ok("diagram -q -o paper");
    /* fault_nan fails every point beyond |beta| 5 deg. */
    snprintf(args, sizeof args, "diagram --model %s/" TP "fault_nan.so "
             "--steer -10:10:1 --beta -7.5:7.5:0.5 --min-converged 0 -q -o failed",
             cli_repo);
    run_ok(args);
    run_ok("compare b3 m14 paper -o cmp");
    snprintf(args, sizeof args, "maneuver %s/scenarios/iso3888-1-70kph.ini "
             "--model multibody14 " COARSE " -q -o man14", cli_repo);
    run_ok(args);
    snprintf(args, sizeof args, "maneuver %s/scenarios/iso3888-1-70kph.ini "
             "--model bicycle3dof " COARSE " -q -o man3", cli_repo);
    run_ok(args);
    cli_write_text("coarse.ini", "[scenario]\nname = coarse\n[grid]\n"
                   "handwheel = -320:320:64\nbeta = -9:9:1.5\n");
    cli_write_text("st.ini", "[sweep]\nname = st\nscenario = coarse.ini\n"
                   "vary = model speed_kph\nmodel = bicycle3dof multibody14\n"
                   "speed_kph = 50:110:30\n");
    run_ok("sweep st.ini -q -o st");
    size_t n = check_all();
    /* 4 MMDs, compare and zoom, 2 x 2 maneuver pictures, 8 study plots. */
    snprintf(out, sizeof out, "%zu pictures", n);
    cr_expect_geq(n, 18, "%s", out);
}

Test(collide, a_planted_overlap_is_found)
{
    char path[512], msg[512];
    double w, h;
    size_t n, t = SIZE_MAX;

    run_ok("diagram " COARSE " -q -o b3");
    snprintf(path, sizeof path, "%s/b3/mmd.png", cli_dir);
    n = read_boxes(path, &w, &h);
    cr_assert_eq(mmd_place_check(n, boxes, w, h, msg, sizeof msg), 0, "%s", msg);
    for (size_t k = 0; k < n && t == SIZE_MAX; k++)
        if (boxes[k].kind == MMD_PLACE_TEXT)
            t = k;
    cr_assert_neq(t, SIZE_MAX);

    /* A text one pixel across another. */
    boxes[n] = boxes[t];
    boxes[n].x0 = boxes[t].x1 - 1;
    boxes[n].x1 = boxes[t].x1 + 30;
    cr_expect_eq(mmd_place_check(n + 1, boxes, w, h, msg, sizeof msg), -1);
    cr_expect(strstr(msg, "overlaps text"), "%s", msg);

    /* A text on a marker. */
    for (size_t k = 0; k < n; k++)
        if (boxes[k].kind == MMD_PLACE_MARK) {
            boxes[n] = boxes[k];
            boxes[n].kind = MMD_PLACE_TEXT;
            boxes[n].x0 += 1;
            cr_expect_eq(mmd_place_check(n + 1, boxes, w, h, msg, sizeof msg), -1);
            cr_expect(strstr(msg, "overlaps mark"), "%s", msg);
            break;
        }

    /* A text over the page's right edge. */
    boxes[n] = (struct mmd_place_box){w - 10, 100, w + 5, 120, MMD_PLACE_TEXT};
    cr_expect_eq(mmd_place_check(n + 1, boxes, w, h, msg, sizeof msg), -1);
    cr_expect(strstr(msg, "leaves"), "%s", msg);

    /* Marks may touch marks. */
    boxes[n] = (struct mmd_place_box){10, 10, 20, 20, MMD_PLACE_MARK};
    boxes[n + 1] = (struct mmd_place_box){15, 15, 25, 25, MMD_PLACE_MARK};
    cr_expect_eq(mmd_place_check(n + 2, boxes, w, h, msg, sizeof msg), 0, "%s", msg);
}
