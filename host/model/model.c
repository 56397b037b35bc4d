/*
 * model.c -- a model instance configured from settings (see model.h).
 */
#include "model/model.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/call.h"
#include "base/log.h"
#include "base/num.h"
#include "core/reserved.h"
#include "core/settings.h"
#include "core/status.h"
#include "base/mem.h"



static const struct mmd_param *find_param(const struct mmd_model *m,
                                          const char *name)
{
    for (uint32_t i = 0; i < m->n_params; i++)
        if (strcmp(m->params[i].name, name) == 0)
            return &m->params[i];
    return NULL;
}

/* A key whose [section] is neither the host's nor one of the model's,
 * near one of those: "unknown section [grd] (did you mean [grid]?)" into
 * err, and 1.  0 when the section is known, or near none. */
static int unknown_section(const struct mmd_model *m,
                           const struct mmd_setting *st, const char *where,
                           char *err, size_t errlen)
{
    const char *last = strrchr(st->key, '.');
    size_t n_host = 0, n = 0, len = last ? (size_t)(last - st->key) : 0;
    char sect[128], (*names)[128];
    const char **list;
    const char *near = NULL;

    if (!last || len >= sizeof sect)
        return 0;
    snprintf(sect, sizeof sect, "%.*s", (int)len, st->key);
    while (mmd_host_sections[n_host])
        n_host++;
    names = mmd_xcalloc(n_host + m->n_params + 1, sizeof *names);
    list = mmd_xcalloc(n_host + m->n_params + 1, sizeof *list);
    if (!names || !list) {
        free(names);
        free(list);
        return 0;
    }
    for (size_t i = 0; i < n_host; i++)
        snprintf(names[n++], sizeof names[0], "%s", mmd_host_sections[i]);
    for (uint32_t i = 0; i < m->n_params; i++) {
        /* "tire.front.model" is in [tire.front] */
        const char *name = m->params[i].name, *dot = strrchr(name, '.');
        size_t k;

        if (!dot || (size_t)(dot - name) >= sizeof names[0])
            continue;
        snprintf(names[n], sizeof names[0], "%.*s", (int)(dot - name), name);
        for (k = 0; k < n && strcmp(names[k], names[n]) != 0; k++)
            ;
        if (k == n)
            n++;
    }
    for (size_t i = 0; i < n; i++) {
        list[i] = names[i];
        if (strncmp(st->key, names[i], strlen(names[i])) == 0 &&
            st->key[strlen(names[i])] == '.') {
            n = 0; /* the key's section (or one of its parents) is known */
            break;
        }
    }
    near = n ? mmd_nearest(sect, list, n) : NULL;
    if (near)
        snprintf(err, errlen, "%sunknown section [%s] for key '%s' (did you "
                 "mean [%s]?)", where, sect, st->key, near);
    free(names);
    free(list);
    return near != NULL;
}

static void unknown_param(const struct mmd_model *m,
                          const struct mmd_setting *st, char *err,
                          size_t errlen)
{
    const char **names = mmd_xmalloc((m->n_params + 1) * sizeof *names);
    const char *near = NULL;
    char where[1100];

    mmd_setting_where(st, where, sizeof where);
    if (unknown_section(m, st, where, err, errlen)) {
        free(names);
        return;
    }
    if (names) {
        for (uint32_t i = 0; i < m->n_params; i++)
            names[i] = m->params[i].name;
        near = mmd_nearest(st->key, names, m->n_params);
    }
    if (near)
        snprintf(err, errlen,
                 "%sunknown key '%s' for model %s (did you mean '%s'?)", where,
                 st->key, m->name, near);
    else
        snprintf(err, errlen,
                 "%sunknown key '%s' for model %s (see: mmd plugin info %s)",
                 where, st->key, m->name, m->name);
    free(names);
}

static int check_constants(const struct mmd_model *m,
                           const struct mmd_constants *k, char *err,
                           size_t errlen)
{
    const struct {
        const char *name;
        double v;
    } c[] = {{"mass", k->mass},
             {"wheelbase", k->wheelbase},
             {"yaw_inertia", k->yaw_inertia},
             {"steering_ratio", k->steering_ratio},
             {"wheel_radius", k->wheel_radius},
             {"track", k->track},
             {"width", k->width}};

    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++)
        if (!isfinite(c[i].v) || c[i].v <= 0) {
            snprintf(err, errlen, "model %s reports constant %s = %g (must be "
                     "finite and > 0)", m->name, c[i].name, c[i].v);
            return -1;
        }
    if (!isfinite(k->cg_to_front) || k->cg_to_front < 0 ||
        k->cg_to_front > k->wheelbase) {
        snprintf(err, errlen, "model %s reports cg_to_front = %g outside the "
                 "wheelbase", m->name, k->cg_to_front);
        return -1;
    }
    return 0;
}

/* A number set reads back as the same double (run.json records what
 * get_param gives, and `maneuver --mmd` compares it): 0, or -1 with a
 * message naming the setting. */
static int reads_back(const struct mmd_instance *mi,
                      const struct mmd_setting *st, const char *value,
                      char *err, size_t errlen)
{
    char buf[MMD_PARAM_VALUE_MAX], where[1100];
    double set, got;

    mmd_setting_where(st, where, sizeof where);
    /* A model may take more than a number (inf, hexadecimal): mmd does
     * not, as run.json and the studies could not read it back. */
    if (mmd_num_parse_as(value, MMD_NUM_BLANKS, &set) < 0) {
        snprintf(err, errlen, "%s%s: '%s' is not a number", where, st->key,
                 value);
        return -1;
    }
    if (mmd_model_get_param(mi->m, mi->inst, st->key, buf, sizeof buf) != 0)
        return 0; /* check_readable reports it */
    if (mmd_num_parse_as(buf, MMD_NUM_BLANKS, &got) == 0 && got == set)
        return 0;
    snprintf(err, errlen, "%smodel %s: %s = %s reads back as \"%.64s\" "
             "(get_param): run.json would record another value than the one "
             "that ran (run `mmd plugin check %s`)", where, mi->m->name,
             st->key, value, buf, mi->m->name);
    return -1;
}

/* Does `word` occur in `text` as a whole key (not inside a longer one)? */
static int names_word(const char *text, const char *word)
{
    size_t n = strlen(word);

    if (n == 0)
        return 0;
    for (const char *p = strstr(text, word); p; p = strstr(p + 1, word)) {
        int before = p > text && (isalnum((unsigned char)p[-1]) ||
                                  p[-1] == '_' || p[-1] == '.');
        int after = isalnum((unsigned char)p[n]) || p[n] == '_';
        if (!before && !after)
            return 1;
    }
    return 0;
}

/* Every parameter reads back (run.json records each, and `maneuver --mmd`
 * compares them): a failing get_param() would silently drop one. */
static int check_readable(const struct mmd_instance *mi, char *err,
                          size_t errlen)
{
    const struct mmd_model *m = mi->m;
    char buf[MMD_PARAM_VALUE_MAX];

    for (uint32_t i = 0; i < m->n_params; i++) {
        int rc = mmd_model_get_param(m, mi->inst, m->params[i].name, buf,
                                     sizeof buf);
        if (rc != 0) {
            snprintf(err, errlen, "model %s: get_param(\"%s\") returned %d: "
                     "every parameter must read back (run `mmd plugin check "
                     "%s`)", m->name, m->params[i].name, rc, m->name);
            return -1;
        }
    }
    return 0;
}

/* A model's setup() message names the settings it is about: whole keys
 * ("vehicle.wheelbase"), keys after a "section: " prefix ("tire.front:
 * mu_scale ..."), or a file a setting names (a tire file's path).  Give
 * the message the file:line of the first such setting and name the
 * others, so a cross-parameter or tire-file error points at the lines to
 * change. */
static void blame(const struct mmd_settings *s, const char *const *host_sections,
                  const char *model, const char *msg, char *err, size_t errlen)
{
    const char *colon = strstr(msg, ": ");
    size_t pre = colon ? (size_t)(colon - msg) : 0, used = 0;
    const struct mmd_setting *first = NULL;
    char others[1024] = "", where[1100], path[2048];

    for (size_t i = 0; i < s->n; i++) {
        const struct mmd_setting *st = &s->v[i];
        int hit;

        if (mmd_is_host_key(st->key, host_sections))
            continue;
        hit = names_word(msg, st->key);
        if (!hit && pre && strncmp(st->key, msg, pre) == 0 &&
            st->key[pre] == '.')
            hit = names_word(msg + pre, st->key + pre + 1);
        if (!hit && st->value[0]) {
            mmd_setting_path(st, path, sizeof path);
            hit = strlen(path) > 2 && strstr(msg, path) != NULL;
        }
        if (!hit)
            continue;
        if (!first) {
            first = st;
            continue;
        }
        mmd_setting_where(st, where, sizeof where);
        where[strlen(where) - 2] = '\0'; /* drop ": " */
        if (used < sizeof others)
            used += (size_t)snprintf(others + used, sizeof others - used,
                                     "%s%s at %s", used ? ", " : "", st->key,
                                     where);
    }
    if (!first) {
        snprintf(err, errlen, "model %s: %s", model, msg);
        return;
    }
    mmd_setting_where(first, where, sizeof where);
    snprintf(err, errlen, "%s%s (model %s)%s%s%s", where, msg, model,
             others[0] ? "; also " : "", others, others[0] ? "" : "");
}

/* A setting of the command line or a scenario that has no effect in this
 * model, as its UNUSED flag or its param_inert() says, is an error
 * naming what would have one; a vehicle file's is not (several models
 * share the file).  0, or -1 with the message. */
static int check_inert(const struct mmd_instance *mi,
                       const struct mmd_settings *s,
                       const char *const *host_sections, char *err,
                       size_t errlen)
{
    const struct mmd_model *m = mi->m;

    for (size_t i = 0; i < s->n; i++) {
        const struct mmd_setting *st = &s->v[i];
        const struct mmd_param *p;
        char why[1024] = "", where[1100];

        if (st->vehicle || mmd_is_host_key(st->key, host_sections) ||
            !(p = find_param(m, st->key)))
            continue;
        mmd_setting_where(st, where, sizeof where);
        if (p->flags & MMD_PARAM_UNUSED) {
            mmd_errf(err, errlen, "%s%s has no effect in model %s (`mmd "
                     "plugin info %s` marks it UNUSED): remove it, or run a "
                     "model that uses it (a vehicle file, which several "
                     "models share, may carry it)", where, st->key, m->name,
                     m->name);
            return -1;
        }
        if (mmd_model_param_inert(m, mi->inst, st->key, why, sizeof why) ==
            1) {
            mmd_errf(err, errlen, "%s%s has no effect in model %s: %s",
                     where, st->key, m->name,
                     why[0] ? why : "the model says so (no reason given)");
            return -1;
        }
    }
    return 0;
}

int mmd_instance_create(struct mmd_instance *mi, const struct mmd_plugin *pl,
                        struct mmd_settings *settings,
                        const char *const *host_sections, int *exit_code,
                        char *err, size_t errlen)
{
    const struct mmd_model *m = pl->model;
    char perr[1024] = "";
    int rc;

    memset(mi, 0, sizeof *mi);
    mi->m = m;
    mi->nx = m->n_states;
    mi->ny = MMD_NUM_STD_OUTPUTS + m->n_extra_outputs;
    mi->host.abi_major = MMD_ABI_VERSION_MAJOR;
    mi->host.struct_size = sizeof mi->host;
    /* host_data is the plugin API's void *; mmd_log_plugin reads it as
     * the model's name and never writes through it */
    mi->host.host_data = (void *)(uintptr_t)m->name;
    mi->host.log = mmd_log_plugin;
    *exit_code = MMD_EXIT_PLUGIN;

    errno = 0;
    mi->inst = mmd_model_create(m, &mi->host, perr, sizeof perr);
    if (!mi->inst) {
        /* The ABI has no out-of-memory code; a failed allocation says so
         * in errno (C and POSIX: ENOMEM). */
        if (errno == ENOMEM)
            mmd_nomem_mark();
        snprintf(err, errlen, "model %s (%s): create failed: %s", m->name,
                 pl->path, perr[0] ? perr : "no reason given");
        return -1;
    }
    for (size_t i = 0; i < settings->n; i++) {
        struct mmd_setting *st = &settings->v[i];
        const struct mmd_param *p;
        char value[2048], where[1100];

        if (mmd_is_host_key(st->key, host_sections))
            continue;
        p = find_param(m, st->key);
        if (!p) {
            unknown_param(m, st, err, errlen);
            *exit_code = MMD_EXIT_CONFIG;
            goto fail;
        }
        if (p->kind == MMD_PARAM_PATH)
            mmd_setting_path(st, value, sizeof value);
        else
            snprintf(value, sizeof value, "%s", st->value);
        perr[0] = '\0';
        rc = mmd_model_set_param(m, mi->inst, st->key, value, perr,
                                 sizeof perr);
        if (rc != 0) {
            mmd_setting_where(st, where, sizeof where);
            snprintf(err, errlen, "%s%s", where,
                     perr[0] ? perr : "value rejected by the model");
            *exit_code = MMD_EXIT_CONFIG;
            goto fail;
        }
        if (p->kind == MMD_PARAM_REAL &&
            reads_back(mi, st, value, err, errlen) < 0)
            goto fail; /* the model's fault: MMD_EXIT_PLUGIN */
        st->used = 1;
    }
    perr[0] = '\0';
    rc = mmd_model_setup(m, mi->inst, perr, sizeof perr);
    if (rc != 0) {
        blame(settings, host_sections, m->name,
              perr[0] ? perr : "setup failed (no reason given)", err, errlen);
        *exit_code = MMD_EXIT_CONFIG;
        goto fail;
    }
    if (check_readable(mi, err, errlen) < 0)
        goto fail;
    if (check_inert(mi, settings, host_sections, err, errlen) < 0) {
        *exit_code = MMD_EXIT_CONFIG;
        goto fail;
    }
    rc = mmd_model_get_constants(m, mi->inst, &mi->k);
    if (rc != 0 || check_constants(m, &mi->k, err, errlen) < 0) {
        if (!err[0])
            snprintf(err, errlen, "model %s: get_constants failed", m->name);
        goto fail;
    }
    return 0;
fail:
    mmd_model_destroy(m, mi->inst);
    mi->inst = NULL;
    return -1;
}

void mmd_instance_destroy(struct mmd_instance *mi)
{
    if (mi->inst) {
        mmd_model_destroy(mi->m, mi->inst);
    }
    mi->inst = NULL;
}
