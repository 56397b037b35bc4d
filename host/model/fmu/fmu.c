/*
 * fmu.c -- the FMI 2.0 Model Exchange bridge (see fmu.h).
 *
 * Opening builds, once, everything an instance needs: the value references
 * of the inputs and of the variables the outputs, velocities and constants
 * are made of, each output as a linear expression over those variables
 * (fmu_map.h), the states shown to the host (the FMU's continuous states
 * less the ignored ones) and the parameter table.  An instance then only
 * moves numbers between the host's arrays and the FMU.
 */
#include "model/fmu/fmu.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "model/fmu/fmi2.h"
#include "model/fmu/fmi3.h"
#include "model/fmu/fmu_map.h"
#include "model/fmu/fmu_md.h"
#include "model/fmu/fmu_unpack.h"
#include "base/log.h"
#include "base/num.h"

/* The operating-point quantities an initial state may use ([states]). */
enum { OP_VX, OP_VY, OP_R, OP_SPEED, OP_BETA, OP_STEER, N_OP };
static const char *const op_names[N_OP] = {"vx", "vy", "r", "speed", "beta",
                                           "steer"};
static const char *const input_names[MMD_NUM_INPUTS] = {"steer", "mz_ext",
                                                        "drive"};
static const char *const std_outputs[MMD_NUM_STD_OUTPUTS] = {
    "vx", "vy", "r", "ax", "ay", "mz_tire", "fy_front", "fy_rear", "roll"};
enum { K_MASS, K_WHEELBASE, K_CG, K_IZ, K_RATIO, K_RADIUS, K_TRACK, K_WIDTH,
       N_K };
static const char *const constant_names[N_K] = {
    "mass", "wheelbase", "cg_to_front", "yaw_inertia", "steering_ratio",
    "wheel_radius", "track", "width"};

/* The FMI functions the bridge calls. */
struct fmi2_api {
    fmi2GetTypesPlatformTYPE *getTypesPlatform;
    fmi2GetVersionTYPE *getVersion;
    fmi2SetDebugLoggingTYPE *setDebugLogging;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *getReal;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2NewDiscreteStatesTYPE *newDiscreteStates;
    fmi2EnterContinuousTimeModeTYPE *enterContinuousTimeMode;
    fmi2SetTimeTYPE *setTime;
    fmi2SetContinuousStatesTYPE *setContinuousStates;
    fmi2GetDerivativesTYPE *getDerivatives;
    fmi2GetContinuousStatesTYPE *getContinuousStates;
};

/* The FMI 3.0 functions the bridge calls. */
struct fmi3_api {
    fmi3GetVersionTYPE *getVersion;
    fmi3InstantiateModelExchangeTYPE *instantiate;
    fmi3FreeInstanceTYPE *freeInstance;
    fmi3EnterInitializationModeTYPE *enterInitializationMode;
    fmi3ExitInitializationModeTYPE *exitInitializationMode;
    fmi3ResetTYPE *reset;
    fmi3GetFloat64TYPE *getFloat64;
    fmi3SetFloat64TYPE *setFloat64;
    fmi3SetInt32TYPE *setInt32;
    fmi3SetBooleanTYPE *setBoolean;
    fmi3UpdateDiscreteStatesTYPE *updateDiscreteStates;
    fmi3EnterContinuousTimeModeTYPE *enterContinuousTimeMode;
    fmi3SetTimeTYPE *setTime;
    fmi3SetContinuousStatesTYPE *setContinuousStates;
    fmi3GetContinuousStateDerivativesTYPE *getDerivatives;
    fmi3GetContinuousStatesTYPE *getContinuousStates;
};

/* Value references whose Real values are fetched together. */
struct vlist {
    size_t n, cap;
    long *var;               /* index into md.v */
    fmi2ValueReference *vr;
};

struct mmd_fmu {
    int slot;
    char fmu_path[PATH_MAX], map_path[PATH_MAX], dir[PATH_MAX];
    char uri[3 * PATH_MAX + 16]; /* resources folder as a file:// URI */
    char name[64], id[96];
    char *description;
    struct mmd_fmu_md md;
    void *dl;
    int v3;                  /* FMI 3.0: fn3, else FMI 2.0: fn */
    struct fmi2_api fn;
    struct fmi3_api fn3;
    struct mmd_model model;
    int events_ignore;

    /* states: shown[i] indexes the FMU's continuous states */
    size_t nxf, nx, *shown;
    struct mmd_var *states;
    struct mmd_lin *x_init; /* nxf, over op_names; n == 0 && offset NAN:
                               keep the FMU's own initial value           */

    /* inputs: FMU input j = in_expr[j] over the standard inputs */
    size_t nin;
    fmi2ValueReference *in_vr;
    struct mmd_lin *in_expr;

    /* outputs over out_refs, velocities over vel_refs, constants over
     * k_refs */
    struct vlist out_refs, vel_refs, k_refs;
    struct mmd_lin out[MMD_NUM_STD_OUTPUTS], vel[3], k[N_K];
    size_t nextra;
    size_t *extra_ref;       /* position in out_refs */
    struct mmd_var *extras;

    /* parameters: model parameter i sets md.v[pvar[i]] */
    size_t np;
    struct mmd_param *params;
    long *pvar;

    pthread_mutex_t lock;
    int live;                /* instances alive */
    char **strings;          /* names and texts the descriptor points at */
    size_t nstrings, cap_strings;
};

struct fmu_inst {
    struct mmd_fmu *f;
    const struct mmd_host *host;
    fmi2CallbackFunctions cb;
    fmi2Component c;
    double *p;               /* parameter values (np)          */
    double *xf, *x0f, *xset, *dxf, *inv, *inset, *outv, *velv;
    double tset;
    int have_t, have_x, have_in;
    int ready;               /* set up: continuous-time mode    */
    int failed;              /* 1 after fmi2Error, 2 after fmi2Fatal */
    struct mmd_constants k;
    char last_error[512];
};

static int ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), t = strlen(tail);

    return n > t && strcmp(s + n - t, tail) == 0;
}

int mmd_fmu_is_fmu_name(const char *name)
{
    return name && (ends_with(name, ".fmu") || ends_with(name, ".ini"));
}

/* A string the descriptor points at, freed with the FMU. */
static char *keep(struct mmd_fmu *f, char *s)
{
    if (s && f->nstrings == f->cap_strings) {
        size_t cap = f->cap_strings ? 2 * f->cap_strings : 64;
        char **v = realloc(f->strings, cap * sizeof *v);
        if (!v) {
            free(s);
            return NULL;
        }
        f->strings = v;
        f->cap_strings = cap;
    }
    if (s)
        f->strings[f->nstrings++] = s;
    return s;
}

static char *keepf(struct mmd_fmu *f, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

static char *keepf(struct mmd_fmu *f, const char *fmt, ...)
{
    va_list ap;
    char *s;
    int n;

    va_start(ap, fmt);
    n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    s = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (s) {
        va_start(ap, fmt);
        vsnprintf(s, (size_t)n + 1, fmt, ap);
        va_end(ap);
    }
    return keep(f, s);
}

/* An FMU name as an mmd name: [a-z_][a-z0-9_.]*, lower case, anything
 * else '_'. */
static void mmd_name(const char *in, char *out, size_t outlen)
{
    size_t k = 0;

    if (!((in[0] >= 'a' && in[0] <= 'z') || (in[0] >= 'A' && in[0] <= 'Z') ||
          in[0] == '_') && k + 1 < outlen)
        out[k++] = '_';
    for (const char *p = in; *p && k + 1 < outlen; p++) {
        char c = *p;
        if (c >= 'A' && c <= 'Z')
            c = (char)(c - 'A' + 'a');
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
              c == '_'))
            c = '_';
        out[k++] = c;
    }
    out[k] = '\0';
}

/* ------------------------------------------------------------------ */
/* Name resolution for expressions. */

static long vlist_add(struct vlist *l, const struct mmd_fmu_md *md, long var)
{
    for (size_t i = 0; i < l->n; i++)
        if (l->var[i] == var)
            return (long)i;
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 16;
        long *v = realloc(l->var, cap * sizeof *v);
        fmi2ValueReference *r;
        if (!v)
            return -1;
        l->var = v;
        r = realloc(l->vr, cap * sizeof *r);
        if (!r)
            return -1;
        l->vr = r;
        l->cap = cap;
    }
    l->var[l->n] = var;
    l->vr[l->n] = md->v[var].vr;
    return (long)l->n++;
}

struct resolve_ctx {
    struct mmd_fmu *f;
    struct vlist *list;      /* FMU Real variables, or NULL: a word list */
    const char *const *words;
    size_t nwords;
};

static long resolve(void *ctx, const char *name)
{
    struct resolve_ctx *r = ctx;

    if (!r->list) {
        for (size_t i = 0; i < r->nwords; i++)
            if (strcmp(name, r->words[i]) == 0)
                return (long)i;
        return -1;
    }
    long v = mmd_fmu_md_find(&r->f->md, name);
    if (v < 0 || r->f->md.v[v].type != MMD_FMU_REAL)
        return -1;
    return vlist_add(r->list, &r->f->md, v);
}

static const char *words_list(const char *const *w, size_t n, char *buf,
                              size_t len)
{
    size_t k = 0;

    buf[0] = '\0';
    for (size_t i = 0; i < n && k < len; i++)
        k += (size_t)snprintf(buf + k, len - k, "%s%s", i ? ", " : "", w[i]);
    return buf;
}

/* The mapping line "section.key", or NULL. */
static struct mmd_setting *map_line(struct mmd_fmu_map *map,
                                          const char *section,
                                          const char *key)
{
    char full[300];

    if (!map)
        return NULL;
    snprintf(full, sizeof full, "%s.%s", section, key);
    return mmd_settings_find(&map->lines, full);
}

/* Parse a mapping line's expression, or the identity of `dflt` (an FMU
 * variable of that name) when the mapping is silent.  Returns 1 if
 * parsed, 0 if neither exists, -1 on an error. */
static int expr_for(struct mmd_fmu *f, struct mmd_fmu_map *map,
                    const char *section, const char *key, struct vlist *list,
                    struct mmd_lin *e, char *err, size_t errlen)
{
    struct mmd_setting *st = map_line(map, section, key);
    struct resolve_ctx rc = {f, list, NULL, 0};
    char why[512], where[1100];

    if (st) {
        st->used = 1;
        if (mmd_lin_parse(e, st->value, resolve, &rc, why, sizeof why) < 0) {
            mmd_setting_where(st, where, sizeof where);
            mmd_errf(err, errlen, "%s%s = %s: %s (names here are the FMU's Real "
                              "variables)",
                 where, key, st->value, why);
            return -1;
        }
        return 1;
    }
    if (mmd_lin_parse(e, key, resolve, &rc, why, sizeof why) == 0)
        return 1;
    return 0;
}

/* ------------------------------------------------------------------ */
/* Building the bridge. */

static int load_api(struct mmd_fmu *f, char *err, size_t errlen)
{
    const struct {
        const char *name;
        void **slot;
    } sym[] = {
        {"fmi2GetTypesPlatform", (void **)&f->fn.getTypesPlatform},
        {"fmi2GetVersion", (void **)&f->fn.getVersion},
        {"fmi2SetDebugLogging", (void **)&f->fn.setDebugLogging},
        {"fmi2Instantiate", (void **)&f->fn.instantiate},
        {"fmi2FreeInstance", (void **)&f->fn.freeInstance},
        {"fmi2SetupExperiment", (void **)&f->fn.setupExperiment},
        {"fmi2EnterInitializationMode",
         (void **)&f->fn.enterInitializationMode},
        {"fmi2ExitInitializationMode", (void **)&f->fn.exitInitializationMode},
        {"fmi2Reset", (void **)&f->fn.reset},
        {"fmi2GetReal", (void **)&f->fn.getReal},
        {"fmi2SetReal", (void **)&f->fn.setReal},
        {"fmi2SetInteger", (void **)&f->fn.setInteger},
        {"fmi2SetBoolean", (void **)&f->fn.setBoolean},
        {"fmi2NewDiscreteStates", (void **)&f->fn.newDiscreteStates},
        {"fmi2EnterContinuousTimeMode",
         (void **)&f->fn.enterContinuousTimeMode},
        {"fmi2SetTime", (void **)&f->fn.setTime},
        {"fmi2SetContinuousStates", (void **)&f->fn.setContinuousStates},
        {"fmi2GetDerivatives", (void **)&f->fn.getDerivatives},
        {"fmi2GetContinuousStates", (void **)&f->fn.getContinuousStates},
    };
    const struct {
        const char *name;
        void **slot;
    } sym3[] = {
        {"fmi3GetVersion", (void **)&f->fn3.getVersion},
        {"fmi3InstantiateModelExchange", (void **)&f->fn3.instantiate},
        {"fmi3FreeInstance", (void **)&f->fn3.freeInstance},
        {"fmi3EnterInitializationMode",
         (void **)&f->fn3.enterInitializationMode},
        {"fmi3ExitInitializationMode",
         (void **)&f->fn3.exitInitializationMode},
        {"fmi3Reset", (void **)&f->fn3.reset},
        {"fmi3GetFloat64", (void **)&f->fn3.getFloat64},
        {"fmi3SetFloat64", (void **)&f->fn3.setFloat64},
        {"fmi3SetInt32", (void **)&f->fn3.setInt32},
        {"fmi3SetBoolean", (void **)&f->fn3.setBoolean},
        {"fmi3UpdateDiscreteStates", (void **)&f->fn3.updateDiscreteStates},
        {"fmi3EnterContinuousTimeMode",
         (void **)&f->fn3.enterContinuousTimeMode},
        {"fmi3SetTime", (void **)&f->fn3.setTime},
        {"fmi3SetContinuousStates", (void **)&f->fn3.setContinuousStates},
        {"fmi3GetContinuousStateDerivatives",
         (void **)&f->fn3.getDerivatives},
        {"fmi3GetContinuousStates", (void **)&f->fn3.getContinuousStates},
    };
    /* FMI 2.0 and 3.0 name the 64-bit Linux platform differently. */
    const char *platform = f->v3 ? "x86_64-linux" : "linux64";
    char so[PATH_MAX + 64];
    struct stat st;
    const char *v;

    snprintf(so, sizeof so, "%s/binaries/%s/%s.so", f->dir, platform,
             f->md.model_identifier);
    if (stat(so, &st) != 0 || !S_ISREG(st.st_mode)) {
        char have[256] = "", *p = have;
        DIR *d;
        snprintf(so, sizeof so, "%s/binaries", f->dir);
        if ((d = opendir(so))) {
            for (struct dirent *e; (e = readdir(d));)
                if (e->d_name[0] != '.' && p < have + sizeof have - 1)
                    p += snprintf(p, (size_t)(have + sizeof have - p), "%s%s",
                                  p == have ? "" : ", ", e->d_name);
            closedir(d);
        }
        mmd_errf(err, errlen,
             "no binary for this platform: binaries/%s/%s.so is not in "
             "the archive (binaries for: %s)",
             platform, f->md.model_identifier, have[0] ? have : "none");
        return -1;
    }
    f->dl = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    if (!f->dl) {
        v = dlerror();
        mmd_errf(err, errlen, "binaries/%s/%s.so cannot be loaded: %s", platform,
             f->md.model_identifier, v ? v : "dlopen failed");
        return -1;
    }
    for (size_t i = 0; f->v3 && i < sizeof sym3 / sizeof sym3[0]; i++) {
        *sym3[i].slot = dlsym(f->dl, sym3[i].name);
        if (!*sym3[i].slot) {
            mmd_errf(err, errlen, "binaries/%s/%s.so does not export %s",
                 platform, f->md.model_identifier, sym3[i].name);
            return -1;
        }
    }
    if (f->v3) {
        v = f->fn3.getVersion();
        if (!v || strncmp(v, "3.", 2) != 0) {
            mmd_errf(err, errlen, "fmi3GetVersion() says \"%s\", not \"3.x\"",
                 v ? v : "(null)");
            return -1;
        }
        return 0;
    }
    for (size_t i = 0; i < sizeof sym / sizeof sym[0]; i++) {
        *sym[i].slot = dlsym(f->dl, sym[i].name);
        if (!*sym[i].slot) {
            mmd_errf(err, errlen, "binaries/%s/%s.so does not export %s",
                 platform, f->md.model_identifier, sym[i].name);
            return -1;
        }
    }
    v = f->fn.getVersion();
    if (!v || strcmp(v, "2.0") != 0) {
        mmd_errf(err, errlen, "fmi2GetVersion() says \"%s\", not \"2.0\"",
             v ? v : "(null)");
        return -1;
    }
    v = f->fn.getTypesPlatform();
    if (!v || strcmp(v, "default") != 0) {
        mmd_errf(err, errlen, "fmi2GetTypesPlatform() says \"%s\", not "
                          "\"default\"",
             v ? v : "(null)");
        return -1;
    }
    return 0;
}

/* file:// URI of the resources folder, percent-encoding all but
 * unreserved characters and '/' (RFC 3986). */
static void resource_uri(struct mmd_fmu *f)
{
    char *o = f->uri;

    /* FMI 3.0 takes the folder as a plain path */
    if (f->v3) {
        snprintf(f->uri, sizeof f->uri, "%s/resources/", f->dir);
        return;
    }

    o += sprintf(o, "file://");
    for (const char *p = f->dir; *p; p++) {
        unsigned char c = (unsigned char)*p;
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
            (c >= '0' && c <= '9') || strchr("/-._~", c))
            *o++ = (char)c;
        else
            o += sprintf(o, "%%%02X", c);
    }
    strcpy(o, "/resources/");
}

static int build_states(struct mmd_fmu *f, struct mmd_fmu_map *map,
                        char *err, size_t errlen)
{
    struct mmd_setting *ig = map_line(map, "states", "ignore");
    int *ignored = calloc(f->md.nx + 1, sizeof *ignored);
    char where[1100] = "";

    f->nxf = f->md.nx;
    f->shown = calloc(f->nxf + 1, sizeof *f->shown);
    f->states = calloc(f->nxf + 1, sizeof *f->states);
    f->x_init = calloc(f->nxf + 1, sizeof *f->x_init);
    if (!ignored || !f->shown || !f->states || !f->x_init) {
        free(ignored);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    if (ig) {
        char list[1024], *save = NULL;
        ig->used = 1;
        mmd_setting_where(ig, where, sizeof where);
        snprintf(list, sizeof list, "%s", ig->value);
        for (char *w = strtok_r(list, " \t,", &save); w;
             w = strtok_r(NULL, " \t,", &save)) {
            size_t i = 0;
            while (i < f->nxf && strcmp(f->md.v[f->md.state[i]].name, w))
                i++;
            if (i == f->nxf) {
                mmd_errf(err, errlen, "%s[states] ignore: '%s' is not a "
                                  "continuous state of the FMU",
                     where, w);
                free(ignored);
                return -1;
            }
            ignored[i] = 1;
        }
    }
    for (size_t i = 0; i < f->nxf; i++) {
        const struct mmd_fmu_var *v = &f->md.v[f->md.state[i]];
        struct resolve_ctx rc = {f, NULL, op_names, N_OP};
        struct mmd_setting *st = map_line(map, "states", v->name);
        char nm[256], why[512];

        f->x_init[i].offset = NAN; /* the FMU's own initial value */
        if (st) {
            st->used = 1;
            if (mmd_lin_parse(&f->x_init[i], st->value, resolve, &rc, why,
                              sizeof why) < 0) {
                mmd_setting_where(st, where, sizeof where);
                mmd_errf(err, errlen, "%s%s = %s: %s (names here: %s)", where,
                     v->name, st->value, why,
                     words_list(op_names, N_OP, nm, sizeof nm));
                free(ignored);
                return -1;
            }
        } else {
            /* An FMU with mmd's names: vx, vy, r from the operating point. */
            if (mmd_lin_parse(&f->x_init[i], v->name, resolve, &rc, why,
                              sizeof why) < 0 ||
                f->x_init[i].ref[0] > OP_R)
                f->x_init[i] = (struct mmd_lin){.offset = NAN};
        }
        if (ignored[i])
            continue;
        mmd_name(v->name, nm, sizeof nm);
        f->states[f->nx] = (struct mmd_var){
            keep(f, strdup(nm)), keep(f, strdup(v->unit ? v->unit : "")),
            keep(f, strdup(v->description ? v->description : "")),
            v->nominal};
        f->shown[f->nx++] = i;
    }
    free(ignored);
    if (f->nx == 0) {
        mmd_errf(err, errlen, "the FMU has no continuous states%s",
             f->nxf ? " left after [states] ignore" : "");
        return -1;
    }
    return 0;
}

static int build_inputs(struct mmd_fmu *f, struct mmd_fmu_map *map,
                        char *err, size_t errlen)
{
    int reached[MMD_NUM_INPUTS] = {0};
    char where[1100], nm[128];

    f->in_vr = calloc(f->md.nv + 1, sizeof *f->in_vr);
    f->in_expr = calloc(f->md.nv + 1, sizeof *f->in_expr);
    if (!f->in_vr || !f->in_expr) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    /* Every [inputs] line names an FMU input. */
    for (size_t i = 0; map && i < map->lines.n; i++) {
        const struct mmd_setting *st = &map->lines.v[i];
        long v;
        if (strncmp(st->key, "inputs.", 7) != 0)
            continue;
        v = mmd_fmu_md_find(&f->md, st->key + 7);
        mmd_setting_where(st, where, sizeof where);
        if (v < 0 || f->md.v[v].causality != MMD_FMU_INPUT ||
            f->md.v[v].type != MMD_FMU_REAL) {
            mmd_errf(err, errlen, "%s[inputs] '%s' is not a Real input of the "
                              "FMU",
                 where, st->key + 7);
            return -1;
        }
    }
    for (size_t v = 0; v < f->md.nv; v++) {
        const struct mmd_fmu_var *fv = &f->md.v[v];
        struct resolve_ctx rc = {f, NULL, input_names, MMD_NUM_INPUTS};
        struct mmd_setting *st;
        struct mmd_lin *e = &f->in_expr[f->nin];
        char why[512];

        if (fv->causality != MMD_FMU_INPUT || fv->type != MMD_FMU_REAL)
            continue;
        st = map_line(map, "inputs", fv->name);
        if (st) {
            st->used = 1;
            if (mmd_lin_parse(e, st->value, resolve, &rc, why, sizeof why) <
                0) {
                mmd_setting_where(st, where, sizeof where);
                mmd_errf(err, errlen, "%s%s = %s: %s (names here: %s)", where,
                     fv->name, st->value, why,
                     words_list(input_names, MMD_NUM_INPUTS, nm, sizeof nm));
                return -1;
            }
        } else if (mmd_lin_parse(e, fv->name, resolve, &rc, why,
                                 sizeof why) < 0) {
            continue; /* an input mmd does not drive keeps its start value */
        }
        for (size_t t = 0; t < e->n; t++)
            reached[e->ref[t]] = 1;
        f->in_vr[f->nin++] = fv->vr;
    }
    for (int k = 0; k < MMD_NUM_INPUTS; k++)
        if (!reached[k]) {
            mmd_errf(err, errlen,
                 "no FMU input receives mmd's input '%s' (name an FMU input "
                 "'%s', or map one in [inputs] of a mapping file)",
                 input_names[k], input_names[k]);
            return -1;
        }
    return 0;
}

static int build_outputs(struct mmd_fmu *f, struct mmd_fmu_map *map,
                         char *err, size_t errlen)
{
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++) {
        int rc = expr_for(f, map, "outputs", std_outputs[k], &f->out_refs,
                          &f->out[k], err, errlen);
        if (rc < 0)
            return -1;
        if (rc == 0) {
            mmd_errf(err, errlen,
                 "no FMU variable gives mmd's output '%s' (name a Real "
                 "variable '%s', or map it in [outputs] of a mapping file)",
                 std_outputs[k], std_outputs[k]);
            return -1;
        }
        if (k <= MMD_OUT_R &&
            expr_for(f, map, "outputs", std_outputs[k], &f->vel_refs,
                     &f->vel[k], err, errlen) < 0)
            return -1;
    }
    for (size_t i = 0; map && i < map->lines.n; i++)
        if (strncmp(map->lines.v[i].key, "outputs.", 8) == 0 &&
            !map->lines.v[i].used) {
            char where[1100];
            mmd_setting_where(&map->lines.v[i], where, sizeof where);
            mmd_errf(err, errlen, "%s[outputs] '%s' is not a standard output "
                              "(vx vy r ax ay mz_tire fy_front fy_rear roll)",
                 where, map->lines.v[i].key + 8);
            return -1;
        }
    /* Every other FMU output is an extra output. */
    f->extra_ref = calloc(f->md.nv + 1, sizeof *f->extra_ref);
    f->extras = calloc(f->md.nv + 1, sizeof *f->extras);
    if (!f->extra_ref || !f->extras) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    for (size_t v = 0; v < f->md.nv; v++) {
        const struct mmd_fmu_var *fv = &f->md.v[v];
        char nm[256];
        int std = 0;
        long pos;

        if (fv->causality != MMD_FMU_OUTPUT || fv->type != MMD_FMU_REAL)
            continue;
        /* an FMU output a standard output is exactly, is not repeated */
        for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
            std |= f->out[k].n == 1 && f->out[k].c[0] == 1.0 &&
                   f->out[k].offset == 0.0 &&
                   f->out_refs.var[f->out[k].ref[0]] == (long)v;
        if (std)
            continue;
        mmd_name(fv->name, nm, sizeof nm);
        for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
            if (strcmp(nm, std_outputs[k]) == 0) {
                /* an FMU output named like a standard one it does not give */
                snprintf(nm, sizeof nm, "fmu_");
                mmd_name(fv->name, nm + 4, sizeof nm - 4);
            }
        for (size_t j = 0; j < f->nextra; j++)
            if (strcmp(f->extras[j].name, nm) == 0) {
                /* two FMU names that differ only in case or punctuation */
                size_t n = strlen(nm);
                snprintf(nm + n, sizeof nm - n, "_%u", fv->vr);
                break;
            }
        pos = vlist_add(&f->out_refs, &f->md, (long)v);
        if (pos < 0) {
            mmd_nomem_printf(err, errlen, "out of memory");
            return -1;
        }
        f->extra_ref[f->nextra] = (size_t)pos;
        f->extras[f->nextra++] = (struct mmd_var){
            keep(f, strdup(nm)), keep(f, strdup(fv->unit ? fv->unit : "")),
            keep(f, strdup(fv->description ? fv->description : "")),
            fv->nominal};
    }
    return 0;
}

/* plugin-api.h: vx, vy and r are functions of the state alone (the host
 * reads them before it sets the inputs), and ax, ay do not depend on the
 * tether moment.  Checked where the FMU declares its outputs'
 * dependencies in <ModelStructure>. */
static int check_dependencies(const struct mmd_fmu *f, char *err,
                              size_t errlen)
{
    for (int k = 0; k <= MMD_OUT_AY; k++) {
        const struct mmd_lin *e = &f->out[k];
        for (size_t t = 0; t < e->n; t++) {
            const struct mmd_fmu_var *v = &f->md.v[f->out_refs.var[e->ref[t]]];
            for (size_t d = 0; v->has_deps && d < v->n_deps; d++) {
                const struct mmd_fmu_var *dep = &f->md.v[v->deps[d]];
                for (size_t j = 0; dep->causality == MMD_FMU_INPUT &&
                                   dep->type == MMD_FMU_REAL && j < f->nin;
                     j++) {
                    const struct mmd_lin *in = &f->in_expr[j];
                    if (f->in_vr[j] != dep->vr)
                        continue;
                    for (size_t q = 0; q < in->n; q++) {
                        if (k > MMD_OUT_R && in->ref[q] != MMD_IN_MZ_EXT)
                            continue;
                        mmd_errf(err, errlen,
                             "mmd's output '%s' is made of FMU variable '%s', "
                             "which depends on FMU input '%s' (fed from mmd's "
                             "'%s'): %s",
                             std_outputs[k], v->name, dep->name,
                             input_names[in->ref[q]],
                             k <= MMD_OUT_R
                                 ? "vx, vy and r must depend on the state "
                                   "alone"
                                 : "a pure yaw moment does not accelerate "
                                   "the CG, so ax and ay must not depend on "
                                   "mz_ext");
                        return -1;
                    }
                }
            }
        }
    }
    return 0;
}

static int build_constants(struct mmd_fmu *f, struct mmd_fmu_map *map,
                           char *err, size_t errlen)
{
    for (int k = 0; k < N_K; k++) {
        int rc = expr_for(f, map, "constants", constant_names[k], &f->k_refs,
                          &f->k[k], err, errlen);
        if (rc < 0)
            return -1;
        if (rc == 0) {
            mmd_errf(err, errlen,
                 "no FMU variable gives the constant '%s' (name a Real "
                 "parameter '%s', or give it in [constants] of a mapping "
                 "file, as an FMU variable or a number)",
                 constant_names[k], constant_names[k]);
            return -1;
        }
    }
    for (size_t i = 0; map && i < map->lines.n; i++)
        if (strncmp(map->lines.v[i].key, "constants.", 10) == 0 &&
            !map->lines.v[i].used) {
            char where[1100];
            mmd_setting_where(&map->lines.v[i], where, sizeof where);
            mmd_errf(err, errlen, "%s[constants] '%s' is not one of mmd's "
                              "constants (mass wheelbase cg_to_front "
                              "yaw_inertia steering_ratio wheel_radius track "
                              "width)",
                 where, map->lines.v[i].key + 10);
            return -1;
        }
    return 0;
}

static int settable(const struct mmd_fmu_var *v)
{
    return v->causality == MMD_FMU_PARAMETER &&
           (v->variability == MMD_FMU_FIXED ||
            v->variability == MMD_FMU_TUNABLE) &&
           v->type != MMD_FMU_OTHER;
}

/* One model parameter for FMU variable v under the name `name`. */
static int add_param(struct mmd_fmu *f, long v, const char *name, char *err,
                     size_t errlen)
{
    const struct mmd_fmu_var *fv = &f->md.v[v];
    struct mmd_param *p = &f->params[f->np];

    if (!fv->start_text) {
        mmd_errf(err, errlen, "parameter '%s' has no start value", fv->name);
        return -1;
    }
    *p = (struct mmd_param){
        keep(f, strdup(name)), keep(f, strdup(fv->unit ? fv->unit : "")),
        NULL, fv->min, fv->max, NULL, MMD_PARAM_REAL, 0u,
        keepf(f, "FMU %s %s%s%s", fv->variability == MMD_FMU_FIXED
                                      ? "fixed parameter" : "parameter",
              fv->name, fv->description ? ": " : "",
              fv->description ? fv->description : "")};
    if (fv->type == MMD_FMU_BOOLEAN) {
        p->kind = MMD_PARAM_CHOICE;
        p->choices = "false|true";
        p->default_value = fv->start ? "true" : "false";
    } else {
        p->default_value = keep(f, strdup(fv->start_text));
    }
    f->pvar[f->np++] = v;
    return 0;
}

static int build_params(struct mmd_fmu *f, struct mmd_fmu_map *map,
                        char *err, size_t errlen)
{
    int *mapped = calloc(f->md.nv + 1, sizeof *mapped);
    char where[1100], nm[256];

    f->params = calloc(f->md.nv + 1, sizeof *f->params);
    f->pvar = calloc(f->md.nv + 1, sizeof *f->pvar);
    if (!mapped || !f->params || !f->pvar) {
        free(mapped);
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    /* [parameters] section.key = FMU_PARAMETER: vehicle-file keys. */
    for (size_t i = 0; map && i < map->lines.n; i++) {
        const struct mmd_setting *st = &map->lines.v[i];
        long v;
        if (strncmp(st->key, "parameters.", 11) != 0)
            continue;
        mmd_setting_where(st, where, sizeof where);
        v = mmd_fmu_md_find(&f->md, st->value);
        if (v < 0 || !settable(&f->md.v[v])) {
            mmd_errf(err, errlen, "%s%s = %s: not a fixed or tunable parameter "
                              "of the FMU",
                 where, st->key + 11, st->value);
            goto fail;
        }
        if (mapped[v]) {
            mmd_errf(err, errlen, "%sFMU parameter %s is mapped twice", where,
                 st->value);
            goto fail;
        }
        mapped[v] = 1;
        if (add_param(f, v, st->key + 11, err, errlen) < 0)
            goto fail;
    }
    /* Every other parameter as fmu.NAME. */
    for (size_t v = 0; v < f->md.nv; v++) {
        if (mapped[v] || !settable(&f->md.v[v]))
            continue;
        snprintf(nm, sizeof nm, "fmu.");
        mmd_name(f->md.v[v].name, nm + 4, sizeof nm - 4);
        for (size_t j = 0; j < f->np; j++)
            if (strcmp(f->params[j].name, nm) == 0) {
                /* two FMU names that differ only in case or punctuation */
                size_t n = strlen(nm);
                snprintf(nm + n, sizeof nm - n, "_%u", f->md.v[v].vr);
                break;
            }
        if (add_param(f, (long)v, nm, err, errlen) < 0)
            goto fail;
    }
    free(mapped);
    return 0;
fail:
    free(mapped);
    return -1;
}

/* ------------------------------------------------------------------ */
/* Instances. */

static int status_rc(struct fmu_inst *I, fmi2Status s, const char *call)
{
    char msg[700];

    if (s == fmi2OK || s == fmi2Warning)
        return 0;
    if (s == fmi2Discard)
        return 1;
    I->failed = s == fmi2Fatal ? 2 : 1;
    I->ready = 0;
    snprintf(msg, sizeof msg, "%s returned %s%s%s%s", call,
             I->f->v3 ? "fmi3" : "fmi2",
             s == fmi2Error ? "Error" : s == fmi2Fatal ? "Fatal" : "Pending",
             I->last_error[0] ? ": " : "", I->last_error);
    if (I->host && I->host->log)
        I->host->log(I->host->host_data, MMD_LOG_ERROR, msg);
    return -1;
}

static void log_text(struct fmu_inst *I, fmi2Status status,
                     const char *category, const char *text);

/* The calls an instance makes, for either FMI version (the status values
 * of FMI 3.0 are FMI 2.0's first five). */
#define NAME(f, n) ((f)->v3 ? "fmi3" n : "fmi2" n)

static int x_set_time(struct fmu_inst *I, double t)
{
    const struct mmd_fmu *f = I->f;

    return status_rc(I, f->v3 ? (fmi2Status)f->fn3.setTime(I->c, t)
                              : f->fn.setTime(I->c, t),
                     NAME(f, "SetTime"));
}

static int x_set_states(struct fmu_inst *I, const double *x, size_t n)
{
    const struct mmd_fmu *f = I->f;

    return status_rc(I, f->v3 ? (fmi2Status)f->fn3.setContinuousStates(
                                    I->c, x, n)
                              : f->fn.setContinuousStates(I->c, x, n),
                     NAME(f, "SetContinuousStates"));
}

static int x_get_states(struct fmu_inst *I, double *x, size_t n)
{
    const struct mmd_fmu *f = I->f;

    return status_rc(I, f->v3 ? (fmi2Status)f->fn3.getContinuousStates(
                                    I->c, x, n)
                              : f->fn.getContinuousStates(I->c, x, n),
                     NAME(f, "GetContinuousStates"));
}

static int x_get_derivatives(struct fmu_inst *I, double *dx, size_t n)
{
    const struct mmd_fmu *f = I->f;

    return status_rc(I, f->v3 ? (fmi2Status)f->fn3.getDerivatives(
                                    I->c, dx, n)
                              : f->fn.getDerivatives(I->c, dx, n),
                     f->v3 ? "fmi3GetContinuousStateDerivatives"
                           : "fmi2GetDerivatives");
}

static int x_set_real(struct fmu_inst *I, const unsigned *vr, size_t n,
                      const double *v)
{
    const struct mmd_fmu *f = I->f;

    return status_rc(I, f->v3 ? (fmi2Status)f->fn3.setFloat64(I->c, vr, n, v,
                                                               n)
                              : f->fn.setReal(I->c, vr, n, v),
                     f->v3 ? "fmi3SetFloat64" : "fmi2SetReal");
}

static int x_get_real(struct fmu_inst *I, const unsigned *vr, size_t n,
                      double *v)
{
    const struct mmd_fmu *f = I->f;

    if (n == 0)
        return 0;
    return status_rc(I, f->v3 ? (fmi2Status)f->fn3.getFloat64(I->c, vr, n, v,
                                                               n)
                              : f->fn.getReal(I->c, vr, n, v),
                     f->v3 ? "fmi3GetFloat64" : "fmi2GetReal");
}

static int x_reset(struct fmu_inst *I)
{
    const struct mmd_fmu *f = I->f;

    return status_rc(I, f->v3 ? (fmi2Status)f->fn3.reset(I->c)
                              : f->fn.reset(I->c),
                     NAME(f, "Reset"));
}

static void fmu_logger(fmi2ComponentEnvironment env, fmi2String instance,
                       fmi2Status status, fmi2String category,
                       fmi2String message, ...)
{
    struct fmu_inst *I = env;
    char text[512];
    va_list ap;

    (void)instance;
    if (!I || !message)
        return;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    log_text(I, status, category, text);
}

/* FMI 3.0's logger takes the message as it is. */
static void fmu_logger3(fmi3InstanceEnvironment env, fmi3Status status,
                        fmi3String category, fmi3String message)
{
    if (env && message)
        log_text(env, (fmi2Status)status, category, message);
}

static void log_text(struct fmu_inst *I, fmi2Status status,
                     const char *category, const char *text)
{
    char line[700];
    int level = status >= fmi2Error    ? MMD_LOG_ERROR
                : status == fmi2Warning ? MMD_LOG_WARNING
                                        : MMD_LOG_DEBUG;

    if (status >= fmi2Error)
        snprintf(I->last_error, sizeof I->last_error, "%s", text);
    if (level > mmd_log_verbosity() && level > MMD_LOG_WARNING)
        return;
    snprintf(line, sizeof line, "FMU [%s] %s", category ? category : "",
             text);
    if (I->host && I->host->log)
        I->host->log(I->host->host_data, level, line);
}

#define CALL(I, expr, name)                                                \
    do {                                                                   \
        int rc_ = status_rc((I), (expr), (name));                          \
        if (rc_ != 0) {                                                    \
            mmd_errf(err, errlen, "%s failed%s%s", (name),                     \
                 (I)->last_error[0] ? ": " : "", (I)->last_error);         \
            return rc_ < 0 ? -1 : 1;                                       \
        }                                                                  \
    } while (0)

/* The standard inputs u[] as the FMU's inputs. */
static void inputs_of(const struct mmd_fmu *f, const double *u, double *out)
{
    for (size_t j = 0; j < f->nin; j++)
        out[j] = mmd_lin_eval(&f->in_expr[j], u);
}

/* A call that returned rc != 0 fails the set-up with its name. */
#define TRY(I, expr, name)                                                 \
    do {                                                                   \
        int rc_ = (expr);                                                  \
        if (rc_ != 0) {                                                    \
            mmd_errf(err, errlen, "%s failed%s%s", (name),                     \
                 (I)->last_error[0] ? ": " : "", (I)->last_error);         \
            return rc_ < 0 ? -1 : 1;                                       \
        }                                                                  \
    } while (0)

static int set_params(struct fmu_inst *I, char *err, size_t errlen)
{
    struct mmd_fmu *f = I->f;

    for (size_t i = 0; i < f->np; i++) {
        const struct mmd_fmu_var *v = &f->md.v[f->pvar[i]];
        fmi2ValueReference vr = v->vr;
        if (v->type == MMD_FMU_REAL) {
            TRY(I, x_set_real(I, &vr, 1, &I->p[i]),
                f->v3 ? "fmi3SetFloat64" : "fmi2SetReal");
        } else if (v->type == MMD_FMU_INTEGER && f->v3) {
            fmi3Int32 x = (fmi3Int32)I->p[i];
            CALL(I, (fmi2Status)f->fn3.setInt32(I->c, &vr, 1, &x, 1),
                 "fmi3SetInt32");
        } else if (v->type == MMD_FMU_INTEGER) {
            fmi2Integer x = (fmi2Integer)I->p[i];
            CALL(I, f->fn.setInteger(I->c, &vr, 1, &x), "fmi2SetInteger");
        } else if (f->v3) {
            fmi3Boolean x = I->p[i] != 0;
            CALL(I, (fmi2Status)f->fn3.setBoolean(I->c, &vr, 1, &x, 1),
                 "fmi3SetBoolean");
        } else {
            fmi2Boolean x = I->p[i] != 0;
            CALL(I, f->fn.setBoolean(I->c, &vr, 1, &x), "fmi2SetBoolean");
        }
    }
    return 0;
}

/* Bounds the event iteration after initialization: a model that keeps
 * asking for new discrete states this often never settles. */
#define MAX_EVENT_ITERATIONS 100

/* Instantiated -> initialization mode (parameters before, inputs at zero
 * inside) -> event mode -> continuous-time mode. */
static int initialize(struct fmu_inst *I, char *err, size_t errlen)
{
    struct mmd_fmu *f = I->f;
    double u0[MMD_NUM_INPUTS] = {0};
    int n = 0, again = 1, stop = 0;

    if (!f->v3)
        CALL(I, f->fn.setupExperiment(I->c, fmi2False, 0.0, 0.0, fmi2False,
                                      0.0),
             "fmi2SetupExperiment");
    if (set_params(I, err, errlen) != 0)
        return -1;
    if (f->v3)
        CALL(I, (fmi2Status)f->fn3.enterInitializationMode(
                    I->c, false, 0.0, 0.0, false, 0.0),
             "fmi3EnterInitializationMode");
    else
        CALL(I, f->fn.enterInitializationMode(I->c),
             "fmi2EnterInitializationMode");
    inputs_of(f, u0, I->inv);
    if (f->nin)
        TRY(I, x_set_real(I, f->in_vr, f->nin, I->inv),
            f->v3 ? "fmi3SetFloat64" : "fmi2SetReal");
    if (f->v3)
        CALL(I, (fmi2Status)f->fn3.exitInitializationMode(I->c),
             "fmi3ExitInitializationMode");
    else
        CALL(I, f->fn.exitInitializationMode(I->c),
             "fmi2ExitInitializationMode");
    while (again) {
        if (++n > MAX_EVENT_ITERATIONS) {
            mmd_errf(err, errlen, "the event iteration after initialization did "
                              "not settle in %d rounds",
                 MAX_EVENT_ITERATIONS);
            return -1;
        }
        if (f->v3) {
            fmi3Boolean need = false, term = false, nom, val, tdef;
            fmi3Float64 tnext;
            CALL(I, (fmi2Status)f->fn3.updateDiscreteStates(
                        I->c, &need, &term, &nom, &val, &tdef, &tnext),
                 "fmi3UpdateDiscreteStates");
            again = need;
            stop = term;
        } else {
            fmi2EventInfo ev = {0};
            CALL(I, f->fn.newDiscreteStates(I->c, &ev),
                 "fmi2NewDiscreteStates");
            again = ev.newDiscreteStatesNeeded;
            stop = ev.terminateSimulation;
        }
        if (stop) {
            mmd_errf(err, errlen, "the FMU asked to terminate at initialization");
            return -1;
        }
    }
    if (f->v3)
        CALL(I, (fmi2Status)f->fn3.enterContinuousTimeMode(I->c),
             "fmi3EnterContinuousTimeMode");
    else
        CALL(I, f->fn.enterContinuousTimeMode(I->c),
             "fmi2EnterContinuousTimeMode");
    return 0;
}

static int do_setup(struct fmu_inst *I, char *err, size_t errlen)
{
    struct mmd_fmu *f = I->f;
    double kv[N_K], *kr;

    I->ready = 0;
    I->have_t = I->have_x = I->have_in = 0;
    I->last_error[0] = '\0';
    if (I->failed == 2) {
        mmd_errf(err, errlen, "the FMU returned %sFatal before: no further "
                          "calls",
             f->v3 ? "fmi3" : "fmi2");
        return -1;
    }
    if (initialize(I, err, errlen) != 0)
        return -1;
    if (f->nxf)
        TRY(I, x_get_states(I, I->x0f, f->nxf), NAME(f, "GetContinuousStates"));
    memcpy(I->xf, I->x0f, f->nxf * sizeof *I->xf);
    kr = calloc(f->k_refs.n + 1, sizeof *kr);
    if (!kr) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    if (x_get_real(I, f->k_refs.vr, f->k_refs.n, kr) != 0) {
        mmd_errf(err, errlen, "%s of the constants failed%s%s",
             f->v3 ? "fmi3GetFloat64" : "fmi2GetReal",
             I->last_error[0] ? ": " : "", I->last_error);
        free(kr);
        return -1;
    }
    for (int k = 0; k < N_K; k++)
        kv[k] = mmd_lin_eval(&f->k[k], kr);
    free(kr);
    I->k = (struct mmd_constants){kv[K_MASS],  kv[K_WHEELBASE], kv[K_CG],
                                  kv[K_IZ],    kv[K_RATIO],     kv[K_RADIUS],
                                  kv[K_TRACK], kv[K_WIDTH]};
    I->ready = 1;
    I->failed = 0;
    return 0;
}

static void inst_free(struct fmu_inst *I)
{
    if (I->c && I->f->v3)
        I->f->fn3.freeInstance(I->c);
    else if (I->c)
        I->f->fn.freeInstance(I->c);
    free(I->p);
    free(I->xf);
    free(I->x0f);
    free(I->xset);
    free(I->dxf);
    free(I->inv);
    free(I->inset);
    free(I->outv);
    free(I->velv);
    free(I);
}

static void *fmu_create(struct mmd_fmu *f, const struct mmd_host *host,
                        char *err, size_t errlen)
{
    struct fmu_inst *I;
    size_t nxf = f->nxf + 1;

    if (!f) {
        mmd_errf(err, errlen, "FMU bridge: no FMU behind this entry point");
        return NULL;
    }
    pthread_mutex_lock(&f->lock);
    if (f->md.once_per_process && f->live > 0) {
        pthread_mutex_unlock(&f->lock);
        mmd_errf(err, errlen,
             "%s: canBeInstantiatedOnlyOncePerProcess, and an instance is "
             "alive: one instance at a time (-j 1)",
             f->fmu_path);
        return NULL;
    }
    f->live++;
    pthread_mutex_unlock(&f->lock);

    I = calloc(1, sizeof *I);
    if (I) {
        I->f = f;
        I->host = host;
        I->p = calloc(f->np + 1, sizeof *I->p);
        I->xf = calloc(nxf, sizeof *I->xf);
        I->x0f = calloc(nxf, sizeof *I->x0f);
        I->xset = calloc(nxf, sizeof *I->xset);
        I->dxf = calloc(nxf, sizeof *I->dxf);
        I->inv = calloc(f->nin + 1, sizeof *I->inv);
        I->inset = calloc(f->nin + 1, sizeof *I->inset);
        I->outv = calloc(f->out_refs.n + 1, sizeof *I->outv);
        I->velv = calloc(f->vel_refs.n + 1, sizeof *I->velv);
    }
    if (!I || !I->p || !I->xf || !I->x0f || !I->xset || !I->dxf || !I->inv ||
        !I->inset || !I->outv || !I->velv) {
        mmd_nomem_printf(err, errlen, "out of memory");
        goto fail;
    }
    for (size_t i = 0; i < f->np; i++)
        I->p[i] = f->md.v[f->pvar[i]].start;
    memcpy((void *)&I->cb,
           &(fmi2CallbackFunctions){fmu_logger, calloc, free, NULL, I},
           sizeof I->cb);
    if (f->v3)
        I->c = f->fn3.instantiate(f->name, f->md.guid, f->uri, false,
                                  mmd_log_verbosity() >= MMD_LOG_DEBUG, I,
                                  fmu_logger3);
    else
        I->c = f->fn.instantiate(f->name, fmi2ModelExchange, f->md.guid,
                                 f->uri, &I->cb, fmi2False,
                                 mmd_log_verbosity() >= MMD_LOG_DEBUG);
    if (!I->c) {
        mmd_errf(err, errlen, "%s failed%s%s",
             f->v3 ? "fmi3InstantiateModelExchange" : "fmi2Instantiate",
             I->last_error[0] ? ": " : "", I->last_error);
        goto fail;
    }
    return I;
fail:
    if (I)
        inst_free(I);
    pthread_mutex_lock(&f->lock);
    f->live--;
    pthread_mutex_unlock(&f->lock);
    return NULL;
}

static void fmu_destroy(void *inst)
{
    struct fmu_inst *I = inst;
    struct mmd_fmu *f = I->f;

    inst_free(I);
    pthread_mutex_lock(&f->lock);
    f->live--;
    pthread_mutex_unlock(&f->lock);
}

static long param_index(const struct mmd_fmu *f, const char *name)
{
    for (size_t i = 0; i < f->np; i++)
        if (strcmp(f->params[i].name, name) == 0)
            return (long)i;
    return -1;
}

static int fmu_set_param(void *inst, const char *name, const char *value,
                         char *err, size_t errlen)
{
    struct fmu_inst *I = inst;
    long i = param_index(I->f, name);
    const struct mmd_param *p;
    double v;

    if (i < 0) {
        mmd_errf(err, errlen, "unknown parameter '%s'", name);
        return -1;
    }
    p = &I->f->params[i];
    if (p->kind == MMD_PARAM_CHOICE) {
        if (strcmp(value, "true") && strcmp(value, "false")) {
            mmd_errf(err, errlen, "%s: '%s' is not true or false", name, value);
            return -1;
        }
        I->p[i] = strcmp(value, "true") == 0;
        return 0;
    }
    if (mmd_num_parse_as(value, MMD_NUM_BLANKS, &v) < 0 ||
        v < p->min || v > p->max) {
        mmd_errf(err, errlen, "%s: '%s' is not a number in [%g, %g]", name, value,
             p->min, p->max);
        return -1;
    }
    if (I->f->md.v[I->f->pvar[i]].type == MMD_FMU_INTEGER &&
        (v != floor(v) || fabs(v) > 2147483647.0)) {
        mmd_errf(err, errlen, "%s: '%s' is not an integer", name, value);
        return -1;
    }
    I->p[i] = v;
    return 0;
}

static int fmu_get_param(void *inst, const char *name, char *buf,
                         size_t buflen)
{
    struct fmu_inst *I = inst;
    long i = param_index(I->f, name);
    int n;

    if (i < 0)
        return -1;
    if (I->f->params[i].kind == MMD_PARAM_CHOICE)
        n = snprintf(buf, buflen, "%s", I->p[i] != 0 ? "true" : "false");
    else /* %.17g: set_param() reads back the same double */
        n = snprintf(buf, buflen, "%.17g", I->p[i]);
    /* a value that does not fit is an error, never truncated */
    return n >= 0 && (size_t)n < buflen ? 0 : -1;
}

static int fmu_setup(void *inst, char *err, size_t errlen)
{
    struct fmu_inst *I = inst;

    if (I->ready || I->failed == 1) {
        I->last_error[0] = '\0';
        TRY(I, x_reset(I), NAME(I->f, "Reset"));
    }
    return do_setup(I, err, errlen) == 0 ? 0 : -1;
}

static int fmu_get_constants(void *inst, struct mmd_constants *c)
{
    struct fmu_inst *I = inst;

    if (!I->ready)
        return -1;
    *c = I->k;
    return 0;
}

static int fmu_initial_state(void *inst, const struct mmd_op *op, double *x0)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    double ov[N_OP];

    ov[OP_VX] = op->speed * cos(op->beta);
    ov[OP_VY] = op->speed * sin(op->beta);
    ov[OP_R] = op->yaw_rate;
    ov[OP_SPEED] = op->speed;
    ov[OP_BETA] = op->beta;
    ov[OP_STEER] = op->steer;
    for (size_t i = 0; i < f->nx; i++) {
        const struct mmd_lin *e = &f->x_init[f->shown[i]];
        x0[i] = isnan(e->offset) ? I->x0f[f->shown[i]] : mmd_lin_eval(e, ov);
    }
    return 0;
}

/* After fmi2Error the instance is reset and set up again once. */
static int usable(struct fmu_inst *I)
{
    char err[512];

    if (I->ready)
        return 0;
    if (I->failed == 2)
        return -1;
    I->last_error[0] = '\0';
    if (x_reset(I) != 0 ||
        do_setup(I, err, sizeof err) != 0) {
        if (I->host && I->host->log)
            I->host->log(I->host->host_data, MMD_LOG_ERROR, err);
        return -1;
    }
    return 0;
}

/* Time and states into the FMU, each only if it changed. */
static int push_states(struct fmu_inst *I, double t, const double *x)
{
    const struct mmd_fmu *f = I->f;
    int rc;

    if (!I->have_t || t != I->tset) {
        if ((rc = x_set_time(I, t)) != 0)
            return rc;
        I->tset = t;
        I->have_t = 1;
    }
    for (size_t i = 0; i < f->nx; i++)
        I->xf[f->shown[i]] = x[i];
    if (!I->have_x || memcmp(I->xf, I->xset, f->nxf * sizeof *I->xf)) {
        I->have_x = 0;
        rc = x_set_states(I, I->xf, f->nxf);
        if (rc != 0)
            return rc;
        memcpy(I->xset, I->xf, f->nxf * sizeof *I->xf);
        I->have_x = 1;
    }
    return 0;
}

static int push_inputs(struct fmu_inst *I, const double *u)
{
    const struct mmd_fmu *f = I->f;
    int rc;

    inputs_of(f, u, I->inv);
    if (I->have_in && !memcmp(I->inv, I->inset, f->nin * sizeof *I->inv))
        return 0;
    I->have_in = 0;
    rc = x_set_real(I, f->in_vr, f->nin, I->inv);
    if (rc != 0)
        return rc;
    memcpy(I->inset, I->inv, f->nin * sizeof *I->inv);
    I->have_in = 1;
    return 0;
}

static int fmu_derivatives(void *inst, double t, const double *x,
                           const double *u, double *xdot)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    int rc;

    if (usable(I) < 0)
        return -1;
    if ((rc = push_states(I, t, x)) != 0 || (rc = push_inputs(I, u)) != 0)
        return rc;
    rc = x_get_derivatives(I, I->dxf, f->nxf);
    if (rc != 0)
        return rc;
    for (size_t i = 0; i < f->nx; i++)
        xdot[i] = I->dxf[f->shown[i]];
    return 0;
}

static int fmu_outputs(void *inst, double t, const double *x,
                       const double *u, double *y)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    int rc;

    if (usable(I) < 0)
        return -1;
    if ((rc = push_states(I, t, x)) != 0 || (rc = push_inputs(I, u)) != 0)
        return rc;
    rc = x_get_real(I, f->out_refs.vr, f->out_refs.n, I->outv);
    if (rc != 0)
        return rc;
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
        y[k] = mmd_lin_eval(&f->out[k], I->outv);
    for (size_t j = 0; j < f->nextra; j++)
        y[MMD_NUM_STD_OUTPUTS + j] = I->outv[f->extra_ref[j]];
    return 0;
}

static int fmu_velocities(void *inst, const double *x, double *v)
{
    struct fmu_inst *I = inst;
    const struct mmd_fmu *f = I->f;
    int rc;

    if (usable(I) < 0)
        return -1;
    if ((rc = push_states(I, I->have_t ? I->tset : 0.0, x)) != 0)
        return rc;
    rc = x_get_real(I, f->vel_refs.vr, f->vel_refs.n, I->velv);
    if (rc != 0)
        return rc;
    for (int k = 0; k < 3; k++)
        v[k] = mmd_lin_eval(&f->vel[k], I->velv);
    return 0;
}

/* ------------------------------------------------------------------ */
/* The entry points create() is reached through: the ABI's create() has no
 * context argument, so open FMU number k is reached through create_k. */

static pthread_mutex_t slot_lock = PTHREAD_MUTEX_INITIALIZER;
static struct mmd_fmu *slot_fmu[MMD_FMU_OPEN_MAX];

static struct mmd_fmu *slot_get(int k)
{
    struct mmd_fmu *f;

    pthread_mutex_lock(&slot_lock);
    f = slot_fmu[k];
    pthread_mutex_unlock(&slot_lock);
    return f;
}

#define SLOT(k)                                                            \
    static void *create_##k(const struct mmd_host *h, char *e, size_t n)   \
    {                                                                      \
        return fmu_create(slot_get(k), h, e, n);                           \
    }
SLOT(0) SLOT(1) SLOT(2) SLOT(3) SLOT(4) SLOT(5) SLOT(6) SLOT(7)
SLOT(8) SLOT(9) SLOT(10) SLOT(11) SLOT(12) SLOT(13) SLOT(14) SLOT(15)
#undef SLOT

static void *(*const slot_create[MMD_FMU_OPEN_MAX])(const struct mmd_host *,
                                                     char *, size_t) = {
    create_0,  create_1,  create_2,  create_3, create_4,  create_5,
    create_6,  create_7,  create_8,  create_9, create_10, create_11,
    create_12, create_13, create_14, create_15};

static int slot_take(struct mmd_fmu *f)
{
    int k;

    pthread_mutex_lock(&slot_lock);
    for (k = 0; k < MMD_FMU_OPEN_MAX && slot_fmu[k]; k++)
        ;
    if (k < MMD_FMU_OPEN_MAX)
        slot_fmu[k] = f;
    pthread_mutex_unlock(&slot_lock);
    return k < MMD_FMU_OPEN_MAX ? k : -1;
}

/* ------------------------------------------------------------------ */

static int check_events(const struct mmd_fmu *f, char *err, size_t errlen)
{
    if (f->md.n_event_indicators == 0 || f->events_ignore)
        return 0;
    mmd_errf(err, errlen,
         "the FMU has %u event indicator%s (state events: switches, "
         "clutches, stops); mmd does not locate events, so it refuses the "
         "FMU unless a mapping file says [fmu] events = ignore",
         f->md.n_event_indicators, f->md.n_event_indicators == 1 ? "" : "s");
    return -1;
}

/* Every line of the mapping file was used: a misspelt name must not be
 * silently ignored. */
static int check_all_used(const struct mmd_fmu_map *map, char *err,
                          size_t errlen)
{
    for (size_t i = 0; map && i < map->lines.n; i++)
        if (!map->lines.v[i].used &&
            strncmp(map->lines.v[i].key, "parameters.", 11) != 0 &&
            strncmp(map->lines.v[i].key, "inputs.", 7) != 0) {
            char where[1100];
            mmd_setting_where(&map->lines.v[i], where, sizeof where);
            mmd_errf(err, errlen, "%s'%s' names no continuous state of the FMU",
                 where, map->lines.v[i].key);
            return -1;
        }
    return 0;
}

static int build(struct mmd_fmu *f, struct mmd_fmu_map *map, char *err,
                 size_t errlen)
{
    char why[1024], md_path[PATH_MAX + 32];
    struct stat st;

    if (mmd_fmu_unpack(f->fmu_path, f->dir, sizeof f->dir, why,
                       sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: %s", f->fmu_path, why);
        return -1;
    }
    snprintf(md_path, sizeof md_path, "%s/modelDescription.xml", f->dir);
    if (stat(md_path, &st) != 0 || !S_ISREG(st.st_mode)) {
        mmd_errf(err, errlen, "%s: no modelDescription.xml in the archive",
             f->fmu_path);
        return -1;
    }
    if (mmd_fmu_md_read(&f->md, md_path, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: %s", f->fmu_path, why);
        return -1;
    }
    f->v3 = f->md.fmi_major == 3;
    f->events_ignore = map && map->events_ignore;
    resource_uri(f);
    snprintf(f->name, sizeof f->name, "%s",
             map && map->name[0] ? map->name : f->md.model_identifier);
    snprintf(f->id, sizeof f->id, "fmu.%s", f->md.model_identifier);
    if (check_events(f, why, sizeof why) < 0 ||
        build_states(f, map, why, sizeof why) < 0 ||
        build_inputs(f, map, why, sizeof why) < 0 ||
        build_outputs(f, map, why, sizeof why) < 0 ||
        check_dependencies(f, why, sizeof why) < 0 ||
        build_constants(f, map, why, sizeof why) < 0 ||
        build_params(f, map, why, sizeof why) < 0 ||
        check_all_used(map, why, sizeof why) < 0 ||
        load_api(f, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: %s", map ? map->path : f->fmu_path, why);
        return -1;
    }
    if (f->md.needs_execution_tool)
        mmd_log(MMD_LOG_WARNING, "%s: needsExecutionTool: the FMU needs its "
                                 "modelling tool installed to run",
                f->fmu_path);
    f->description = keepf(
        f, "%s%sFMI %d.0 Model Exchange FMU %s (model %s%s%s)",
        f->md.description ? f->md.description : "",
        f->md.description ? " -- " : "", f->md.fmi_major, f->fmu_path,
        f->md.model_name ? f->md.model_name : f->md.model_identifier,
        f->md.generation_tool ? ", made by " : "",
        f->md.generation_tool ? f->md.generation_tool : "");
    f->model = (struct mmd_model){
        MMD_ABI_VERSION_MAJOR,
        MMD_ABI_VERSION_MINOR,
        sizeof(struct mmd_model),
        .id = f->id,
        .name = f->name,
        .version = f->md.version ? f->md.version : "unversioned",
        .description = f->description ? f->description : "",
        .n_states = (uint32_t)f->nx,
        .states = f->states,
        .n_params = (uint32_t)f->np,
        .params = f->params,
        .n_extra_outputs = (uint32_t)f->nextra,
        .extra_outputs = f->extras,
        .create = slot_create[f->slot],
        .destroy = fmu_destroy,
        .set_param = fmu_set_param,
        .get_param = fmu_get_param,
        .setup = fmu_setup,
        .get_constants = fmu_get_constants,
        .initial_state = fmu_initial_state,
        .derivatives = fmu_derivatives,
        .outputs = fmu_outputs,
        .velocities = fmu_velocities,
    };
    return 0;
}

/* Resolve a file name to its canonical absolute form. */
static int real_file(const char *in, char *out, char *err, size_t errlen)
{
    if (!realpath(in, out)) {
        mmd_errf(err, errlen, "%s: cannot open: %s", in, strerror(errno));
        return -1;
    }
    return 0;
}

int mmd_fmu_open(struct mmd_fmu **out, const char *path,
                 const struct mmd_model **model, char *err, size_t errlen)
{
    struct mmd_fmu_map map, *mp = NULL;
    struct mmd_fmu *f = calloc(1, sizeof *f);

    *out = NULL;
    if (!f) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    pthread_mutex_init(&f->lock, NULL);
    f->slot = slot_take(f);
    if (f->slot < 0) {
        mmd_errf(err, errlen, "%s: more than %d FMUs open at once", path,
             MMD_FMU_OPEN_MAX);
        free(f);
        return -1;
    }
    if (ends_with(path, ".ini")) {
        if (real_file(path, f->map_path, err, errlen) < 0 ||
            mmd_fmu_map_read(&map, f->map_path, err, errlen) < 0) {
            if (f->map_path[0])
                mmd_fmu_map_free(&map);
            mmd_fmu_close(f);
            return -1;
        }
        mp = &map;
        path = map.fmu;
    }
    if (real_file(path, f->fmu_path, err, errlen) < 0 ||
        build(f, mp, err, errlen) < 0) {
        if (mp)
            mmd_fmu_map_free(mp);
        mmd_fmu_close(f);
        return -1;
    }
    if (mp)
        mmd_fmu_map_free(mp);
    *out = f;
    *model = &f->model;
    return 0;
}

void mmd_fmu_close(struct mmd_fmu *f)
{
    if (!f)
        return;
    if (f->dl)
        dlclose(f->dl);
    pthread_mutex_lock(&slot_lock);
    if (f->slot >= 0 && slot_fmu[f->slot] == f)
        slot_fmu[f->slot] = NULL;
    pthread_mutex_unlock(&slot_lock);
    mmd_fmu_md_free(&f->md);
    free(f->shown);
    free(f->states);
    free(f->x_init);
    free(f->in_vr);
    free(f->in_expr);
    free(f->out_refs.var);
    free(f->out_refs.vr);
    free(f->vel_refs.var);
    free(f->vel_refs.vr);
    free(f->k_refs.var);
    free(f->k_refs.vr);
    free(f->extra_ref);
    free(f->extras);
    free(f->params);
    free(f->pvar);
    for (size_t i = 0; i < f->nstrings; i++)
        free(f->strings[i]);
    free(f->strings);
    pthread_mutex_destroy(&f->lock);
    free(f);
}

const char *mmd_fmu_path(const struct mmd_fmu *f)
{
    return f->fmu_path;
}

void *mmd_fmu_handle(const struct mmd_fmu *f)
{
    return f->dl;
}

int mmd_fmu_once_per_process(const struct mmd_fmu *f)
{
    return f->md.once_per_process;
}

void mmd_fmu_print_info(const struct mmd_fmu *f, FILE *out)
{
    fprintf(out, "FMU          FMI %d.0 Model Exchange, %s %s%s\n",
            f->md.fmi_major, f->v3 ? "instantiationToken" : "guid",
            f->md.guid,
            f->md.once_per_process ? ", one instance per process" : "");
    if (f->map_path[0])
        fprintf(out, "mapping      %s\n", f->map_path);
    fprintf(out, "unpacked in  %s\n", f->dir);
    fprintf(out, "FMU states   %zu, %zu shown to mmd", f->nxf, f->nx);
    if (f->nxf > f->nx) {
        fprintf(out, " (ignored:");
        for (size_t i = 0, j = 0; i < f->nxf; i++) {
            if (j < f->nx && f->shown[j] == i) {
                j++;
                continue;
            }
            fprintf(out, " %s", f->md.v[f->md.state[i]].name);
        }
        fprintf(out, ")");
    }
    fprintf(out, "\nevents       %u indicators%s\n", f->md.n_event_indicators,
            f->md.n_event_indicators ? " (ignored)" : "");
}

const char *mmd_fmu_source(const struct mmd_fmu *f)
{
    return f->map_path[0] ? f->map_path : f->fmu_path;
}
