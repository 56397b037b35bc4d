/*
 * args.c -- the command line's one grammar (see args.h).
 */
#include "core/args.h"

#include <stdlib.h>
#include <string.h>

#include "base/log.h"
#include "base/mem.h"
#include "core/settings.h"

/* The short options that take a value, in every command: -j and -o. */
static int short_with_value(const char *a)
{
    return a[0] == '-' && (a[1] == 'j' || a[1] == 'o');
}

/* Append s (copied) to v; -1 when out of memory. */
static int push(char **v, int *n, const char *s, size_t len)
{
    v[*n] = mmd_xstrndup(s, len);
    if (!v[*n])
        return -1;
    (*n)++;
    return 0;
}

char **mmd_args_normalise(int argc, char **argv, int first, int *out_argc,
                          char *err, size_t errlen)
{
    char **v;
    int n = 0, same = 1;

    mmd_errf(err, errlen, "%s", "");
    for (int i = first; i < argc && same; i++)
        same = !(strncmp(argv[i], "--", 2) == 0 && argv[i][2] &&
                 strchr(argv[i], '=')) &&
               strcmp(argv[i], "--jobs") != 0 &&
               !(short_with_value(argv[i]) && argv[i][2]);
    if (same) {
        /* Already in the spaced form: argv itself, nothing allocated. */
        *out_argc = argc;
        return argv;
    }
    /* Each argument becomes at most two. */
    v = mmd_xcalloc(2 * (size_t)argc + 1, sizeof *v);
    if (!v)
        return NULL;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        const char *eq = strchr(a, '=');
        int rc;

        if (i < first) {
            rc = push(v, &n, a, strlen(a));
        } else if (strncmp(a, "--", 2) == 0 && a[2] && eq) {
            /* --beta=-9:9:1 */
            size_t len = (size_t)(eq - a);
            if (len == 6 && strncmp(a, "--jobs", 6) == 0)
                rc = push(v, &n, "-j", 2);
            else
                rc = push(v, &n, a, len);
            rc = rc < 0 ? rc : push(v, &n, eq + 1, strlen(eq + 1));
        } else if (strcmp(a, "--jobs") == 0) {
            rc = push(v, &n, "-j", 2);
        } else if (short_with_value(a) && a[2] == '=') {
            mmd_errf(err, errlen, "%s: a short option takes its value as "
                     "-%c %s or -%c%s", a, a[1], a + 3, a[1], a + 3);
            mmd_args_free(v, n);
            return NULL;
        } else if (short_with_value(a) && a[2]) {
            /* -j2, -oDIR */
            rc = push(v, &n, a, 2);
            rc = rc < 0 ? rc : push(v, &n, a + 2, strlen(a + 2));
        } else {
            rc = push(v, &n, a, strlen(a));
        }
        if (rc < 0) {
            mmd_args_free(v, n);
            return NULL;
        }
    }
    v[n] = NULL;
    *out_argc = n;
    return v;
}

void mmd_args_free(char **argv, int argc)
{
    if (!argv)
        return;
    for (int i = 0; i < argc; i++)
        free(argv[i]);
    free(argv);
}

void mmd_args_unknown(const char *cmd, const char *arg,
                      const char *const *known, size_t n)
{
    const char *near = mmd_nearest(arg, known, n);

    for (size_t i = 0; i < n; i++)
        if (strcmp(arg, known[i]) == 0) {
            /* known, so it came without the value it takes */
            mmd_log(MMD_LOG_ERROR, "%s needs a value (mmd %s --help lists "
                    "the options)", arg, cmd);
            return;
        }
    if (near)
        mmd_log(MMD_LOG_ERROR, "unknown option %s; did you mean %s? "
                "(mmd %s --help lists the options)", arg, near, cmd);
    else
        mmd_log(MMD_LOG_ERROR, "unknown option %s (mmd %s --help lists "
                "the options)", arg, cmd);
}
