/*
 * check_params.c -- `mmd plugin check`: the parameters, on a fresh
 * instance of their own (check.h): every value read back exactly, every
 * bad one refused.
 */
#include "plugin/check.h"

#include <math.h>
#include <stdint.h>

/* The model's log messages during probes are expected (refused values,
 * bad states) and not shown. */
static void quiet_log(void *host_data, int level, const char *message)
{
    (void)host_data;
    (void)level;
    (void)message;
}

struct raw {
    struct mmd_host host;
    void *inst;
};

static int raw_create(struct check_ctx *c, struct raw *w, char *err,
                      size_t errlen)
{
    w->host = (struct mmd_host){MMD_ABI_VERSION_MAJOR, sizeof w->host, NULL,
                                quiet_log};
    err[0] = '\0';
    w->inst = mmd_model_create(c->m, &w->host, err, errlen);
    return w->inst ? 0 : -1;
}

/* Set `value`, read it back; 0 if it reads back as the same (a number as
 * the same double, else the same string), else -1 with why. */
static int roundtrip(struct check_ctx *c, void *inst,
                     const struct mmd_param *p, const char *value, char *why,
                     size_t whylen)
{
    char err[1024] = "", buf[MMD_PARAM_VALUE_MAX];
    int rc = mmd_model_set_param(c->m, inst, p->name, value, err,
                                 sizeof err);
    double a, b;

    if (rc != 0) {
        snprintf(why, whylen, "set_param(\"%s\", \"%s\") refused a valid "
                 "value (returned %d: %s)", p->name, value, rc,
                 err[0] ? err : "no message");
        return -1;
    }
    memset(buf, 0, sizeof buf);
    rc = mmd_model_get_param(c->m, inst, p->name, buf, sizeof buf);
    if (rc != 0) {
        snprintf(why, whylen, "get_param(\"%s\") returned %d after "
                 "set_param(\"%s\"): every parameter must read back (run.json "
                 "records it)", p->name, rc, value);
        return -1;
    }
    if (memchr(buf, '\0', sizeof buf) == NULL) {
        snprintf(why, whylen, "get_param(\"%s\") did not terminate its "
                 "string", p->name);
        return -1;
    }
    if (p->kind == MMD_PARAM_REAL) {
        if (mmd_num_parse_as(buf, MMD_NUM_BLANKS, &b) < 0 ||
            mmd_num_parse_as(value, MMD_NUM_BLANKS, &a) < 0 ||
            !same_bits(a, b)) {
            snprintf(why, whylen, "%s: set %s, get_param() gives \"%.200s\": "
                     "print with \"%%.17g\" so the value reads back as the "
                     "same double", p->name, value, buf);
            return -1;
        }
    } else if (strcmp(buf, value) != 0) {
        snprintf(why, whylen, "%s: set \"%.200s\", get_param() gives \"%.200s\"",
                 p->name, value, buf);
        return -1;
    }
    return 0;
}

/* The value must not come back truncated into a buffer one byte short. */
static int no_truncation(struct check_ctx *c, void *inst,
                         const struct mmd_param *p, char *why, size_t whylen)
{
    char full[MMD_PARAM_VALUE_MAX], shortbuf[MMD_PARAM_VALUE_MAX];
    size_t n;

    if (mmd_model_get_param(c->m, inst, p->name, full, sizeof full) != 0)
        return 0; /* reported by the round trip */
    n = strlen(full);
    if (n == 0)
        return 0;
    memset(shortbuf, 0, sizeof shortbuf);
    if (mmd_model_get_param(c->m, inst, p->name, shortbuf, n) == 0) {
        snprintf(why, whylen, "get_param(\"%s\") with buflen %zu returned 0 "
                 "for the %zu-character value \"%s\" (giving \"%.*s\"): a "
                 "value that does not fit must return < 0, not be truncated",
                 p->name, n, n, full, (int)(n > 0 ? n - 1 : 0), shortbuf);
        return -1;
    }
    return 0;
}

/* The values a REAL parameter is tried with: default, min, max, and one
 * with all 17 digits inside the range. */
static size_t real_values(const struct mmd_param *p, char v[4][40])
{
    size_t n = 0;
    double lo = p->min, hi = p->max, mid;

    snprintf(v[n++], 40, "%s", p->default_value);
    if (isfinite(lo))
        snprintf(v[n++], 40, "%.17g", lo);
    if (isfinite(hi))
        snprintf(v[n++], 40, "%.17g", hi);
    /* 1/pi of the way: a number no short format prints exactly */
    mid = isfinite(lo) && isfinite(hi) ? lo + (hi - lo) * 0.31830988618379067
                                       : 0.31830988618379067;
    if (mid >= lo && mid <= hi)
        snprintf(v[n++], 40, "%.17g", mid);
    return n;
}

void mmd_plugin_check_param_roundtrip(struct check_ctx *c,
                                      struct mmd_check_result *r)
{
    const struct mmd_model *m = c->m;
    char why[1024] = "", err[1024];
    struct raw w;
    size_t tried = 0;

    if (raw_create(c, &w, err, sizeof err) < 0) {
        say(r, MMD_CHECK_FAIL, "create() with the defaults failed: %s",
            err[0] ? err : "no message");
        return;
    }
    for (uint32_t i = 0; i < m->n_params && !why[0]; i++) {
        const struct mmd_param *p = &m->params[i];
        char buf[MMD_PARAM_VALUE_MAX] = "", v[4][40];
        double a, b;
        int rc = mmd_model_get_param(m, w.inst, p->name, buf, sizeof buf);

        /* the default, as create() left it */
        if (rc != 0) {
            snprintf(why, sizeof why, "get_param(\"%s\") returned %d right "
                     "after create(): every parameter must read back (run.json "
                     "records it)", p->name, rc);
            break;
        }
        if (p->kind == MMD_PARAM_REAL
                ? !(mmd_num_parse_as(buf, MMD_NUM_BLANKS, &a) == 0 &&
                    mmd_num_parse_as(p->default_value, MMD_NUM_BLANKS,
                                     &b) == 0 &&
                    a == b)
                : strcmp(buf, p->default_value) != 0) {
            snprintf(why, sizeof why, "%s: after create() get_param() gives "
                     "\"%s\", the descriptor's default is \"%s\"", p->name,
                     buf, p->default_value);
            break;
        }
        if (p->kind == MMD_PARAM_REAL) {
            size_t n = real_values(p, v);
            for (size_t k = 0; k < n && !why[0]; k++, tried++)
                roundtrip(c, w.inst, p, v[k], why, sizeof why);
        } else if (p->kind == MMD_PARAM_CHOICE) {
            for (const char *s = p->choices; s && !why[0]; tried++) {
                size_t len = strcspn(s, "|");
                snprintf(v[0], sizeof v[0], "%.*s", (int)len, s);
                roundtrip(c, w.inst, p, v[0], why, sizeof why);
                s = s[len] ? s + len + 1 : NULL;
            }
        } else {
            roundtrip(c, w.inst, p, p->default_value, why, sizeof why);
            tried++;
        }
        if (!why[0])
            roundtrip(c, w.inst, p, p->default_value, why, sizeof why);
        if (!why[0])
            no_truncation(c, w.inst, p, why, sizeof why);
    }
    mmd_model_destroy(m, w.inst);
    if (why[0])
        say(r, MMD_CHECK_FAIL, "%s", why);
    else
        say(r, MMD_CHECK_PASS, "%u parameters: defaults and %zu values read "
            "back exactly", (unsigned)m->n_params, tried);
}

/* set_param must refuse `value` with a message and keep the old value. */
static int refuses(struct check_ctx *c, void *inst, const char *name,
                   const char *value, char *why, size_t whylen)
{
    char err[1024] = "", before[MMD_PARAM_VALUE_MAX] = "",
         after[MMD_PARAM_VALUE_MAX] = "";
    int known =
        mmd_model_get_param(c->m, inst, name, before, sizeof before) == 0;
    int rc = mmd_model_set_param(c->m, inst, name, value, err, sizeof err);

    if (rc >= 0) {
        snprintf(why, whylen, "set_param(\"%s\", \"%s\") returned %d: a "
                 "malformed, out-of-range or unknown value must return < 0 "
                 "with the reason in err", name, value, rc);
        return -1;
    }
    if (!err[0]) {
        snprintf(why, whylen, "set_param(\"%s\", \"%s\") refused it but "
                 "wrote no reason into err: the user sees only the file and "
                 "line", name, value);
        return -1;
    }
    if (known && (mmd_model_get_param(c->m, inst, name, after,
                                      sizeof after) != 0 ||
                  strcmp(before, after) != 0)) {
        snprintf(why, whylen, "set_param(\"%s\", \"%s\") refused the value "
                 "but changed the parameter from \"%s\" to \"%s\"", name,
                 value, before, after);
        return -1;
    }
    return 0;
}

void mmd_plugin_check_param_refusal(struct check_ctx *c,
                                    struct mmd_check_result *r)
{
    static const char *const malformed[] = {"", "abc", "1x", "nan", "1e999",
                                            "--1"};
    const struct mmd_model *m = c->m;
    char why[1024] = "", err[1024], v[40], buf[64];
    struct raw w;
    size_t tried = 0;

    if (raw_create(c, &w, err, sizeof err) < 0) {
        say(r, MMD_CHECK_FAIL, "create() with the defaults failed: %s",
            err[0] ? err : "no message");
        return;
    }
    refuses(c, w.inst, "no_such.parameter_xyz", "1", why, sizeof why);
    tried++;
    if (!why[0] && mmd_model_get_param(m, w.inst, "no_such.parameter_xyz",
                                       buf, sizeof buf) >= 0)
        snprintf(why, sizeof why, "get_param(\"no_such.parameter_xyz\") "
                 "returned >= 0: an unknown name must return < 0");
    for (uint32_t i = 0; i < m->n_params && !why[0]; i++) {
        const struct mmd_param *p = &m->params[i];
        if (p->kind == MMD_PARAM_REAL) {
            for (size_t k = 0; k < sizeof malformed / sizeof *malformed &&
                               !why[0]; k++, tried++)
                refuses(c, w.inst, p->name, malformed[k], why, sizeof why);
            /* the nearest doubles outside the range */
            if (!why[0] && isfinite(p->min)) {
                snprintf(v, sizeof v, "%.17g", nextafter(p->min, -INFINITY));
                refuses(c, w.inst, p->name, v, why, sizeof why);
                tried++;
            }
            if (!why[0] && isfinite(p->max)) {
                snprintf(v, sizeof v, "%.17g", nextafter(p->max, INFINITY));
                refuses(c, w.inst, p->name, v, why, sizeof why);
                tried++;
            }
        } else if (p->kind == MMD_PARAM_CHOICE) {
            refuses(c, w.inst, p->name, "no_such_choice_xyz", why,
                    sizeof why);
            if (!why[0])
                refuses(c, w.inst, p->name, "", why, sizeof why);
            tried += 2;
        }
    }
    mmd_model_destroy(m, w.inst);
    if (why[0])
        say(r, MMD_CHECK_FAIL, "%s", why);
    else
        say(r, MMD_CHECK_PASS, "%zu bad values refused with a message, the "
            "old value kept", tried);
}
