/*
 * descriptor.c -- the checks a model descriptor must pass before the host
 * uses it (see descriptor.h).
 */
#include "model/descriptor.h"
#include "core/reserved.h"
#include "base/log.h"
#include "base/num.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The size of struct mmd_model as ABI 1.0 defines it.  Minor versions only
 * append fields, so this stays the minimum a 1.x descriptor may declare. */
#define MODEL_SIZE_1_0 \
    (offsetof(struct mmd_model, outputs) + \
     sizeof(((const struct mmd_model *)0)->outputs))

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
        if (mmd_num_parse_as(p->default_value, MMD_NUM_BLANKS, &v) < 0) {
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

static int check_functions(const struct mmd_model *m, char *err,
                           size_t errlen)
{
    const struct {
        const char *name;
        int present;
    } fn[] = {
        {"create", m->create != NULL || MMD_MODEL_FIELD(m, create2) != NULL},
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

int mmd_model_check_abi(const struct mmd_model *m, char *err, size_t errlen)
{
    if (!m) {
        malformed(err, errlen, "the descriptor pointer is NULL");
        return -1;
    }
    if (m->abi_major != MMD_ABI_VERSION_MAJOR) {
        mmd_errf(err, errlen,
             "ABI major version mismatch: the model is built for ABI %u.%u, "
             "this host implements ABI %d.%d",
             (unsigned)m->abi_major, (unsigned)m->abi_minor,
             MMD_ABI_VERSION_MAJOR, MMD_ABI_VERSION_MINOR);
        return -1;
    }
    if (m->struct_size < MODEL_SIZE_1_0) {
        mmd_errf(err, errlen,
             "descriptor struct_size %u is too small: ABI 1.0 needs at least "
             "%zu bytes",
             (unsigned)m->struct_size, (size_t)MODEL_SIZE_1_0);
        return -1;
    }
    return 0;
}

int mmd_model_validate_layout(const struct mmd_model *m, char *err,
                              size_t errlen)
{
    if (mmd_model_check_abi(m, err, errlen) < 0)
        return -1;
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
        check_functions(m, err, errlen) < 0)
        return -1;
    return 0;
}

int mmd_model_validate(const struct mmd_model *m, char *err, size_t errlen)
{
    char why[1024];

    if (mmd_model_validate_layout(m, err, errlen) < 0)
        return -1;
    if (mmd_check_output_names(m, why, sizeof why) < 0 ||
        mmd_check_param_names(m, why, sizeof why) < 0) {
        malformed(err, errlen, "%s", why);
        return -1;
    }
    return 0;
}
