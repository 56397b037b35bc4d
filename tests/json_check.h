/*
 * json_check.h -- check the JSON files mmd wrote into a folder against
 * docs/schema/, for any test that makes its own output folders (cli.h's
 * scratch folder uses it too).  Needs no state: the tests run from the
 * repository, where tools/validate-json is.
 */
#ifndef MMD_TEST_JSON_CHECK_H
#define MMD_TEST_JSON_CHECK_H

#include <criterion/criterion.h>
#include <dirent.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

/* Is name one of the files a schema is for (run.json, metrics.json,
 * OUTSTEM-metrics.json, maneuver.json, study.json, optimum.json)? */
static inline int json_check_named(const char *name)
{
    size_t n = strlen(name), m = strlen("-metrics.json");

    return !strcmp(name, "run.json") || !strcmp(name, "metrics.json") ||
           !strcmp(name, "maneuver.json") || !strcmp(name, "study.json") ||
           !strcmp(name, "optimum.json") ||
           (n > m && !strcmp(name + n - m, "-metrics.json"));
}

/* Does dir (links not followed) hold such a file, at most depth folders
 * down?  Saves the validator's start-up for a folder without any. */
static inline int json_check_any(const char *dir, int depth)
{
    char path[4096];
    struct dirent *e;
    struct stat st;
    DIR *d = opendir(dir);
    int found = 0;

    if (!d)
        return 0;
    while (!found && (e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (lstat(path, &st) != 0)
            continue;
        if (S_ISREG(st.st_mode))
            found = json_check_named(e->d_name);
        else if (S_ISDIR(st.st_mode) && depth > 0)
            found = json_check_any(path, depth - 1);
    }
    closedir(d);
    return found;
}

/* Check every run.json, metrics.json, maneuver.json and study.json under
 * dir against docs/schema/ (tools/validate-json, from the repository, or
 * from repo when not NULL): a file that is not valid fails the test, with
 * the file and the path in it, and makes this return -1.  A folder
 * without such files passes. */
static inline int json_check_dir_from(const char *repo, const char *dir)
{
    char cmd[4400], out[16384];
    size_t used = 0, n;
    FILE *p;
    int status;

    if (!json_check_any(dir, 8))
        return 0;
    snprintf(cmd, sizeof cmd, "'%s/tools/validate-json' --any '%s' 2>&1",
             repo && repo[0] ? repo : ".", dir);
    p = popen(cmd, "r");
    cr_assert_not_null(p, "%s", cmd);
    while (used + 1 < sizeof out &&
           (n = fread(out + used, 1, sizeof out - 1 - used, p)) > 0)
        used += n;
    out[used] = '\0';
    status = pclose(p);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
        return 0;
    cr_expect_fail("a file written does not follow its schema "
                   "(docs/schema/):\n%s", out);
    return -1;
}
#define json_check_dir(dir) json_check_dir_from(NULL, dir)

/* The same from a suite's .fini, where Criterion only prints a failed
 * expectation and still counts the test as passed: a folder that is not
 * valid is removed and the teardown crashes instead, which Criterion
 * reports and tools/run-tests counts as a failure. */
static inline void json_check_teardown_from(const char *repo, const char *dir)
{
    char cmd[4200];

    if (json_check_dir_from(repo, dir) == 0)
        return;
    cr_log_error("a file written does not follow its schema: %s", dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    (void)system(cmd);
    abort();
}
#define json_check_teardown(dir) json_check_teardown_from(NULL, dir)

#endif
