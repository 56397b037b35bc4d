/*
 * plugin_check.c -- `mmd plugin check` (see plugin_check.h): the table of
 * checks, run in order on one shared context in a check process of its
 * own (a check whose inputs a failed check should have made is skipped),
 * and the report.  The checks themselves are check_*.c's (check.h).
 */
#include "plugin/plugin_check.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "model/isolate.h"
#include "model/watch.h"
#include "base/json.h"
#include "plugin/check.h"

/* A check process that has not finished after this long is stopped, s
 * (a model that never returns). */
#define CHECK_TIMEOUT_S 120
/* The status of a check while it runs: if the check process dies, that
 * is the check it died in. */
#define RUNNING (-1)

/* ------------------------------------------------------------------ */
/* The table of checks */

enum need { NEED_NONE, NEED_LAYOUT, NEED_INSTANCE, NEED_SAMPLE };
/* Which models a check applies to: all, those mmd integrates (their
 * outputs and derivatives at states of its choosing), those that step
 * themselves (ABI 1.3 step(): a Co-Simulation FMU). */
enum kind { ALL, INTEGRATED, STEPPING };

static const struct {
    const char *name, *what;
    enum need need;
    void (*run)(struct check_ctx *c, struct mmd_check_result *r);
    enum kind kind;
} checks[] = {
    {"descriptor", "layout the loader checks", NEED_NONE,
     mmd_plugin_check_descriptor},
    {"output_names", "extra outputs vs host columns", NEED_LAYOUT,
     mmd_plugin_check_output_names},
    {"param_names", "parameters vs host sections", NEED_LAYOUT,
     mmd_plugin_check_param_names},
    {"param_roundtrip", "set_param/get_param round trip", NEED_LAYOUT,
     mmd_plugin_check_param_roundtrip},
    {"param_refusal", "bad values refused", NEED_LAYOUT,
     mmd_plugin_check_param_refusal},
    {"instance", "create, settings, setup, constants", NEED_LAYOUT,
     mmd_plugin_check_instance},
    {"buffers", "arrays written exactly", NEED_INSTANCE,
     mmd_plugin_check_buffers, INTEGRATED},
    {"finite", "finite over the default grid", NEED_INSTANCE,
     mmd_plugin_check_finite, INTEGRATED},
    {"velocities", "velocities() equals outputs()", NEED_SAMPLE,
     mmd_plugin_check_velocities, INTEGRATED},
    {"state_outputs", "VX, VY, R independent of u", NEED_SAMPLE,
     mmd_plugin_check_state_outputs, INTEGRATED},
    {"accel_mz_ext", "AX, AY independent of the tether", NEED_SAMPLE,
     mmd_plugin_check_accel_mz_ext, INTEGRATED},
    {"pure", "same call, same result", NEED_SAMPLE, mmd_plugin_check_pure, INTEGRATED},
    {"thread_safe", "two threads, serial results", NEED_SAMPLE,
     mmd_plugin_check_thread_safe, INTEGRATED},
    {"initial_state", "initial_state() near steady", NEED_INSTANCE,
     mmd_plugin_check_initial_state, INTEGRATED},
    {"nominals", "nominals vs magnitudes", NEED_SAMPLE,
     mmd_plugin_check_nominals, INTEGRATED},
    {"cost", "CPU time per call", NEED_SAMPLE, mmd_plugin_check_cost,
     INTEGRATED},
    {"step", "steps finite, kept state repeats", NEED_INSTANCE,
     mmd_plugin_check_step, STEPPING},
};
#define N_CHECKS (sizeof checks / sizeof checks[0])

static struct mmd_check_result *add(struct mmd_check_report *rep,
                                    const char *name, const char *what)
{
    struct mmd_check_result *r = &rep->r[rep->n++];

    memset(r, 0, sizeof *r);
    r->name = name;
    r->what = what;
    return r;
}

static void identity(struct mmd_check_report *rep, const char *path)
{
    memset(rep, 0, sizeof *rep);
    rep->ns_derivatives = rep->ns_outputs = rep->ns_velocities = NAN;
    snprintf(rep->path, sizeof rep->path, "%s", path);
}

void mmd_check_load_failed(struct mmd_check_report *rep, const char *spec,
                           const char *message)
{
    identity(rep, spec);
    say(add(rep, "load", "the file serves an ABI 1.x model"), MMD_CHECK_FAIL,
        "%s", message);
}

/* Every check after "load", into rep (which may be shared memory). */
static void run_checks(const struct mmd_plugin *pl,
                       struct mmd_settings *settings,
                       struct mmd_check_report *rep)
{
    struct check_ctx c;

    memset(&c, 0, sizeof c);
    c.pl = pl;
    c.m = pl->model;
    c.settings = settings;
    c.rep = rep;
    for (size_t k = 0; k < N_CHECKS; k++) {
        struct mmd_check_result *r = add(rep, checks[k].name, checks[k].what);
        const char *missing = NULL;
        r->status = RUNNING;
        if (c.layout_ok && checks[k].kind != ALL &&
            (checks[k].kind == STEPPING) != mmd_model_steps(c.m)) {
            say(r, MMD_CHECK_SKIP, "%s",
                checks[k].kind == STEPPING
                    ? "not run: the model is integrated by mmd (it has no "
                      "step())"
                    : "not run: the model steps itself (a Co-Simulation "
                      "FMU), so it has no outputs or derivatives at a "
                      "state of mmd's choosing");
            continue;
        }
        switch (checks[k].need) {
        case NEED_SAMPLE:
            if (!c.sample_ok)
                missing = "finite";
            /* fall through */
        case NEED_INSTANCE:
            if (!c.inst_ok)
                missing = "instance";
            /* fall through */
        case NEED_LAYOUT:
            if (!c.layout_ok)
                missing = "descriptor";
            break;
        case NEED_NONE:
            break;
        }
        if (!missing && checks[k].need >= NEED_INSTANCE && !c.mem &&
            checks[k].kind != STEPPING && mmd_plugin_check_sample(&c) < 0) {
            say(r, MMD_CHECK_FAIL, "could not set up the probes (out of "
                "memory or no steady solver)");
            continue;
        }
        if (missing)
            say(r, MMD_CHECK_SKIP, "not run: needs '%s' to pass", missing);
        else
            checks[k].run(&c, r);
    }
    if (c.layout_ok) {
        snprintf(rep->model, sizeof rep->model, "%s", c.m->name);
        snprintf(rep->id, sizeof rep->id, "%s", c.m->id);
        snprintf(rep->version, sizeof rep->version, "%s", c.m->version);
    }
    if (c.inst_ok)
        mmd_instance_destroy(&c.mi);
    free(c.mem);
}

/* The check process ended before the report was complete: the check that
 * was running fails with how it ended, the rest are skipped. */
static void died(struct mmd_check_report *rep, int status, int hung)
{
    char how[128];
    size_t k = rep->n;

    if (hung)
        snprintf(how, sizeof how, "did not finish within %d s",
                 CHECK_TIMEOUT_S);
    else if (WIFSIGNALED(status))
        snprintf(how, sizeof how, "crashed (signal %d, %s)", WTERMSIG(status),
                 strsignal(WTERMSIG(status)));
    else
        snprintf(how, sizeof how, "ended the process (exit status %d)",
                 WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    if (k > 0 && rep->r[k - 1].status == RUNNING)
        say(&rep->r[k - 1], MMD_CHECK_FAIL, "the model %s during this check: "
            "a crash in derivatives() or outputs() is most often a write "
            "past an array (size every array from the descriptor's counts) "
            "or a call to exit()/abort()", how);
    for (size_t j = 0; j < N_CHECKS; j++) {
        int seen = 0;
        for (size_t i = 0; i < rep->n && !seen; i++)
            seen = strcmp(rep->r[i].name, checks[j].name) == 0;
        if (!seen && rep->n < MMD_CHECK_MAX)
            say(add(rep, checks[j].name, checks[j].what), MMD_CHECK_SKIP,
                "not run: the model %s in an earlier check", how);
    }
}

int mmd_plugin_check(const struct mmd_plugin *pl,
                     struct mmd_settings *settings,
                     struct mmd_check_report *rep)
{
    struct mmd_check_report *shared;
    struct mmd_watch w;
    int fails = 0;
    pid_t pid = -1;

    identity(rep, pl->path);
    say(add(rep, "load", "the file serves an ABI 1.x model"), MMD_CHECK_PASS,
        "model %u of %s: ABI %u.%u, descriptor %u bytes", (unsigned)pl->index,
        pl->path, (unsigned)pl->model->abi_major,
        (unsigned)pl->model->abi_minor, (unsigned)pl->model->struct_size);
    /* The checks run in a watched worker (model/watch.h), so a model that
     * crashes or hangs is reported, not fatal; where none can be started,
     * in this process.  The checks call the model directly, so the whole
     * check counts as one model call: hung after CHECK_TIMEOUT_S s
     * without a recorded call (mmd_instance_*). */
    shared = mmd_shared_alloc(sizeof *shared);
    if (shared) {
        memcpy(shared, rep, sizeof *rep);
        pid = mmd_watch_fork(&w, NULL, MMD_WATCH_ONE_CALL, NULL, NULL, NULL,
                             0);
    }
    if (pid < 0) {
        mmd_shared_free(shared, sizeof *shared);
        run_checks(pl, settings, rep);
    } else {
        if (pid == 0) {
            run_checks(pl, settings, shared);
            mmd_watch_return(w.rec);
        }
        mmd_watch_wait(&w, CHECK_TIMEOUT_S);
        memcpy(rep, shared, sizeof *rep);
        mmd_shared_free(shared, sizeof *shared);
        if (w.end != MMD_WATCH_RETURNED ||
            (rep->n > 0 && rep->r[rep->n - 1].status == RUNNING))
            died(rep, w.wstatus, w.end == MMD_WATCH_HUNG);
    }
    for (size_t k = 0; k < rep->n; k++)
        fails += rep->r[k].status == MMD_CHECK_FAIL;
    return fails;
}

int mmd_check_status_of(const struct mmd_check_report *rep, const char *name)
{
    for (size_t k = 0; k < rep->n; k++)
        if (strcmp(rep->r[k].name, name) == 0)
            return rep->r[k].status;
    return -1;
}

/* ------------------------------------------------------------------ */
/* Output */

static const char *const status_word[] = {"PASS", "WARN", "FAIL", "SKIP"};

/* Wrap text to `width` columns after an indent of `indent`. */
static void wrapped(FILE *out, const char *text, int indent, int first_col,
                    int width)
{
    int col = first_col;

    while (*text) {
        size_t w;
        text += strspn(text, " ");
        w = strcspn(text, " ");
        if (w == 0)
            break;
        if (col > indent && col + 1 + (int)w > width) {
            fprintf(out, "\n%*s", indent, "");
            col = indent;
        } else if (col > indent) {
            fputc(' ', out);
            col++;
        }
        col += fprintf(out, "%.*s", (int)w, text);
        text += w;
    }
    fputc('\n', out);
}

void mmd_check_print(const struct mmd_check_report *rep, FILE *out)
{
    size_t count[4] = {0};

    if (rep->model[0])
        fprintf(out, "mmd plugin check: %s (%s, version %s)\n  %s\n\n",
                rep->model, rep->id, rep->version, rep->path);
    else
        fprintf(out, "mmd plugin check: %s\n\n", rep->path);
    for (size_t k = 0; k < rep->n; k++) {
        const struct mmd_check_result *r = &rep->r[k];
        int col = fprintf(out, "%s  %-16s ", status_word[r->status], r->name);
        count[r->status]++;
        wrapped(out, r->message, col, col, 100);
    }
    fprintf(out, "\n%zu checks: %zu passed, %zu warnings, %zu failed, %zu "
            "skipped%s\n", rep->n, count[MMD_CHECK_PASS],
            count[MMD_CHECK_WARN], count[MMD_CHECK_FAIL],
            count[MMD_CHECK_SKIP],
            count[MMD_CHECK_FAIL] ? "" : ": the model conforms");
}

cJSON *mmd_check_json(const struct mmd_check_report *rep)
{
    static const char *const lower[] = {"pass", "warn", "fail", "skip"};
    cJSON *root = cJSON_CreateObject(), *o, *arr;
    int fails = 0;

    if (!root)
        return NULL;
    o = cJSON_AddObjectToObject(root, "model");
    cJSON_AddStringToObject(o, "name", rep->model);
    cJSON_AddStringToObject(o, "id", rep->id);
    cJSON_AddStringToObject(o, "version", rep->version);
    cJSON_AddStringToObject(o, "path", rep->path);
    arr = cJSON_AddArrayToObject(root, "checks");
    for (size_t k = 0; k < rep->n; k++) {
        cJSON *e = cJSON_CreateObject();
        cJSON_AddStringToObject(e, "name", rep->r[k].name);
        cJSON_AddStringToObject(e, "what", rep->r[k].what);
        cJSON_AddStringToObject(e, "status", lower[rep->r[k].status]);
        cJSON_AddStringToObject(e, "message", rep->r[k].message);
        cJSON_AddItemToArray(arr, e);
        fails += rep->r[k].status == MMD_CHECK_FAIL;
    }
    o = cJSON_AddObjectToObject(root, "cost_ns_per_call");
    mmd_json_num(o, "derivatives", rep->ns_derivatives);
    mmd_json_num(o, "outputs", rep->ns_outputs);
    mmd_json_num(o, "velocities", rep->ns_velocities);
    cJSON_AddBoolToObject(root, "conforms", fails == 0);
    return root;
}

