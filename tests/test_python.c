/*
 * test_python.c -- the Python readers (python/mmd, docs/python.md) in
 * `make test`: their own tests (tests/python, unittest: every cell they
 * read against the files read with the csv and json modules, NaN for
 * failed points and missing cases) under Debian's python3, which
 * tools/install-deps gives pandas and matplotlib; and their colours and
 * words, which must be the style module's (host/picture/style.c, .h).
 */
#include <criterion/criterion.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "picture/style.h"

/* Debian's python3 (where install-deps puts pandas and matplotlib), not
 * whichever python3 comes first on PATH. */
static const char *python(void)
{
    return access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3"
                                                 : "python3";
}

/* The output of a shell command (at most len - 1 bytes); its exit code. */
static int run(const char *cmd, char *out, size_t len)
{
    FILE *p = popen(cmd, "r");
    size_t n = 0, got;

    cr_assert_not_null(p, "%s", cmd);
    while (n + 1 < len && (got = fread(out + n, 1, len - 1 - n, p)) > 0)
        n += got;
    out[n] = '\0';
    {
        char sink[4096];
        while (fread(sink, 1, sizeof sink, p) > 0)
            ;
    }
    return pclose(p);
}

Test(python, the_readers_tests_pass, .timeout = 240)
{
    static char out[1 << 16];
    char cmd[512];
    int rc;

    snprintf(cmd, sizeof cmd,
             "MMD_BUILD=%s %s -m unittest discover -s tests/python 2>&1",
             BUILD_DIR, python());
    rc = run(cmd, out, sizeof out);
    cr_expect_eq(rc, 0, "%s:\n%s", cmd, out);
    cr_log_info("%s", strstr(out, "Ran ") ? strstr(out, "Ran ") : out);
}

/* python/mmd/style.py's tables, as CSS, equal mmd_style_css()'s. */
Test(python, colours_are_the_styles)
{
    char want[4096], got[4096], cmd[512];

    cr_assert_lt(mmd_style_css(want, sizeof want), sizeof want);
    snprintf(cmd, sizeof cmd,
             "%s -c 'import sys; sys.path.insert(0, \"python\"); "
             "import mmd.style as s; print(s.css(), end=\"\")' 2>&1",
             python());
    cr_assert_eq(run(cmd, got, sizeof got), 0, "%s: %s", cmd, got);
    cr_expect_str_eq(got, want);
}

/* style.py's WORDS equal style.h's MMD_WORD_* (the name after MMD_WORD_,
 * in lower case), every one of them. */
Test(python, words_are_the_styles)
{
    static const struct {
        const char *name, *text;
    } words[] = {
        {"ay", MMD_WORD_AY},       {"ax", MMD_WORD_AX},
        {"cn", MMD_WORD_CN},       {"delta_lines", MMD_WORD_DELTA_LINES},
        {"beta_lines", MMD_WORD_BETA_LINES},
        {"trim", MMD_WORD_TRIM},   {"front", MMD_WORD_FRONT},
        {"rear", MMD_WORD_REAR},   {"maxay", MMD_WORD_MAXAY},
        {"maneuver", MMD_WORD_MANEUVER},
        {"time", MMD_WORD_TIME},   {"x", MMD_WORD_X},
        {"y", MMD_WORD_Y},
    };
    char line[512], got[4096], cmd[512], defines[64];
    size_t n = sizeof words / sizeof words[0], lines = 0;

    snprintf(cmd, sizeof cmd,
             "%s -c 'import sys; sys.path.insert(0, \"python\"); "
             "import mmd.style as s; "
             "print(\"\".join(\"%%s=%%s\\n\" %% kv for kv in s.WORDS.items()), "
             "end=\"\")' 2>&1",
             python());
    got[0] = '\n'; /* every line then starts after a newline */
    cr_assert_eq(run(cmd, got + 1, sizeof got - 1), 0, "%s: %s", cmd, got + 1);
    for (const char *p = got + 1; *p; p++)
        lines += *p == '\n';
    cr_expect_eq(lines, n, "style.py has %zu words, style.h %zu:\n%s", lines,
                 n, got);
    for (size_t i = 0; i < n; i++) {
        snprintf(line, sizeof line, "\n%s=%s\n", words[i].name,
                 words[i].text);
        cr_expect_not_null(strstr(got, line), "style.py lacks %s", line + 1);
    }
    /* and the table above lists every MMD_WORD_ of style.h */
    cr_assert_eq(run("grep -c '^#define MMD_WORD_' host/picture/style.h",
                     defines, sizeof defines), 0);
    cr_expect_eq((size_t)atoi(defines), n,
                 "style.h has %s MMD_WORD_ strings, this test %zu", defines, n);
}
