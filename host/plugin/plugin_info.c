/*
 * plugin_info.c -- `mmd plugin info`: a loaded descriptor as text (see
 * plugin_info.h).
 */
#include "plugin/plugin_info.h"

#include <string.h>

#include "model/descriptor.h"
#include "model/fmu/fmu.h"
#include "model/plugin_find.h"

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
