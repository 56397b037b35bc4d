/*
 * fmu_bind.c -- the bindings of an open FMU, built once when it opens:
 * the states shown to the host (the FMU's continuous states less the
 * ignored ones) with their initial-state expressions, the inputs as
 * expressions of the standard inputs, each output, velocity and constant
 * as a linear expression (fmu_map.h) over FMU variables whose value
 * references are fetched together, and the parameter table.
 */
#include "model/fmu/fmu_bridge.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/log.h"
#include "base/mem.h"

static const char *const op_names[N_OP] = {"vx", "vy", "r", "speed", "beta",
                                           "steer"};
static const char *const input_names[MMD_NUM_INPUTS] = {"steer", "mz_ext",
                                                        "drive"};
static const char *const std_outputs[MMD_NUM_STD_OUTPUTS] = {
    "vx", "vy", "r", "ax", "ay", "mz_tire", "fy_front", "fy_rear", "roll"};
static const char *const constant_names[N_K] = {
    "mass", "wheelbase", "cg_to_front", "yaw_inertia", "steering_ratio",
    "wheel_radius", "track", "width"};

/* A string the descriptor points at, freed with the FMU. */
static char *keep(struct mmd_fmu *f, char *s)
{
    if (s && f->nstrings == f->cap_strings) {
        size_t cap = f->cap_strings ? 2 * f->cap_strings : 64;
        char **v = mmd_xrealloc(f->strings, cap * sizeof *v);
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

char *mmd_fmu_keepf(struct mmd_fmu *f, const char *fmt, ...)
{
    va_list ap;
    char *s;
    int n;

    va_start(ap, fmt);
    n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    s = n >= 0 ? mmd_xmalloc((size_t)n + 1) : NULL;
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
        long *v = mmd_xrealloc(l->var, cap * sizeof *v);
        fmi2ValueReference *r;
        if (!v)
            return -1;
        l->var = v;
        r = mmd_xrealloc(l->vr, cap * sizeof *r);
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
                    struct mmd_map_expr *e, char *err, size_t errlen)
{
    struct mmd_setting *st = map_line(map, section, key);
    struct resolve_ctx rc = {f, list, NULL, 0};
    char why[512], where[1100];

    if (st) {
        st->used = 1;
        if (mmd_map_expr_parse(e, st->value, resolve, &rc, why,
                               sizeof why) < 0) {
            mmd_setting_where(st, where, sizeof where);
            mmd_errf(err, errlen, "%s%s = %s: %s (names here are the FMU's Real "
                              "variables)",
                 where, key, st->value, why);
            return -1;
        }
        return 1;
    }
    if (mmd_map_expr_parse(e, key, resolve, &rc, why, sizeof why) == 0)
        return 1;
    return 0;
}

/* ------------------------------------------------------------------ */
/* Building the bindings. */

static int build_states(struct mmd_fmu *f, struct mmd_fmu_map *map,
                        char *err, size_t errlen)
{
    struct mmd_setting *ig = map_line(map, "states", "ignore");
    int *ignored = mmd_xcalloc(f->md.nx + 1, sizeof *ignored);
    char where[1100] = "";

    f->nxf = f->md.nx;
    f->shown = mmd_xcalloc(f->nxf + 1, sizeof *f->shown);
    f->states = mmd_xcalloc(f->nxf + 1, sizeof *f->states);
    f->x_init = mmd_xcalloc(f->nxf + 1, sizeof *f->x_init);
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
            if (mmd_map_expr_parse(&f->x_init[i], st->value, resolve, &rc,
                                   why, sizeof why) < 0) {
                mmd_setting_where(st, where, sizeof where);
                mmd_errf(err, errlen, "%s%s = %s: %s (names here: %s)", where,
                     v->name, st->value, why,
                     words_list(op_names, N_OP, nm, sizeof nm));
                free(ignored);
                return -1;
            }
        } else {
            /* An FMU with mmd's names: vx, vy, r from the operating point. */
            if (mmd_map_expr_parse(&f->x_init[i], v->name, resolve, &rc,
                                   why, sizeof why) < 0 ||
                f->x_init[i].ref[0] > OP_R)
                f->x_init[i] = (struct mmd_map_expr){.offset = NAN};
        }
        if (ignored[i])
            continue;
        mmd_name(v->name, nm, sizeof nm);
        f->states[f->nx] = (struct mmd_var){
            keep(f, mmd_xstrdup(nm)), keep(f, mmd_xstrdup(v->unit ? v->unit : "")),
            keep(f, mmd_xstrdup(v->description ? v->description : "")),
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

    f->in_vr = mmd_xcalloc(f->md.nv + 1, sizeof *f->in_vr);
    f->in_expr = mmd_xcalloc(f->md.nv + 1, sizeof *f->in_expr);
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
        struct mmd_map_expr *e = &f->in_expr[f->nin];
        char why[512];

        if (fv->causality != MMD_FMU_INPUT || fv->type != MMD_FMU_REAL)
            continue;
        st = map_line(map, "inputs", fv->name);
        if (st) {
            st->used = 1;
            if (mmd_map_expr_parse(e, st->value, resolve, &rc, why,
                                   sizeof why) < 0) {
                mmd_setting_where(st, where, sizeof where);
                mmd_errf(err, errlen, "%s%s = %s: %s (names here: %s)", where,
                     fv->name, st->value, why,
                     words_list(input_names, MMD_NUM_INPUTS, nm, sizeof nm));
                return -1;
            }
        } else if (mmd_map_expr_parse(e, fv->name, resolve, &rc, why,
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
    f->extra_ref = mmd_xcalloc(f->md.nv + 1, sizeof *f->extra_ref);
    f->extras = mmd_xcalloc(f->md.nv + 1, sizeof *f->extras);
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
            keep(f, mmd_xstrdup(nm)), keep(f, mmd_xstrdup(fv->unit ? fv->unit : "")),
            keep(f, mmd_xstrdup(fv->description ? fv->description : "")),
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
        const struct mmd_map_expr *e = &f->out[k];
        for (size_t t = 0; t < e->n; t++) {
            const struct mmd_fmu_var *v = &f->md.v[f->out_refs.var[e->ref[t]]];
            for (size_t d = 0; v->has_deps && d < v->n_deps; d++) {
                const struct mmd_fmu_var *dep = &f->md.v[v->deps[d]];
                for (size_t j = 0; dep->causality == MMD_FMU_INPUT &&
                                   dep->type == MMD_FMU_REAL && j < f->nin;
                     j++) {
                    const struct mmd_map_expr *in = &f->in_expr[j];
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
        keep(f, mmd_xstrdup(name)), keep(f, mmd_xstrdup(fv->unit ? fv->unit : "")),
        NULL, fv->min, fv->max, NULL, MMD_PARAM_REAL, 0u,
        mmd_fmu_keepf(f, "FMU %s %s%s%s", fv->variability == MMD_FMU_FIXED
                                      ? "fixed parameter" : "parameter",
              fv->name, fv->description ? ": " : "",
              fv->description ? fv->description : "")};
    if (fv->type == MMD_FMU_BOOLEAN) {
        p->kind = MMD_PARAM_CHOICE;
        p->choices = "false|true";
        p->default_value = fv->start ? "true" : "false";
    } else {
        p->default_value = keep(f, mmd_xstrdup(fv->start_text));
    }
    if (!p->name || !p->unit || !p->doc || !p->default_value) {
        mmd_nomem_printf(err, errlen, "out of memory describing parameter "
                                      "'%s'", fv->name);
        return -1;
    }
    f->pvar[f->np++] = v;
    return 0;
}

static int build_params(struct mmd_fmu *f, struct mmd_fmu_map *map,
                        char *err, size_t errlen)
{
    int *mapped = mmd_xcalloc(f->md.nv + 1, sizeof *mapped);
    char where[1100], nm[256];

    f->params = mmd_xcalloc(f->md.nv + 1, sizeof *f->params);
    f->pvar = mmd_xcalloc(f->md.nv + 1, sizeof *f->pvar);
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


static int check_events(const struct mmd_fmu *f, char *err, size_t errlen)
{
    /* A Co-Simulation FMU locates its own events inside doStep. */
    if (f->md.n_event_indicators == 0 || f->events_ignore || f->md.cosim)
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


int mmd_fmu_bind(struct mmd_fmu *f, struct mmd_fmu_map *map, char *err,
                 size_t errlen)
{
    if (check_events(f, err, errlen) < 0 ||
        build_states(f, map, err, errlen) < 0 ||
        build_inputs(f, map, err, errlen) < 0 ||
        build_outputs(f, map, err, errlen) < 0 ||
        check_dependencies(f, err, errlen) < 0 ||
        build_constants(f, map, err, errlen) < 0 ||
        build_params(f, map, err, errlen) < 0 ||
        check_all_used(map, err, errlen) < 0)
        return -1;
    return 0;
}
