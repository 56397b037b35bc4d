/*
 * plot_out.c -- every picture's way to its files (see plot_out.h).
 *
 * PLplot draws once, through the extcairo device, onto cairo surfaces of
 * ours: a recording, teed to the SVG surface; the PNG is rasterised from
 * the recording and encoded on a second thread.  Each file goes to a
 * temporary made by mmd_atomic_open() and is renamed when complete.  PLplot
 * stops the process on a fatal error and asks on stdin for a device it
 * does not know, so the device is checked before plinit().
 */
#include "picture/plot_out.h"
#include "base/log.h"

#include <math.h>
#include <plplot.h>
#include <png.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/atomic.h"
#include "picture/cairo_lazy.h"
#include "picture/canvas.h"
#include "base/mem.h"

static int have_device(const char *name)
{
    const char *menu[128], *dev[128], **mp = menu, **dp = dev;
    int n = 128;

    plgDevs(&mp, &dp, &n);
    for (int k = 0; k < n; k++)
        if (strcmp(dev[k], name) == 0)
            return 1;
    return 0;
}

static cairo_status_t to_file(void *fp, const unsigned char *data,
                              unsigned int len)
{
    return fwrite(data, 1, len, fp) == len ? CAIRO_STATUS_SUCCESS
                                           : CAIRO_STATUS_WRITE_ERROR;
}

/* PLplot draws through extcairo onto a context of ours, as svgcairo and
 * pngcairo did on theirs (same page, white page fill from cmap0[0]). */
static void plplot_pass(const struct mmd_cairo *cx, cairo_surface_t *target,
                        const struct mmd_page *page, mmd_draw_fn draw,
                        const void *ctx)
{
    cairo_t *cr = cx->create(target);
    char geo[32];

    snprintf(geo, sizeof geo, "%dx%d", page->width, page->height);
    plsdev("extcairo");
    plsetopt("geometry", geo);
    plsetopt("drvopt", "set_background=1");
    plscmap0n(16);
    plscol0(0, 255, 255, 255);
    if (page->colours)
        page->colours();
    plinit();
    pl_cmd(PLESC_DEVINIT, cr);
    plsfont(PL_FCI_SANS, PL_FCI_UPRIGHT, PL_FCI_MEDIUM);
    mmd_canvas_begin(page->width, page->height);
    pladv(0);
    draw(ctx);
    plend();
    cx->destroy(cr);
}

/* The raster is drawn and encoded in bands of this many rows: one small
 * buffer, reused, instead of 4 MB of fresh pages (first touches of memory
 * cost more than the drawing on a virtual machine).  Integer offsets give
 * the same pixels as one whole-page raster. */
#define BAND_ROWS 100

/* STEM.png from the recorded picture: 8-bit RGB as pngcairo wrote it,
 * from cairo's RGB24 rows (B, G, R, unused on little-endian machines:
 * libpng reorders and drops the filler), at zlib level 1 without row
 * filters, on these flat colours the fastest and the smallest of the
 * cheap settings; boxes (place.h's list, or NULL) goes into a zTXt chunk
 * "mmd-boxes".  Returns 0 or -1 with a message. */
static int write_png(const struct mmd_cairo *cx, FILE *fp, cairo_surface_t *rec,
                     int width, int height, char *boxes, const char *path,
                     char *err, size_t errlen)
{
    const int stride = cx->format_stride_for_width(CAIRO_FORMAT_RGB24, width);
    const uint32_t one = 1;
    unsigned char little;
    unsigned char *band = mmd_xmalloc((size_t)stride * BAND_ROWS);
    png_structp png = band ? png_create_write_struct(PNG_LIBPNG_VER_STRING,
                                                     NULL, NULL, NULL)
                           : NULL;
    png_infop info = png ? png_create_info_struct(png) : NULL;

    memcpy(&little, &one, 1);
    if (!info) {
        png_destroy_write_struct(&png, &info);
        free(band);
        mmd_nomem_printf(err, errlen, "%s: out of memory for the PNG", path);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(band);
        snprintf(err, errlen, "%s: the PNG encoder failed", path);
        return -1;
    }
    png_init_io(png, fp);
    png_set_compression_level(png, 1);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_IHDR(png, info, (png_uint_32)width, (png_uint_32)height, 8,
                 PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    if (boxes) {
        static char key[] = "mmd-boxes";
        png_text t = {0};
        t.compression = PNG_TEXT_COMPRESSION_zTXt;
        t.key = key;
        t.text = boxes;
        t.text_length = strlen(boxes);
        png_set_text(png, info, &t, 1);
    }
    png_write_info(png, info);
    png_set_filler(png, 0, little ? PNG_FILLER_AFTER : PNG_FILLER_BEFORE);
    if (little)
        png_set_bgr(png);
    for (int y0 = 0; y0 < height; y0 += BAND_ROWS) {
        int rows = height - y0 < BAND_ROWS ? height - y0 : BAND_ROWS;
        cairo_surface_t *img = cx->image_surface_create_for_data(
            band, CAIRO_FORMAT_RGB24, width, rows, stride);
        cairo_t *cr = cx->create(img);
        cairo_status_t st;

        cx->set_source_surface(cr, rec, 0, -y0);
        cx->paint(cr);
        cx->destroy(cr);
        cx->surface_flush(img);
        st = cx->surface_status(img);
        cx->surface_destroy(img);
        if (st != CAIRO_STATUS_SUCCESS) {
            png_destroy_write_struct(&png, &info);
            free(band);
            snprintf(err, errlen, "%s: %s", path, cx->status_to_string(st));
            return -1;
        }
        for (int y = 0; y < rows; y++)
            png_write_row(png, band + (size_t)y * (size_t)stride);
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    free(band);
    return 0;
}

/* The PNG on a thread of its own while the SVG is finished: cairo
 * surfaces are independent, and PLplot is done with the recording. */
struct png_job {
    const struct mmd_cairo *cx;
    cairo_surface_t *rec;
    int width, height;
    char *boxes; /* the place list (place.h), or NULL */
    char path[4096];
    int rc;
    char err[4200];
};

static void *png_job_run(void *arg)
{
    struct png_job *j = arg;
    const struct mmd_cairo *cx = j->cx;
    struct mmd_atomic_file af;

    j->rc = mmd_atomic_open(&af, j->path, j->err, sizeof j->err);
    if (j->rc < 0)
        return NULL;
    if (write_png(cx, af.fp, j->rec, j->width, j->height, j->boxes, j->path,
                  j->err, sizeof j->err) < 0) {
        mmd_atomic_abort(&af);
        j->rc = -1;
    } else {
        j->rc = mmd_atomic_commit(&af, j->err, sizeof j->err);
    }
    return NULL;
}

/* Text is laid out once, for the recording (whole-pixel advances): the
 * PNG is pixel for pixel what pngcairo drew, the SVG what svgcairo wrote
 * but for glyph positions that move by at most 0.002 pt. */
int mmd_page_emit(const char *stem, const struct mmd_page *page,
                  mmd_draw_fn draw, const void *ctx, char *err, size_t errlen)
{
    const cairo_rectangle_t area = {0, 0, page->width, page->height};
    const struct mmd_cairo *cx = mmd_cairo_load(err, errlen);
    struct png_job *job;
    struct mmd_atomic_file af;
    cairo_surface_t *svg, *tee;
    cairo_status_t st;
    pthread_t thread;
    int threaded, rc;
    char path[4096];

    if (!cx)
        return -1;
    if (!have_device("extcairo")) {
        snprintf(err, errlen, "PLplot has no extcairo device (install "
                 "plplot-driver-cairo)");
        return -1;
    }
    job = mmd_xcalloc(1, sizeof *job);
    if (!job) {
        mmd_nomem_printf(err, errlen, "out of memory for the plot");
        return -1;
    }
    if ((size_t)snprintf(path, sizeof path, "%s.svg", stem) >= sizeof path ||
        (size_t)snprintf(job->path, sizeof job->path, "%s.png", stem) >=
            sizeof job->path) {
        snprintf(err, errlen, "%s: path too long", stem);
        free(job);
        return -1;
    }
    job->cx = cx;
    job->width = page->width;
    job->height = page->height;
    if (mmd_atomic_open(&af, path, err, errlen) < 0) {
        free(job);
        return -1;
    }
    svg = cx->svg_surface_create_for_stream(to_file, af.fp, page->width,
                                            page->height);
    job->rec = cx->recording_surface_create(CAIRO_CONTENT_COLOR, &area);
    tee = cx->tee_surface_create(job->rec);
    cx->tee_surface_add(tee, svg);
    plplot_pass(cx, tee, page, draw, ctx);
    cx->surface_destroy(tee);
    {
        size_t n = mmd_place_format(NULL, 0) + 1;
        job->boxes = mmd_xmalloc(n);
        if (job->boxes)
            mmd_place_format(job->boxes, n);
    }

    threaded = pthread_create(&thread, NULL, png_job_run, job) == 0;
    /* cairo writes the whole SVG document here. */
    cx->surface_finish(svg);
    st = cx->surface_status(svg);
    cx->surface_destroy(svg);
    if (st != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "%s: %s", path, cx->status_to_string(st));
        mmd_atomic_abort(&af);
        rc = -1;
    } else {
        rc = mmd_atomic_commit(&af, err, errlen);
    }
    if (threaded)
        pthread_join(thread, NULL);
    else
        png_job_run(job);
    if (rc == 0 && job->rc < 0) {
        snprintf(err, errlen, "%s", job->err);
        rc = -1;
    }
    cx->surface_destroy(job->rec);
    free(job->boxes);
    free(job);
    return rc;
}

void mmd_page_warm_up(const struct mmd_page *page, mmd_draw_fn draw,
                      const void *ctx)
{
    const cairo_rectangle_t area = {0, 0, page->width, page->height};
    char err[256];
    const struct mmd_cairo *cx = mmd_cairo_load(err, sizeof err);
    cairo_surface_t *rec;

    if (!cx || !have_device("extcairo"))
        return; /* the picture will say so */
    rec = cx->recording_surface_create(CAIRO_CONTENT_COLOR, &area);
    plplot_pass(cx, rec, page, draw, ctx);
    cx->surface_destroy(rec);
}

void mmd_page_polyline(size_t n, const double *x, const double *y,
                       const char *lone)
{
    size_t k = 0;

    while (k < n) {
        size_t j = k;

        while (j < n && isfinite(x[j]) && isfinite(y[j]))
            j++;
        if (j - k >= 2)
            plline((PLINT)(j - k), x + k, y + k);
        else if (j - k == 1 && lone)
            plstring(1, x + k, y + k, lone);
        k = j + 1;
    }
}
