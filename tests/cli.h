/*
 * cli.h -- run the mmd binary as a user would, in a scratch folder of the
 * test's own, and look at what it left there; run any shell command and
 * read any file whole, for the tests that need no scratch folder.
 */
#ifndef MMD_TEST_CLI_H
#define MMD_TEST_CLI_H

#include <criterion/criterion.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "json_check.h"

#define MMD BUILD_DIR "/mmd"

/* The scratch folder (absolute) and the repository (the tests' cwd). */
static char cli_dir[] = "/tmp/mmd-cli-XXXXXX";
static char cli_repo[1024];
static int cli_json_unchecked;

static inline void cli_setup(void)
{
    cli_json_unchecked = 0;
    cr_assert_not_null(mkdtemp(cli_dir));
    cr_assert_not_null(getcwd(cli_repo, sizeof cli_repo));
}

/* Check every run.json, metrics.json, maneuver.json and study.json under
 * dir against docs/schema/ (json_check.h). */
static inline void cli_validate_json(const char *dir)
{
    (void)json_check_dir_from(cli_repo, dir);
}

/* cli_setup's teardown validates every JSON file in the scratch folder.
 * A suite that plants broken mmd files there on purpose sets up with
 * cli_setup_unchecked instead, and says why. */
static inline void cli_setup_unchecked(void)
{
    cli_setup();
    cli_json_unchecked = 1;
}

/* The default now; kept for the suites that asked for it by name. */
static inline void cli_setup_checked(void)
{
    cli_setup();
}

static inline void cli_teardown(void)
{
    char cmd[256];
    if (!cli_json_unchecked)
        json_check_teardown_from(cli_repo, cli_dir);
    snprintf(cmd, sizeof cmd, "rm -rf %s", cli_dir);
    cr_assert_eq(system(cmd), 0);
}

static inline void cli_write(const char *name, const char *text, size_t len)
{
    char path[512];
    FILE *f;

    snprintf(path, sizeof path, "%s/%s", cli_dir, name);
    f = fopen(path, "wb");
    cr_assert_not_null(f, "%s", path);
    cr_assert_eq(fwrite(text, 1, len, f), len);
    cr_assert_eq(fclose(f), 0);
}
#define cli_write_text(name, text) cli_write(name, text, strlen(text))

/* Run a shell command as written, from the tests' working folder (the
 * repository): its stdout, and its stderr too when both is set, into out
 * (at most outlen - 1 bytes, NUL-terminated).  Returns the exit code, or
 * -1 if a signal ended the command. */
static inline int cli_pipe(const char *cmd, int both, char *out,
                           size_t outlen)
{
    char full[8192];
    size_t used = 0, n;
    FILE *p;
    int status;

    cr_assert_lt(strlen(cmd), sizeof full - sizeof " 2>&1",
                 "command too long: %s", cmd);
    snprintf(full, sizeof full, "%s%s", cmd, both ? " 2>&1" : "");
    p = popen(full, "r");
    cr_assert_not_null(p, "%s", cmd);
    while (used + 1 < outlen &&
           (n = fread(out + used, 1, outlen - 1 - used, p)) > 0)
        used += n;
    out[used] = '\0';
    status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* Run `mmd ARGS` (shell words) in the scratch folder, stderr and stdout
 * into out; returns the exit code (-1 if killed). */
static inline int cli_run(const char *args, char *out, size_t outlen)
{
    char cmd[4096];

    snprintf(cmd, sizeof cmd, "cd %s && %s/" MMD " %s", cli_dir, cli_repo,
             args);
    return cli_pipe(cmd, 1, out, outlen);
}

/* The whole of the file at path (from the tests' working folder, or
 * absolute), NUL-terminated, in memory the caller frees; its length in
 * *len unless len is NULL.  NULL if the file cannot be opened. */
static inline char *cli_slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    size_t cap = 0, n = 0, got;

    if (!f)
        return NULL;
    do {
        if (cap - n < 65536) {
            cap = cap ? 2 * cap : 65536;
            buf = realloc(buf, cap);
            cr_assert_not_null(buf, "out of memory reading %s", path);
        }
        got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
    } while (got > 0);
    cr_assert(!ferror(f), "cannot read %s", path);
    fclose(f);
    buf[n] = '\0';
    if (len)
        *len = n;
    return buf;
}

/* Does scratch/NAME exist? */
static inline int cli_exists(const char *name)
{
    char path[512];
    struct stat st;

    snprintf(path, sizeof path, "%s/%s", cli_dir, name);
    return stat(path, &st) == 0;
}

/* Run a shell command in the scratch folder; its exit status. */
static inline int cli_sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

static inline int cli_sh(const char *fmt, ...)
{
    char cmd[4096], body[3800];
    va_list ap;
    int status;

    va_start(ap, fmt);
    vsnprintf(body, sizeof body, fmt, ap);
    va_end(ap);
    snprintf(cmd, sizeof cmd, "cd %s && %s", cli_dir, body);
    status = system(cmd);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* The rows of scratch/DIR/mmd.csv after the header, and run.json's
 * "points": equal for one run's set. */
static inline long cli_csv_rows(const char *dir)
{
    char path[512], line[8192];
    long n = -1;
    FILE *f;

    snprintf(path, sizeof path, "%s/%s/mmd.csv", cli_dir, dir);
    if (!(f = fopen(path, "r")))
        return -2;
    while (fgets(line, sizeof line, f))
        n++;
    fclose(f);
    return n;
}

static inline long cli_json_points(const char *dir)
{
    char path[512], buf[1 << 16], *p;
    size_t n;
    FILE *f;

    snprintf(path, sizeof path, "%s/%s/run.json", cli_dir, dir);
    if (!(f = fopen(path, "r")))
        return -2;
    n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    p = strstr(buf, "\"points\":");
    return p ? strtol(p + 9, NULL, 10) : -3;
}

#endif
