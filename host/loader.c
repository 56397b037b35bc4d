/*
 * loader.c -- find, dlopen and validate vehicle-model plugins (see loader.h).
 *
 * Every failure names the file and gives one reason, so whoever dropped a
 * broken .so on the path learns which file to fix and what is wrong with
 * it.  A descriptor is checked in full before the host touches anything
 * behind it: later code may then trust names, counts and pointers.
 */
#include "loader.h"

#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fmu.h"
#include "plugin_find.h"

const char *const mmd_std_output_names[MMD_NUM_STD_OUTPUTS] = {
    "vx", "vy", "r", "ax", "ay", "mz_tire", "fy_front", "fy_rear", "roll"};
const char *const mmd_std_output_units[MMD_NUM_STD_OUTPUTS] = {
    "m/s", "m/s", "rad/s", "m/s2", "m/s2", "N.m", "N", "N", "rad"};
static const char *const std_output_docs[MMD_NUM_STD_OUTPUTS] = {
    "longitudinal velocity of the CG",
    "lateral velocity of the CG",
    "yaw rate",
    "longitudinal acceleration of the CG (body axes)",
    "lateral acceleration of the CG (body axes)",
    "yaw moment of tires and aero about the CG",
    "front axle lateral force, tire axes",
    "rear axle lateral force, tire axes",
    "sprung-mass roll angle, right side down +"};

/* The size of struct mmd_model as ABI 1.0 defines it.  Minor versions only
 * append fields, so this stays the minimum a 1.x descriptor may declare. */
#define MODEL_SIZE_1_0 \
    (offsetof(struct mmd_model, outputs) + \
     sizeof(((const struct mmd_model *)0)->outputs))

static void errf(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void errf(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;

    if (!err || errlen == 0)
        return;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

/* ------------------------------------------------------------------ */
/* Descriptor checks.  Each failure writes "malformed descriptor: " and
 * the field, e.g. "states[1].name 'vx' duplicates states[0]". */

static void malformed(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void malformed(char *err, size_t errlen, const char *fmt, ...)
{
    static const char prefix[] = "malformed descriptor: ";
    va_list ap;

    if (!err || errlen < sizeof prefix)
        return;
    memcpy(err, prefix, sizeof prefix);
    va_start(ap, fmt);
    vsnprintf(err + sizeof prefix - 1, errlen - (sizeof prefix - 1), fmt, ap);
    va_end(ap);
}

/* State, parameter and output names: [a-z_][a-z0-9_.]* (plugin-api.h). */
static int is_var_name(const char *s)
{
    if (!((*s >= 'a' && *s <= 'z') || *s == '_'))
        return 0;
    for (s++; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') ||
              *s == '_' || *s == '.'))
            return 0;
    return 1;
}

/* Model names and ids become file stems and CSV fields:
 * [A-Za-z0-9_-][A-Za-z0-9_.-]*. */
static int is_word(const char *s)
{
    for (const char *p = s; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') ||
              (*p >= '0' && *p <= '9') || *p == '_' || *p == '-' ||
              (*p == '.' && p != s)))
            return 0;
    return *s != '\0';
}

/* A string field that must be present; may be empty if allow_empty. */
static int check_text(const char *field, const char *s, int allow_empty,
                      char *err, size_t errlen)
{
    if (!s) {
        malformed(err, errlen, "%s is NULL", field);
        return -1;
    }
    if (!allow_empty && !*s) {
        malformed(err, errlen, "%s is empty", field);
        return -1;
    }
    return 0;
}

static int check_var_name(const char *list, uint32_t i, const char *name,
                          char *err, size_t errlen)
{
    if (!name) {
        malformed(err, errlen, "%s[%u].name is NULL", list, (unsigned)i);
        return -1;
    }
    if (!*name) {
        malformed(err, errlen, "%s[%u].name is empty", list, (unsigned)i);
        return -1;
    }
    if (!is_var_name(name)) {
        malformed(err, errlen,
                  "%s[%u].name '%s' does not match [a-z_][a-z0-9_.]*", list,
                  (unsigned)i, name);
        return -1;
    }
    return 0;
}

static void duplicate(const char *list, uint32_t i, uint32_t j,
                      const char *name, char *err, size_t errlen)
{
    malformed(err, errlen, "%s[%u].name '%s' duplicates %s[%u]", list,
              (unsigned)i, name, list, (unsigned)j);
}

static int check_vars(const char *list, const struct mmd_var *v, uint32_t n,
                      char *err, size_t errlen)
{
    if (n > 0 && !v) {
        malformed(err, errlen, "%s is NULL but n_%s = %u", list, list,
                  (unsigned)n);
        return -1;
    }
    for (uint32_t i = 0; i < n; i++) {
        if (check_var_name(list, i, v[i].name, err, errlen) < 0)
            return -1;
        for (uint32_t j = 0; j < i; j++)
            if (strcmp(v[j].name, v[i].name) == 0) {
                duplicate(list, i, j, v[i].name, err, errlen);
                return -1;
            }
        if (!v[i].unit || !v[i].description) {
            malformed(err, errlen, "%s[%u] '%s': %s is NULL (use \"\")", list,
                      (unsigned)i, v[i].name,
                      !v[i].unit ? "unit" : "description");
            return -1;
        }
        if (!isfinite(v[i].nominal) || v[i].nominal <= 0) {
            malformed(err, errlen,
                      "%s[%u] '%s': nominal = %g, must be finite and > 0",
                      list, (unsigned)i, v[i].name, v[i].nominal);
            return -1;
        }
    }
    return 0;
}

/* Parse a REAL value the way plugins/common/params.c does: a whole finite
 * number, trailing blanks allowed. */
static int parse_real(const char *s, double *v)
{
    char *end;

    errno = 0;
    *v = strtod(s, &end);
    while (*end == ' ' || *end == '\t')
        end++;
    return end != s && *end == '\0' && errno != ERANGE && isfinite(*v);
}

/* Whether `word` is one of the '|'-separated `choices`. */
static int is_choice(const char *choices, const char *word)
{
    size_t wl = strlen(word);

    for (const char *p = choices;;) {
        const char *bar = strchr(p, '|');
        size_t len = bar ? (size_t)(bar - p) : strlen(p);
        if (len == wl && strncmp(p, word, len) == 0)
            return 1;
        if (!bar)
            return 0;
        p = bar + 1;
    }
}

/* Every word of `choices` is non-empty. */
static int choices_well_formed(const char *choices)
{
    size_t n = strlen(choices);

    return n > 0 && choices[0] != '|' && choices[n - 1] != '|' &&
           !strstr(choices, "||");
}

static int check_param(const struct mmd_param *p, uint32_t i, char *err,
                       size_t errlen)
{
    double v;

    if (!p->unit || !p->default_value || !p->doc) {
        malformed(err, errlen, "params[%u] '%s': %s is NULL", (unsigned)i,
                  p->name,
                  !p->unit ? "unit" : !p->default_value ? "default_value"
                                                         : "doc");
        return -1;
    }
    switch (p->kind) {
    case MMD_PARAM_REAL:
        if (!(p->min <= p->max)) {
            malformed(err, errlen, "params[%u] '%s': range [%g, %g] is empty",
                      (unsigned)i, p->name, p->min, p->max);
            return -1;
        }
        if (!parse_real(p->default_value, &v)) {
            malformed(err, errlen,
                      "params[%u] '%s': default_value '%s' is not a number",
                      (unsigned)i, p->name, p->default_value);
            return -1;
        }
        if (v < p->min || v > p->max) {
            malformed(err, errlen,
                      "params[%u] '%s': default_value %s is outside its "
                      "range [%g, %g]",
                      (unsigned)i, p->name, p->default_value, p->min, p->max);
            return -1;
        }
        return 0;
    case MMD_PARAM_CHOICE:
        if (!p->choices || !choices_well_formed(p->choices)) {
            malformed(err, errlen,
                      "params[%u] '%s': choices '%s' must be non-empty words "
                      "separated by '|'",
                      (unsigned)i, p->name,
                      p->choices ? p->choices : "(NULL)");
            return -1;
        }
        if (!is_choice(p->choices, p->default_value)) {
            malformed(err, errlen,
                      "params[%u] '%s': default_value '%s' is not one of its "
                      "choices %s",
                      (unsigned)i, p->name, p->default_value, p->choices);
            return -1;
        }
        return 0;
    case MMD_PARAM_PATH:
        return 0;
    default:
        malformed(err, errlen, "params[%u] '%s': unknown kind %d",
                  (unsigned)i, p->name, p->kind);
        return -1;
    }
}

static int check_params(const struct mmd_param *p, uint32_t n, char *err,
                        size_t errlen)
{
    if (n > 0 && !p) {
        malformed(err, errlen, "params is NULL but n_params = %u",
                  (unsigned)n);
        return -1;
    }
    for (uint32_t i = 0; i < n; i++) {
        if (check_var_name("params", i, p[i].name, err, errlen) < 0)
            return -1;
        for (uint32_t j = 0; j < i; j++)
            if (strcmp(p[j].name, p[i].name) == 0) {
                duplicate("params", i, j, p[i].name, err, errlen);
                return -1;
            }
        if (check_param(&p[i], i, err, errlen) < 0)
            return -1;
    }
    return 0;
}

/* Extra outputs follow the standard ones in y[] and in CSV headers, so
 * they must not reuse a standard name. */
static int check_output_clash(const struct mmd_var *v, uint32_t n, char *err,
                              size_t errlen)
{
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
            if (strcmp(v[i].name, mmd_std_output_names[k]) == 0) {
                malformed(err, errlen,
                          "extra_outputs[%u].name '%s' clashes with the "
                          "standard output of that name",
                          (unsigned)i, v[i].name);
                return -1;
            }
    return 0;
}

static int check_functions(const struct mmd_model *m, char *err,
                           size_t errlen)
{
    const struct {
        const char *name;
        int present;
    } fn[] = {
        {"create", m->create != NULL},
        {"destroy", m->destroy != NULL},
        {"set_param", m->set_param != NULL},
        {"get_param", m->get_param != NULL},
        {"setup", m->setup != NULL},
        {"get_constants", m->get_constants != NULL},
        {"initial_state", m->initial_state != NULL},
        {"derivatives", m->derivatives != NULL},
        {"outputs", m->outputs != NULL},
    };

    for (size_t i = 0; i < sizeof fn / sizeof fn[0]; i++)
        if (!fn[i].present) {
            malformed(err, errlen, "function pointer %s is NULL", fn[i].name);
            return -1;
        }
    return 0;
}

int mmd_model_validate(const struct mmd_model *m, char *err, size_t errlen)
{
    if (!m) {
        malformed(err, errlen, "the descriptor pointer is NULL");
        return -1;
    }
    if (m->abi_major != MMD_ABI_VERSION_MAJOR) {
        errf(err, errlen,
             "ABI major version mismatch: the model is built for ABI %u.%u, "
             "this host implements ABI %d.%d",
             (unsigned)m->abi_major, (unsigned)m->abi_minor,
             MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR);
        return -1;
    }
    if (m->struct_size < MODEL_SIZE_1_0) {
        errf(err, errlen,
             "descriptor struct_size %u is too small: ABI 1.0 needs at least "
             "%zu bytes",
             (unsigned)m->struct_size, (size_t)MODEL_SIZE_1_0);
        return -1;
    }
    if (check_text("id", m->id, 0, err, errlen) < 0 ||
        check_text("name", m->name, 0, err, errlen) < 0 ||
        check_text("version", m->version, 0, err, errlen) < 0 ||
        check_text("description", m->description, 1, err, errlen) < 0)
        return -1;
    if (!is_word(m->id) || !is_word(m->name)) {
        malformed(err, errlen,
                  "%s '%s' does not match [A-Za-z0-9_-][A-Za-z0-9_.-]*",
                  !is_word(m->id) ? "id" : "name",
                  !is_word(m->id) ? m->id : m->name);
        return -1;
    }
    if (m->n_states == 0) {
        malformed(err, errlen, "n_states is 0: a model needs at least one "
                               "state");
        return -1;
    }
    if (check_vars("states", m->states, m->n_states, err, errlen) < 0 ||
        check_params(m->params, m->n_params, err, errlen) < 0 ||
        check_vars("extra_outputs", m->extra_outputs, m->n_extra_outputs, err,
                   errlen) < 0 ||
        check_output_clash(m->extra_outputs, m->n_extra_outputs, err,
                           errlen) < 0 ||
        check_functions(m, err, errlen) < 0)
        return -1;
    return 0;
}

/* ------------------------------------------------------------------ */
/* Resolving a name to a file. */

/* Split "NAME:K" into NAME and K; a spec without a numeric suffix is all
 * name, model 0. */
static int split_index(const char *spec, char *name, size_t namelen,
                       uint32_t *index, char *err, size_t errlen)
{
    const char *colon = strrchr(spec, ':');
    size_t len = strlen(spec);

    *index = 0;
    if (colon && colon[1] && strspn(colon + 1, "0123456789") ==
                                 strlen(colon + 1)) {
        unsigned long k;
        errno = 0;
        k = strtoul(colon + 1, NULL, 10);
        if (errno == ERANGE || k > UINT32_MAX) {
            errf(err, errlen, "plugin '%s': model index %s is too large", spec,
                 colon + 1);
            return -1;
        }
        *index = (uint32_t)k;
        len = (size_t)(colon - spec);
    }
    if (len == 0) {
        errf(err, errlen, "plugin '%s': empty name", spec);
        return -1;
    }
    if (len >= namelen) {
        errf(err, errlen, "plugin '%.64s...': name too long", spec);
        return -1;
    }
    memcpy(name, spec, len);
    name[len] = '\0';
    return 0;
}

static int is_path(const char *name)
{
    size_t n = strlen(name);

    return strchr(name, '/') || (n >= 3 && strcmp(name + n - 3, ".so") == 0);
}

/* Store the canonical form of an existing file name in out. */
static int set_path(const char *file, char *out, size_t outlen, char *err,
                    size_t errlen)
{
    char real[PATH_MAX];

    if (!realpath(file, real)) {
        errf(err, errlen, "%s: cannot resolve: %s", file, strerror(errno));
        return -1;
    }
    if (strlen(real) >= outlen) {
        errf(err, errlen, "%s: path longer than %zu characters", real,
             outlen - 1);
        return -1;
    }
    strcpy(out, real);
    return 0;
}

struct search {
    const char *name;
    char found[PATH_MAX];
    char searched[8192]; /* "dir/NAME.so, dir/NAME.so, ..." for the error */
    size_t len;
};

static int search_dir(const char *dir, void *ctx)
{
    struct search *s = ctx;
    char file[PATH_MAX];
    struct stat st;
    int n;

    if (snprintf(file, sizeof file, "%s/%s.so", dir, s->name) >=
        (int)sizeof file)
        return 0;
    n = snprintf(s->searched + s->len, sizeof s->searched - s->len, "%s%s",
                 s->len ? ", " : "", file);
    if (n > 0)
        s->len += (size_t)n < sizeof s->searched - s->len
                      ? (size_t)n
                      : sizeof s->searched - s->len - 1;
    if (stat(file, &st) == 0 && S_ISREG(st.st_mode)) {
        strcpy(s->found, file);
        return 1;
    }
    return 0;
}

/* A path names the file itself; a bare "x.so" means the one in the working
 * directory, not whatever dlopen's own library search would find. */
static int resolve_path(const char *name, char *out, size_t outlen,
                        char *err, size_t errlen)
{
    char file[PATH_MAX];
    struct stat st;

    if (snprintf(file, sizeof file, "%s%s", strchr(name, '/') ? "" : "./",
                 name) >= (int)sizeof file) {
        errf(err, errlen, "plugin '%.64s...': path too long", name);
        return -1;
    }
    if (stat(file, &st) != 0) {
        errf(err, errlen, "plugin %s not found (searched: %s: %s)", name, file,
             strerror(errno));
        return -1;
    }
    return set_path(file, out, outlen, err, errlen);
}

/* A plain name is NAME.so in the first search directory that has one. */
static int resolve_name(const char *name, char *out, size_t outlen,
                        char *err, size_t errlen)
{
    struct search s = {name, "", "", 0};

    if (mmd_plugin_dirs_each(search_dir, &s))
        return set_path(s.found, out, outlen, err, errlen);
    errf(err, errlen,
         "plugin '%s' not found: no %s.so in MMD_PLUGIN_PATH or the shipped "
         "plugins (searched: %s)",
         name, name, s.len ? s.searched : "no directories");
    return -1;
}

/* ------------------------------------------------------------------ */

int mmd_plugin_open(struct mmd_plugin *pl, const char *name_or_path,
                    char *err, size_t errlen)
{
    char name[PATH_MAX], why[1024];
    mmd_model_get_fn get;
    const struct mmd_model *m;
    void *h;

    memset(pl, 0, sizeof *pl);
    if (!name_or_path || !*name_or_path) {
        errf(err, errlen, "no plugin named (give a path or a model name)");
        return -1;
    }
    if (mmd_fmu_is_fmu_name(name_or_path))
        return mmd_fmu_plugin_open(pl, name_or_path, err, errlen);
    if (split_index(name_or_path, name, sizeof name, &pl->index, err,
                    errlen) < 0 ||
        (is_path(name) ? resolve_path : resolve_name)(name, pl->path,
                                                      sizeof pl->path, err,
                                                      errlen) < 0)
        goto fail;

    h = dlopen(pl->path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *d = dlerror();
        errf(err, errlen, "%s: not a shared object that can be loaded: %s",
             pl->path, d ? d : "dlopen failed");
        goto fail;
    }
    *(void **)(&get) = dlsym(h, MMD_ENTRY_SYMBOL);
    if (!get) {
        errf(err, errlen,
             "%s: no %s symbol: a shared object, but not an mmd model plugin",
             pl->path, MMD_ENTRY_SYMBOL);
        goto fail_close;
    }
    m = get(pl->index);
    if (!m) {
        uint32_t n = mmd_plugin_model_count(h);
        if (n == 0)
            errf(err, errlen, "%s: no model at index %u: the file holds no "
                              "models",
                 pl->path, (unsigned)pl->index);
        else
            errf(err, errlen,
                 "%s: no model at index %u: the file holds %u (0..%u)",
                 pl->path, (unsigned)pl->index, (unsigned)n,
                 (unsigned)(n - 1));
        goto fail_close;
    }
    if (mmd_model_validate(m, why, sizeof why) < 0) {
        errf(err, errlen, "%s: model %u: %s", pl->path, (unsigned)pl->index,
             why);
        goto fail_close;
    }
    pl->handle = h;
    pl->model = m;
    return 0;

fail_close:
    dlclose(h);
fail:
    memset(pl, 0, sizeof *pl);
    return -1;
}

void mmd_plugin_close(struct mmd_plugin *pl)
{
    if (pl->fmu)
        mmd_fmu_close(pl->fmu);
    else if (pl->handle)
        dlclose(pl->handle);
    memset(pl, 0, sizeof *pl);
}

/* ------------------------------------------------------------------ */
/* mmd plugin info */

/* Print text word-wrapped to `width` columns, each line indented. */
static void print_wrapped(FILE *out, const char *text, int indent, int width)
{
    int col = 0;

    while (*text) {
        size_t w;
        text += strspn(text, " \t\n");
        w = strcspn(text, " \t\n");
        if (w == 0)
            break;
        if (col > 0 && col + 1 + (int)w > width) {
            fputc('\n', out);
            col = 0;
        }
        if (col == 0)
            col = fprintf(out, "%*s", indent, "");
        else
            col += fprintf(out, " ");
        col += fprintf(out, "%.*s", (int)w, text);
        text += w;
    }
    if (col > 0)
        fputc('\n', out);
}

static const char *or_dash(const char *s)
{
    return s[0] ? s : "-";
}

static int max_int(int a, int b)
{
    return a > b ? a : b;
}

static void print_vars(FILE *out, const char *title,
                       const struct mmd_var *v, uint32_t n)
{
    int wn = 4, wu = 4;

    fprintf(out, "\n%s (%u):\n", title, (unsigned)n);
    if (n == 0) {
        fprintf(out, "  (none)\n");
        return;
    }
    for (uint32_t i = 0; i < n; i++) {
        wn = max_int(wn, (int)strlen(v[i].name));
        wu = max_int(wu, (int)strlen(v[i].unit));
    }
    fprintf(out, "  %-*s  %-*s  %-10s  %s\n", wn, "NAME", wu, "UNIT",
            "NOMINAL", "DESCRIPTION");
    for (uint32_t i = 0; i < n; i++)
        fprintf(out, "  %-*s  %-*s  %-10g  %s\n", wn, v[i].name, wu,
                or_dash(v[i].unit), v[i].nominal, v[i].description);
}

/* What a parameter accepts, as shown in the table. */
static void param_range(const struct mmd_param *p, char *buf, size_t buflen)
{
    switch (p->kind) {
    case MMD_PARAM_REAL:
        snprintf(buf, buflen, "[%g, %g]", p->min, p->max);
        break;
    case MMD_PARAM_CHOICE:
        snprintf(buf, buflen, "%s", p->choices);
        break;
    default:
        snprintf(buf, buflen, "(file name)");
        break;
    }
}

static void print_params(FILE *out, const struct mmd_param *p, uint32_t n)
{
    int wn = 4, wu = 4, wd = 7, wr = 15;
    char range[512];

    fprintf(out, "\nparameters (%u):\n", (unsigned)n);
    if (n == 0) {
        fprintf(out, "  (none)\n");
        return;
    }
    for (uint32_t i = 0; i < n; i++) {
        param_range(&p[i], range, sizeof range);
        wn = max_int(wn, (int)strlen(p[i].name));
        wu = max_int(wu, (int)strlen(p[i].unit));
        wd = max_int(wd, (int)strlen(p[i].default_value));
        wr = max_int(wr, (int)strlen(range));
    }
    fprintf(out, "  %-*s  %-*s  %-*s  %-*s  %-6s  %s\n", wn, "NAME", wu,
            "UNIT", wd, "DEFAULT", wr, "RANGE / CHOICES", "FLAGS", "DOC");
    for (uint32_t i = 0; i < n; i++) {
        param_range(&p[i], range, sizeof range);
        fprintf(out, "  %-*s  %-*s  %-*s  %-*s  %-6s  %s\n", wn, p[i].name,
                wu, or_dash(p[i].unit), wd, or_dash(p[i].default_value), wr,
                range, (p[i].flags & MMD_PARAM_UNUSED) ? "UNUSED" : "",
                p[i].doc);
    }
    for (uint32_t i = 0; i < n; i++)
        if (p[i].flags & MMD_PARAM_UNUSED) {
            fprintf(out, "  UNUSED: accepted (so one vehicle file serves "
                         "several models) but without effect here\n");
            break;
        }
}

static void print_std_outputs(FILE *out)
{
    fprintf(out, "\nstandard outputs (%d):\n", MMD_NUM_STD_OUTPUTS);
    fprintf(out, "  %-8s  %-5s  %s\n", "NAME", "UNIT", "DESCRIPTION");
    for (int k = 0; k < MMD_NUM_STD_OUTPUTS; k++)
        fprintf(out, "  %-8s  %-5s  %s\n", mmd_std_output_names[k],
                mmd_std_output_units[k], std_output_docs[k]);
}

void mmd_plugin_print_info(const struct mmd_plugin *pl, FILE *out)
{
    const struct mmd_model *m = pl->model;
    uint32_t n = pl->fmu ? 1 : mmd_plugin_model_count(pl->handle);

    fprintf(out, "model        %s (%s), version %s\n", m->name, m->id,
            m->version);
    fprintf(out, "file         %s\n", pl->path);
    fprintf(out, "index        %u of %u in the file%s\n", (unsigned)pl->index,
            (unsigned)n, n > 1 ? " (select with NAME:K)" : "");
    fprintf(out, "ABI          %u.%u, descriptor %u bytes (host ABI %d.%d)\n",
            (unsigned)m->abi_major, (unsigned)m->abi_minor,
            (unsigned)m->struct_size, MMD_ABI_VERSION_MAJOR,
            MMD_ABI_VERSION_MINOR);
    if (pl->fmu)
        mmd_fmu_print_info(pl->fmu, out);
    if (m->description[0]) {
        fputc('\n', out);
        print_wrapped(out, m->description, 2, 78);
    }
    print_vars(out, "states", m->states, m->n_states);
    print_params(out, m->params, m->n_params);
    print_std_outputs(out);
    print_vars(out, "extra outputs", m->extra_outputs, m->n_extra_outputs);
}
