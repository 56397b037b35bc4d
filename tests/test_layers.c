/*
 * test_layers.c -- host/ keeps its one-way layer order (host/LAYERS):
 * build/tools/layers finds no fault in the tree, and does find each kind
 * of fault planted in a copy of it (an include against the order, a
 * circle of headers, an include not written by its path, a folder that
 * LAYERS does not list).  The architecture picture in docs/ is the one
 * the tool draws from today's tree.
 */
#include <criterion/criterion.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#define LAYERS BUILD_DIR "/tools/layers"

/* `layers VERB ROOT` (ROOT relative to the repository or absolute): its
 * exit code, and what it printed in out. */
static int layers(const char *verb, const char *root, char *out, size_t len)
{
    char cmd[4096];

    snprintf(cmd, sizeof cmd, "%s/%s %s %s", cli_repo, LAYERS, verb, root);
    return cli_pipe(cmd, 1, out, len);
}

/* A copy of the repository's host/ in the scratch folder. */
static void copy_host(void)
{
    cr_assert_eq(cli_sh("cp -r %s/host %s/host", cli_repo, cli_dir), 0);
}

/* Append `line` to scratch/host/FILE; the number of the new line. */
static int plant(const char *file, const char *line)
{
    char path[1024], buf[4096];
    FILE *f;
    int n = 0;

    snprintf(path, sizeof path, "%s/host/%s", cli_dir, file);
    f = fopen(path, "r");
    cr_assert_not_null(f, "%s", path);
    while (fgets(buf, sizeof buf, f))
        n++;
    fclose(f);
    f = fopen(path, "a");
    cr_assert_not_null(f);
    fprintf(f, "%s\n", line);
    cr_assert_eq(fclose(f), 0);
    return n + 1;
}

TestSuite(layers, .init = cli_setup, .fini = cli_teardown, .timeout = 60);

Test(layers, the_tree_keeps_its_order)
{
    static char out[1 << 16];
    int rc = layers("check", cli_repo, out, sizeof out);

    cr_assert_eq(rc, 0, "%s", out);
    cr_assert_str_empty(out);
}

Test(layers, the_copy_keeps_it_too)
{
    static char out[1 << 16];

    copy_host();
    cr_assert_eq(layers("check", cli_dir, out, sizeof out), 0, "%s", out);
}

Test(layers, an_include_up_the_order_fails_with_file_and_line)
{
    static char out[1 << 16];
    char want[512];
    int line;

    copy_host();
    line = plant("base/log.c", "#include \"cli/commands.h\"");
    cr_assert_eq(layers("check", cli_dir, out, sizeof out), 1, "%s", out);
    snprintf(want, sizeof want,
             "host/base/log.c:%d: includes \"cli/commands.h\", but cli/ is "
             "above base/",
             line);
    cr_assert(strstr(out, want), "wanted '%s' in:\n%s", want, out);
    cr_assert(strstr(out, "1 fault against host/LAYERS"), "%s", out);
}

Test(layers, one_step_up_fails_too)
{
    static char out[1 << 16];

    copy_host();
    /* model/fmu is listed just below model: the bridge may not use the
     * loader that uses it. */
    plant("model/fmu/fmu.c", "#include \"model/loader.h\"");
    cr_assert_eq(layers("check", cli_dir, out, sizeof out), 1, "%s", out);
    cr_assert(strstr(out, "but model/ is above model/fmu/"), "%s", out);
}

Test(layers, a_circle_of_headers_fails)
{
    static char out[1 << 16];

    copy_host();
    cli_write_text("host/core/ring_a.h", "#include \"core/ring_b.h\"\n");
    cli_write_text("host/core/ring_b.h", "#include \"core/ring_a.h\"\n");
    cr_assert_eq(layers("check", cli_dir, out, sizeof out), 1, "%s", out);
    cr_assert(strstr(out, "closes a circle"), "%s", out);
    cr_assert(strstr(out, "host/core/ring_a.h") &&
                  strstr(out, "host/core/ring_b.h"),
              "%s", out);
}

Test(layers, a_bare_include_fails)
{
    static char out[1 << 16];
    int line;
    char want[256];

    copy_host();
    line = plant("solve/sweep.c", "#include \"log.h\"");
    cr_assert_eq(layers("check", cli_dir, out, sizeof out), 1, "%s", out);
    snprintf(want, sizeof want,
             "host/solve/sweep.c:%d: includes \"log.h\", which is no header "
             "under host/",
             line);
    cr_assert(strstr(out, want), "%s", out);
}

Test(layers, an_unlisted_folder_fails)
{
    static char out[1 << 16];

    copy_host();
    cr_assert_eq(cli_sh("mkdir -p host/extra"), 0);
    cli_write_text("host/extra/x.c", "#include \"base/log.h\"\n");
    cr_assert_eq(layers("check", cli_dir, out, sizeof out), 1, "%s", out);
    cr_assert(strstr(out, "host/extra/x.c:1: folder 'extra' is not in "
                          "host/LAYERS"),
              "%s", out);
}

Test(layers, the_picture_in_docs_is_current)
{
    static char now[1 << 17], kept[1 << 17];
    char path[1200];
    FILE *f;
    size_t n;

    cr_assert_eq(layers("svg", cli_repo, now, sizeof now), 0, "%s", now);
    snprintf(path, sizeof path, "%s/docs/architecture.svg", cli_repo);
    f = fopen(path, "r");
    cr_assert_not_null(f, "docs/architecture.svg is missing: run make docs");
    n = fread(kept, 1, sizeof kept - 1, f);
    kept[n] = '\0';
    fclose(f);
    cr_assert_str_eq(kept, now,
                     "docs/architecture.svg is stale: run make docs");
}

/* One allocation path: no host file but base/mem.c calls the C library's
 * allocators itself, so that a failure always marks the run out of
 * memory (base/mem.h). */
Test(layers, every_allocation_goes_through_base_mem)
{
    static char out[1 << 16];
    char cmd[2048];

    snprintf(cmd, sizeof cmd,
             "cd %s/host && grep -rnE "
             "'(^|[^a-zA-Z0-9_.>])(malloc|calloc|realloc|strdup|strndup)\\(' "
             "--include='*.c' --include='*.h' . | grep -v '^./base/mem.c:' "
             "| grep -vE '^[^:]+:[0-9]+: *(/\\*|//|\\*( |$|/))'",
             cli_repo);
    cli_pipe(cmd, 0, out, sizeof out);
    cr_assert_str_empty(out, "allocations outside base/mem.h's mmd_x*:\n%s",
                        out);
}
