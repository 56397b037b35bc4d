/*
 * cli.h -- run the mmd binary as a user would, in a scratch folder of the
 * test's own, and look at what it left there.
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

#define MMD BUILD_DIR "/mmd"

/* The scratch folder (absolute) and the repository (the tests' cwd). */
static char cli_dir[] = "/tmp/mmd-cli-XXXXXX";
static char cli_repo[1024];

static inline void cli_setup(void)
{
    cr_assert_not_null(mkdtemp(cli_dir));
    cr_assert_not_null(getcwd(cli_repo, sizeof cli_repo));
}

static inline void cli_teardown(void)
{
    char cmd[256];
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

/* Run `mmd ARGS` (shell words) in the scratch folder, stderr and stdout
 * into out; returns the exit code (-1 if killed). */
static inline int cli_run(const char *args, char *out, size_t outlen)
{
    char cmd[4096];
    FILE *p;
    size_t n;
    int status;

    snprintf(cmd, sizeof cmd, "cd %s && %s/" MMD " %s 2>&1", cli_dir,
             cli_repo, args);
    p = popen(cmd, "r");
    cr_assert_not_null(p);
    n = fread(out, 1, outlen - 1, p);
    out[n] = '\0';
    status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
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
