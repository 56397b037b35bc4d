/*
 * cmd_plugin.c -- `mmd plugin`: inspect vehicle-model plugins.
 *
 *   mmd plugin info PATH|NAME[:K]   the descriptor of one model
 *   mmd plugin list                 every model on the search path (.so
 *                                   and .fmu files)
 *   mmd plugin check MODEL [--vehicle F] [--set K=V]... [--json]
 *                                   the conformance report (plugin_check.h)
 *   mmd plugin new NAME [-o DIR]    a ready plugin folder (plugin_new.c)
 *
 * Load failures exit with MMD_EXIT_PLUGIN and the loader's message, so a
 * vendor can check a new .so with `mmd plugin info ./my.so` before use.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "model/isolate.h"
#include "model/loader.h"
#include "base/log.h"
#include "plugin/plugin_check.h"
#include "model/plugin_find.h"
#include "plugin/plugin_info.h"
#include "plugin/plugin_new.h"
#include "core/settings.h"
#include "core/args.h"
#include "core/status.h"
#include "base/mem.h"

#define FILE_MAX 4096 /* a plugin file name, as in struct mmd_plugin */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: mmd plugin info PATH|NAME[:K]  describe model K (default "
            "0) of a plugin\n"
            "       mmd plugin list                list the models on the "
            "search path\n"
            "       mmd plugin check PATH|NAME [--vehicle FILE] [--set "
            "KEY=VALUE]... [--json]\n"
            "                                      test a model against "
            "plugin-api.h, check by check\n"
            "       mmd plugin new NAME [-o DIR]   write a ready plugin "
            "folder (source, Makefile)\n"
            "\n"
            "A value containing '/' or ending in \".so\" is a file; otherwise "
            "NAME.so is\n"
            "looked up in each directory of MMD_PLUGIN_PATH "
            "(colon-separated), then in\n"
            "plugins/ beside the mmd executable, then in ../plugins/ from "
            "there.\n"
            "A file ending in \".fmu\" is an FMI 2.0/3.0 Model Exchange FMU; "
            "one ending in \".ini\"\n"
            "is a mapping file that names its FMU (docs/fmu.md).\n"
            "\n"
            "exit codes: 0 ok (check: every required check passed), 1 usage, "
            "2 bad vehicle\n"
            "file or --set value, 3 plugin failed to load, 4 check: a "
            "required check failed,\n"
            "5 output not written\n");
}

/* stdout must have reached its destination for the command to succeed. */
static int finish_output(void)
{
    if (fflush(stdout) != 0 || ferror(stdout)) {
        mmd_log(MMD_LOG_ERROR, "could not write to standard output");
        return MMD_EXIT_IO;
    }
    return MMD_EXIT_OK;
}

/* What a listing or description printed, handed back from the worker
 * process it ran in (a plugin's constructor or mmd_model_get() may crash:
 * that costs its own row, not the listing).  1 MiB holds the longest
 * description by far (bicycle3dof: ~20 kB); the mapping is paged in only
 * as far as it is written. */
#define PRINTED_MAX (1u << 20)
struct printed {
    size_t len;
    int models;
    char text[PRINTED_MAX];
};

/* s without a returning call before a plugin being loaded counts as hung:
 * loading one takes milliseconds. */
#define LOAD_TIMEOUT 10.0

struct job {
    const char *spec;
    struct printed *out;
    int (*run)(const char *spec, FILE *f, int *models);
};

static int job_run(void *ctx)
{
    struct job *j = ctx;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    int rc;

    if (!f)
        return MMD_EXIT_IO;
    rc = j->run(j->spec, f, &j->out->models);
    if (fclose(f) != 0)
        return MMD_EXIT_IO;
    j->out->len = len < PRINTED_MAX ? len : PRINTED_MAX;
    memcpy(j->out->text, buf, j->out->len);
    free(buf);
    return rc;
}

/* run(spec) in a worker; its text onto stdout if it finished.  Returns
 * its code, or -1 with why the worker died in `how` and `where`. */
static int isolated(const char *spec,
                    int (*run)(const char *spec, FILE *f, int *models),
                    int *models, char *how, size_t howlen, char *where,
                    size_t wherelen)
{
    struct printed *out = mmd_shared_alloc(sizeof *out);
    struct mmd_call_rec rec = {0};
    struct job j = {spec, out, run};
    int rc = -1, fn_rc;

    if (!out) {
        snprintf(how, howlen, "out of memory");
        snprintf(where, wherelen, "before loading");
        return -1;
    }
    if (mmd_isolated_run(MMD_ISOLATE_PROCESS, LOAD_TIMEOUT, &rec, job_run,
                         &j, &fn_rc, how, howlen) == 0) {
        fwrite(out->text, 1, out->len, stdout);
        *models += out->models;
        rc = fn_rc;
    } else {
        mmd_call_where(&rec, where, wherelen);
    }
    mmd_shared_free(out, sizeof *out);
    return rc;
}

static int open_model(struct mmd_plugin *pl, const char *spec, char *err,
                      size_t errlen)
{
    int rc;

    mmd_call_enter(MMD_CALL_LOAD);
    rc = mmd_plugin_open(pl, spec, err, errlen);
    mmd_call_done();
    return rc;
}

static int describe(const char *spec, FILE *f, int *models)
{
    struct mmd_plugin pl;
    char err[2048];

    if (open_model(&pl, spec, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_PLUGIN;
    }
    mmd_plugin_print_info(&pl, f);
    mmd_plugin_close(&pl);
    (*models)++;
    return MMD_EXIT_OK;
}

static int info(const char *spec)
{
    char how[64], where[64];
    int models = 0, rc;

    rc = isolated(spec, describe, &models, how, sizeof how, where,
                  sizeof where);
    if (rc < 0) {
        mmd_log(MMD_LOG_ERROR, "%s: %s %s", spec, how, where);
        return MMD_EXIT_PLUGIN;
    }
    if (rc != MMD_EXIT_OK)
        return rc;
    return finish_output();
}

struct listing {
    int models;          /* rows printed                     */
    char searched[4096]; /* "dir, dir, ..." for an empty list */
    size_t len;
};

static void print_row(const struct mmd_plugin *pl, FILE *f)
{
    char file[FILE_MAX + 12];

    if (pl->index > 0)
        snprintf(file, sizeof file, "%s:%u", pl->path, (unsigned)pl->index);
    else
        snprintf(file, sizeof file, "%s", pl->path);
    fprintf(f, "%-16s  %-28s  %-8s  %s\n", pl->model->name, pl->model->id,
            pl->model->version, file);
}

/* One row per model of the file (a .so, or an .fmu: its one model, named
 * as `plugin info` names it).  A model that does not load is reported
 * on stderr and skipped; if model 0 fails, the file's count is unknown and
 * the whole file is reported as one error. */
static int list_models(const char *file, FILE *f, int *models)
{
    struct mmd_plugin pl;
    char err[2048], spec[FILE_MAX + 12]; /* file ":" K */
    uint32_t n;

    if (open_model(&pl, file, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_WARNING, "%s", err);
        return 0;
    }
    n = pl.fmu ? 1 : mmd_plugin_model_count(pl.handle); /* an FMU: one */
    print_row(&pl, f);
    (*models)++;
    mmd_plugin_close(&pl);
    for (uint32_t k = 1; k < n; k++) {
        snprintf(spec, sizeof spec, "%s:%u", file, (unsigned)k);
        if (open_model(&pl, spec, err, sizeof err) < 0) {
            mmd_log(MMD_LOG_WARNING, "%s", err);
            continue;
        }
        print_row(&pl, f);
        (*models)++;
        mmd_plugin_close(&pl);
    }
    return 0;
}

/* A file whose loading crashes is reported and skipped. */
static void list_file(const char *file, struct listing *ls)
{
    char how[64], where[64];

    if (isolated(file, list_models, &ls->models, how, sizeof how, where,
                 sizeof where) < 0)
        mmd_log(MMD_LOG_WARNING, "%s: %s %s while being listed; skipped",
                file, how, where);
}

/* The search path's directories, for the message of an empty list. */
static int note_dir(const char *dir, void *ctx)
{
    struct listing *ls = ctx;
    int w = snprintf(ls->searched + ls->len, sizeof ls->searched - ls->len,
                     "%s%s", ls->len ? ", " : "", dir);

    if (w > 0 && (size_t)w < sizeof ls->searched - ls->len)
        ls->len += (size_t)w;
    return 0;
}

static int list_one(const char *file, void *ctx)
{
    list_file(file, ctx);
    return 0;
}

static int list(void)
{
    struct listing ls = {0};

    printf("%-16s  %-28s  %-8s  %s\n", "NAME", "ID", "VERSION", "FILE");
    mmd_plugin_dirs_each(note_dir, &ls);
    mmd_plugin_model_files_each(list_one, &ls);
    if (ls.models == 0)
        mmd_log(MMD_LOG_WARNING, "no plugins found (searched: %s)",
                ls.len ? ls.searched : "no directories");
    return finish_output();
}

/* mmd plugin check MODEL [--vehicle F] [--set K=V]... [--json] */
static int check(int argc, char **argv)
{
    struct mmd_settings settings = {0};
    struct mmd_check_report *rep = mmd_xcalloc(1, sizeof *rep);
    struct mmd_plugin pl;
    const char *spec = NULL, *vehicle = NULL;
    char err[2048];
    int json = 0, fails, code = MMD_EXIT_OK;

    if (!rep) {
        mmd_nomem_log("out of memory");
        return MMD_EXIT_NOMEM;
    }
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (strcmp(argv[i], "--vehicle") == 0 && i + 1 < argc) {
            vehicle = argv[++i];
        } else if (strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
            if (mmd_settings_put_arg(&settings, argv[++i], err,
                                     sizeof err) < 0) {
                mmd_log(MMD_LOG_ERROR, "%s", err);
                code = MMD_EXIT_USAGE;
                goto out;
            }
        } else if (argv[i][0] == '-') {
            static const char *const known[] = {"--json", "--vehicle",
                                                "--set", "--help", "-h"};
            mmd_args_unknown("plugin", argv[i], known,
                             sizeof known / sizeof known[0]);
            code = MMD_EXIT_USAGE;
            goto out;
        } else if (!spec) {
            spec = argv[i];
        } else {
            mmd_log(MMD_LOG_ERROR, "'%s': plugin check checks one model "
                    "(already given '%s')", argv[i], spec);
            code = MMD_EXIT_USAGE;
            goto out;
        }
    }
    if (!spec) {
        mmd_log(MMD_LOG_ERROR, "plugin check: give a PATH or NAME (mmd "
                "plugin list names them)");
        code = MMD_EXIT_USAGE;
        goto out;
    }
    if (vehicle) {
        struct mmd_settings file = {0};
        if (mmd_settings_read_kind(&file, vehicle, "vehicle", err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            mmd_settings_free(&file);
            code = MMD_EXIT_CONFIG;
            goto out;
        }
        mmd_settings_mark_vehicle(&file);
        /* the file first, so --set overrides it */
        for (size_t k = 0; k < settings.n; k++)
            mmd_settings_put(&file, settings.v[k].key, settings.v[k].value,
                             "", 0);
        mmd_settings_free(&settings);
        settings = file;
    }
    if (mmd_plugin_load(&pl, spec, err, sizeof err) < 0) {
        mmd_check_load_failed(rep, spec, err);
        code = MMD_EXIT_PLUGIN;
    } else {
        fails = mmd_plugin_check(&pl, &settings, rep);
        mmd_plugin_close(&pl);
        code = rep->config_error ? MMD_EXIT_CONFIG
               : fails            ? MMD_EXIT_MODEL
                                  : MMD_EXIT_OK;
    }
    if (json) {
        cJSON *root = mmd_check_json(rep);
        char *text = root ? cJSON_Print(root) : NULL;
        if (!text) {
            mmd_log(MMD_LOG_ERROR, "cJSON_Print failed");
            cJSON_Delete(root);
            code = MMD_EXIT_IO;
            goto out;
        }
        printf("%s\n", text);
        free(text);
        cJSON_Delete(root);
    } else {
        mmd_check_print(rep, stdout);
    }
    if (finish_output() != MMD_EXIT_OK)
        code = MMD_EXIT_IO;
out:
    mmd_settings_free(&settings);
    free(rep);
    return code;
}

/* mmd plugin new NAME [-o DIR] */
static int new_plugin(int argc, char **argv)
{
    const char *name = NULL, *dir = NULL;
    char err[2048];

    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) {
            dir = argv[++i];
        } else if (argv[i][0] == '-') {
            static const char *const known[] = {"-o", "--help", "-h"};
            mmd_args_unknown("plugin", argv[i], known,
                             sizeof known / sizeof known[0]);
            return MMD_EXIT_USAGE;
        } else if (!name) {
            name = argv[i];
        } else {
            mmd_log(MMD_LOG_ERROR, "'%s': plugin new makes one plugin "
                    "(already given '%s')", argv[i], name);
            return MMD_EXIT_USAGE;
        }
    }
    if (!name) {
        mmd_log(MMD_LOG_ERROR, "plugin new: give the plugin's NAME (mmd "
                "plugin new NAME [-o DIR])");
        return MMD_EXIT_USAGE;
    }
    if (mmd_plugin_new(name, dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "plugin new: %s", err);
        return strstr(err, "must match") ? MMD_EXIT_USAGE : MMD_EXIT_IO;
    }
    {
        const char *d = dir ? dir : name;
        printf("wrote %s/%s.c and %s/Makefile.\n"
               "It builds against the installed plugin kit (mmd's `make "
               "install`: plugin-api.h and mmd-plugin.pc; the Makefile runs "
               "cc $(pkg-config --cflags mmd-plugin); for another PREFIX than "
               "/usr/local set PKG_CONFIG_PATH=PREFIX/lib/pkgconfig):\n"
               "  make -C %s && mmd plugin check %s/%s.so\n"
               "  make -C %s install    # into pkg-config's plugindir, then "
               "--model %s\n"
               "  mmd diagram --model %s --vehicle vehicles/bigcar.ini    # "
               "the shipped vehicle files drive it\n",
               d, name, d, d, d, name, d, name, name);
    }
    return finish_output();
}

int cmd_plugin(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return finish_output();
        }
    if (argc >= 2 && strcmp(argv[1], "check") == 0)
        return check(argc, argv);
    if (argc >= 2 && strcmp(argv[1], "new") == 0)
        return new_plugin(argc, argv);
    if (argc == 3 && strcmp(argv[1], "info") == 0)
        return info(argv[2]);
    if (argc == 2 && strcmp(argv[1], "list") == 0)
        return list();

    if (argc < 2)
        mmd_log(MMD_LOG_ERROR, "plugin: missing subcommand");
    else if (strcmp(argv[1], "info") == 0)
        mmd_log(MMD_LOG_ERROR, "plugin info: give exactly one PATH or NAME");
    else if (strcmp(argv[1], "list") == 0)
        mmd_log(MMD_LOG_ERROR, "plugin list: takes no arguments");
    else {
        static const char *const subs[] = {"info", "list", "check", "new"};
        const char *near = mmd_nearest(argv[1], subs, 4);
        if (near)
            mmd_log(MMD_LOG_ERROR, "plugin: unknown subcommand '%s'; did you "
                    "mean '%s'? (mmd plugin --help)", argv[1], near);
        else
            mmd_log(MMD_LOG_ERROR, "plugin: unknown subcommand '%s' (mmd "
                    "plugin --help)", argv[1]);
        return MMD_EXIT_USAGE;
    }
    usage(stderr);
    return MMD_EXIT_USAGE;
}
