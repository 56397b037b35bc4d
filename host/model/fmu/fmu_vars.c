/*
 * fmu_vars.c -- the variables of modelDescription.xml (see fmu_xml.h):
 * each ScalarVariable (FMI 2.0) or typed variable (FMI 3.0) with its
 * causality, variability, unit and start value, and their value
 * references, integers in range and unique where the standard says so.
 */
#include "model/fmu/fmu_md.h"
#include "model/fmu/fmu_xml.h"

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

static int parse_causality(const char *s)
{
    /* FMI 3.0: a structural parameter sizes arrays; mmd does not set it */
    if (s && strcmp(s, "structuralParameter") == 0)
        return MMD_FMU_CALCULATED;
    static const char *const w[] = {"local", "parameter",
                                    "calculatedParameter", "input", "output",
                                    "independent"};
    for (int i = 0; i < 6; i++)
        if (s && strcmp(s, w[i]) == 0)
            return i;
    return s ? -1 : MMD_FMU_LOCAL;
}

static int parse_variability(const char *s)
{
    static const char *const w[] = {"continuous", "constant", "fixed",
                                    "tunable", "discrete"};
    for (int i = 0; i < 5; i++)
        if (s && strcmp(s, w[i]) == 0)
            return i;
    return s ? -1 : MMD_FMU_CONTINUOUS;
}

/* The unit of a declared type: <SimpleType name=...><Real unit=.../>
 * (FMI 2.0) or <Float64Type name=... unit=.../> (FMI 3.0). */
static char *declared_unit(const xmlNode *root, const char *type)
{
    const xmlNode *td = mmd_xml_child(root, "TypeDefinitions");

    for (const xmlNode *t = td ? td->children : NULL; t; t = t->next) {
        if (mmd_xml_is(t, "SimpleType") && mmd_xml_attr_is(t, "name", type)) {
            const xmlNode *r = mmd_xml_child(t, "Real");
            return r ? mmd_xml_attr(r, "unit") : NULL;
        }
        if (mmd_xml_is(t, "Float64Type") && mmd_xml_attr_is(t, "name", type))
            return mmd_xml_attr(t, "unit");
    }
    return NULL;
}

/* One variable: an FMI 2.0 <ScalarVariable> with its type element inside,
 * or an FMI 3.0 element named for its type (<Float64 .../>). */
static int read_var(const xmlNode *root, const xmlNode *sv, int v3, size_t k,
                    struct mmd_fmu_var *v, char *err, size_t errlen)
{
    const xmlNode *t;
    char *c = mmd_xml_attr(sv, "causality"), *vb = mmd_xml_attr(sv, "variability");
    char *vr = mmd_xml_attr(sv, "valueReference");
    long x = -1;
    int ok = 1;

    v->name = mmd_xml_attr(sv, "name");
    v->description = mmd_xml_attr(sv, "description");
    v->causality = parse_causality(c);
    v->variability = parse_variability(vb);
    free(c);
    free(vb);
    if (!v->name || mmd_xml_attr_u32(sv, "valueReference", &x) <= 0) {
        if (!v->name || !vr)
            mmd_errf(err, errlen, "ScalarVariable %zu has %s", k,
                     !v->name ? "no name" : "no valueReference");
        else
            mmd_errf(err, errlen, "variable '%s': no valid valueReference: "
                                  "\"%.40s\" is not an unsigned 32-bit "
                                  "integer",
                     v->name, vr);
        free(vr);
        return -1;
    }
    free(vr);
    v->vr = (unsigned)x;
    if (v->causality < 0 || v->variability < 0) {
        mmd_errf(err, errlen, "variable '%s': unknown %s", v->name,
             v->causality < 0 ? "causality" : "variability");
        return -1;
    }
    v->type = MMD_FMU_OTHER;
    if (v3) {
        t = sv;
        if (mmd_xml_child(sv, "Dimension"))
            v->type = MMD_FMU_OTHER; /* an array: not exchanged */
        else if (mmd_xml_is(t, "Float64"))
            v->type = MMD_FMU_REAL;
        else if (mmd_xml_is(t, "Int32"))
            v->type = MMD_FMU_INTEGER;
        else if (mmd_xml_is(t, "Boolean"))
            v->type = MMD_FMU_BOOLEAN;
    } else {
        for (t = sv->children; t; t = t->next)
            if (t->type == XML_ELEMENT_NODE)
                break;
        if (t && mmd_xml_is(t, "Real"))
            v->type = MMD_FMU_REAL;
        else if (t && (mmd_xml_is(t, "Integer") || mmd_xml_is(t, "Enumeration")))
            v->type = MMD_FMU_INTEGER;
        else if (t && mmd_xml_is(t, "Boolean"))
            v->type = MMD_FMU_BOOLEAN;
    }
    v->min = -DBL_MAX;
    v->max = DBL_MAX;
    v->nominal = 1.0;
    if (!t || v->type == MMD_FMU_OTHER)
        return 0;
    v->start_text = mmd_xml_attr(t, "start");
    if (v->type == MMD_FMU_BOOLEAN) {
        if (v->start_text)
            v->start = mmd_xml_attr_bool(t, "start");
    } else {
        v->start = mmd_xml_attr_num(t, "start", 0.0, &ok);
        v->min = mmd_xml_attr_num(t, "min", -DBL_MAX, &ok);
        v->max = mmd_xml_attr_num(t, "max", DBL_MAX, &ok);
    }
    if (v->type == MMD_FMU_REAL) {
        long d = 0;
        int has = mmd_xml_attr_u32(t, "derivative", &d);
        v->nominal = fabs(mmd_xml_attr_num(t, "nominal", 1.0, &ok));
        if (!(v->nominal > 0))
            v->nominal = 1.0;
        v->has_deriv = has != 0;
        if (has < 0)
            ok = 0;
        v->deriv_ref = has > 0 ? (unsigned long)d : 0;
        /* FMI 2.0 names the state by its 1-based index, FMI 3.0 by its
         * value reference (resolved once all variables are read) */
        v->derivative = v->has_deriv && !v3 ? (size_t)v->deriv_ref : 0;
        if (v->has_deriv && !v3 && v->derivative == 0)
            ok = 0;
        v->unit = mmd_xml_attr(t, "unit");
        if (!v->unit) {
            char *dt = mmd_xml_attr(t, "declaredType");
            if (dt)
                v->unit = declared_unit(root, dt);
            free(dt);
        }
    }
    if (!ok) {
        mmd_errf(err, errlen, "variable '%s': an attribute (start, min, max, "
                          "nominal or derivative) is not a number",
             v->name);
        return -1;
    }
    return 0;
}

/* The variable with value reference vr, or -1. */
long mmd_fmu_md_find_vr(const struct mmd_fmu_md *md, unsigned long vr)
{
    for (size_t i = 0; i < md->nv; i++)
        if (md->v[i].vr == vr)
            return (long)i;
    return -1;
}

struct vr_key {
    unsigned long vr;
    int type;
    size_t i;
};

/* By value reference, then by type (FMI 2.0's aliases share both). */
static int by_vr(const void *a, const void *b)
{
    const struct vr_key *x = a, *y = b;

    if (x->vr != y->vr)
        return x->vr < y->vr ? -1 : 1;
    if (x->type != y->type)
        return x->type < y->type ? -1 : 1;
    return x->i < y->i ? -1 : x->i > y->i;
}

/* Value references are unique: FMI 3.0 gives every variable its own; in
 * FMI 2.0 they are unique per base type, variables of one type that share
 * one being aliases of each other, which an input may not be (setting it
 * would set the other). */
static int unique_vrs(const struct mmd_fmu_md *md, char *err, size_t errlen)
{
    struct vr_key *ix = mmd_xcalloc(md->nv ? md->nv : 1, sizeof *ix);
    int rc = 0;

    if (!ix) {
        mmd_errf(err, errlen, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < md->nv; i++)
        ix[i] = (struct vr_key){md->v[i].vr, md->v[i].type, i};
    qsort(ix, md->nv, sizeof *ix, by_vr);
    for (size_t i = 1; i < md->nv && rc == 0; i++) {
        const struct mmd_fmu_var *a = &md->v[ix[i - 1].i], *b = &md->v[ix[i].i];
        if (a->vr != b->vr || (md->fmi_major == 2 && a->type != b->type))
            continue;
        if (md->fmi_major == 3) {
            mmd_errf(err, errlen, "variables '%s' and '%s' share "
                                  "valueReference %u: refused (FMI 3.0 "
                                  "gives each variable its own)",
                     a->name, b->name, a->vr);
            rc = -1;
        } else if (a->causality == MMD_FMU_INPUT ||
                   b->causality == MMD_FMU_INPUT) {
            mmd_errf(err, errlen, "variables '%s' and '%s' share "
                                  "valueReference %u, and %s is an input: "
                                  "refused (an input has no alias)",
                     a->name, b->name, a->vr,
                     a->causality == MMD_FMU_INPUT ? a->name : b->name);
            rc = -1;
        }
    }
    free(ix);
    return rc;
}

int mmd_fmu_md_read_vars(struct mmd_fmu_md *md, const xmlNode *root, char *err,
                     size_t errlen)
{
    const xmlNode *mv = mmd_xml_child(root, "ModelVariables");
    size_t n = 0;

    if (!mv) {
        mmd_errf(err, errlen, "no <ModelVariables>");
        return -1;
    }
    int v3 = md->fmi_major == 3;

    /* FMI 2.0: <ScalarVariable> elements; FMI 3.0: every element. */
    for (const xmlNode *c = mv->children; c; c = c->next)
        n += v3 ? (size_t)(c->type == XML_ELEMENT_NODE)
                : (size_t)mmd_xml_is(c, "ScalarVariable");
    md->v = mmd_xcalloc(n ? n : 1, sizeof *md->v);
    if (!md->v) {
        mmd_errf(err, errlen, "out of memory");
        return -1;
    }
    for (const xmlNode *c = mv->children; c; c = c->next)
        if (v3 ? c->type == XML_ELEMENT_NODE : mmd_xml_is(c, "ScalarVariable")) {
            md->nv++;
            if (read_var(root, c, v3, md->nv, &md->v[md->nv - 1], err,
                         errlen) < 0)
                return -1;
        }
    if (unique_vrs(md, err, errlen) < 0)
        return -1;
    for (size_t i = 0; v3 && i < md->nv; i++)
        if (md->v[i].has_deriv) {
            long s = mmd_fmu_md_find_vr(md, md->v[i].deriv_ref);
            if (s < 0) {
                mmd_errf(err, errlen, "variable '%s': derivative=\"%lu\" is no "
                                  "value reference",
                     md->v[i].name, md->v[i].deriv_ref);
                return -1;
            }
            md->v[i].derivative = (size_t)s + 1;
        }
    for (size_t i = 0; i < md->nv; i++)
        if (md->v[i].derivative > md->nv ||
            (md->v[i].derivative &&
             md->v[md->v[i].derivative - 1].type != MMD_FMU_REAL)) {
            mmd_errf(err, errlen, "variable '%s': derivative=\"%zu\" names no "
                              "Real variable",
                 md->v[i].name, md->v[i].derivative);
            return -1;
        }
    return 0;
}
