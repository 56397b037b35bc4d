/*
 * cmd_diagram.c -- `mmd diagram`: settings in, MMD files out.
 *
 * Settings are layered (settings.h): the model's defaults (the Big Car for the shipped models),
 * then the vehicle file, then the scenario's own model keys, then --set and
 * the dedicated options.  The scenario's host sections ([scenario], [grid],
 * [controller]) configure the run itself.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "picture/compare.h"
#include "base/outdir.h"
#include "core/diagram.h"
#include "model/fmu/fmu.h"
#include "model/isolate.h"
#include "base/log.h"
#include "run/run.h"
#include "core/limits.h"
#include "report/report.h"
#include "core/status.h"
#include "solve/sweep.h"

static void usage(FILE *out)
{
    fprintf(out,
"usage: mmd diagram [SCENARIO.ini] [options]\n"
"\n"
"Compute a Milliken Moment Diagram by controlled simulation: every\n"
"(steer, sideslip) point of the grid is held by a simulated tether (PID on\n"
"sideslip driving an external yaw moment) and a speed hold until steady.\n"
"With no scenario: the paper's Big Car at %.0f km/h, steering wheel\n"
"-%.0f..%.0f deg by %.0f, sideslip -%.0f..%.0f deg by %.1f (%.0f points).\n"
"\n"
"  --model M          plugin path or name (default %s); a scenario\n"
"                     with [scenario] models = A B runs each into DIR/<model>/\n"
"                     and compares them in DIR (the fidelity comparison)\n"
"  --vehicle FILE     vehicle INI (default: the scenario's, else the model's\n"
"                     own defaults, the Big Car for the shipped models;\n"
"                     none: the model's defaults whatever the scenario says)\n"
"  --set KEY=VALUE    override any model or scenario key (repeatable)\n"
"  --speed KPH        speed, km/h\n"
"  --steer F:T:S      road-wheel steer grid, deg\n"
"  --handwheel F:T:S  steering-wheel grid, deg (divided by the ratio)\n"
"  --beta F:T:S       sideslip grid, deg\n"
"  --method M         dynamic (default), steady or both\n"
"  -j N               threads (default: all cores; output is the same)\n"
"  -o DIR             output folder (default out/<scenario name>)\n"
"  --min-converged F  exit 4 if fewer than this fraction converge (%.1f)\n"
"  --max-points N     refuse grids of more points (default %.0f)\n"
"  --max-angle DEG    refuse |beta| or |road-wheel steer| beyond (%.0f, <= %.0f)\n"
"  --no-plot          tables only (draw later with mmd plot DIR)\n"
"  --no-report        no report.html (write it later with mmd report DIR)\n"
"  --isolate MODE     process (default): every model call in worker\n"
"                     processes, a crash or hang costs its point only;\n"
"                     off: threads of this process (for gdb)\n"
"  --point-timeout S  kill a worker when no model call returned for 50x\n"
"                     the slowest point so far, 0.2 s to S s (default 10);\n"
"                     the point gets status hung\n"
"  --fmu-interface I  me or cs: the interface of an FMU that has both\n"
"                     (default me)\n"
"  --comm-step S      a Co-Simulation FMU's communication step, s (default\n"
"                     its DefaultExperiment stepSize, else 0.001)\n"
"  --resume DIR       finish an interrupted run in DIR (its own arguments)\n"
"  -q                 no progress line or summary\n"
"  -v                 debug messages (the model's, CVODE's and KINSOL's, and\n"
"                     the time per phase)\n"
"\n"
"Writes DIR/mmd.csv, DIR/run.json, DIR/metrics.json, DIR/mmd.svg, DIR/mmd.png\n"
"and DIR/report.html (the run in a browser).\n"
"Exit codes: 0 ok, 1 usage, 2 config, 3 plugin load, 4 model failure or\n"
"too few points converged, 5 output not written or the folder in use by\n"
"another run, 7 out of memory, 130/143 interrupted by SIGINT/SIGTERM (what\n"
"was finished is written; --resume DIR goes on).  DIR holds one complete\n"
"run: written aside, switched in whole.\n",
            MMD_DEFAULT_SPEED_KPH, MMD_DEFAULT_HANDWHEEL_MAX_DEG,
            MMD_DEFAULT_HANDWHEEL_MAX_DEG, MMD_DEFAULT_HANDWHEEL_STEP_DEG,
            MMD_DEFAULT_BETA_MAX_DEG, MMD_DEFAULT_BETA_MAX_DEG,
            MMD_DEFAULT_BETA_STEP_DEG,
            (2 * MMD_DEFAULT_HANDWHEEL_MAX_DEG / MMD_DEFAULT_HANDWHEEL_STEP_DEG +
             1) * floor(2 * MMD_DEFAULT_BETA_MAX_DEG / MMD_DEFAULT_BETA_STEP_DEG +
                        1.5),
            MMD_DEFAULT_MODEL, MMD_DEFAULT_MIN_CONVERGED,
            MMD_DEFAULT_MAX_POINTS, MMD_DEFAULT_MAX_ANGLE_DEG,
            MMD_HARD_MAX_ANGLE_DEG);
}

/* A scenario whose [scenario] models key names several models (the
 * fidelity comparison) runs the same grid on each into DIR/<model>/ (the
 * model's descriptor name, made a safe folder name) and then compares
 * them into DIR.  Returns an exit code, or -1 when the
 * scenario names no such list (a single run follows).  opt stays the
 * caller's: each model's run gets a copy of its --set list. */
static int several_models(const struct mmd_run_options *opt)
{
    struct mmd_settings scen = {0};
    const struct mmd_setting *list, *name;
    char err[4400], words[1024], base[4096], dirs[MMD_COMPARE_MAX][4096];
    char shown[MMD_COMPARE_MAX][4200], *save = NULL;
    const char *models[MMD_COMPARE_MAX], *dir_list[MMD_COMPARE_MAX];
    const char *shown_list[MMD_COMPARE_MAX];
    char folders[MMD_COMPARE_MAX][128], paths[MMD_COMPARE_MAX][2048];
    const char *folder_list[MMD_COMPARE_MAX];
    struct mmd_outdir od;
    int n = 0, worst = MMD_EXIT_OK, busy;

    if (!opt->scenario ||
        mmd_settings_read_kind(&scen, opt->scenario, "scenario", err,
                               sizeof err) < 0 ||
        !(list = mmd_settings_find(&scen, "scenario.models"))) {
        mmd_settings_free(&scen);
        return -1;
    }
    snprintf(words, sizeof words, "%s", list->value);
    for (char *w = strtok_r(words, ", \t", &save); w;
         w = strtok_r(NULL, ", \t", &save)) {
        if (n == MMD_COMPARE_MAX) {
            mmd_setting_where(list, err, sizeof err);
            mmd_log(MMD_LOG_ERROR,
                    "%sscenario.models names more than %d models (one "
                    "comparison holds at most %d)",
                    err, MMD_COMPARE_MAX, MMD_COMPARE_MAX);
            mmd_settings_free(&scen);
            return MMD_EXIT_CONFIG;
        }
        /* A model named by a path is relative to the scenario, as
         * scenario.model is. */
        if (strchr(w, '/') || mmd_fmu_is_fmu_name(w)) {
            struct mmd_setting one = *list;
            snprintf(one.value, sizeof one.value, "%s", w);
            mmd_setting_path(&one, paths[n], sizeof paths[n]);
            w = paths[n];
        }
        models[n++] = w;
    }
    name = mmd_settings_find(&scen, "scenario.name");
    if (name && !mmd_run_name_ok(name->value)) {
        mmd_setting_where(name, err, sizeof err);
        mmd_log(MMD_LOG_ERROR, "%sscenario.name '%s' must be a plain name "
                "(letters, digits, space, '-_.+', not starting with '.'): "
                "it names the folder out/<name>", err, name->value);
        mmd_settings_free(&scen);
        return MMD_EXIT_CONFIG;
    }
    if (opt->out_dir)
        snprintf(base, sizeof base, "%s", opt->out_dir);
    else
        snprintf(base, sizeof base, "out/%.255s",
                 name ? name->value : "fidelity");
    if (n < 2) {
        mmd_setting_where(list, err, sizeof err);
        mmd_log(MMD_LOG_ERROR, "%sscenario.models needs two or more models",
                err);
        mmd_settings_free(&scen);
        return MMD_EXIT_CONFIG;
    }
    /* One folder for the whole set: every model's DIR/<model>/ and the
     * comparison are written aside and switch in together. */
    if (mmd_outdir_begin(&od, base, &busy, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_settings_free(&scen);
        return MMD_EXIT_IO;
    }
    for (int k = 0; k < n; k++) {
        struct mmd_run_options o = *opt;
        struct mmd_run run;
        int rc;

        memset(&o.cli, 0, sizeof o.cli);
        for (size_t i = 0; i < opt->cli.n; i++)
            if (mmd_settings_put(&o.cli, opt->cli.v[i].key,
                                 opt->cli.v[i].value, "", 0) < 0) {
                mmd_nomem_log("out of memory");
                mmd_settings_free(&o.cli);
                mmd_settings_free(&scen);
                mmd_outdir_abort(&od);
                return MMD_EXIT_NOMEM;
            }
        o.model = models[k];
        o.out_dir = base;
        rc = mmd_run_prepare(&run, &o); /* run owns o.cli from here */
        if (rc != MMD_EXIT_OK) {
            mmd_settings_free(&scen);
            mmd_outdir_abort(&od);
            return rc;
        }
        /* Named by the model, not by the path that named it: a path
         * (../lib/vendor.so) would lead out of the folder. */
        mmd_run_model_folder(run.plugin.model->name, folder_list, k,
                             folders[k], sizeof folders[k]);
        folder_list[k] = folders[k];
        snprintf(shown[k], sizeof shown[k], "%s/%s", base, folders[k]);
        if ((size_t)snprintf(dirs[k], sizeof dirs[k], "%s/%s", od.aside,
                             folders[k]) >= sizeof dirs[k] ||
            (size_t)snprintf(run.out_dir, sizeof run.out_dir, "%s",
                             shown[k]) >= sizeof run.out_dir) {
            mmd_log(MMD_LOG_ERROR, "%s: path too long", shown[k]);
            mmd_run_free(&run);
            mmd_settings_free(&scen);
            mmd_outdir_abort(&od);
            return MMD_EXIT_IO;
        }
        dir_list[k] = dirs[k];
        shown_list[k] = shown[k];
        memcpy(run.write_dir, dirs[k], sizeof run.write_dir);
        rc = mmd_run_diagram(&run);
        /* Exit 4 with the tables written is a complete, poor, diagram. */
        if (rc != MMD_EXIT_OK && !(rc == MMD_EXIT_MODEL && run.wrote)) {
            mmd_run_free(&run);
            mmd_settings_free(&scen);
            mmd_outdir_abort(&od);
            return rc;
        }
        mmd_run_free(&run);
        if (rc != MMD_EXIT_OK)
            worst = rc;
        if (!opt->no_report &&
            mmd_report_diagram(dirs[k], shown[k], err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            mmd_settings_free(&scen);
            mmd_outdir_abort(&od);
            return MMD_EXIT_IO;
        }
    }
    {
        int rc = mmd_compare_into(dir_list, shown_list, (size_t)n, base,
                                  od.aside, 0, !opt->no_plot);
        if (rc != MMD_EXIT_IO && !opt->no_report &&
            mmd_report_compare(od.aside, base, dir_list, (size_t)n, err,
                               sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            rc = MMD_EXIT_IO;
        }
        if (rc != MMD_EXIT_OK)
            worst = rc;
        if (rc == MMD_EXIT_IO) {
            mmd_outdir_abort(&od);
        } else if (mmd_outdir_commit(&od, err, sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            worst = MMD_EXIT_IO;
        }
    }
    mmd_settings_free(&scen);
    return worst;
}

/* --resume DIR: its own flag, parsed before the rest. */
static int own_flag(void *ctx, const char *flag, const char *value)
{
    if (strcmp(flag, "--resume") != 0)
        return -1;
    *(const char **)ctx = value;
    return 0;
}

static const char *const own_names[] = {"--resume", NULL};

int cmd_diagram(int argc, char **argv)
{
    struct mmd_run run;
    struct mmd_run_options opt;
    struct mmd_outdir od;
    const char *resume = NULL;
    int rc, rargc = 0;
    char **rargv = NULL;

    mmd_interrupt_install();
    rc = mmd_run_parse_args(&opt, argc, argv, usage, own_flag, &resume,
                            own_names);
    if (rc >= 0)
        return rc;
    if (resume) {
        /* The interrupted run's own arguments, into its own folder. */
        mmd_settings_free(&opt.cli);
        if (mmd_run_resume_args(resume, &rargc, &rargv) < 0)
            return MMD_EXIT_USAGE;
        rc = mmd_run_parse_args(&opt, rargc, rargv, usage, NULL, NULL, NULL);
        if (rc >= 0)
            goto done;
        opt.out_dir = resume;
        opt.resume = resume;
    }
    if (!opt.model && !resume) {
        rc = several_models(&opt);
        if (rc >= 0) {
            mmd_settings_free(&opt.cli);
            goto done;
        }
    }
    rc = mmd_run_prepare(&run, &opt);
    if (rc == MMD_EXIT_OK)
        rc = mmd_run_outdir_begin(&run, &od);
    if (rc == MMD_EXIT_OK) {
        char err[4400];

        rc = mmd_run_diagram(&run);
        /* The report reads the tables just written. */
        if (run.wrote && !opt.no_report &&
            mmd_report_diagram(run.write_dir, run.out_dir, err,
                               sizeof err) < 0) {
            mmd_log(MMD_LOG_ERROR, "%s", err);
            run.wrote = 0;
            rc = MMD_EXIT_IO;
        }
        /* Fewer points converged than asked, a misbehaving model (exit 4)
         * or an interrupt (130, 143), with the outputs written: they are
         * the run's, complete. */
        rc = mmd_run_outdir_end(&run, &od, rc,
                                run.wrote && (rc == MMD_EXIT_OK ||
                                              rc == MMD_EXIT_MODEL ||
                                              mmd_interrupted()));
        mmd_run_free(&run);
    } else if (run.inst) {
        mmd_run_free(&run);
    }
done:
    for (int k = 0; k < rargc; k++)
        free(rargv[k]);
    free(rargv);
    return rc;
}
