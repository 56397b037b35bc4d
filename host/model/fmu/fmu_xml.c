/*
 * fmu_xml.c -- reading elements and attributes of modelDescription.xml
 * (see fmu_xml.h).
 */
#include "model/fmu/fmu_xml.h"
#include "model/fmu/fmu_libs.h"

#include <errno.h>
#include <float.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/log.h"
#include "base/mem.h"
#include "base/num.h"

int mmd_xml_is(const xmlNode *n, const char *name)
{
    return n->type == XML_ELEMENT_NODE &&
           strcmp((const char *)n->name, name) == 0;
}

const xmlNode *mmd_xml_child(const xmlNode *n, const char *name)
{
    for (const xmlNode *c = n->children; c; c = c->next)
        if (mmd_xml_is(c, name))
            return c;
    return NULL;
}

/* An attribute as a malloc'ed string, or NULL. */
char *mmd_xml_attr(const xmlNode *n, const char *name)
{
    xmlChar *v = mmd_fmu_lib.xmlGetProp(n, (const xmlChar *)name);
    char *s = v ? mmd_xstrdup((const char *)v) : NULL;

    free(v); /* libxml2 allocates with libc's (fmu_md.c: xmlMemSetup) */
    return s;
}

int mmd_xml_attr_is(const xmlNode *n, const char *name, const char *value)
{
    char *v = mmd_xml_attr(n, name);
    int eq = v && strcmp(v, value) == 0;

    free(v);
    return eq;
}

int mmd_xml_attr_bool(const xmlNode *n, const char *name)
{
    return mmd_xml_attr_is(n, name, "true") || mmd_xml_attr_is(n, name, "1");
}

/* A numeric attribute; *ok = 0 if present but not a number. */
double mmd_xml_attr_num(const xmlNode *n, const char *name, double dflt,
                        int *ok)
{
    char *v = mmd_xml_attr(n, name);
    double x = dflt;

    if (v && mmd_num_parse_as(v, MMD_NUM_BLANKS, &x) < 0)
        *ok = 0;
    free(v);
    return x;
}

/* An unsigned 32-bit integer attribute (a value reference or an index):
 * 1 and *x set, 0 if absent, -1 if present but not such an integer. */
int mmd_xml_attr_u32(const xmlNode *n, const char *name, long *x)
{
    char *v = mmd_xml_attr(n, name);
    int rc = !v ? 0
             : v[0] >= '0' && v[0] <= '9' &&
                     mmd_num_parse_long(v, 0, MMD_NUM_U32_MAX, x) == 0
                 ? 1
                 : -1;

    free(v);
    return rc;
}
