/*
 * cmd_sweep.c -- `mmd sweep`: a study of many diagrams (study.h), on this
 * machine's cores, as one shard of a cluster job, or as a Slurm array
 * script; `mmd sweep collect DIR` merges the shards' cases into the table.
 */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/atomic.h"
#include "cli/commands.h"
#include "base/log.h"
#include "base/num.h"
#include "base/progress.h"
#include "core/limits.h"
#include "core/args.h"
#include "core/status.h"
#include "base/datadir.h"
#include "report/report.h"
#include "study/study.h"

/* Slurm's default MaxArraySize is 1001: at most 1000 array tasks unless
 * asked (larger studies put several cases in each task). */
#define SBATCH_MAX_TASKS 1000

static void usage(FILE *out)
{
    fprintf(out,
"usage: mmd sweep STUDY.ini [options]\n"
"       mmd sweep collect DIR [--no-plot] [--no-report] [--if-complete] [-q]\n"
"\n"
"Run a study: one diagram per case, the cases being the product of the\n"
"values of the varied keys ([sweep] vary = ..., zip = ... moves keys\n"
"together) plus the sensitivity cases ([sweep] sensitivity = ...).  Each\n"
"case goes to DIR/cases/ID/ (ID: a hash of its settings); the study to\n"
"DIR/study.csv, study.json, sensitivity.csv, DIR/plots/ and DIR/report.html\n"
"(the study in a browser: its plots and the cases, sortable).\n"
"\n"
"  -j N           cases in parallel (default: all cores), each on one thread\n"
"  -o DIR         output folder (default out/<study name>)\n"
"  --no-plot      tables only\n"
"  --no-report    no report.html (write it later with mmd report DIR)\n"
"  --resume       keep the cases that finished (their case.json exists)\n"
"  --shard I/N    run only cases i with i mod N = I, and no table (for Slurm\n"
"                 arrays, PBS, GNU parallel); then: mmd sweep collect DIR\n"
"  --sbatch       write DIR/sweep.sbatch, a Slurm array script, and run nothing\n"
"  --tasks N      array tasks for --sbatch (default: cases, at most 1000)\n"
"  -q, -v         quiet; debug messages\n"
"\n"
"collect: the table from every DIR/cases/ID/case.json of the plan; missing\n"
"cases are listed and their rows say \"missing\".  --if-complete writes\n"
"nothing (and exits 0) while cases are missing.\n"
"\n"
"Exit codes: 0 every case ok, 1 usage, 2 bad study file, 3 plugin load,\n"
"4 some case failed or is missing (the tables are still written), 5 an\n"
"output not written.\n");
}

static int parse_shard(const char *v, int *i, int *n)
{
    char head[32];
    const char *slash = strchr(v, '/');
    long a, b;

    if (!slash || (size_t)(slash - v) >= sizeof head)
        return -1;
    memcpy(head, v, (size_t)(slash - v));
    head[slash - v] = '\0';
    if (mmd_num_parse_long(slash + 1, 1, 1000000, &b) < 0 ||
        mmd_num_parse_long(head, 0, b - 1, &a) < 0)
        return -1;
    *i = (int)a;
    *n = (int)b;
    return 0;
}

static int default_jobs(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)(n > MMD_JOBS_MAX ? MMD_JOBS_MAX : n) : 1;
}

static int collect(int argc, char **argv)
{
    const char *dir = NULL;
    int plots = 1, if_complete = 0, quiet = 0, report = 1;
    struct mmd_study s;
    char err[4400];
    size_t missing, failed;

    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "--no-plot") == 0)
            plots = 0;
        else if (strcmp(argv[k], "--no-report") == 0)
            report = 0;
        else if (strcmp(argv[k], "--if-complete") == 0)
            if_complete = 1;
        else if (strcmp(argv[k], "-q") == 0)
            quiet = 1;
        else if (strcmp(argv[k], "--help") == 0 || strcmp(argv[k], "-h") == 0) {
            usage(stdout);
            return MMD_EXIT_OK;
        } else if (argv[k][0] == '-') {
            static const char *const known[] = {"--no-plot", "--no-report",
                                                "--if-complete", "-q",
                                                "--help", "-h"};
            mmd_args_unknown("sweep collect", argv[k], known,
                             sizeof known / sizeof known[0]);
            return MMD_EXIT_USAGE;
        } else if (!dir) {
            dir = argv[k];
        } else {
            mmd_log(MMD_LOG_ERROR, "'%s': sweep collect takes one study "
                    "folder (already given '%s')", argv[k], dir);
            return MMD_EXIT_USAGE;
        }
    }
    if (!dir) {
        mmd_log(MMD_LOG_ERROR, "which study folder? (mmd sweep collect DIR)");
        return MMD_EXIT_USAGE;
    }
    if (mmd_study_read_plan(&s, dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_CONFIG;
    }
    if (if_complete) {
        size_t n = 0;
        for (size_t i = 0; i < s.n_cases; i++) {
            char path[4300];
            struct stat sb;
            snprintf(path, sizeof path, "%s/cases/%s/case.json", dir,
                     s.cases[i].id);
            n += stat(path, &sb) != 0;
        }
        if (n > 0) {
            if (!quiet)
                mmd_log(MMD_LOG_INFO, "%zu of %zu cases still missing: no "
                        "table yet", n, s.n_cases);
            mmd_study_free(&s);
            return MMD_EXIT_OK;
        }
    }
    if (mmd_study_finish(&s, dir, plots, &missing, &failed, err,
                         sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_study_free(&s);
        return MMD_EXIT_IO;
    }
    if (report && mmd_report_study(dir, dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_study_free(&s);
        return MMD_EXIT_IO;
    }
    if (!quiet || missing)
        mmd_log(missing ? MMD_LOG_ERROR : MMD_LOG_INFO,
                "%s: %zu cases, %zu missing, %zu failed; wrote %s/study.csv",
                s.name, s.n_cases, missing, failed, dir);
    mmd_study_free(&s);
    return missing || failed ? MMD_EXIT_MODEL : MMD_EXIT_OK;
}

/* A path made absolute (the script runs elsewhere). */
static void absolute(const char *p, char *out, size_t len)
{
    char buf[PATH_MAX];

    if (realpath(p, buf))
        snprintf(out, len, "%s", buf);
    else
        snprintf(out, len, "%s", p);
}

/* Single quotes for sh. */
static void sh_quote(FILE *fp, const char *s)
{
    fputc('\'', fp);
    for (; *s; s++)
        if (*s == '\'')
            fputs("'\\''", fp);
        else
            fputc(*s, fp);
    fputc('\'', fp);
}

static int write_sbatch(const struct mmd_study *s, const char *study_file,
                        const char *dir, int tasks, int no_plot,
                        int no_report)
{
    struct mmd_atomic_file af;
    char err[4400], path[4200], exe[PATH_MAX], adir[PATH_MAX], afile[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);

    if (n <= 0)
        snprintf(exe, sizeof exe, "mmd");
    else
        exe[n] = '\0';
    absolute(dir, adir, sizeof adir);
    absolute(study_file, afile, sizeof afile);
    snprintf(path, sizeof path, "%s/sweep.sbatch", dir);
    if (mmd_atomic_open(&af, path, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    mmd_atomic_printf(&af,
            "#!/bin/sh\n"
            "# Slurm array for the study %s: %zu cases in %d tasks, task I\n"
            "# running cases i with i mod %d = I.  Submit: sbatch %s\n"
            "# Each task then tries the final collect; the one that finds no\n"
            "# case missing writes study.csv (the others write nothing).\n"
            "# By hand, any time: mmd sweep collect DIR (lists what is missing).\n"
            "#SBATCH --job-name=mmd-%s\n"
            "#SBATCH --array=0-%d\n"
            "#SBATCH --ntasks=1\n"
            "#SBATCH --cpus-per-task=1\n"
            "#SBATCH --output=%s/slurm-%%A_%%a.out\n"
            "set -eu\n"
            "MMD=", s->name, s->n_cases, tasks, tasks, path, s->name,
            tasks - 1, adir);
    sh_quote(af.fp, exe);
    fputs("\nSTUDY=", af.fp);
    sh_quote(af.fp, afile);
    fputs("\nDIR=", af.fp);
    sh_quote(af.fp, adir);
    mmd_atomic_printf(&af,
            "\n\"$MMD\" sweep \"$STUDY\" -o \"$DIR\" -q --resume --no-plot "
            "-j \"${SLURM_CPUS_PER_TASK:-1}\" \\\n"
            "    --shard \"$SLURM_ARRAY_TASK_ID/%d\" || true\n"
            "\"$MMD\" sweep collect \"$DIR\" --if-complete -q%s%s\n",
            tasks, no_plot ? " --no-plot" : "",
            no_report ? " --no-report" : "");
    if (mmd_atomic_commit(&af, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return MMD_EXIT_IO;
    }
    if (chmod(path, 0755) < 0)
        mmd_log(MMD_LOG_WARNING, "chmod %s failed", path);
    printf("%s\n", path);
    return MMD_EXIT_OK;
}

int cmd_sweep(int argc, char **argv)
{
    const char *file = NULL, *out = NULL;
    static char file_path[4096];
    int jobs = default_jobs(), no_plot = 0, quiet = 0, sbatch = 0, tasks = 0;
    int no_report = 0;
    struct mmd_study_run_opts ro = {0};
    struct mmd_study s;
    char err[4400], dir[4096];
    size_t ran, kept, missing, failed;
    int code;
    double t0 = mmd_now();

    if (argc >= 2 && strcmp(argv[1], "collect") == 0)
        return collect(argc - 1, argv + 1);
    ro.shards = 1;
    for (int k = 1; k < argc; k++) {
        const char *a = argv[k], *v = k + 1 < argc ? argv[k + 1] : NULL;
        long n;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return MMD_EXIT_OK;
        } else if (strcmp(a, "--no-plot") == 0) {
            no_plot = 1;
        } else if (strcmp(a, "--no-report") == 0) {
            no_report = 1;
        } else if (strcmp(a, "--resume") == 0) {
            ro.resume = 1;
        } else if (strcmp(a, "--sbatch") == 0) {
            sbatch = 1;
        } else if (strcmp(a, "-q") == 0) {
            quiet = 1;
        } else if (strcmp(a, "-v") == 0) {
            mmd_log_set_verbosity(MMD_LOG_DEBUG);
        } else if (strcmp(a, "-j") == 0 && v) {
            if (mmd_num_parse_long(v, 1, MMD_JOBS_MAX, &n) < 0) {
                mmd_log(MMD_LOG_ERROR, "-j expects 1..%d workers, got "
                        "'%s'", MMD_JOBS_MAX, v);
                return MMD_EXIT_USAGE;
            }
            jobs = (int)n;
            k++;
        } else if (strcmp(a, "--tasks") == 0 && v) {
            if (mmd_num_parse_long(v, 1, 1000000, &n) < 0) {
                mmd_log(MMD_LOG_ERROR, "--tasks '%s': expects a count "
                        "1..1000000", v);
                return MMD_EXIT_USAGE;
            }
            tasks = (int)n;
            k++;
        } else if (strcmp(a, "-o") == 0 && v) {
            out = v;
            k++;
        } else if (strcmp(a, "--shard") == 0 && v) {
            if (parse_shard(v, &ro.shard, &ro.shards) < 0) {
                mmd_log(MMD_LOG_ERROR, "--shard '%s': expects I/N with "
                        "0 <= I < N", v);
                return MMD_EXIT_USAGE;
            }
            k++;
        } else if (a[0] == '-') {
            static const char *const known[] = {
                "--help", "-h", "--no-plot", "--no-report", "--resume",
                "--sbatch", "-q",
                "-v", "-j", "--jobs", "--tasks", "-o", "--shard"};
            if ((strcmp(a, "-j") == 0 || strcmp(a, "--tasks") == 0 ||
                 strcmp(a, "-o") == 0 || strcmp(a, "--shard") == 0) && !v)
                mmd_log(MMD_LOG_ERROR, "%s needs a value (mmd sweep --help "
                        "lists the options)", a);
            else
                mmd_args_unknown("sweep", a, known,
                                 sizeof known / sizeof known[0]);
            return MMD_EXIT_USAGE;
        } else if (!file) {
            file = a;
        } else {
            mmd_log(MMD_LOG_ERROR, "'%s': sweep runs one study file (already "
                    "given '%s')", a, file);
            return MMD_EXIT_USAGE;
        }
    }
    if (!file) {
        mmd_log(MMD_LOG_ERROR, "which study file? (mmd sweep STUDY.ini; mmd "
                "sweep --help)");
        return MMD_EXIT_USAGE;
    }
    /* A shard writes no table, so no report either. */
    if (no_report && ro.shards > 1) {
        mmd_log(MMD_LOG_ERROR, "--no-report with --shard would do nothing: a "
                "shard writes no report (mmd sweep collect DIR --no-report "
                "does)");
        return MMD_EXIT_USAGE;
    }
    /* a shipped study may be named by its name (base/datadir.h) */
    file = mmd_datadir_find("scenarios", file, file_path, sizeof file_path);
    if (mmd_study_load(&s, file, &code, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        return code;
    }
    if (out)
        snprintf(dir, sizeof dir, "%s", out);
    else
        snprintf(dir, sizeof dir, "out/%s", s.name);
    if (mmd_make_dirs(dir, err, sizeof err) < 0 ||
        mmd_study_write_plan(&s, dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_study_free(&s);
        return MMD_EXIT_IO;
    }
    if (sbatch) {
        if (tasks == 0)
            tasks = s.n_cases < SBATCH_MAX_TASKS ? (int)s.n_cases
                                                 : SBATCH_MAX_TASKS;
        if (tasks < 1)
            tasks = 1;
        code = write_sbatch(&s, file, dir, tasks, no_plot, no_report);
        mmd_study_free(&s);
        return code;
    }
    ro.jobs = jobs;
    ro.progress = !quiet;
    if (mmd_study_run_local(&s, dir, &ro, &ran, &kept, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_study_free(&s);
        return MMD_EXIT_IO;
    }
    if (ro.shards > 1) {
        if (!quiet)
            mmd_log(MMD_LOG_INFO, "%s: shard %d/%d ran %zu cases (kept %zu) "
                    "in %.1f s; when every shard is done: mmd sweep collect %s",
                    s.name, ro.shard, ro.shards, ran, kept, mmd_now() - t0,
                    dir);
        mmd_study_free(&s);
        return MMD_EXIT_OK;
    }
    if (mmd_study_finish(&s, dir, !no_plot, &missing, &failed, err,
                         sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_study_free(&s);
        return MMD_EXIT_IO;
    }
    if (!no_report && mmd_report_study(dir, dir, err, sizeof err) < 0) {
        mmd_log(MMD_LOG_ERROR, "%s", err);
        mmd_study_free(&s);
        return MMD_EXIT_IO;
    }
    if (!quiet) {
        double t = mmd_now() - t0;
        mmd_log(MMD_LOG_INFO, "%s: %zu cases (%zu ran, %zu kept), %zu failed, "
                "in %.1f s (%.2f cases/s on %d workers); wrote %s/study.csv",
                s.name, s.n_cases, ran, kept, failed, t,
                t > 0 ? (double)ran / t : 0.0, jobs, dir);
    }
    mmd_study_free(&s);
    return missing || failed ? MMD_EXIT_MODEL : MMD_EXIT_OK;
}
