/*
 * test_docs.c -- every shell example of README.md and docs/ (*.md) runs.
 *
 * Each ```sh block is run line by line (comments and blank lines left
 * out), in a scratch folder of its own, each line by sh under a time limit,
 * and every line must exit 0.  The folder holds what the examples name:
 * build/, scenarios/, vehicles/, python/ (links to the repository's), the
 * test FMUs as car.fmu, vendor-map.ini and vendorcar.fmu
 * (build/tests/fmu/), `mmd` on PATH (the build's), Debian's python3 first
 * on PATH, and the plugin kit as `make install` leaves it (an
 * mmd-plugin.pc on PKG_CONFIG_PATH naming the repository's plugin-api.h
 * and a plugin folder of the scratch folder's own, on MMD_PLUGIN_PATH).
 *
 * A block that cannot run here (it needs a fresh machine, a cluster, ...)
 * opts out with the line
 *     <!-- doctest: skip: REASON -->
 * right before its opening fence; a skip without a reason fails.
 */
#include <criterion/criterion.h>
#include <glob.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"

/* Seconds a documented command may take (the heaviest, the speed study
 * of 26 paper-grid diagrams, takes some 20 s on the loaded 2-core
 * machine; under make san, its allocator and checks, several times that,
 * more with another suite beside it). */
#define LINE_TIMEOUT_S (strstr(BUILD_DIR, "san") ? 1500 : 300)

static int blocks_run, lines_run;

static char *trim(char *s)
{
    char *e;

    while (*s == ' ' || *s == '\t')
        s++;
    e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' ||
                     e[-1] == '\n'))
        *--e = '\0';
    return s;
}

/* The command of a line without its trailing comment (" # ..."). */
static void command_of(const char *line, char *cmd, size_t len)
{
    const char *hash = strstr(line, " #");
    size_t n = hash ? (size_t)(hash - line) : strlen(line);

    if (n >= len)
        n = len - 1;
    while (n > 0 && (*line == ' ' || *line == '\t')) {
        line++;
        n--;
    }
    memcpy(cmd, line, n);
    cmd[n] = '\0';
    trim(cmd);
}

/* A scratch folder for one block, with the paths the examples name. */
static void block_folder(char *dir, size_t len, int k)
{
    char cmd[32768];

    snprintf(dir, len, "%s/block%d", cli_dir, k);
    snprintf(cmd, sizeof cmd,
             "mkdir -p %1$s/bin %1$s/pc %1$s/plugins && cd %1$s && "
             /* build/ is this test's own build (build-san under make san),
              * so that mmd and the test FMUs it loads are built alike */
             "ln -s %2$s/" BUILD_DIR " build && ln -s %2$s/scenarios scenarios && "
             "ln -s %2$s/vehicles vehicles && ln -s %2$s/python python && "
             "ln -s %2$s/" BUILD_DIR "/mmd bin/mmd && "
             /* python3 is Debian's, which install-deps gives pandas and
              * matplotlib (docs/python.md), wherever PATH finds another */
             "{ [ ! -x /usr/bin/python3 ] || ln -s /usr/bin/python3 bin/python3; } && "
             "ln -s %2$s/" BUILD_DIR "/tests/fmu/bicycle.fmu car.fmu && "
             "ln -s %2$s/" BUILD_DIR "/tests/fmu/vendor-map.ini vendor-map.ini && "
             "ln -s %2$s/" BUILD_DIR "/tests/fmu/vendorcar.fmu vendorcar.fmu && "
             "printf '%%s\\n' 'includedir=%2$s' 'plugindir=%1$s/plugins' "
             "'templatedir=%2$s/plugins/template' '' 'Name: mmd-plugin' "
             "'Description: mmd plugin kit (test)' 'Version: 1.2' "
             "'Cflags: -I${includedir}' > pc/mmd-plugin.pc",
             dir, cli_repo);
    cr_assert_eq(system(cmd), 0, "%s", cmd);
}

/* Run one documented line in dir; its exit code, output into out. */
static int run_line(const char *dir, const char *line, char *out, size_t len)
{
    char cmd[16384], quoted[4096], *q = quoted;

    for (const char *p = line; *p && q < quoted + sizeof quoted - 5; p++)
        if (*p == '\'') {
            q = stpcpy(q, "'\\''");
        } else {
            *q++ = *p;
        }
    *q = '\0';
    snprintf(cmd, sizeof cmd,
             "cd %1$s && env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS "
             "PATH=%1$s/bin:$PATH PKG_CONFIG_PATH=%1$s/pc "
             "MMD_PLUGIN_PATH=%1$s/plugins XDG_CACHE_HOME=%1$s/cache "
             "timeout -k 5 %2$d sh -c '%3$s' </dev/null",
             dir, LINE_TIMEOUT_S, quoted);
    return cli_pipe(cmd, 1, out, len);
}

static void run_block(const char *file, int fence_line, char **lines, int n,
                      int k)
{
    static char out[1 << 16];
    char dir[1200], cmd[2000];

    block_folder(dir, sizeof dir, k);
    blocks_run++;
    for (int i = 0; i < n; i++) {
        struct timespec t0, t1;
        int rc;

        command_of(lines[i], cmd, sizeof cmd);
        if (!cmd[0] || cmd[0] == '#')
            continue;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        rc = run_line(dir, cmd, out, sizeof out);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        lines_run++;
        cr_log_info("%s:%d: %.1f s, exit %d: %s", file, fence_line + 1 + i,
                    (double)(t1.tv_sec - t0.tv_sec) +
                        1e-9 * (double)(t1.tv_nsec - t0.tv_nsec),
                    rc, cmd);
        cr_expect_eq(rc, 0, "%s:%d: `%s` exits %d:\n%s", file,
                     fence_line + 1 + i, cmd, rc,
                     strlen(out) > 3000 ? out + strlen(out) - 3000 : out);
    }
}

/* Every ```sh block of one markdown file. */
static void run_file(const char *file, int *k)
{
    char *text = cli_slurp(file, NULL), *save = NULL, *line;
    char *block[256], prev[512] = "";
    int n = -1, lineno = 0, fence = 0, skip = 0;

    cr_assert_not_null(text, "%s", file);
    /* strtok_r would fold blank lines: split by hand */
    for (line = text; line; line = save) {
        char *nl = strchr(line, '\n'), *t;

        save = nl ? nl + 1 : NULL;
        if (nl)
            *nl = '\0';
        lineno++;
        t = trim(line);
        if (n >= 0) { /* inside a block */
            if (strncmp(t, "```", 3) == 0) {
                if (!skip)
                    run_block(file, fence, block, n, (*k)++);
                n = -1;
            } else {
                cr_assert_lt(n, 256, "%s:%d: block too long", file, fence);
                block[n++] = line;
            }
        } else if (strcmp(t, "```sh") == 0 || strcmp(t, "```bash") == 0 ||
                   strcmp(t, "```shell") == 0) {
            n = 0;
            fence = lineno;
            skip = strncmp(prev, "<!-- doctest: skip", 18) == 0;
            if (skip)
                cr_expect(strncmp(prev, "<!-- doctest: skip: ", 20) == 0 &&
                              strlen(prev) > 28,
                          "%s:%d: a skipped block says why "
                          "(<!-- doctest: skip: REASON -->)", file, lineno - 1);
        }
        snprintf(prev, sizeof prev, "%s", t);
    }
    cr_expect_lt(n, 0, "%s:%d: block not closed", file, fence);
    free(text);
}

Test(docs, every_shell_example_runs, .init = cli_setup, .fini = cli_teardown,
     .timeout = 3000)
{
    glob_t g;
    int k = 0;

    run_file("README.md", &k);
    cr_assert_eq(glob("docs/*.md", 0, NULL, &g), 0);
    for (size_t i = 0; i < g.gl_pathc; i++)
        run_file(g.gl_pathv[i], &k);
    globfree(&g);
    cr_expect_geq(blocks_run, 3);
    cr_expect_geq(lines_run, 20);
}
