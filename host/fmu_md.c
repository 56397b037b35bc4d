/*
 * fmu_md.c -- modelDescription.xml of an FMI 2.0 FMU (see fmu_md.h).
 */
#include "fmu_md.h"

#include <errno.h>
#include <float.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void errf(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void errf(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

static int is(const xmlNode *n, const char *name)
{
    return n->type == XML_ELEMENT_NODE &&
           strcmp((const char *)n->name, name) == 0;
}

static const xmlNode *child(const xmlNode *n, const char *name)
{
    for (const xmlNode *c = n->children; c; c = c->next)
        if (is(c, name))
            return c;
    return NULL;
}

/* An attribute as a malloc'ed string, or NULL. */
static char *attr(const xmlNode *n, const char *name)
{
    xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
    char *s = v ? strdup((const char *)v) : NULL;

    xmlFree(v);
    return s;
}

static int attr_is(const xmlNode *n, const char *name, const char *value)
{
    char *v = attr(n, name);
    int eq = v && strcmp(v, value) == 0;

    free(v);
    return eq;
}

static int attr_bool(const xmlNode *n, const char *name)
{
    return attr_is(n, name, "true") || attr_is(n, name, "1");
}

/* A numeric attribute; *ok = 0 if present but not a number. */
static double attr_num(const xmlNode *n, const char *name, double dflt,
                       int *ok)
{
    char *v = attr(n, name), *end;
    double x = dflt;

    if (v) {
        errno = 0;
        x = strtod(v, &end);
        if (end == v || *end || errno == ERANGE || !isfinite(x))
            *ok = 0;
    }
    free(v);
    return x;
}

static int parse_causality(const char *s)
{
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

/* The unit of a <SimpleType name=...><Real unit=.../> in TypeDefinitions. */
static char *declared_unit(const xmlNode *root, const char *type)
{
    const xmlNode *td = child(root, "TypeDefinitions");

    for (const xmlNode *t = td ? td->children : NULL; t; t = t->next)
        if (is(t, "SimpleType") && attr_is(t, "name", type)) {
            const xmlNode *r = child(t, "Real");
            return r ? attr(r, "unit") : NULL;
        }
    return NULL;
}

static int read_var(const xmlNode *root, const xmlNode *sv, size_t k,
                    struct mmd_fmu_var *v, char *err, size_t errlen)
{
    const xmlNode *t;
    char *c = attr(sv, "causality"), *vb = attr(sv, "variability");
    char *vr = attr(sv, "valueReference"), *end = NULL;
    int ok = 1;

    v->name = attr(sv, "name");
    v->description = attr(sv, "description");
    v->causality = parse_causality(c);
    v->variability = parse_variability(vb);
    if (vr) {
        errno = 0;
        unsigned long x = strtoul(vr, &end, 10);
        v->vr = (unsigned)x;
        ok = end != vr && !*end && errno == 0 && x <= 0xffffffffu;
    }
    free(c);
    free(vb);
    free(vr);
    if (!v->name || !end || !ok) {
        errf(err, errlen, "ScalarVariable %zu has %s", k,
             !v->name ? "no name" : "no valid valueReference");
        return -1;
    }
    if (v->causality < 0 || v->variability < 0) {
        errf(err, errlen, "variable '%s': unknown %s", v->name,
             v->causality < 0 ? "causality" : "variability");
        return -1;
    }
    v->type = MMD_FMU_OTHER;
    for (t = sv->children; t; t = t->next)
        if (t->type == XML_ELEMENT_NODE)
            break;
    if (t && is(t, "Real"))
        v->type = MMD_FMU_REAL;
    else if (t && (is(t, "Integer") || is(t, "Enumeration")))
        v->type = MMD_FMU_INTEGER;
    else if (t && is(t, "Boolean"))
        v->type = MMD_FMU_BOOLEAN;
    v->min = -DBL_MAX;
    v->max = DBL_MAX;
    v->nominal = 1.0;
    if (!t || v->type == MMD_FMU_OTHER)
        return 0;
    v->start_text = attr(t, "start");
    if (v->type == MMD_FMU_BOOLEAN) {
        if (v->start_text)
            v->start = attr_bool(t, "start");
    } else {
        v->start = attr_num(t, "start", 0.0, &ok);
        v->min = attr_num(t, "min", -DBL_MAX, &ok);
        v->max = attr_num(t, "max", DBL_MAX, &ok);
    }
    if (v->type == MMD_FMU_REAL) {
        double d = attr_num(t, "derivative", 0.0, &ok);
        v->nominal = fabs(attr_num(t, "nominal", 1.0, &ok));
        if (!(v->nominal > 0))
            v->nominal = 1.0;
        v->derivative = d >= 1 && d == floor(d) ? (size_t)d : 0;
        if (d != 0 && v->derivative == 0)
            ok = 0;
        v->unit = attr(t, "unit");
        if (!v->unit) {
            char *dt = attr(t, "declaredType");
            if (dt)
                v->unit = declared_unit(root, dt);
            free(dt);
        }
    }
    if (!ok) {
        errf(err, errlen, "variable '%s': an attribute (start, min, max, "
                          "nominal or derivative) is not a number",
             v->name);
        return -1;
    }
    return 0;
}

static int read_vars(struct mmd_fmu_md *md, const xmlNode *root, char *err,
                     size_t errlen)
{
    const xmlNode *mv = child(root, "ModelVariables");
    size_t n = 0;

    if (!mv) {
        errf(err, errlen, "no <ModelVariables>");
        return -1;
    }
    for (const xmlNode *c = mv->children; c; c = c->next)
        n += (size_t)is(c, "ScalarVariable");
    md->v = calloc(n ? n : 1, sizeof *md->v);
    if (!md->v) {
        errf(err, errlen, "out of memory");
        return -1;
    }
    for (const xmlNode *c = mv->children; c; c = c->next)
        if (is(c, "ScalarVariable")) {
            md->nv++;
            if (read_var(root, c, md->nv, &md->v[md->nv - 1], err, errlen) <
                0)
                return -1;
        }
    for (size_t i = 0; i < md->nv; i++)
        if (md->v[i].derivative > md->nv ||
            (md->v[i].derivative &&
             md->v[md->v[i].derivative - 1].type != MMD_FMU_REAL)) {
            errf(err, errlen, "variable '%s': derivative=\"%zu\" names no "
                              "Real variable",
                 md->v[i].name, md->v[i].derivative);
            return -1;
        }
    return 0;
}

/* States: <ModelStructure><Derivatives><Unknown index=.../>, each the
 * derivative of a Real variable. */
static int read_states(struct mmd_fmu_md *md, const xmlNode *root, char *err,
                       size_t errlen)
{
    const xmlNode *ms = child(root, "ModelStructure");
    const xmlNode *ders = ms ? child(ms, "Derivatives") : NULL;
    size_t n = 0;

    for (const xmlNode *c = ders ? ders->children : NULL; c; c = c->next)
        n += (size_t)is(c, "Unknown");
    md->state = calloc(n ? n : 1, sizeof *md->state);
    md->deriv = calloc(n ? n : 1, sizeof *md->deriv);
    if (!md->state || !md->deriv) {
        errf(err, errlen, "out of memory");
        return -1;
    }
    for (const xmlNode *c = ders ? ders->children : NULL; c; c = c->next) {
        int ok = 1;
        double k;
        if (!is(c, "Unknown"))
            continue;
        k = attr_num(c, "index", 0.0, &ok);
        if (!ok || k < 1 || k > (double)md->nv || k != floor(k) ||
            md->v[(size_t)k - 1].derivative == 0) {
            errf(err, errlen, "<Derivatives><Unknown index> %g names no "
                              "variable with a derivative attribute",
                 k);
            return -1;
        }
        md->deriv[md->nx] = (size_t)k - 1;
        md->state[md->nx] = md->v[(size_t)k - 1].derivative - 1;
        md->nx++;
    }
    return 0;
}

static int is_c_identifier(const char *s)
{
    if (!s || !((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') ||
                *s == '_'))
        return 0;
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') ||
              (*s >= '0' && *s <= '9') || *s == '_'))
            return 0;
    return 1;
}

static int read_root(struct mmd_fmu_md *md, const xmlDoc *doc, char *err,
                     size_t errlen)
{
    const xmlNode *root = xmlDocGetRootElement(doc), *me;
    char *ver;
    int ok = 1;

    if (!root || !is(root, "fmiModelDescription")) {
        errf(err, errlen, "the root element is <%s>, not "
                          "<fmiModelDescription>",
             root ? (const char *)root->name : "(none)");
        return -1;
    }
    ver = attr(root, "fmiVersion");
    if (!ver || strcmp(ver, "2.0") != 0) {
        if (ver && strncmp(ver, "3.", 2) == 0)
            errf(err, errlen, "fmiVersion \"%s\": FMI 3.0 is not supported "
                              "(this bridge implements FMI 2.0 Model "
                              "Exchange)",
                 ver);
        else
            errf(err, errlen, "fmiVersion \"%s\" is not \"2.0\"",
                 ver ? ver : "(missing)");
        free(ver);
        return -1;
    }
    free(ver);
    md->model_name = attr(root, "modelName");
    md->guid = attr(root, "guid");
    md->description = attr(root, "description");
    md->version = attr(root, "version");
    md->generation_tool = attr(root, "generationTool");
    md->n_event_indicators =
        (unsigned)attr_num(root, "numberOfEventIndicators", 0.0, &ok);
    md->has_cosimulation = child(root, "CoSimulation") != NULL;
    if (!md->guid) {
        errf(err, errlen, "<fmiModelDescription> has no guid");
        return -1;
    }
    me = child(root, "ModelExchange");
    if (!me) {
        errf(err, errlen,
             md->has_cosimulation
                 ? "Co-Simulation only: no <ModelExchange> element (mmd "
                   "needs Model Exchange to hold the car at each operating "
                   "point)"
                 : "no <ModelExchange> element");
        return -1;
    }
    md->model_identifier = attr(me, "modelIdentifier");
    if (!is_c_identifier(md->model_identifier)) {
        errf(err, errlen, "modelIdentifier \"%s\" is not a C identifier",
             md->model_identifier ? md->model_identifier : "(missing)");
        return -1;
    }
    md->once_per_process = attr_bool(me, "canBeInstantiatedOnlyOncePerProcess");
    md->needs_execution_tool = attr_bool(me, "needsExecutionTool");
    if (read_vars(md, root, err, errlen) < 0 ||
        read_states(md, root, err, errlen) < 0)
        return -1;
    return 0;
}

int mmd_fmu_md_read(struct mmd_fmu_md *md, const char *path, char *err,
                    size_t errlen)
{
    xmlParserCtxtPtr ctxt;
    xmlDocPtr doc;
    int rc;

    memset(md, 0, sizeof *md);
    ctxt = xmlNewParserCtxt();
    if (!ctxt) {
        errf(err, errlen, "xmlNewParserCtxt failed");
        return -1;
    }
    /* No XML_PARSE_NOENT, XML_PARSE_DTDLOAD or XML_PARSE_DTDATTR: entities
     * stay unexpanded and no external subset is fetched. */
    doc = xmlCtxtReadFile(ctxt, path, NULL,
                          XML_PARSE_NONET | XML_PARSE_NOERROR |
                              XML_PARSE_NOWARNING);
    if (!doc) {
        const xmlError *e = xmlCtxtGetLastError(ctxt);
        if (e && e->code == XML_IO_LOAD_ERROR)
            errf(err, errlen, "no modelDescription.xml in the archive");
        else
            errf(err, errlen,
                 "modelDescription.xml is not well-formed XML (line %d: %s)",
                 e ? e->line : 0,
                 e && e->message ? strtok(e->message, "\n") : "unknown");
        xmlFreeParserCtxt(ctxt);
        return -1;
    }
    xmlFreeParserCtxt(ctxt);
    if (doc->intSubset || doc->extSubset) {
        errf(err, errlen, "modelDescription.xml declares a DTD (<!DOCTYPE>): "
                          "refused, so no entity is ever expanded");
        xmlFreeDoc(doc);
        return -1;
    }
    rc = read_root(md, doc, err, errlen);
    xmlFreeDoc(doc);
    if (rc < 0)
        mmd_fmu_md_free(md);
    return rc;
}

void mmd_fmu_md_free(struct mmd_fmu_md *md)
{
    for (size_t i = 0; i < md->nv && md->v; i++) {
        free(md->v[i].name);
        free(md->v[i].description);
        free(md->v[i].unit);
        free(md->v[i].start_text);
    }
    free(md->v);
    free(md->state);
    free(md->deriv);
    free(md->model_name);
    free(md->model_identifier);
    free(md->guid);
    free(md->description);
    free(md->version);
    free(md->generation_tool);
    memset(md, 0, sizeof *md);
}

long mmd_fmu_md_find(const struct mmd_fmu_md *md, const char *name)
{
    for (size_t i = 0; i < md->nv; i++)
        if (strcmp(md->v[i].name, name) == 0)
            return (long)i;
    return -1;
}
