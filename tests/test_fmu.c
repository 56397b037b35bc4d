/*
 * test_fmu.c -- Model Exchange FMUs (FMI 2.0 and 3.0) through the bridge
 * (host/model/fmu/: fmu.c, and the archive, modelDescription.xml and
 * mapping files it reads).
 *
 * The test FMUs (tests/fmu/, built by the Makefile) compute the bicycle of
 * tests/fmu/bicycle.h; tests/plugins/fmu_twin.c is the native plugin of the
 * same source.  An FMU with mmd's names and a vendor-style FMU (steering-
 * wheel degrees, SAE signs, per-wheel forces and drive torques, global X,
 * Y and heading states) through its mapping file, and an FMI 3.0 FMU with
 * mmd's names, must each give the twin's diagram.  Every hostile or broken
 * archive must be refused with its own reason, and nothing may be written
 * outside the cache.
 */
#include <criterion/criterion.h>

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fmu/bicycle.h"
#include "model/call.h"
#include "model/fmu/fmu.h"
#include "model/fmu/fmu_map.h"
#include "model/fmu/fmu_md.h"
#include "model/fmu/fmu_unpack.h"
#include "job.h"
#include "model/loader.h"
#include "base/log.h"
#include "maneuver/maneuver.h"
#include "model/model.h"
#include "plugin/plugin_check.h"
#include "json_check.h"

#define FMU_DIR BUILD_DIR "/tests/fmu/"
#define BICYCLE FMU_DIR "bicycle.fmu"
#define VENDOR FMU_DIR "vendor-map.ini"
#define TWIN BUILD_DIR "/tests/plugins/fmu_twin.so"
#define CACHE BUILD_DIR "/tests/fmu-cache"

/* Every test unpacks into the build's own cache folder, never ~/.cache. */
static void use_test_cache(void)
{
    char abs[4096];

    mkdir(CACHE, 0700);
    cr_assert(realpath(CACHE, abs));
    cr_assert_eq(setenv("XDG_CACHE_HOME", abs, 1), 0);
}

TestSuite(fmu, .init = use_test_cache);

/* CN and AY of two diagrams of the same grid agree to `tol` at every
 * point, and every point converged in both. */
static void same_diagram(const struct mmd_diagram *a,
                         const struct mmd_diagram *b, double tol)
{
    cr_assert_eq(a->n_steer, b->n_steer);
    cr_assert_eq(a->n_beta, b->n_beta);
    for (size_t i = 0; i < a->n_steer * a->n_beta; i++) {
        cr_assert(a->pt[i].converged && b->pt[i].converged, "point %zu", i);
        cr_expect(fabs(a->pt[i].cn - b->pt[i].cn) <= tol,
                  "point %zu: CN %.17g vs %.17g", i, a->pt[i].cn, b->pt[i].cn);
        cr_expect(fabs(a->pt[i].ay_g - b->pt[i].ay_g) <= tol,
                  "point %zu: AY %.17g vs %.17g g", i, a->pt[i].ay_g,
                  b->pt[i].ay_g);
    }
}

static void compare_with_twin(const char *model, int method,
                              const char *const *fmu_sets,
                              const char *const *twin_sets)
{
    struct job f, t;

    run_job_with(&f, model, NULL, "-6:6:2", "-6:6:2", "1", method, fmu_sets);
    run_job_with(&t, TWIN, NULL, "-6:6:2", "-6:6:2", "1", method, twin_sets);
    cr_assert_float_eq(f.d.k.mass, t.d.k.mass, 1e-12 * t.d.k.mass);
    cr_assert_float_eq(f.d.k.wheelbase, t.d.k.wheelbase, 1e-12);
    /* the diagram is not trivially zero */
    cr_assert_gt(fabs(t.d.pt[0].ay_g), 0.1);
    same_diagram(&f.d, &t.d, 1e-9);
    free_job(&f);
    free_job(&t);
}

Test(fmu, mmd_names_give_the_native_diagram_dynamic)
{
    compare_with_twin(BICYCLE, MMD_METHOD_DYNAMIC, NULL, NULL);
}

Test(fmu, mmd_names_give_the_native_diagram_steady)
{
    compare_with_twin(BICYCLE, MMD_METHOD_STEADY, NULL, NULL);
}

Test(fmu, fmi3_gives_the_native_diagram_dynamic)
{
    compare_with_twin(FMU_DIR "bicycle3.fmu", MMD_METHOD_DYNAMIC, NULL, NULL);
}

Test(fmu, fmi3_gives_the_native_diagram_steady)
{
    static const char *const fmu[] = {"fmu.mass=1900", NULL};
    static const char *const twin[] = {"vehicle.mass=1900", NULL};

    compare_with_twin(FMU_DIR "bicycle3.fmu", MMD_METHOD_STEADY, fmu, twin);
}

Test(fmu, vendor_names_through_a_mapping_give_the_native_diagram_dynamic)
{
    compare_with_twin(VENDOR, MMD_METHOD_DYNAMIC, NULL, NULL);
}

Test(fmu, vendor_names_through_a_mapping_give_the_native_diagram_steady)
{
    compare_with_twin(VENDOR, MMD_METHOD_STEADY, NULL, NULL);
}

/* Vehicle-file keys reach the FMU through [parameters]; other FMU
 * parameters are fmu.NAME. */
Test(fmu, parameters_reach_the_fmu)
{
    static const char *const vendor[] = {"vehicle.mass=1900",
                                         "fmu.cf=60000", NULL};
    static const char *const twin[] = {"vehicle.mass=1900",
                                       "tire.front.cornering_stiffness=60000",
                                       NULL};
    static const char *const bike[] = {"fmu.mass=1900", "fmu.cf=60000", NULL};

    compare_with_twin(VENDOR, MMD_METHOD_STEADY, vendor, twin);
    compare_with_twin(BICYCLE, MMD_METHOD_STEADY, bike, twin);
}

/* The closed-loop maneuver through the FMU follows the twin's. */
Test(fmu, step_steer_maneuver_equals_the_native_one)
{
    static const char *const host_sections[] = {"scenario", NULL};
    const char *models[2] = {VENDOR, TWIN};
    struct mmd_trajectory tr[2];
    char err[1024] = "";

    for (int m = 0; m < 2; m++) {
        struct mmd_settings s = {0};
        struct mmd_plugin pl;
        struct mmd_instance mi;
        struct mmd_maneuver_config c;
        int code;

        cr_assert_eq(mmd_plugin_open(&pl, models[m], err, sizeof err), 0,
                     "%s", err);
        cr_assert_eq(mmd_instance_create(&mi, &pl, &s, host_sections, &code,
                                         err, sizeof err), 0, "%s", err);
        cr_assert_eq(mmd_maneuver_default(&c, MMD_MAN_STEP_STEER, 70 / MMD_KPH_PER_MPS,
                                          1.85, err, sizeof err), 0);
        c.handwheel = 30 * MMD_RAD_PER_DEG;
        c.duration = 3.0;
        cr_assert_eq(mmd_maneuver_run(&mi, &c, &tr[m], err, sizeof err), 0,
                     "%s %s", err, tr[m].failure);
        mmd_instance_destroy(&mi);
        mmd_plugin_close(&pl);
    }
    cr_assert_eq(tr[0].n, tr[1].n);
    for (size_t k = 0; k < tr[0].n; k++) {
        cr_expect(fabs(tr[0].s[k].r - tr[1].s[k].r) <= 1e-9, "sample %zu", k);
        cr_expect(fabs(tr[0].s[k].y - tr[1].s[k].y) <= 1e-9, "sample %zu", k);
    }
    cr_assert_gt(tr[1].s[tr[1].n - 1].r, 0.05); /* it turned left */
    mmd_trajectory_free(&tr[0]);
    mmd_trajectory_free(&tr[1]);
}

static char err[4096];

static long resolve_words(void *ctx, const char *name)
{
    const char *const *w = ctx;

    for (long i = 0; i < 3; i++)
        if (strcmp(w[i], name) == 0)
            return i;
    return -1;
}

static void refused(const char *file, const char *reason)
{
    struct mmd_plugin pl;

    err[0] = '\0';
    cr_assert_eq(mmd_plugin_open(&pl, file, err, sizeof err), -1,
                 "%s was accepted", file);
    cr_assert_null(pl.model);
    cr_assert(strstr(err, strrchr(file, '/') + 1), "no file name in: %s",
              err);
    cr_assert(strstr(err, reason), "expected '%s' in: %s", reason, err);
}

Test(fmu, broken_fmus_are_refused_each_with_its_reason)
{
    refused(FMU_DIR "nomd.fmu", "no modelDescription.xml in the archive");
    refused(FMU_DIR "badxml.fmu", "is not well-formed XML (line");
    refused(FMU_DIR "wrongver.fmu",
            "fmiVersion \"1.0\" is neither \"2.0\" nor \"3.0\"");
    refused(FMU_DIR "nobinary3.fmu",
            "no binary for this platform: binaries/x86_64-linux/bicycle3.so "
            "is not in the archive (binaries for: linux64)");
    refused(FMU_DIR "cosim.fmu", "does not export fmi2DoStep");
    refused(FMU_DIR "nobinary.fmu",
            "no binary for this platform: binaries/linux64/bicycle.so is not "
            "in the archive (binaries for: win64)");
    refused(FMU_DIR "events.fmu", "2 event indicators");
    refused(FMU_DIR "dtd.fmu", "declares a DTD");
    refused(FMU_DIR "notzip.fmu", "not a zip archive");
    /* plugin-api.h's rules on what the outputs may depend on */
    refused(FMU_DIR "depvx.fmu",
            "mmd's output 'vx' is made of FMU variable 'vx', which depends "
            "on FMU input 'steer' (fed from mmd's 'steer'): vx, vy and r "
            "must depend on the state alone");
    refused(FMU_DIR "depay.fmu",
            "mmd's output 'ay' is made of FMU variable 'ay', which depends "
            "on FMU input 'mz_ext' (fed from mmd's 'mz_ext')");
}

Test(fmu, hostile_archives_are_refused_before_anything_is_written)
{
    char own[4096], path[4200];
    struct stat st;
    DIR *d;

    /* a cache of its own: other tests unpack into the shared one meanwhile */
    cr_assert(realpath(CACHE, own));
    strcat(own, "/hostile-XXXXXX");
    cr_assert(mkdtemp(own));
    cr_assert_eq(setenv("XDG_CACHE_HOME", own, 1), 0);

    refused(FMU_DIR "dotdot.fmu", "has a '..' path component");
    refused(FMU_DIR "absolute.fmu", "has an absolute path");
    refused(FMU_DIR "backslash.fmu", "has a backslash");
    refused(FMU_DIR "drive.fmu", "has a drive letter");
    refused(FMU_DIR "symlink.fmu", "'resources' is a symbolic link");
    refused(FMU_DIR "bomb.fmu", "unpacks to more than 268435456 bytes");
    refused(FMU_DIR "deep.fmu", "has more than 32 path components");
    refused(FMU_DIR "longname.fmu", "has a name longer than 1024 bytes");
    /* 400 entries that imply 12,000 folders: removed once refused */
    refused(FMU_DIR "dirbomb.fmu", "the archive unpacks to more than 10000 "
                                   "files and folders (the folders its names "
                                   "imply count)");
    /* nothing escaped, no half-unpacked folder is left behind */
    cr_assert_neq(stat("/tmp/mmd-fmu-escaped.txt", &st), 0);
    snprintf(path, sizeof path, "%s/mmd/escaped.txt", own);
    cr_assert_neq(stat(path, &st), 0);
    snprintf(path, sizeof path, "%s/mmd/fmu/escaped.txt", own);
    cr_assert_neq(stat(path, &st), 0);
    snprintf(path, sizeof path, "%s/mmd/fmu", own);
    cr_assert((d = opendir(path)));
    for (struct dirent *e; (e = readdir(d));)
        cr_expect(e->d_name[0] == '.' && (!e->d_name[1] ||
                                          !strcmp(e->d_name, "..") ||
                                          !strcmp(e->d_name, ".unpack.lock")),
                  "left in the cache: %s", e->d_name);
    closedir(d);
}

/* A folder `levels` deep below dir/name, each level "aaaa": its path is
 * longer than PATH_MAX once levels > 820. */
static void deep_tree(const char *dir, const char *name, int levels)
{
    int fd = open(dir, O_RDONLY | O_DIRECTORY);

    cr_assert_geq(fd, 0);
    cr_assert_eq(mkdirat(fd, name, 0700), 0);
    for (int i = 0, next; i <= levels; i++) {
        next = openat(fd, i ? "aaaa" : name, O_RDONLY | O_DIRECTORY);
        cr_assert_geq(next, 0);
        close(fd);
        fd = next;
        cr_assert_eq(mkdirat(fd, "aaaa", 0700), 0);
        close(openat(fd, "f", O_WRONLY | O_CREAT, 0600));
    }
    close(fd);
}

/* A temporary folder left by an unpack that was killed (a load timeout)
 * is removed by the next unpack, however deep it is; one whose unpack is
 * under way (it holds the cache's lock) is not. */
Test(fmu, a_killed_unpack_is_cleaned_up_by_the_next)
{
    char own[4096], cache[4200], dir[4300], path[4400];
    struct stat st;
    int lock;

    cr_assert(realpath(CACHE, own));
    strcat(own, "/stale-XXXXXX");
    cr_assert(mkdtemp(own));
    cr_assert_eq(setenv("XDG_CACHE_HOME", own, 1), 0);
    cr_assert_eq(mmd_fmu_cache_dir(cache, sizeof cache, err, sizeof err), 0,
                 "%s", err);
    deep_tree(cache, ".unpack-dead-000000", 1500);

    /* an unpack under way elsewhere: nothing is swept */
    snprintf(path, sizeof path, "%s/.unpack.lock", cache);
    lock = open(path, O_RDWR | O_CREAT, 0600);
    cr_assert_geq(lock, 0);
    cr_assert_eq(flock(lock, LOCK_SH), 0);
    cr_assert_eq(mmd_fmu_unpack(BICYCLE, dir, sizeof dir, err, sizeof err), 0,
                 "%s", err);
    snprintf(path, sizeof path, "%s/.unpack-dead-000000", cache);
    cr_expect_eq(stat(path, &st), 0, "swept while another unpack held the lock");
    close(lock);

    /* none under way: the next unpack removes it */
    cr_assert_eq(mmd_fmu_unpack(FMU_DIR "bicycle3.fmu", dir, sizeof dir, err,
                                sizeof err), 0, "%s", err);
    cr_expect_neq(stat(path, &st), 0, "a killed unpack's folder is left");
}

Test(fmu, the_cache_is_private_and_reused)
{
    struct mmd_plugin a, b;
    struct stat st;
    char dir[4096];

    cr_assert_eq(mmd_plugin_open(&a, BICYCLE, err, sizeof err), 0, "%s", err);
    cr_assert_eq(mmd_plugin_open(&b, BICYCLE, err, sizeof err), 0, "%s", err);
    cr_assert_eq(stat(CACHE "/mmd/fmu", &st), 0);
    cr_assert_eq(st.st_mode & 0777, 0700);
    /* one folder per archive content, named by its SHA-256 */
    cr_assert_eq(mmd_fmu_cache_dir(dir, sizeof dir, err, sizeof err), 0);
    strcat(dir, "/");
    FILE *p = popen("sha256sum " BICYCLE, "r");
    cr_assert(p);
    cr_assert(fgets(dir + strlen(dir), 65, p));
    pclose(p);
    cr_assert_eq(stat(dir, &st), 0, "no %s", dir);
    cr_assert(S_ISDIR(st.st_mode));
    mmd_plugin_close(&a);
    mmd_plugin_close(&b);
}

Test(fmu, events_are_run_when_the_mapping_says_ignore)
{
    struct mmd_plugin pl;

    cr_assert_eq(mmd_plugin_open(&pl, FMU_DIR "events-map.ini", err,
                                 sizeof err), 0, "%s", err);
    mmd_plugin_close(&pl);
}

/* Each open FMU has its own descriptor, and create2 finds its FMU from
 * it: twenty open at once each make an instance, which sets up and
 * computes, and the descriptors have no create() at all. */
Test(fmu, twenty_open_at_once)
{
    enum { N = 20 };
    struct mmd_plugin pl[N];
    void *inst[N];
    double x[3] = {20, 0.1, 0.2}, u[3] = {0.01, 0, 0}, xd[N][3];

    for (int k = 0; k < N; k++) {
        cr_assert_eq(mmd_plugin_open(&pl[k], BICYCLE, err, sizeof err), 0,
                     "FMU %d: %s", k, err);
        cr_assert_null(pl[k].model->create);
        for (int j = 0; j < k; j++)
            cr_assert_neq(pl[k].model, pl[j].model);
    }
    for (int k = 0; k < N; k++) {
        inst[k] = mmd_model_create(pl[k].model, NULL, err, sizeof err);
        cr_assert_not_null(inst[k], "FMU %d: %s", k, err);
        cr_assert_eq(pl[k].model->setup(inst[k], err, sizeof err), 0,
                     "FMU %d: %s", k, err);
    }
    for (int k = 0; k < N; k++) {
        cr_assert_eq(pl[k].model->derivatives(inst[k], 0, x, u, xd[k]), 0);
        cr_expect_eq(memcmp(xd[k], xd[0], sizeof xd[0]), 0, "FMU %d", k);
    }
    for (int k = 0; k < N; k++) {
        pl[k].model->destroy(inst[k]);
        mmd_plugin_close(&pl[k]);
    }
}

/* canBeInstantiatedOnlyOncePerProcess: a second live instance is refused,
 * and a run in threads (--isolate off) asked for 2 runs on 1 with the
 * same diagram. */
Test(fmu, once_per_process_runs_one_instance)
{
    struct job f, t;
    struct mmd_plugin pl;
    void *a, *b;

    cr_assert_eq(mmd_plugin_open(&pl, FMU_DIR "once.fmu", err, sizeof err), 0,
                 "%s", err);
    cr_assert(pl.once_per_process);
    a = mmd_model_create(pl.model, NULL, err, sizeof err);
    cr_assert_not_null(a, "%s", err);
    b = mmd_model_create(pl.model, NULL, err, sizeof err);
    cr_assert_null(b);
    cr_assert(strstr(err, "canBeInstantiatedOnlyOncePerProcess"), "%s", err);
    pl.model->destroy(a);
    a = mmd_model_create(pl.model, NULL, err, sizeof err);
    cr_assert_not_null(a, "%s", err);
    pl.model->destroy(a);
    mmd_plugin_close(&pl);

    job_isolate = MMD_ISOLATE_OFF;
    run_job_with(&f, FMU_DIR "once.fmu", NULL, "-4:4:2", "-4:4:2", "2",
                 MMD_METHOD_DYNAMIC, NULL);
    cr_assert_eq(f.run.jobs, 1);
    run_job_with(&t, TWIN, NULL, "-4:4:2", "-4:4:2", "1", MMD_METHOD_DYNAMIC,
                 NULL);
    job_isolate = MMD_ISOLATE_PROCESS;
    same_diagram(&f.d, &t.d, 1e-9);
    free_job(&f);
    free_job(&t);
}

/* The same FMU in worker processes (the default) runs in parallel: -j 2
 * computes in two processes, each with one instance (the FMU itself
 * refuses a second), and gives -j 1's mmd.csv bit for bit and the native
 * twin's diagram. */
Test(fmu, once_per_process_runs_in_parallel_worker_processes)
{
    char base[] = "/tmp/mmd-fmu-once-XXXXXX", cmd[1024], pids[64],
         one[64], two[64];
    struct mmd_diagram a, b;
    struct job t;
    FILE *p;
    int n = 0;

    cr_assert_not_null(mkdtemp(base));
    snprintf(pids, sizeof pids, "%s/pids", base);
    snprintf(one, sizeof one, "%s/j1", base);
    snprintf(two, sizeof two, "%s/j2", base);
    cr_assert_eq(mkdir(pids, 0755), 0);
    snprintf(cmd, sizeof cmd, "MMD_TEST_FMU_PIDS=%s %s diagram --model "
             "%sonce.fmu --steer -4:4:0.5 --beta -4:4:0.5 -j 2 --no-plot -q "
             "-o %s", pids, BUILD_DIR "/mmd", FMU_DIR, two);
    cr_assert_eq(system(cmd), 0, "%s", cmd);
    snprintf(cmd, sizeof cmd, "ls %s | wc -l", pids);
    cr_assert_not_null(p = popen(cmd, "r"));
    cr_assert_eq(fscanf(p, "%d", &n), 1);
    pclose(p);
    cr_expect_geq(n, 2, "the model ran in %d process(es)", n);
    snprintf(cmd, sizeof cmd, "%s diagram --model %sonce.fmu --steer "
             "-4:4:0.5 --beta -4:4:0.5 -j 1 --no-plot -q -o %s",
             BUILD_DIR "/mmd", FMU_DIR, one);
    cr_assert_eq(system(cmd), 0, "%s", cmd);
    snprintf(cmd, sizeof cmd, "cmp %s/mmd.csv %s/mmd.csv", one, two);
    cr_expect_eq(system(cmd), 0, "-j 1 and -j 2 differ");
    cr_assert_eq(mmd_diagram_read(&a, one, err, sizeof err), 0, "%s", err);
    cr_assert_eq(mmd_diagram_read(&b, two, err, sizeof err), 0, "%s", err);
    run_job_with(&t, TWIN, NULL, "-4:4:0.5", "-4:4:0.5", "1",
                 MMD_METHOD_DYNAMIC, NULL);
    same_diagram(&b, &t.d, 1e-9);
    mmd_diagram_free(&a);
    mmd_diagram_free(&b);
    free_job(&t);
    json_check_dir(base);
    snprintf(cmd, sizeof cmd, "rm -rf %s", base);
    cr_assert_eq(system(cmd), 0);
}

/* What the FMU's logger says reaches the host's log. */
static char logged[4096];
static void record(void *data, int level, const char *msg)
{
    (void)data;
    (void)level;
    strncat(logged, msg, sizeof logged - strlen(logged) - 2);
    strcat(logged, "\n");
}

/* fmi2Discard is recoverable (> 0), fmi2Error fatal (< 0); after an error
 * the instance is set up again and answers the next call. */
static void status_codes_and_logger(const char *file, const char *failed)
{
    struct mmd_host host = {MMD_ABI_VERSION_MAJOR, sizeof host, NULL, record};
    struct mmd_plugin pl;
    double x[3] = {20, 0.1, 0.2}, u[3] = {0.01, 0, 0}, xd[3], slow[3] = {0.05};
    double bad[3] = {NAN, 0, 0}, y[9], ref[9], xt[3];
    const double p[BIKE_NP] = {1707, 2.69, 1.014, 2901, 79345,
                               59545, 16, 0.33, 1.54, 1.85};
    void *inst;

    cr_assert_eq(mmd_plugin_open(&pl, file, err, sizeof err), 0, "%s", err);
    inst = mmd_model_create(pl.model, &host, err, sizeof err);
    cr_assert_not_null(inst, "%s", err);
    cr_assert_eq(pl.model->setup(inst, err, sizeof err), 0, "%s", err);
    cr_assert_eq(pl.model->derivatives(inst, 0, x, u, xd), 0);
    cr_assert_eq(pl.model->outputs(inst, 0, x, u, y), 0);
    /* the bridge moves the numbers unchanged */
    cr_assert_eq(bike_eval(p, x, u, ref, xt), 0);
    for (int k = 0; k < 9; k++)
        cr_expect_eq(y[k], ref[k], "output %d", k);
    for (int k = 0; k < 3; k++)
        cr_expect_eq(xd[k], xt[k], "derivative %d", k);

    mmd_log_set_verbosity(MMD_LOG_DEBUG); /* -v: the FMU's Discard notes */
    logged[0] = '\0';
    cr_assert_eq(pl.model->derivatives(inst, 0, slow, u, xd), 1);
    cr_assert(strstr(logged, "forward speed too low"), "log: %s", logged);
    logged[0] = '\0';
    cr_assert_lt(pl.model->derivatives(inst, 0, bad, u, xd), 0);
    cr_assert(strstr(logged, "non-finite state or input"), "log: %s", logged);
    cr_assert(strstr(logged, failed), "%s", logged);
    cr_assert_eq(pl.model->derivatives(inst, 0, x, u, xd), 0);
    cr_expect_eq(xd[2], xt[2]);
    pl.model->destroy(inst);
    mmd_plugin_close(&pl);
}

Test(fmu, status_codes_and_logger_fmi2)
{
    status_codes_and_logger(BICYCLE, "fmi2GetDerivatives returned fmi2Error");
}

Test(fmu, status_codes_and_logger_fmi3)
{
    status_codes_and_logger(FMU_DIR "bicycle3.fmu",
                            "fmi3GetContinuousStateDerivatives returned "
                            "fmi3Error");
}

/* The vendor mapping with `from` replaced by `to` (to == NULL: the line
 * removed) is refused with `reason`, at file:line of the changed line
 * when `at_line`. */
static void bad_map(const char *from, const char *to, const char *reason,
                    int at_line)
{
    char text[8192], out[8400], path[] = FMU_DIR "bad-map-XXXXXX.ini";
    char want[4200];
    FILE *f = fopen(VENDOR, "r");
    size_t n;
    const char *hit;
    int fd, line = 1;

    cr_assert(f);
    n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    hit = strstr(text, from);
    cr_assert(hit, "'%s' not in %s", from, VENDOR);
    for (const char *c = text; c < hit; c++)
        line += *c == '\n';
    snprintf(out, sizeof out, "%.*s%s%s", (int)(hit - text), text,
             to ? to : "", hit + strlen(from) + (to ? 0 : 1));
    fd = mkstemps(path, 4);
    cr_assert_geq(fd, 0);
    f = fdopen(fd, "w");
    fputs(out, f);
    fclose(f);
    refused(path, reason);
    snprintf(want, sizeof want, "%s:%d: ", path, line);
    if (at_line)
        cr_assert(strstr(err, want), "expected '%s' in: %s", want, err);
    unlink(path);
}

Test(fmu, mapping_errors_name_file_and_line)
{
    bad_map("-Fy_FL - Fy_FR", "-Fy_FL - Fy_XX", "unknown name 'Fy_XX'", 1);
    bad_map("ignore = X Y psi", "ignore = X Y heading",
            "'heading' is not a continuous state", 1);
    bad_map("SWA =", "SWAX =", "[inputs] 'SWAX' is not a Real input", 1);
    bad_map("T_RR = 0.5 * drive", "T_RR = 0.5 * drive * steer",
            "a term may hold one name", 1);
    bad_map("roll = 0", NULL, "no FMU variable gives mmd's output 'roll'", 0);
    bad_map("name = vendorcar", "events = maybe", "expected ignore or refuse",
            1);
    bad_map("vehicle.mass = m", "vehicle.mass = m_total",
            "not a fixed or tunable parameter", 1);
    bad_map("[outputs]", "[output]", "'output.vx' is not in a mapping section",
            0);
    bad_map("psidot = -r", "psidot = -yaw", "unknown name 'yaw'", 1);
}

/* A coefficient or constant is finite: 1e200 * 1e200 was once taken, and
 * every point then failed with nothing naming the line. */
Test(fmu, mapping_coefficients_are_finite)
{
    bad_map("T_RR = 0.5 * drive", "T_RR = 1e200 * 1e200 * drive",
            "a coefficient beyond the largest number", 1);
    bad_map("T_RR = 0.5 * drive", "T_RR = 0.5 * drive + 1e308 + 1e308",
            "a constant beyond the largest number", 1);
}

/* Stack bytes left as an earlier call wrote them. */
static __attribute__((noinline)) void dirty_stack(void)
{
    volatile unsigned char junk[1 << 20];

    for (size_t i = 0; i < sizeof junk; i++)
        junk[i] = 0x5a;
}

/* A mapping file that does not resolve is refused with its name, and
 * nothing is freed that was never set up (realpath fails after writing
 * part of its buffer). */
Test(fmu, a_missing_mapping_file_is_refused)
{
    struct mmd_plugin pl;

    dirty_stack();
    cr_assert_eq(mmd_plugin_open(&pl, "/nonexistent/mmd/x.ini", err,
                                 sizeof err), -1);
    cr_expect(strstr(err, "/nonexistent/mmd/x.ini: cannot open: No such "
                          "file or directory"), "%s", err);
}

Test(fmu, expressions)
{
    static const char *const w[] = {"steer", "mz_ext", "drive"};
    struct mmd_map_expr e;
    char why[256];
    double v[3] = {0.1, 200, -30};

    cr_assert_eq(mmd_map_expr_parse(&e, "-57.29577951308232 * 16 * steer + 2 - "
                                        "mz_ext / 4 + drive*0.5",
                                    resolve_words, (void *)w, why, sizeof why),
                 0, "%s", why);
    cr_assert_float_eq(mmd_map_expr_eval(&e, v),
                       -57.29577951308232 * 16 * 0.1 + 2 - 50 - 15, 1e-12);
    cr_assert_eq(mmd_map_expr_parse(&e, "steer +", resolve_words, (void *)w,
                                    why, sizeof why), -1);
    cr_assert_eq(mmd_map_expr_parse(&e, "steer / 0", resolve_words, (void *)w,
                                    why, sizeof why), -1);
    cr_assert(strstr(why, "division by zero"), "%s", why);
    cr_assert_eq(mmd_map_expr_parse(&e, "3 / steer", resolve_words, (void *)w,
                                    why, sizeof why), -1);
    cr_assert_eq(mmd_map_expr_parse(&e, "0", resolve_words, (void *)w,
                                    why, sizeof why), 0);
    cr_assert_eq(e.n, 0);
    cr_assert_eq(mmd_map_expr_eval(&e, v), 0.0);
}

/* Numbers in an expression are decimal and finite, as everywhere. */
Test(fmu, expression_numbers_are_decimal)
{
    static const char *const w[] = {"steer", "mz_ext", "drive"};
    struct mmd_map_expr e;
    char why[256];
    double v[3] = {0.1, 200, -30};

    cr_assert_eq(mmd_map_expr_parse(&e, "2.5e1 * steer + .5", resolve_words,
                               (void *)w, why, sizeof why), 0, "%s", why);
    cr_assert_float_eq(mmd_map_expr_eval(&e, v), 2.5 + 0.5, 1e-12);
    cr_expect_eq(mmd_map_expr_parse(&e, "0x10 * steer", resolve_words, (void *)w,
                               why, sizeof why), -1);
    cr_expect_eq(mmd_map_expr_parse(&e, "1e400 * steer", resolve_words, (void *)w,
                               why, sizeof why), -1);
}

/* tests/fmu/`xml` through the sed expression `expr`, read: 0 or -1 with
 * the message in why. */
static int md_sed(const char *xml, const char *expr, char *why, size_t len)
{
    char cmd[1024], path[] = "/tmp/mmd-md-XXXXXX";
    struct mmd_fmu_md md;
    int fd = mkstemp(path), rc;

    cr_assert(fd >= 0);
    close(fd);
    snprintf(cmd, sizeof cmd, "sed '%s' tests/fmu/%s > %s", expr, xml, path);
    cr_assert_eq(system(cmd), 0);
    memset(&md, 0, sizeof md);
    rc = mmd_fmu_md_read(&md, path, why, len);
    if (rc == 0)
        mmd_fmu_md_free(&md);
    unlink(path);
    return rc;
}

/* tests/fmu/bicycle.xml with `from` replaced by `to`, read. */
static int md_with(const char *from, const char *to, char *why, size_t len)
{
    char expr[512];

    snprintf(expr, sizeof expr, "s/%s/%s/", from, to);
    return md_sed("bicycle.xml", expr, why, len);
}

/* Value references and dependencies are decimal integers of 32 bits. */
Test(fmu, model_description_integers_are_decimal)
{
    char why[512];

    cr_expect_eq(md_with("x", "x", why, sizeof why), 0, "%s", why);
    cr_expect_eq(md_with("valueReference=\"0\"", "valueReference=\"0x0\"",
                         why, sizeof why), -1);
    cr_expect(strstr(why, "no valid valueReference"), "%s", why);
    cr_expect_eq(md_with("valueReference=\"0\"",
                         "valueReference=\"4294967296\"", why, sizeof why),
                 -1);
    cr_expect(strstr(why, "no valid valueReference"), "%s", why);
    cr_expect_eq(md_with("dependencies=\"11\"", "dependencies=\"11x\"", why,
                         sizeof why), -1);
    cr_expect(strstr(why, "is not a list of unsigned integers"), "%s", why);
    cr_expect_eq(md_with("dependencies=\"11\"", "dependencies=\" 11  12 \"",
                         why, sizeof why), 0, "%s", why);
}

/* A dependency list is unsigned integers separated by blanks (spaces,
 * tabs, line ends), nothing else: "11+11" once overran the list. */
Test(fmu, dependencies_are_blank_separated_unsigned_integers)
{
    char why[512];

    cr_expect_eq(md_with("dependencies=\"11\"",
                         "dependencies=\"11+11+11+11+11+11+11+11\"", why,
                         sizeof why), -1);
    cr_expect(strstr(why, "is not a list of unsigned integers separated by "
                          "blanks"), "%s", why);
    cr_expect_eq(md_with("dependencies=\"11\"", "dependencies=\"+11\"", why,
                         sizeof why), -1);
    cr_expect(strstr(why, "is not a list of unsigned integers"), "%s", why);
    cr_expect_eq(md_with("dependencies=\"11\"", "dependencies=\"11,12\"", why,
                         sizeof why), -1);
    cr_expect(strstr(why, "is not a list of unsigned integers"), "%s", why);
    cr_expect_eq(md_with("dependencies=\"11\"", "dependencies=\"99\"", why,
                         sizeof why), -1);
    cr_expect(strstr(why, "names no variable (99)"), "%s", why);
    cr_expect_eq(md_with("dependencies=\"11\"", "dependencies=\"11\t12\"",
                         why, sizeof why), 0, "%s", why);
}

/* A value reference, index or derivative is an unsigned 32-bit integer:
 * "1e300" was once taken as 0 and "10.5" as 10. */
Test(fmu, value_references_are_integers_in_range)
{
    char why[512];

    cr_expect_eq(md_sed("bicycle3.xml",
                        "s/valueReference=\"16\"/valueReference=\"1e300\"/",
                        why, sizeof why), -1);
    cr_expect(strstr(why, "'steer': no valid valueReference: \"1e300\" is "
                          "not an unsigned 32-bit integer"), "%s", why);
    cr_expect_eq(md_with("valueReference=\"16\"", "valueReference=\"10.5\"",
                         why, sizeof why), -1);
    cr_expect(strstr(why, "\"10.5\" is not an unsigned 32-bit integer"), "%s",
              why);
    cr_expect_eq(md_with("valueReference=\"16\"", "valueReference=\"-1\"",
                         why, sizeof why), -1);
    cr_expect(strstr(why, "no valid valueReference"), "%s", why);
    cr_expect_eq(md_sed("bicycle3.xml",
                        "s/<Output valueReference=\"10\"/<Output "
                        "valueReference=\"1e300\"/",
                        why, sizeof why), -1);
    cr_expect(strstr(why, "an output in <ModelStructure> names no variable"),
              "%s", why);
    cr_expect_eq(md_with("<Unknown index=\"11\"", "<Unknown index=\"11.5\"",
                         why, sizeof why), -1);
    cr_expect(strstr(why, "names no variable"), "%s", why);
}

/* References are unique (FMI 3.0), or per base type with no input among
 * aliases (FMI 2.0); the message names the two variables. */
Test(fmu, shared_value_references_are_named)
{
    char why[512];

    /* the input steer given the output vx's reference */
    cr_expect_eq(md_with("name=\"steer\" valueReference=\"16\"",
                         "name=\"steer\" valueReference=\"10\"", why,
                         sizeof why), -1);
    cr_expect(strstr(why, "variables 'vx' and 'steer' share valueReference "
                          "10, and steer is an input"), "%s", why);
    cr_expect_eq(md_sed("bicycle3.xml",
                        "s/name=\"steer\" valueReference=\"16\"/name=\"steer\""
                        " valueReference=\"10\"/",
                        why, sizeof why), -1);
    cr_expect(strstr(why, "variables 'vx' and 'steer' share valueReference 10"),
              "%s", why);
    /* every reference 0: told as that, not as a dependency problem */
    cr_expect_eq(md_sed("bicycle.xml",
                        "s/valueReference=\"[0-9]*\"/valueReference=\"0\"/",
                        why, sizeof why), -1);
    cr_expect(strstr(why, "share valueReference 0"), "%s", why);
    cr_expect_eq(md_sed("bicycle3.xml",
                        "s/valueReference=\"[0-9]*\"/valueReference=\"0\"/",
                        why, sizeof why), -1);
    cr_expect(strstr(why, "share valueReference 0"), "%s", why);
    /* FMI 2.0: references are per type, aliases of one type are fine */
    cr_expect_eq(md_with("name=\"fy_rear\" valueReference=\"23\"",
                         "name=\"fy_rear\" valueReference=\"22\"", why,
                         sizeof why), 0, "%s", why);
}

/* An attribute beyond the XML reader's limit is told as that, not as the
 * error that follows from it. */
Test(fmu, an_attribute_too_long_is_told_by_its_size)
{
    char path[] = "/tmp/mmd-md-XXXXXX", why[512], x[1024];
    struct mmd_fmu_md md;
    int fd = mkstemp(path);
    FILE *f = fdopen(fd, "w");

    cr_assert(f);
    fputs("<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" "
          "guid=\"x\" description=\"", f);
    memset(x, 'x', sizeof x);
    for (int i = 0; i < 20 << 10; i++) /* 20 MiB */
        cr_assert_eq(fwrite(x, 1, sizeof x, f), sizeof x);
    fputs("\"/>\n", f);
    cr_assert_eq(fclose(f), 0);
    cr_expect_eq(mmd_fmu_md_read(&md, path, why, sizeof why), -1);
    unlink(path);
    cr_expect(strstr(why, "a value longer than 10000000 bytes"), "%s", why);
    cr_expect(!strstr(why, "Extra content"), "%s", why);
}

/* `mmd plugin check` finds nothing wrong with the FMUs through the bridge
 * (two instances on two threads, purity, buffers, the output rules). */
Test(fmu, plugin_check_passes, .timeout = 60)
{
    const char *files[] = {BICYCLE, VENDOR, FMU_DIR "bicycle3.fmu"};
    struct mmd_settings none = {0};

    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        static struct mmd_check_report rep;
        struct mmd_plugin pl;
        int failed;

        cr_assert_eq(mmd_plugin_load(&pl, files[i], err, sizeof err), 0,
                     "%s", err);
        failed = mmd_plugin_check(&pl, &none, &rep);
        if (failed)
            mmd_check_print(&rep, stderr);
        cr_expect_eq(failed, 0, "%s: %d checks failed", files[i], failed);
        /* it ran (WARN: the shared machine gave too few overlaps) */
        cr_expect(mmd_check_status_of(&rep, "thread_safe") == MMD_CHECK_PASS ||
                      mmd_check_status_of(&rep, "thread_safe") ==
                          MMD_CHECK_WARN,
                  "%s", files[i]);
        mmd_plugin_close(&pl);
    }
}

/* `mmd plugin list` lists the .fmu files on the search path with the
 * model name `plugin info` gives, and one that does not open with its
 * error, as a broken .so; the .so files on the path (the build's
 * plugins/) are listed too. */
Test(fmu, plugin_list_lists_fmus)
{
    char dir[] = "/tmp/mmd-fmu-list-XXXXXX", cmd[4096], out[16384];
    char want[4200];
    size_t len;
    FILE *p;

    cr_assert_not_null(mkdtemp(dir));
    snprintf(cmd, sizeof cmd, "cp %sbicycle.fmu %snotzip.fmu %s/", FMU_DIR,
             FMU_DIR, dir);
    cr_assert_eq(system(cmd), 0, "%s", cmd);
    snprintf(cmd, sizeof cmd, "MMD_PLUGIN_PATH=%s %s plugin list 2>&1", dir,
             BUILD_DIR "/mmd");
    cr_assert_not_null(p = popen(cmd, "r"));
    len = fread(out, 1, sizeof out - 1, p);
    out[len] = '\0';
    cr_expect_eq(pclose(p), 0, "%s", out);
    snprintf(want, sizeof want, "%s/bicycle.fmu\n", dir);
    cr_expect(strstr(out, "bicycle           fmu.bicycle") && strstr(out, want),
              "%s", out);
    snprintf(want, sizeof want, "%s/notzip.fmu: not a zip archive", dir);
    cr_expect(strstr(out, want), "%s", out);
    cr_expect(strstr(out, "org.mmd.bicycle3dof"), "%s", out);
    snprintf(cmd, sizeof cmd, "rm -r %s", dir);
    cr_assert_eq(system(cmd), 0);
}
