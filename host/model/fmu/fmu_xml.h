/*
 * fmu_xml.h -- the pieces of reading modelDescription.xml shared by
 * fmu_md.c (the document, its interfaces and structure), fmu_vars.c (its
 * variables) and fmu_xml.c (elements and attributes); inside model/fmu/
 * only.
 */
#ifndef MMD_FMU_XML_H
#define MMD_FMU_XML_H

#include <libxml/tree.h>
#include <stddef.h>

#include "model/fmu/fmu_md.h"

/* n is an element named `name`. */
int mmd_xml_is(const xmlNode *n, const char *name);
/* n's first child element named `name`, or NULL. */
const xmlNode *mmd_xml_child(const xmlNode *n, const char *name);
/* The attribute's value (free() it), or NULL when absent. */
char *mmd_xml_attr(const xmlNode *n, const char *name);
/* The attribute is present and equal to value. */
int mmd_xml_attr_is(const xmlNode *n, const char *name, const char *value);
/* The attribute is "true" or "1". */
int mmd_xml_attr_bool(const xmlNode *n, const char *name);
/* A number attribute, dflt when absent; *ok = 0 when it is no number. */
double mmd_xml_attr_num(const xmlNode *n, const char *name, double dflt,
                        int *ok);
/* An unsigned 32-bit integer attribute (a value reference or an index):
 * 1 and *x set, 0 if absent, -1 if present but not such an integer. */
int mmd_xml_attr_u32(const xmlNode *n, const char *name, long *x);

/* Every variable of the document's root into md->v (fmu_vars.c).
 * Returns 0, or -1 with a message. */
int mmd_fmu_md_read_vars(struct mmd_fmu_md *md, const xmlNode *root,
                         char *err, size_t errlen);
/* The index in md->v of the variable with value reference vr, or -1. */
long mmd_fmu_md_find_vr(const struct mmd_fmu_md *md, unsigned long vr);

#endif
