/*
 * fmu_libs.c -- libzip and libxml2 looked up on first use (see
 * fmu_libs.h).
 */
#include "model/fmu/fmu_libs.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "base/log.h"

#define LIBZIP "libzip.so.4"
#define LIBXML2 "libxml2.so.2"

struct mmd_fmu_libs mmd_fmu_lib;
static char load_err[512];
static int load_nomem;
static pthread_once_t once = PTHREAD_ONCE_INIT;

/* Each entry: its library (0 libzip, 1 libxml2), its name and where its
 * address goes.  Function and object pointers convert through memcpy,
 * which POSIX dlsym use requires. */
#define ZIP(f) {0, #f, &mmd_fmu_lib.f, sizeof mmd_fmu_lib.f}
#define XML(f) {1, #f, &mmd_fmu_lib.f, sizeof mmd_fmu_lib.f}
static void load(void)
{
    static const char *const names[2] = {LIBZIP, LIBXML2};
    const struct {
        int lib;
        const char *name;
        void *slot;
        size_t size;
    } entries[] = {
        ZIP(zip_discard), ZIP(zip_error_code_zip), ZIP(zip_error_fini),
        ZIP(zip_error_init), ZIP(zip_error_strerror), ZIP(zip_fclose),
        ZIP(zip_file_get_external_attributes), ZIP(zip_file_strerror),
        ZIP(zip_fopen_index), ZIP(zip_fread), ZIP(zip_get_name),
        ZIP(zip_get_num_entries), ZIP(zip_open_from_source),
        ZIP(zip_source_buffer_create), ZIP(zip_source_free),
        ZIP(zip_stat_index), ZIP(zip_strerror),
        XML(xmlCtxtGetLastError), XML(xmlCtxtReadMemory),
        XML(xmlDocGetRootElement), XML(xmlFreeDoc), XML(xmlFreeParserCtxt),
        XML(xmlGetProp), XML(xmlMemSetup), XML(xmlNewParserCtxt)};
    void *lib[2];

    for (int k = 0; k < 2; k++)
        if (!(lib[k] = dlopen(names[k], RTLD_NOW | RTLD_LOCAL))) {
            const char *why = dlerror();
            /* dlopen's own allocations failed: say so as every such
             * failure is said */
            load_nomem = why && strstr(why, "Cannot allocate memory");
            snprintf(load_err, sizeof load_err, "cannot load %s%s%s",
                     names[k], why ? ": " : "", why ? why : "");
            return;
        }
    for (size_t k = 0; k < sizeof entries / sizeof entries[0]; k++) {
        void *f = dlsym(lib[entries[k].lib], entries[k].name);
        if (!f) {
            snprintf(load_err, sizeof load_err, "%s has no %s",
                     names[entries[k].lib], entries[k].name);
            return;
        }
        memcpy(entries[k].slot, &f, entries[k].size);
    }
}
#undef ZIP
#undef XML

int mmd_fmu_libs_load(char *err, size_t errlen)
{
    pthread_once(&once, load);
    if (!load_err[0])
        return 0;
    if (load_nomem)
        mmd_nomem_printf(err, errlen, "%s", load_err);
    else
        snprintf(err, errlen, "%s", load_err);
    return -1;
}
