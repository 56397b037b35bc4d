/*
 * cairo_lazy.h -- the cairo functions the pictures use, loaded on first
 * use rather than at start-up.
 *
 * Linking libcairo costs every mmd command time before main() (it brings
 * X11, xcb, fontconfig and pixman along; README: Performance); only
 * pictures need it, and PLplot's cairo driver loads the same library when
 * the first picture starts, so looking the functions up then costs next
 * to nothing.
 */
#ifndef MMD_CAIRO_LAZY_H
#define MMD_CAIRO_LAZY_H

#include <stddef.h>

#include <cairo-svg.h>
#include <cairo-tee.h>
#include <cairo.h>

struct mmd_cairo {
    __typeof__(cairo_create) *create;
    __typeof__(cairo_destroy) *destroy;
    __typeof__(cairo_set_source_surface) *set_source_surface;
    __typeof__(cairo_paint) *paint;
    __typeof__(cairo_status_to_string) *status_to_string;
    __typeof__(cairo_surface_destroy) *surface_destroy;
    __typeof__(cairo_surface_finish) *surface_finish;
    __typeof__(cairo_surface_flush) *surface_flush;
    __typeof__(cairo_surface_status) *surface_status;
    __typeof__(cairo_format_stride_for_width) *format_stride_for_width;
    __typeof__(cairo_image_surface_create_for_data) *image_surface_create_for_data;
    __typeof__(cairo_recording_surface_create) *recording_surface_create;
    __typeof__(cairo_svg_surface_create_for_stream) *svg_surface_create_for_stream;
    __typeof__(cairo_tee_surface_create) *tee_surface_create;
    __typeof__(cairo_tee_surface_add) *tee_surface_add;
    __typeof__(cairo_image_surface_create) *image_surface_create;
    __typeof__(cairo_select_font_face) *select_font_face;
    __typeof__(cairo_set_font_size) *set_font_size;
    __typeof__(cairo_text_extents) *text_extents;
};

/* The functions, libcairo loaded on the first call (from any thread).
 * Returns NULL with a message if the library or a function is missing. */
const struct mmd_cairo *mmd_cairo_load(char *err, size_t errlen);

#endif
