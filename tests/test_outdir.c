/*
 * test_outdir.c -- an output folder always holds one complete run: no
 * stale files of an earlier run, the old set kept whole when a run fails,
 * runs out of disk or is killed, no temporaries left, one run at a time
 * (exit 5 for the second) and no lock file left beside it, nested folders
 * switched with their parent.
 */
#include <dirent.h>
#include <fcntl.h>

#include "base/atomic.h"
#include "core/diagram.h"

#include "cli.h"
#include "core/status.h"
#include "run/run.h"

TestSuite(outdir, .init = cli_setup_checked, .fini = cli_teardown);

#define SMALL "--steer -1:1:1 --beta -1:1:1 -q -j 1"     /* 9 points     */
#define OTHER "--steer -2:2:1 --beta -2:2:1 -q -j 1"     /* 25 points    */
/* Long enough to be caught in the sweep (14,661 points, ~1 s on one
 * thread here), small enough to keep the suite fast. */
#define LONG "--steer -20:20:0.5 --beta -9:9:0.1 -q -j 1 --no-plot"

/* Entries of scratch/DIR (or the scratch folder) that a finished run must
 * not leave: aside folders and temporary files. */
static int leftovers(const char *dir, char *names, size_t len)
{
    char path[600];
    DIR *d;
    struct dirent *e;
    int n = 0;

    snprintf(path, sizeof path, "%s/%s", cli_dir, dir);
    names[0] = '\0';
    if (!(d = opendir(path)))
        return 0;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".mmd-new-") || strstr(e->d_name, ".mmd-old-") ||
            strstr(e->d_name, ".tmp.") || strstr(e->d_name, ".mmd-lock")) {
            n++;
            strncat(names, e->d_name, len - strlen(names) - 2);
            strcat(names, " ");
        }
    closedir(d);
    return n;
}

static void expect_one_run(const char *dir, long points)
{
    char names[1024];

    cr_expect_eq(cli_json_points(dir), points, "%s: run.json", dir);
    cr_expect_eq(cli_csv_rows(dir), points, "%s: mmd.csv", dir);
    cr_expect_eq(leftovers(".", names, sizeof names), 0, "left: %s", names);
    cr_expect_eq(leftovers(dir, names, sizeof names), 0, "left: %s", names);
}

Test(outdir, a_later_run_leaves_no_files_of_an_earlier_one)
{
    char out[8192];

    cr_assert_eq(cli_run("diagram " SMALL " --method both -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cr_assert(cli_exists("o/mmd.png") && cli_exists("o/crosscheck.csv"));
    cr_assert_eq(cli_run("diagram " OTHER " --no-plot -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cr_expect(!cli_exists("o/mmd.png"), "pictures of the earlier run stayed");
    cr_expect(!cli_exists("o/mmd.svg"));
    cr_expect(!cli_exists("o/crosscheck.csv"), "crosscheck.csv stayed");
    cr_expect(cli_exists("o/metrics.json"));
    expect_one_run("o", 25);
    /* mmd plot redraws in place through the same switch. */
    cr_assert_eq(cli_run("plot o", out, sizeof out), MMD_EXIT_OK, "%s", out);
    cr_expect(cli_exists("o/mmd.png") && cli_exists("o/mmd.svg"));
    expect_one_run("o", 25);
}

/* No point converges in 0.01 s: exit 4 with the new tables, and nothing
 * of the old run (its metrics and pictures) beside them. */
Test(outdir, a_run_without_converged_points_replaces_the_whole_set)
{
    char out[8192];

    cr_assert_eq(cli_run("diagram " SMALL " -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cr_assert_eq(cli_run("diagram " OTHER " -o o --set controller.t_max=0.01",
                         out, sizeof out), MMD_EXIT_MODEL, "%s", out);
    expect_one_run("o", 25);
    cr_expect(!cli_exists("o/metrics.json"), "metrics.json of the old run");
    cr_expect(!cli_exists("o/mmd.png"), "mmd.png of the old run");
}

/* A run that fails before writing (the model cannot be set up) keeps the
 * old set as it was. */
Test(outdir, a_failed_run_keeps_the_old_set)
{
    char out[8192];

    cr_assert_eq(cli_run("diagram " SMALL " --no-plot -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cr_assert_eq(cli_run("diagram " OTHER " -o o --model no_such_model", out,
                         sizeof out), MMD_EXIT_PLUGIN, "%s", out);
    expect_one_run("o", 9);
}

/* -o never deletes a folder mmd did not write. */
Test(outdir, a_folder_of_other_files_is_not_replaced)
{
    char out[8192];

    cr_assert_eq(cli_sh("mkdir -p mine && echo keep > mine/notes.txt"), 0);
    cr_expect_eq(cli_run("diagram " SMALL " -o mine", out, sizeof out),
                 MMD_EXIT_IO, "%s", out);
    cr_expect(strstr(out, "not replacing it"), "%s", out);
    cr_expect(cli_exists("mine/notes.txt"));
    cr_expect(!cli_exists("mine/mmd.csv"));
    cr_expect_eq(cli_run("diagram " SMALL " -o .", out, sizeof out),
                 MMD_EXIT_IO, "%s", out);
    cr_expect(strstr(out, "name a folder of its own"), "%s", out);
}

/* Two runs into one -o: the second is refused while the first holds the
 * folder, and the folder holds the first run, whole. */
Test(outdir, a_second_run_into_a_folder_in_use_is_refused)
{
    char out[8192], rc2[16] = "", rc1[16] = "";
    FILE *f;

    cr_assert_eq(cli_sh("(%s/" MMD " diagram " LONG " -o o & a=$!; n=0; "
                        "until ls -A | grep -q '^\\.o\\.mmd-new-'; do "
                        "n=$((n+1)); [ $n -gt 1000 ] && break; sleep 0.01; done; "
                        "%s/" MMD " diagram " SMALL " --no-plot -o o "
                        ">second.txt 2>&1; echo $? >second.rc; wait $a; "
                        "echo $? >first.rc)", cli_repo, cli_repo), 0);
    f = fopen(strcat(strcpy((char[600]){0}, cli_dir), "/second.rc"), "r");
    cr_assert(f && fgets(rc2, sizeof rc2, f));
    fclose(f);
    f = fopen(strcat(strcpy((char[600]){0}, cli_dir), "/first.rc"), "r");
    cr_assert(f && fgets(rc1, sizeof rc1, f));
    fclose(f);
    cr_expect_eq(atoi(rc1), MMD_EXIT_OK);
    cr_expect_eq(atoi(rc2), MMD_EXIT_IO, "second run: exit %s", rc2);
    cr_expect_eq(cli_sh("grep -q 'being written by another mmd run' second.txt"),
                 0);
    expect_one_run("o", 81 * 181);
    /* Free again: the next run goes in. */
    cr_expect_eq(cli_run("diagram " SMALL " --no-plot -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    expect_one_run("o", 9);
}

/* A run killed in the middle (SIGKILL: no handler can run) leaves the old
 * set whole at o; its aside folder is removed by the next run. */
static void killed_by(const char *sig, int old_set_kept)
{
    char out[8192], names[1024];

    cr_assert_eq(cli_run("diagram " SMALL " --no-plot -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cr_assert_eq(cli_sh("(%s/" MMD " diagram " LONG " -o o & a=$!; n=0; "
                        "until ls -A | grep -q '^\\.o\\.mmd-new-'; do "
                        "n=$((n+1)); [ $n -gt 1000 ] && break; sleep 0.01; done; "
                        "sleep 0.1; kill -%s $a; wait $a; true) 2>/dev/null", cli_repo,
                        sig), 0);
    if (old_set_kept) { /* its aside folder is still there: not checked */
        cr_expect_eq(cli_json_points("o"), 9);
        cr_expect_eq(cli_csv_rows("o"), 9);
    }
    else /* a run that handles the signal may write its set: one, whole */
        cr_expect_eq(cli_json_points("o"), cli_csv_rows("o"));
    cr_assert_eq(cli_run("diagram " OTHER " --no-plot -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    expect_one_run("o", 25);
    cr_expect_eq(leftovers(".", names, sizeof names), 0, "%s", names);
}

Test(outdir, a_killed_run_leaves_the_old_set_and_no_temporaries)
{
    killed_by("KILL", 1);
}

Test(outdir, an_interrupted_run_leaves_one_complete_set)
{
    killed_by("INT", 0);
}

/* A full filesystem (a 256 kB tmpfs in a mount namespace of its own): the
 * run that does not fit fails with exit 5, the folder keeps the earlier
 * run whole, and no temporary is left. */
Test(outdir, a_full_disk_keeps_the_old_set_and_leaves_nothing)
{
    char res[600], line[4096] = "", out[8192];
    int rc;
    FILE *f;

    snprintf(res, sizeof res, "%s/res", cli_dir);
    cr_assert_eq(mkdir(res, 0755), 0);
    cr_assert_eq(cli_sh("mkdir mnt"), 0);
    rc = cli_sh("unshare -m sh -c 'mount -t tmpfs -o size=256k mmdtest mnt "
                ">res/mount.txt 2>&1 || exit 77; cd mnt; "
                "%s/" MMD " diagram " SMALL " --no-plot -o o >../res/1.txt 2>&1; "
                "echo $? >../res/1.rc; "
                "%s/" MMD " diagram --steer -20:20:2 --beta -9:9:0.2 -q -j 1 "
                "--no-plot -o o >../res/2.txt 2>&1; echo $? >../res/2.rc; "
                "cp -r o ../res/o; ls -A >../res/top.txt; "
                "find . -name \"*.tmp.*\" -o -name \".*mmd-new*\" >../res/left.txt' "
                ">res/unshare.txt 2>&1",
                cli_repo, cli_repo);
    if (rc != 0) {
        f = fopen(strcat(strcpy((char[700]){0}, res), rc == 77 ? "/mount.txt"
                                                                : "/unshare.txt"),
                  "r");
        if (f) {
            if (!fgets(line, sizeof line, f))
                line[0] = '\0';
            fclose(f);
        }
        /* printf, not cr_log_warn: Criterion 2.4 exits 1 after a warning,
         * and a skip is not a failure. */
        printf("test_outdir: full-disk test skipped: cannot mount a tmpfs "
               "(%s)\n", line);
        cr_skip_test("cannot mount a tmpfs: %s", line);
    }
    cr_assert_eq(cli_sh("test \"$(cat res/1.rc)\" = 0"), 0);
    cr_expect_eq(cli_sh("test \"$(cat res/2.rc)\" = %d", MMD_EXIT_IO), 0);
    cr_expect_eq(cli_sh("grep -q 'No space left' res/2.txt"), 0);
    expect_one_run("res/o", 9);
    cr_expect_eq(cli_sh("test ! -s res/left.txt"), 0, "temporaries left");
    cr_expect_eq(cli_sh("grep -c mmd-new res/top.txt >/dev/null"), 1);
    (void)out;
}

/* The multi-model scenario's DIR/<model>/ folders and the comparison in
 * DIR switch in as one set; a later --no-plot run leaves no picture in
 * any of them, and a compare of DIR's own subfolders into DIR keeps them. */
Test(outdir, nested_folders_switch_with_their_parent)
{
    char out[8192], args[2048];
    const char *pics[] = {"f/compare.png", "f/bicycle3dof/mmd.png",
                          "f/multibody14/mmd.svg"};

    snprintf(args, sizeof args, "diagram %s/scenarios/fidelity-70kph.ini "
             "--steer -1:1:1 --beta -1:1:1 -q -j 1 -o f", cli_repo);
    cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_OK, "%s", out);
    for (size_t k = 0; k < 3; k++)
        cr_assert(cli_exists(pics[k]), "%s", pics[k]);
    strcat(args, " --no-plot --beta -2:2:1");
    cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_OK, "%s", out);
    for (size_t k = 0; k < 3; k++)
        cr_expect(!cli_exists(pics[k]), "%s stayed", pics[k]);
    expect_one_run("f/bicycle3dof", 15);
    expect_one_run("f/multibody14", 15);
    cr_expect(cli_exists("f/compare.csv"));
    cr_assert_eq(cli_run("compare f/bicycle3dof f/multibody14 -o f --no-plot",
                         out, sizeof out), MMD_EXIT_OK, "%s", out);
    expect_one_run("f/bicycle3dof", 15);
    expect_one_run("f/multibody14", 15);
}

/* A multi-model scenario names each model's folder by the model's
 * descriptor name, whatever path named the model: a relative path with
 * "..", an absolute path and a symbolic link of another name all land in
 * out/<name>/, two models of one name in name and name-2, and nothing is
 * written outside out/. */
Test(outdir, model_folders_are_named_by_the_model_inside_the_folder)
{
    char out[8192], names[1024], listing[4096];

    cr_assert_eq(cli_sh("mkdir -p lib sc && cp %s/" BUILD_DIR "/plugins/"
                        "bicycle3dof.so lib/vendor.so && ln -s %s/" BUILD_DIR
                        "/tests/plugins/peaked.so lib/link.so && "
                        "printf '[scenario]\nmodels = ../lib/vendor.so "
                        "bicycle3dof %s/lib/link.so\n' > sc/s.ini && "
                        "touch .before && sleep 0.01",
                        cli_repo, cli_repo, cli_dir), 0);
    cr_assert_eq(cli_run("diagram sc/s.ini " SMALL " --no-plot -o out", out,
                         sizeof out), MMD_EXIT_OK, "%s", out);
    expect_one_run("out/bicycle3dof", 9);
    expect_one_run("out/bicycle3dof-2", 9);
    expect_one_run("out/peaked", 9);
    cr_expect(cli_exists("out/compare.csv"));
    cr_expect(!cli_exists("lib/vendor.so/mmd.csv") && !cli_exists("out/lib"));
    /* Nothing new outside out/ (and no lock file beside it). */
    cr_assert_eq(cli_pipe(strcat(strcat(strcpy((char[4200]){0}, "cd "),
                                        cli_dir),
                                 " && find . -mindepth 1 -newer .before "
                                 "-not -path './out' -not -path './out/*'"),
                          1, listing, sizeof listing), 0);
    cr_expect_str_eq(listing, "", "written outside out/: %s", listing);
    cr_expect_eq(leftovers(".", names, sizeof names), 0, "left: %s", names);
}

/* The folder name is one plain component whatever the name holds. */
Test(outdir, a_model_folder_name_is_one_safe_component)
{
    const char *taken[] = {"car", "car-2"};
    char f[128];

    mmd_run_model_folder("../../etc", NULL, 0, f, sizeof f);
    cr_expect_str_eq(f, "_._.._etc");
    mmd_run_model_folder("/abs/car", NULL, 0, f, sizeof f);
    cr_expect_str_eq(f, "_abs_car");
    mmd_run_model_folder(".hidden", NULL, 0, f, sizeof f);
    cr_expect_str_eq(f, "_hidden");
    mmd_run_model_folder("Vendor Car 2.0", NULL, 0, f, sizeof f);
    cr_expect_str_eq(f, "Vendor_Car_2.0");
    mmd_run_model_folder("", NULL, 0, f, sizeof f);
    cr_expect_str_eq(f, "model");
    mmd_run_model_folder("car", taken, 1, f, sizeof f);
    cr_expect_str_eq(f, "car-2");
    mmd_run_model_folder("car", taken, 2, f, sizeof f);
    cr_expect_str_eq(f, "car-3");
}

/* -o naming a symbolic link to a folder is refused (it is not a folder
 * mmd can replace whole), and the folder it points to is left as it was. */
Test(outdir, an_output_folder_that_is_a_link_is_refused)
{
    char out[8192];

    cr_assert_eq(cli_sh("mkdir elsewhere && echo keep > elsewhere/k.txt && "
                        "ln -s elsewhere o"), 0);
    cr_expect_eq(cli_run("diagram " SMALL " --no-plot -o o", out, sizeof out),
                 MMD_EXIT_IO, "%s", out);
    cr_expect(strstr(out, "not a folder"), "%s", out);
    cr_expect(cli_exists("elsewhere/k.txt") && !cli_exists("elsewhere/mmd.csv"));
}

/* A manoeuvre's DIR/mmd/ is part of its set; --mmd DIR/mmd -o DIR keeps
 * it in the new set. */
Test(outdir, a_maneuver_keeps_its_mmd_inside_its_folder)
{
    char out[8192], args[2048];

    snprintf(args, sizeof args, "maneuver %s/scenarios/step-steer-70kph.ini "
             "--model bicycle3dof --steer -4:4:4 --beta -2:2:2 -q -j 1 "
             "--no-plot -o m", cli_repo);
    cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_OK, "%s", out);
    expect_one_run("m/mmd", 9);
    cr_expect(cli_exists("m/trajectory.csv"));
    strcat(args, " --mmd m/mmd");
    cr_assert_eq(cli_run(args, out, sizeof out), MMD_EXIT_OK, "%s", out);
    expect_one_run("m/mmd", 9);
    cr_expect(cli_exists("m/trajectory.csv") && cli_exists("m/ssab.json"));
}

/* A reader that opened the folder before a switch reads the old run or
 * fails (the old set is deleted), never the new run's files: it cannot mix
 * one run's run.json with another's mmd.csv. */
Test(outdir, a_reader_holding_the_folder_never_mixes_runs)
{
    char out[8192], path[600], err[1024];
    struct mmd_diagram d;
    int fd;

    cr_assert_eq(cli_run("diagram " SMALL " --no-plot -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    snprintf(path, sizeof path, "%s/o", cli_dir);
    fd = open(path, O_RDONLY | O_DIRECTORY);
    cr_assert_geq(fd, 0);
    cr_assert_eq(mmd_diagram_readat(&d, fd, path, err, sizeof err), 0, "%s", err);
    cr_expect_eq(d.n_steer * d.n_beta, 9);
    mmd_diagram_free(&d);
    cr_assert_eq(cli_run("diagram " OTHER " --no-plot -o o", out, sizeof out),
                 MMD_EXIT_OK, "%s", out);
    cr_expect_eq(mmd_diagram_readat(&d, fd, path, err, sizeof err), -1,
                 "read the folder of the new run through the old handle");
    close(fd);
    cr_assert_eq(mmd_diagram_read(&d, path, err, sizeof err), 0, "%s", err);
    cr_expect_eq(d.n_steer * d.n_beta, 25);
    mmd_diagram_free(&d);
}

/* A file committed inside a folder written aside is complete at its name
 * at once; it reaches the disk with the whole folder (one
 * mmd_atomic_sync_tree before the switch, not an fsync per file), and a
 * tree that cannot be synced says which path. */
Test(outdir, files_written_aside_reach_the_disk_with_their_folder)
{
    char aside[600], path[700], err[4500], got[64] = "";
    FILE *fp;

    snprintf(aside, sizeof aside, "%s/aside", cli_dir);
    cr_assert_eq(mkdir(aside, 0755), 0);
    snprintf(path, sizeof path, "%s/sub", aside);
    cr_assert_eq(mkdir(path, 0755), 0);
    mmd_atomic_defer_sync(aside);
    snprintf(path, sizeof path, "%s/sub/a.txt", aside);
    cr_assert_eq(mmd_atomic_write_string(path, "one run\n", err, sizeof err),
                 0, "%s", err);
    mmd_atomic_defer_sync(NULL);
    cr_assert_not_null(fp = fopen(path, "r"));
    cr_expect_not_null(fgets(got, sizeof got, fp));
    fclose(fp);
    cr_expect_str_eq(got, "one run\n");
    cr_expect_eq(mmd_atomic_sync_tree(aside, err, sizeof err), 0, "%s", err);
    snprintf(path, sizeof path, "%s/gone", aside);
    cr_expect_eq(mmd_atomic_sync_tree(path, err, sizeof err), -1);
    cr_expect(strstr(err, path) && strstr(err, "No such file"), "%s", err);
}
