/*
 * fmu_md.c -- modelDescription.xml of an FMI 2.0 or 3.0 FMU (see fmu_md.h):
 * the document read and checked, its interfaces and model structure; its
 * variables are read in fmu_vars.c.
 */
#include "model/fmu/fmu_md.h"
#include "model/fmu/fmu_xml.h"
#include "model/fmu/fmu_libs.h"
#include "base/infile.h"
#include "base/log.h"
#include "base/num.h"
#include "base/mem.h"

#include <errno.h>
#include <float.h>
#include <libxml/parser.h>
#include <libxml/parserInternals.h>
#include <libxml/xmlmemory.h>
#include <libxml/tree.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* XML's blanks, the separators of a list attribute. */
static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

/* The dependencies attribute of an output's <ModelStructure> entry: 1-based
 * indices (FMI 2.0) or value references (FMI 3.0), a list of unsigned
 * decimal integers separated by blanks; any other byte is refused. */
static int read_deps(struct mmd_fmu_md *md, const xmlNode *u, long k,
                     char *err, size_t errlen)
{
    char *d = mmd_xml_attr(u, "dependencies");
    const char *p, *end;
    struct mmd_fmu_var *v = &md->v[k];
    size_t n = 0;

    if (!d)
        return 0; /* undeclared: may depend on anything */
    for (p = d; *p; p++)
        n += !is_blank(*p) && (p == d || is_blank(p[-1]));
    v->deps = mmd_xcalloc(n + 1, sizeof *v->deps);
    if (!v->deps) {
        free(d);
        mmd_errf(err, errlen, "out of memory");
        return -1;
    }
    v->has_deps = 1;
    for (p = d;; p = end) {
        long x = 0, j = -1;
        while (is_blank(*p))
            p++;
        if (!*p)
            break;
        end = *p >= '0' && *p <= '9'
                  ? mmd_num_scan_long(p, 0, MMD_NUM_U32_MAX, &x)
                  : NULL;
        if (!end || (*end && !is_blank(*end))) {
            mmd_errf(err, errlen, "output '%s': dependencies=\"%.200s\" is not "
                              "a list of unsigned integers separated by "
                              "blanks",
                 v->name, d);
            free(d);
            return -1;
        }
        j = md->fmi_major == 3 ? mmd_fmu_md_find_vr(md, (unsigned long)x)
            : x >= 1 && (size_t)x <= md->nv ? x - 1 : -1;
        if (j < 0) {
            mmd_errf(err, errlen, "output '%s': dependencies=\"%.200s\" names "
                              "no variable (%ld)",
                 v->name, d, x);
            free(d);
            return -1;
        }
        v->deps[v->n_deps++] = (size_t)j;
    }
    free(d);
    return 0;
}

/* Output dependencies: FMI 2.0 <Outputs><Unknown index=...>, FMI 3.0
 * <Output valueReference=...>. */
static int read_outputs(struct mmd_fmu_md *md, const xmlNode *ms, char *err,
                        size_t errlen)
{
    const xmlNode *outs = md->fmi_major == 3 ? ms : mmd_xml_child(ms, "Outputs");

    for (const xmlNode *c = outs ? outs->children : NULL; c; c = c->next) {
        long k, r = 0;
        if (md->fmi_major == 3 && mmd_xml_is(c, "Output")) {
            k = mmd_xml_attr_u32(c, "valueReference", &r) > 0
                    ? mmd_fmu_md_find_vr(md, (unsigned long)r) : -1;
        } else if (md->fmi_major == 2 && mmd_xml_is(c, "Unknown")) {
            k = mmd_xml_attr_u32(c, "index", &r) > 0 && r >= 1 && (size_t)r <= md->nv
                    ? r - 1 : -1;
        } else {
            continue;
        }
        if (k < 0) {
            mmd_errf(err, errlen, "an output in <ModelStructure> names no "
                              "variable");
            return -1;
        }
        if (!md->v[k].has_deps && read_deps(md, c, k, err, errlen) < 0)
            return -1;
    }
    return 0;
}

/* FMI 3.0 states: <ModelStructure><ContinuousStateDerivative
 * valueReference=.../>, each a scalar Float64 with a derivative attribute;
 * <EventIndicator> elements count the event indicators. */
static int read_states3(struct mmd_fmu_md *md, const xmlNode *ms, char *err,
                        size_t errlen)
{
    size_t n = 0;

    for (const xmlNode *c = ms ? ms->children : NULL; c; c = c->next) {
        n += (size_t)mmd_xml_is(c, "ContinuousStateDerivative");
        md->n_event_indicators += (unsigned)mmd_xml_is(c, "EventIndicator");
    }
    md->state = mmd_xcalloc(n ? n : 1, sizeof *md->state);
    md->deriv = mmd_xcalloc(n ? n : 1, sizeof *md->deriv);
    if (!md->state || !md->deriv) {
        mmd_errf(err, errlen, "out of memory");
        return -1;
    }
    for (const xmlNode *c = ms ? ms->children : NULL; c; c = c->next) {
        long r = -1, k;
        if (!mmd_xml_is(c, "ContinuousStateDerivative"))
            continue;
        k = mmd_xml_attr_u32(c, "valueReference", &r) > 0
                ? mmd_fmu_md_find_vr(md, (unsigned long)r) : -1;
        if (k < 0 || md->v[k].derivative == 0 ||
            md->v[k].type != MMD_FMU_REAL ||
            md->v[md->v[k].derivative - 1].type != MMD_FMU_REAL) {
            mmd_errf(err, errlen, "<ContinuousStateDerivative valueReference=\"%ld\">"
                              " names no scalar Float64 derivative of a "
                              "scalar Float64 state",
                 r);
            return -1;
        }
        md->deriv[md->nx] = (size_t)k;
        md->state[md->nx] = md->v[k].derivative - 1;
        md->nx++;
    }
    return 0;
}

/* States: <ModelStructure><Derivatives><Unknown index=.../>, each the
 * derivative of a Real variable. */
static int read_states(struct mmd_fmu_md *md, const xmlNode *root, char *err,
                       size_t errlen)
{
    const xmlNode *ms = mmd_xml_child(root, "ModelStructure");
    const xmlNode *ders = ms ? mmd_xml_child(ms, "Derivatives") : NULL;
    size_t n = 0;

    if (ms && read_outputs(md, ms, err, errlen) < 0)
        return -1;
    if (md->fmi_major == 3)
        return read_states3(md, ms, err, errlen);
    for (const xmlNode *c = ders ? ders->children : NULL; c; c = c->next)
        n += (size_t)mmd_xml_is(c, "Unknown");
    md->state = mmd_xcalloc(n ? n : 1, sizeof *md->state);
    md->deriv = mmd_xcalloc(n ? n : 1, sizeof *md->deriv);
    if (!md->state || !md->deriv) {
        mmd_errf(err, errlen, "out of memory");
        return -1;
    }
    for (const xmlNode *c = ders ? ders->children : NULL; c; c = c->next) {
        long k = 0;
        if (!mmd_xml_is(c, "Unknown"))
            continue;
        if (mmd_xml_attr_u32(c, "index", &k) <= 0 || k < 1 || (size_t)k > md->nv ||
            md->v[(size_t)k - 1].derivative == 0) {
            mmd_errf(err, errlen, "<Derivatives><Unknown index> %ld names no "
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

/* One interface element's attributes (nothing for NULL). */
static int read_interface(struct mmd_fmu_iface *fi, const xmlNode *e,
                          char *err, size_t errlen)
{
    if (!e)
        return 0;
    fi->model_identifier = mmd_xml_attr(e, "modelIdentifier");
    if (!is_c_identifier(fi->model_identifier)) {
        mmd_errf(err, errlen, "modelIdentifier \"%s\" is not a C identifier",
             fi->model_identifier ? fi->model_identifier : "(missing)");
        return -1;
    }
    fi->once_per_process =
        mmd_xml_attr_bool(e, "canBeInstantiatedOnlyOncePerProcess");
    fi->needs_execution_tool = mmd_xml_attr_bool(e, "needsExecutionTool");
    return 0;
}

void mmd_fmu_md_use(struct mmd_fmu_md *md, int cosim)
{
    const struct mmd_fmu_iface *fi = cosim ? &md->cs : &md->me;

    md->cosim = cosim;
    md->model_identifier = fi->model_identifier;
    md->once_per_process = fi->once_per_process;
    md->needs_execution_tool = fi->needs_execution_tool;
}

static int read_root(struct mmd_fmu_md *md, const xmlDoc *doc, char *err,
                     size_t errlen)
{
    const xmlNode *root = mmd_fmu_lib.xmlDocGetRootElement(doc), *me, *cs;
    char *ver;
    int ok = 1;

    if (!root || !mmd_xml_is(root, "fmiModelDescription")) {
        mmd_errf(err, errlen, "the root element is <%s>, not "
                          "<fmiModelDescription>",
             root ? (const char *)root->name : "(none)");
        return -1;
    }
    ver = mmd_xml_attr(root, "fmiVersion");
    md->fmi_major = !ver ? 0 : strcmp(ver, "2.0") == 0 ? 2
                             : strncmp(ver, "3.", 2) == 0 ? 3 : 0;
    if (!md->fmi_major) {
        mmd_errf(err, errlen, "fmiVersion \"%s\" is neither \"2.0\" nor \"3.0\"",
             ver ? ver : "(missing)");
        free(ver);
        return -1;
    }
    free(ver);
    md->model_name = mmd_xml_attr(root, "modelName");
    md->guid = mmd_xml_attr(root, md->fmi_major == 3 ? "instantiationToken" : "guid");
    md->description = mmd_xml_attr(root, "description");
    md->version = mmd_xml_attr(root, "version");
    md->generation_tool = mmd_xml_attr(root, "generationTool");
    {
        double n = mmd_xml_attr_num(root, "numberOfEventIndicators", 0.0, &ok);
        if (!ok || n < 0 || n > 1e9 || n != floor(n)) {
            mmd_errf(err, errlen, "numberOfEventIndicators is not a count");
            return -1;
        }
        md->n_event_indicators = (unsigned)n;
    }
    if (!md->guid) {
        mmd_errf(err, errlen, "<fmiModelDescription> has no %s",
             md->fmi_major == 3 ? "instantiationToken" : "guid");
        return -1;
    }
    me = mmd_xml_child(root, "ModelExchange");
    cs = mmd_xml_child(root, "CoSimulation");
    if (!me && !cs) {
        mmd_errf(err, errlen, "neither a <ModelExchange> nor a <CoSimulation> "
                              "element");
        return -1;
    }
    md->has_me = me != NULL;
    md->has_cs = cs != NULL;
    /* An FMU with both runs as Model Exchange unless told otherwise
     * (mmd_fmu_md_use); these are Model Exchange's until then. */
    if (read_interface(&md->me, me, err, errlen) < 0 ||
        read_interface(&md->cs, cs, err, errlen) < 0)
        return -1;
    if (cs) {
        md->cs_can_state = mmd_xml_attr_bool(cs, "canGetAndSetFMUstate") ||
                           mmd_xml_attr_bool(cs, "canGetAndSetFMUState");
        md->cs_variable_step =
            mmd_xml_attr_bool(cs, "canHandleVariableCommunicationStepSize");
        md->cs_serialize = mmd_xml_attr_bool(cs, "canSerializeFMUstate") ||
                           mmd_xml_attr_bool(cs, "canSerializeFMUState");
    }
    {
        const xmlNode *de = mmd_xml_child(root, "DefaultExperiment");
        md->step_size = de ? mmd_xml_attr_num(de, "stepSize", 0.0, &ok) : 0.0;
        if (!ok || !(md->step_size >= 0.0) || !isfinite(md->step_size)) {
            mmd_errf(err, errlen, "<DefaultExperiment> stepSize is not a "
                                  "number >= 0");
            return -1;
        }
    }
    mmd_fmu_md_use(md, !me);
    if (mmd_fmu_md_read_vars(md, root, err, errlen) < 0 ||
        read_states(md, root, err, errlen) < 0)
        return -1;
    return 0;
}

/* The largest modelDescription.xml read: far beyond any real FMU's
 * (tens of kB to a few MB), well within libxml2's int sizes. */
#define MMD_FMU_MD_MAX_BYTES (64u << 20)

/* libxml2 allocates through the host's allocation path (mem.h), so a
 * failure inside the parser marks the run out of memory.  The functions
 * are libc's underneath: memory from before the switch frees alike. */
static pthread_once_t xml_mem_once = PTHREAD_ONCE_INIT;

static void xml_mem_setup(void)
{
    mmd_fmu_lib.xmlMemSetup(free, mmd_xmalloc, mmd_xrealloc, mmd_xstrdup);
}

/* The parser's first error: later ones follow from it ("Extra content at
 * the end of the document" after an attribute too long to read). */
struct first_error {
    int seen, line, code;
    char message[200];
};

static void keep_first_error(void *ctx, xmlErrorPtr e)
{
    struct first_error *f = ((xmlParserCtxtPtr)ctx)->_private;

    if (!f || f->seen++ || !e)
        return;
    f->line = e->line;
    f->code = e->code;
    snprintf(f->message, sizeof f->message, "%s",
             e->message ? e->message : "unknown");
    f->message[strcspn(f->message, "\n")] = '\0';
}

int mmd_fmu_md_read(struct mmd_fmu_md *md, const char *path, char *err,
                    size_t errlen)
{
    char why[1200], *text;
    size_t len;
    xmlParserCtxtPtr ctxt;
    xmlDocPtr doc;
    int rc;

    struct first_error first = {0};

    memset(md, 0, sizeof *md);
    if (mmd_fmu_libs_load(err, errlen) < 0)
        return -1;
    pthread_once(&xml_mem_once, xml_mem_setup);
    ctxt = mmd_fmu_lib.xmlNewParserCtxt();
    if (!ctxt) {
        mmd_nomem_printf(err, errlen, "out of memory reading %s", path);
        return -1;
    }
    ctxt->_private = &first;
    ctxt->sax->serror = keep_first_error;
    /* No XML_PARSE_NOENT, XML_PARSE_DTDLOAD or XML_PARSE_DTDATTR: entities
     * stay unexpanded and no external subset is fetched. */
    /* Read whole through the host's reader (bounded, regular files only,
     * its failures told as ours), then parsed from memory: libxml2 does
     * no file I/O of its own. */
    if (access(path, F_OK) != 0 && errno == ENOENT) {
        mmd_errf(err, errlen, "no modelDescription.xml in the archive");
        mmd_fmu_lib.xmlFreeParserCtxt(ctxt);
        return -1;
    }
    text = mmd_infile_read(path, MMD_FMU_MD_MAX_BYTES, &len, why, sizeof why);
    if (!text) {
        if (mmd_nomem_seen())
            mmd_nomem_printf(err, errlen, "out of memory reading "
                                          "modelDescription.xml");
        else
            mmd_errf(err, errlen, "%s", why);
        mmd_fmu_lib.xmlFreeParserCtxt(ctxt);
        return -1;
    }
    doc = mmd_fmu_lib.xmlCtxtReadMemory(ctxt, text, (int)len, path, NULL,
                            XML_PARSE_NONET | XML_PARSE_NOERROR |
                                XML_PARSE_NOWARNING);
    free(text);
    if (!doc) {
        const xmlError *e = mmd_fmu_lib.xmlCtxtGetLastError(ctxt);
        if (mmd_nomem_seen() || (e && e->code == XML_ERR_NO_MEMORY))
            mmd_nomem_printf(err, errlen, "out of memory reading "
                                          "modelDescription.xml");
        else if (first.seen && strstr(first.message, "length too long"))
            mmd_errf(err, errlen,
                     "modelDescription.xml is not well-formed XML (line %d: "
                     "a value longer than %d bytes, the XML reader's limit: "
                     "%s)",
                     first.line, XML_MAX_TEXT_LENGTH, first.message);
        else if (first.seen)
            mmd_errf(err, errlen,
                     "modelDescription.xml is not well-formed XML (line %d: "
                     "%s)",
                     first.line, first.message);
        else
            mmd_errf(err, errlen,
                 "modelDescription.xml is not well-formed XML (line %d: %s)",
                 e ? e->line : 0,
                 e && e->message ? strtok(e->message, "\n") : "unknown");
        mmd_fmu_lib.xmlFreeParserCtxt(ctxt);
        return -1;
    }
    mmd_fmu_lib.xmlFreeParserCtxt(ctxt);
    if (doc->intSubset || doc->extSubset) {
        mmd_errf(err, errlen, "modelDescription.xml declares a DTD (<!DOCTYPE>): "
                          "refused, so no entity is ever expanded");
        mmd_fmu_lib.xmlFreeDoc(doc);
        return -1;
    }
    rc = read_root(md, doc, err, errlen);
    mmd_fmu_lib.xmlFreeDoc(doc);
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
        free(md->v[i].deps);
    }
    free(md->v);
    free(md->state);
    free(md->deriv);
    free(md->model_name);
    free(md->me.model_identifier);
    free(md->cs.model_identifier);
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
