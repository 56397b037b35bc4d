/*
 * cairo_lazy.c -- libcairo looked up on first use (see cairo_lazy.h).
 */
#include "picture/cairo_lazy.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#define LIBCAIRO "libcairo.so.2"

static struct mmd_cairo api;
static char load_err[256];
static pthread_once_t once = PTHREAD_ONCE_INIT;

/* Each entry: the name and where its address goes.  Function and object
 * pointers convert through memcpy, which POSIX dlsym use requires. */
#define ENTRY(f) {"cairo_" #f, &api.f, sizeof api.f}
static void load(void)
{
    const struct {
        const char *name;
        void *slot;
        size_t size;
    } entries[] = {
        ENTRY(create), ENTRY(destroy), ENTRY(set_source_surface),
        ENTRY(paint), ENTRY(status_to_string), ENTRY(surface_destroy),
        ENTRY(surface_finish), ENTRY(surface_flush), ENTRY(surface_status),
        ENTRY(format_stride_for_width), ENTRY(image_surface_create_for_data),
        ENTRY(recording_surface_create), ENTRY(svg_surface_create_for_stream),
        ENTRY(tee_surface_create), ENTRY(tee_surface_add),
        ENTRY(image_surface_create), ENTRY(select_font_face),
        ENTRY(set_font_size), ENTRY(text_extents)};
    void *lib = dlopen(LIBCAIRO, RTLD_NOW | RTLD_LOCAL);

    if (!lib) {
        snprintf(load_err, sizeof load_err, "cannot load %s: %s", LIBCAIRO,
                 dlerror());
        return;
    }
    for (size_t k = 0; k < sizeof entries / sizeof entries[0]; k++) {
        void *f = dlsym(lib, entries[k].name);
        if (!f) {
            snprintf(load_err, sizeof load_err, "%s has no %s", LIBCAIRO,
                     entries[k].name);
            return;
        }
        memcpy(entries[k].slot, &f, entries[k].size);
    }
}
#undef ENTRY

const struct mmd_cairo *mmd_cairo_load(char *err, size_t errlen)
{
    pthread_once(&once, load);
    if (load_err[0]) {
        snprintf(err, errlen, "%s", load_err);
        return NULL;
    }
    return &api;
}
