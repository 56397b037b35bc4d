/*
 * fmu_libs.h -- the libzip and libxml2 functions the FMI bridge uses,
 * loaded when the first FMU is opened rather than at start-up.
 *
 * Linked, the two cost every mmd command time before main(): they bring
 * libcrypto, ICU, libstdc++, bz2 and lzma along (README: Performance),
 * and only an FMU needs them.  The bridge calls them through mmd_fmu_lib
 * (mmd_fmu_lib.zip_fread(...)), filled by mmd_fmu_libs_load().
 */
#ifndef MMD_FMU_LIBS_H
#define MMD_FMU_LIBS_H

#include <stddef.h>

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlmemory.h>
#include <zip.h>

#define MMD_FMU_LIB(f) __typeof__(f) *f
struct mmd_fmu_libs {
    /* libzip */
    MMD_FMU_LIB(zip_discard);
    MMD_FMU_LIB(zip_error_code_zip);
    MMD_FMU_LIB(zip_error_fini);
    MMD_FMU_LIB(zip_error_init);
    MMD_FMU_LIB(zip_error_strerror);
    MMD_FMU_LIB(zip_fclose);
    MMD_FMU_LIB(zip_file_get_external_attributes);
    MMD_FMU_LIB(zip_file_strerror);
    MMD_FMU_LIB(zip_fopen_index);
    MMD_FMU_LIB(zip_fread);
    MMD_FMU_LIB(zip_get_name);
    MMD_FMU_LIB(zip_get_num_entries);
    MMD_FMU_LIB(zip_open_from_source);
    MMD_FMU_LIB(zip_source_buffer_create);
    MMD_FMU_LIB(zip_source_free);
    MMD_FMU_LIB(zip_stat_index);
    MMD_FMU_LIB(zip_strerror);
    /* libxml2 */
    MMD_FMU_LIB(xmlCtxtGetLastError);
    MMD_FMU_LIB(xmlCtxtReadMemory);
    MMD_FMU_LIB(xmlDocGetRootElement);
    MMD_FMU_LIB(xmlFreeDoc);
    MMD_FMU_LIB(xmlFreeParserCtxt);
    MMD_FMU_LIB(xmlGetProp);
    MMD_FMU_LIB(xmlMemSetup);
    MMD_FMU_LIB(xmlNewParserCtxt);
};
#undef MMD_FMU_LIB

/* The functions; valid once mmd_fmu_libs_load() returned 0. */
extern struct mmd_fmu_libs mmd_fmu_lib;

/* Load both libraries (once, from any thread; later calls return what
 * the first did).  Returns 0, or -1 with a message; a load that failed
 * for want of memory marks the run out of memory (mmd_nomem_mark). */
int mmd_fmu_libs_load(char *err, size_t errlen);

#endif
