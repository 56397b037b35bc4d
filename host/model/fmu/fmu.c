/*
 * fmu.c -- the FMI 2.0 and 3.0 Model Exchange bridge (see fmu.h): opening
 * and closing an FMU.
 *
 * Opening unpacks the FMU, reads its modelDescription.xml, builds once
 * everything an instance needs (fmu_bind.c), loads the binary through its
 * FMI version's table (fmi_ops.h) and fills the descriptor with the
 * instance functions of fmu_inst.c.
 */
#include "model/fmu/fmu.h"
#include "model/fmu/fmu_bridge.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "model/fmu/fmu_map.h"
#include "model/fmu/fmu_md.h"
#include "model/fmu/fmu_unpack.h"
#include "base/log.h"
#include "base/mem.h"

/* The interface an FMU with both runs as (mmd_fmu_set_interface). */
static int fmu_interface = MMD_FMU_IFACE_AUTO;

void mmd_fmu_set_interface(int iface)
{
    fmu_interface = iface;
}

/* The interface element this FMU is run through, or -1 with the reason. */
static int choose_interface(struct mmd_fmu *f, char *err, size_t errlen)
{
    const struct mmd_fmu_md *md = &f->md;

    if (fmu_interface == MMD_FMU_IFACE_ME && !md->has_me) {
        mmd_errf(err, errlen, "--fmu-interface me: the FMU is Co-Simulation "
                              "only (no <ModelExchange> element); leave the "
                              "option out to run it as Co-Simulation");
        return -1;
    }
    if (fmu_interface == MMD_FMU_IFACE_CS && !md->has_cs) {
        mmd_errf(err, errlen, "--fmu-interface cs: the FMU is Model Exchange "
                              "only (no <CoSimulation> element); leave the "
                              "option out to run it as Model Exchange");
        return -1;
    }
    mmd_fmu_md_use(&f->md,
                   fmu_interface == MMD_FMU_IFACE_CS || !md->has_me);
    return 0;
}

static int ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), t = strlen(tail);

    return n > t && strcmp(s + n - t, tail) == 0;
}

int mmd_fmu_is_fmu_name(const char *name)
{
    return name && (ends_with(name, ".fmu") || ends_with(name, ".ini"));
}

/* ------------------------------------------------------------------ */
/* Loading the binary. */

static int load_api(struct mmd_fmu *f, char *err, size_t errlen)
{
    const char *platform = f->ops->platform;
    char so[PATH_MAX + 64], label[300];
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
    snprintf(label, sizeof label, "binaries/%s/%s.so", platform,
             f->md.model_identifier);
    return f->ops->bind(&f->bin, f->dl, label, f->md.cosim,
                        f->md.cs_can_state, err, errlen);
}

/* Whether a Co-Simulation restart from mmd's state vector sets the FMU's
 * whole state, as far as its modelDescription.xml tells: it lists its
 * continuous states, and each one mmd sees has a start value.  The states
 * a mapping ignores (global X, Y, heading) restart at their initial values,
 * where the mapping holds them; nothing of the turn depends on them. */
static int sets_whole_state(const struct mmd_fmu *f)
{
    if (f->nxf == 0 || f->nx == 0)
        return 0;
    for (size_t i = 0; i < f->nx; i++)
        if (!f->md.v[f->md.state[f->shown[i]]].start_text)
            return 0;
    return 1;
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
    if (choose_interface(f, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: %s", f->fmu_path, why);
        return -1;
    }
    f->ops = f->md.fmi_major == 3 ? &mmd_fmi3_ops : &mmd_fmi2_ops;
    f->events_ignore = map && map->events_ignore;
    f->ops->resource_location(f->dir, f->uri, sizeof f->uri);
    snprintf(f->name, sizeof f->name, "%s",
             map && map->name[0] ? map->name : f->md.model_identifier);
    snprintf(f->id, sizeof f->id, "fmu.%s", f->md.model_identifier);
    if (mmd_fmu_bind(f, map, why, sizeof why) < 0 ||
        load_api(f, why, sizeof why) < 0) {
        mmd_errf(err, errlen, "%s: %s", map ? map->path : f->fmu_path, why);
        return -1;
    }
    if (f->md.needs_execution_tool)
        mmd_log(MMD_LOG_WARNING, "%s: needsExecutionTool: the FMU needs its "
                                 "modelling tool installed to run",
                f->fmu_path);
    f->description = mmd_fmu_keepf(
        f, "%s%sFMI %d.0 %s FMU %s (model %s%s%s)",
        f->md.description ? f->md.description : "",
        f->md.description ? " -- " : "", f->md.fmi_major,
        f->md.cosim ? "Co-Simulation" : "Model Exchange", f->fmu_path,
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
    };
    mmd_fmu_inst_functions(&f->model, f->md.cosim);
    if (f->md.cosim) {
        f->model.step_size = f->md.step_size;
        f->model.step_flags =
            (f->md.cs_variable_step ? 0u : MMD_STEP_FIXED) |
            (f->md.cs_can_state ? MMD_STEP_CAN_KEEP : 0u) |
            (sets_whole_state(f) ? MMD_STEP_SETS_STATE : 0u);
    }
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
    struct mmd_fmu_map map = {0}, *mp = NULL;
    struct mmd_fmu *f = mmd_xcalloc(1, sizeof *f);

    *out = NULL;
    if (!f) {
        mmd_nomem_printf(err, errlen, "out of memory");
        return -1;
    }
    pthread_mutex_init(&f->lock, NULL);
    if (ends_with(path, ".ini")) {
        if (real_file(path, f->map_path, err, errlen) < 0 ||
            mmd_fmu_map_read(&map, f->map_path, err, errlen) < 0) {
            /* zeroed, or as far as mmd_fmu_map_read got: freed alike
             * (realpath may have written map_path before failing) */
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
    if (f->bin)
        f->ops->unbind(f->bin);
    if (f->dl)
        dlclose(f->dl);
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
    fprintf(out, "FMU          FMI %d.0 %s, %s %s%s\n",
            f->md.fmi_major,
            f->md.cosim ? "Co-Simulation" : "Model Exchange",
            f->ops->token_name,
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
            f->md.n_event_indicators
                ? (f->md.cosim ? " (the FMU's own)" : " (ignored)") : "");
    if (f->md.cosim)
        fprintf(out, "stepping     communication step %g s%s; %s; %s\n",
                f->md.step_size > 0 ? f->md.step_size : 1e-3,
                f->md.step_size > 0 ? " (DefaultExperiment)"
                                    : " (mmd's default)",
                f->md.cs_variable_step ? "variable steps"
                                       : "one step size throughout",
                f->model.step_flags & MMD_STEP_SETS_STATE
                    ? "each point restarts the FMU from the state "
                      "extrapolated from its neighbours"
                : f->md.cs_can_state ? "each point starts from its "
                                       "neighbour's kept FMU state"
                                     : "each point restarts the FMU from "
                                       "the states it can set");
}

const char *mmd_fmu_source(const struct mmd_fmu *f)
{
    return f->map_path[0] ? f->map_path : f->fmu_path;
}

