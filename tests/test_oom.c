/*
 * test_oom.c -- out of memory anywhere in a small run ends cleanly: the
 * Nth allocation is made to fail (tests/oom/failalloc.c, LD_PRELOAD) for N
 * walked over every allocation of the run (with a stride, MMD_OOM_STRIDE,
 * default 7, 29 in the sanitizer build; 1 walks them all: about 660 runs
 * of 20 ms), and each run must exit 0
 * with every output the same as the run's without a failure (the
 * allocation was not needed: stdio falls back to unbuffered, ...) or exit
 * MMD_EXIT_NOMEM with a message saying so -- never another code, a
 * signal, a sanitizer report or an output silently short of something.
 * The runs: a 3 x 3 grid (tables only, one thread, so the allocations
 * come in the same order every time) with each solver, on an FMU, a
 * maneuver on such a grid, and a study of three such grids.  A run whose
 * allocations are many (libxml2 and libzip for the FMU) is walked with a
 * stride that keeps it near a hundred runs.  Then the diagram with the Nth
 * allocation of every worker process failing (MMD_FAIL_ALLOC_WORKERS):
 * out of memory in a worker must reach mmd's own process, which exits
 * MMD_EXIT_NOMEM.
 */
#include <criterion/criterion.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/status.h"
#include "json_check.h"

#define MMD BUILD_DIR "/mmd"
#define FAILALLOC BUILD_DIR "/tests/failalloc.so"

/* The sanitizer build links ASan first; the interposer comes before it
 * here, then hands every allocation on to ASan's. */
#define ENV "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0 " \
            "LD_PRELOAD=" FAILALLOC " "

static char dir[] = "/tmp/mmd-test-oom-XXXXXX";

static void make_dir(void)
{
    cr_assert_not_null(mkdtemp(dir));
}

static void remove_dir(void)
{
    char cmd[256];

    json_check_teardown(dir);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    (void)system(cmd);
}

TestSuite(oom, .init = make_dir, .fini = remove_dir, .timeout = 600);

/* Run `mmd ARGS -o dir/out` with allocation n failing (0: none) -- of
 * mmd's own process, or of each of its workers if `workers`; the exit
 * code (or 128 + signal) and whether stderr says "out of memory" or
 * "Cannot allocate memory". */
static int run_in(int workers, const char *args, long n, int *said,
                  char *log, size_t len)
{
    char cmd[2048], path[300];
    int st;
    FILE *fp;
    size_t got;

    snprintf(path, sizeof path, "%s/stderr", dir);
    snprintf(cmd, sizeof cmd,
             "%sXDG_CACHE_HOME=%s/cache MMD_FAIL_ALLOC=%ld "
             "MMD_FAIL_ALLOC_COUNT=%s/count " ENV MMD " %s -q -o %s/out 2>%s",
             workers ? "MMD_FAIL_ALLOC_WORKERS=1 " : "", dir, n, dir, args,
             dir, path);
    st = system(cmd);
    fp = fopen(path, "r");
    got = fp ? fread(log, 1, len - 1, fp) : 0;
    if (fp)
        fclose(fp);
    log[got] = '\0';
    *said = strstr(log, "out of memory") != NULL ||
            strstr(log, "Cannot allocate memory") != NULL ||
            strstr(log, "cannot allocate memory") != NULL;
    if (WIFSIGNALED(st))
        return 128 + WTERMSIG(st);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int run(const char *args, long n, int *said, char *log, size_t len)
{
    return run_in(0, args, n, said, log, len);
}

static long count_allocations(const char *args)
{
    char path[300], log[4096];
    long n = 0;
    int said;
    FILE *fp;

    cr_assert_eq(run(args, 0, &said, log, sizeof log), MMD_EXIT_OK, "%s",
                 log);
    snprintf(path, sizeof path, "%s/count", dir);
    fp = fopen(path, "r");
    cr_assert_not_null(fp, "the interposer wrote no count");
    cr_assert_eq(fscanf(fp, "%ld", &n), 1);
    fclose(fp);
    return n;
}

/* A file's lines without those holding a time (run.json's wall times). */
static char *timeless(const char *path)
{
    FILE *fp = fopen(path, "r");
    char line[8192], *out;
    size_t len = 0, cap = 1 << 20;

    if (!fp)
        return NULL;
    out = malloc(cap);
    cr_assert_not_null(out);
    out[0] = '\0';
    while (fgets(line, sizeof line, fp)) {
        size_t n = strlen(line);
        if (strstr(line, "time") || len + n + 1 > cap)
            continue;
        memcpy(out + len, line, n + 1);
        len += n;
    }
    fclose(fp);
    return out;
}

/* The outputs of the last run equal the reference's (in dir/ref): the
 * NULL-terminated list of files, relative to the output folder. */
static int same_outputs(const char *const *files)
{
    int same = 1;

    for (int k = 0; files[k] && same; k++) {
        char a[300], b[300], *ta, *tb;
        snprintf(a, sizeof a, "%s/out/%s", dir, files[k]);
        snprintf(b, sizeof b, "%s/ref/%s", dir, files[k]);
        ta = timeless(a);
        tb = timeless(b);
        same = ta && tb && strcmp(ta, tb) == 0;
        if (!same)
            cr_log_error("%s differs from the run without a failure (or is "
                         "missing)", files[k]);
        free(ta);
        free(tb);
    }
    return same;
}

static void walk(const char *name, const char *args,
                 const char *const *files)
{
    const char *s = getenv("MMD_OOM_STRIDE");
    long stride = s ? atol(s) : strstr(BUILD_DIR, "san") ? 29 : 7;
    long total = count_allocations(args);
    long nomem = 0, bad = 0;
    char log[4096];

    /* Counted again: the first run filled the FMU cache, which every run
     * after it reads (libzip's own allocations while unpacking are not
     * walked: it reports some of their failures as a damaged archive). */
    total = count_allocations(args);
    cr_assert_gt(total, 100, "only %ld allocations counted", total);
    if (!s && total / stride > 100)
        stride = total / 100;
    {
        char cmd[700];
        snprintf(cmd, sizeof cmd, "rm -rf %s/ref && mv %s/out %s/ref", dir,
                 dir, dir);
        cr_assert_eq(system(cmd), 0);
    }
    for (long n = 1; n <= total; n += stride > 0 ? stride : 1) {
        char cmd[300];
        int said, rc;
        snprintf(cmd, sizeof cmd, "rm -rf %s/out", dir);
        (void)system(cmd);
        rc = run(args, n, &said, log, sizeof log);
        if (rc == MMD_EXIT_NOMEM && said) {
            nomem++;
        } else if (rc != MMD_EXIT_OK || strstr(log, "ERROR: AddressSanitizer") ||
                   strstr(log, "runtime error") || !same_outputs(files)) {
            cr_log_error("%s: allocation %ld of %ld failing: exit %d%s\n%s",
                         name, n, total, rc,
                         rc == MMD_EXIT_NOMEM ? " without saying why" : "",
                         log);
            bad++;
        }
    }
    cr_log_info("%s: %ld allocations, every %ld-th failed in turn: %ld ended "
                "with exit %d, the rest left the same outputs", name, total,
                stride, nomem, MMD_EXIT_NOMEM);
    cr_expect_eq(bad, 0, "%s: %ld runs did not end cleanly (above)", name,
                 bad);
    cr_expect_gt(nomem, 0, "%s: no failed allocation was noticed", name);
}

#define GRID "--steer -5:5:5 --beta -2:2:2 --no-plot -j 1"

static const char *const diagram_files[] = {"mmd.csv", "metrics.json",
                                            "run.json", NULL};

Test(oom, dynamic_method)
{
    walk("dynamic", "diagram " GRID " --method dynamic", diagram_files);
}

Test(oom, steady_method)
{
    walk("steady", "diagram " GRID " --method steady", diagram_files);
}

/* The FMU bridge: unpacking, modelDescription.xml, the instance. */
Test(oom, fmu_model)
{
    walk("fmu", "diagram " GRID " --model " BUILD_DIR "/tests/fmu/bicycle.fmu",
         diagram_files);
}

/* The maneuver's own simulation and margins after its MMD. */
Test(oom, maneuver)
{
    static const char *const files[] = {"maneuver.json", "trajectory.csv",
                                        "mmd/mmd.csv", NULL};

    walk("maneuver",
         "maneuver scenarios/step-steer-70kph.ini --vehicle none " GRID
         " --set maneuver.duration_s=0.5",
         files);
}

/* A study: its plan, cases in processes of their own, and the table. */
Test(oom, sweep)
{
    static const char *const files[] = {"study.csv", NULL};
    char text[512];
    FILE *f;

    snprintf(text, sizeof text, "%s/scen.ini", dir);
    f = fopen(text, "w");
    cr_assert_not_null(f);
    fprintf(f, "[scenario]\nspeed_kph = 70\n"
               "[grid]\nsteer = -5:5:5\nbeta = -2:2:2\n");
    cr_assert_eq(fclose(f), 0);
    snprintf(text, sizeof text, "%s/study.ini", dir);
    f = fopen(text, "w");
    cr_assert_not_null(f);
    fprintf(f, "[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
               "speed_kph = 50:90:20\n");
    cr_assert_eq(fclose(f), 0);
    snprintf(text, sizeof text, "sweep %s/study.ini --no-plot -j 1", dir);
    walk("sweep", text, files);
}

/* Every allocation of the workers in turn (they make few: the sweep's
 * worker runs the dedicated solves after the points); the most one worker
 * made is the count.  A failure there that costs an output must make mmd
 * exit MMD_EXIT_NOMEM, as it would in mmd's own process. */
Test(oom, in_a_sweep_worker)
{
    const char *args = "diagram " GRID " --method dynamic";
    char path[300], log[4096], cmd[700];
    long total = 0, nomem = 0, bad = 0;
    int said;
    FILE *fp;

    cr_assert_eq(run_in(1, args, 0, &said, log, sizeof log), MMD_EXIT_OK,
                 "%s", log);
    snprintf(path, sizeof path, "%s/count", dir);
    fp = fopen(path, "r");
    cr_assert_not_null(fp, "the interposer wrote no count");
    cr_assert_eq(fscanf(fp, "%ld", &total), 1);
    fclose(fp);
    cr_assert_gt(total, 0, "no allocation in a worker counted");
    snprintf(cmd, sizeof cmd, "rm -rf %s/ref && mv %s/out %s/ref", dir, dir,
             dir);
    cr_assert_eq(system(cmd), 0);
    for (long n = 1; n <= total; n++) {
        int rc;
        snprintf(cmd, sizeof cmd, "rm -rf %s/out", dir);
        (void)system(cmd);
        rc = run_in(1, args, n, &said, log, sizeof log);
        if (rc == MMD_EXIT_NOMEM && said) {
            nomem++;
        } else if (rc != MMD_EXIT_OK || strstr(log, "ERROR: AddressSanitizer") ||
                   strstr(log, "runtime error") ||
                   !same_outputs(diagram_files)) {
            cr_log_error("allocation %ld of %ld in each worker failing: exit "
                         "%d%s\n%s", n, total, rc,
                         rc == MMD_EXIT_NOMEM ? " without saying why" : "",
                         log);
            bad++;
        }
    }
    cr_expect_eq(bad, 0, "%ld runs did not end cleanly (above)", bad);
    cr_expect_gt(nomem, 0, "no failed allocation in a worker reached mmd");
}
