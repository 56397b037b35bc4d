/*
 * test_standalone.c -- the repository stands on its own: no file of it and
 * no text `mmd plugin info` prints for a shipped model refers to material
 * outside the repository, and every section reference into docs/models.md
 * names a section that exists.
 *
 * Outside references are the developers' research folder beside the
 * clone (a parent-relative path to it, its data/ and notes/ subfolders,
 * the names of its note and tire-reference files), absolute paths of the
 * development machine, and a reference to a models file other than
 * docs/models.md (a bare one, with no folder, meant the research notes).
 * The files are those git tracks when git and a .git are there, otherwise
 * every file under the root but build outputs, so the test also runs in a
 * clone or tarball on a machine without git.  The patterns below are spelt
 * in pieces so this file does not match itself.
 */
#include <criterion/criterion.h>
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"

#define MODELS_DOC "docs/models.md"
#define MMD BUILD_DIR "/mmd"

static const char *const outside[] = {
    ".." "/shared", /* the research folder, parent-relative */
    "shared" "/data", "shared" "/notes", /* its subfolders */
    "REFERENCE" ".md", "SOURCE" ".md", /* its tire notes */
    "notes" "/libraries", "notes" "/performance", "notes" "/style",
    "notes" "/fmi", "notes" "/distributed", /* its other notes */
    "/wo" "rk/",    /* absolute paths of the development machine (last) */
};

/* ---- a growing list of strings -------------------------------------- */

struct list {
    char **v;
    size_t n, cap;
};

static void list_add(struct list *l, const char *s)
{
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 64;
        l->v = realloc(l->v, l->cap * sizeof *l->v);
        cr_assert(l->v, "realloc");
    }
    l->v[l->n] = strdup(s);
    cr_assert(l->v[l->n], "strdup");
    l->n++;
}

static void list_free(struct list *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

/* ---- the sections of docs/models.md ---------------------------------- */

/* Every "## N " and "### N.M " heading number, as "N" and "N.M". */
static void read_sections(struct list *sections)
{
    FILE *f = fopen(MODELS_DOC, "r");
    char line[1024];

    cr_assert(f, "fopen %s: %s", MODELS_DOC, strerror(errno));
    while (fgets(line, sizeof line, f)) {
        char *p = line, num[32];
        size_t n = 0;

        if (strncmp(p, "## ", 3) == 0)
            p += 3;
        else if (strncmp(p, "### ", 4) == 0)
            p += 4;
        else
            continue;
        while ((p[n] >= '0' && p[n] <= '9') || p[n] == '.')
            n++;
        if (n == 0 || n >= sizeof num || p[n] != ' ')
            continue;
        memcpy(num, p, n);
        num[n] = '\0';
        list_add(sections, num);
    }
    cr_assert(!ferror(f), "read %s", MODELS_DOC);
    fclose(f);
}

static int has_section(const struct list *sections, const char *num)
{
    for (size_t i = 0; i < sections->n; i++)
        if (strcmp(sections->v[i], num) == 0)
            return 1;
    return 0;
}

/* ---- the matcher ----------------------------------------------------- */

/* Appends "WHERE:LINE: why" to bad for every outside reference in text
 * (len bytes, not necessarily terminated), and for every
 * "docs/models.md §N" whose section does not exist.  paths_ok: absolute
 * paths are the user's own (a program's output), not a reference. */
static void scan(const char *where, const char *text, size_t len,
                 int paths_ok, const struct list *sections, struct list *bad)
{
    static const char doc[] = MODELS_DOC, name[] = "models" ".md";
    static const char sect[] = "\xc2\xa7"; /* U+00A7 SECTION SIGN, UTF-8 */
    char msg[512];
    size_t line = 1;

    for (size_t i = 0; i < len; i++) {
        const char *p = text + i, *why = NULL;
        size_t rest = len - i, skip = 0;

        if (*p == '\n') {
            line++;
            continue;
        }
        for (size_t k = 0; k < sizeof outside / sizeof outside[0]; k++)
            if (!why && rest >= strlen(outside[k]) &&
                memcmp(p, outside[k], strlen(outside[k])) == 0 &&
                !(paths_ok && k == sizeof outside / sizeof outside[0] - 1)) {
                why = outside[k];
                skip = strlen(outside[k]);
            }
        if (!why && rest >= sizeof name - 1 &&
            memcmp(p, name, sizeof name - 1) == 0) {
            size_t pre = sizeof doc - sizeof name; /* strlen("docs/") */

            if (i < pre || memcmp(p - pre, doc, pre) != 0) {
                why = "a models" ".md that is not " MODELS_DOC;
                skip = sizeof name - 1;
            }
        }
        if (!why && rest >= sizeof doc - 1 &&
            memcmp(p, doc, sizeof doc - 1) == 0) {
            const char *q = p + sizeof doc - 1, *end = text + len;
            char num[32];
            size_t n = 0;

            while (q < end && (*q == ' ' || *q == '`'))
                q++;
            if (end - q >= 2 && memcmp(q, sect, 2) == 0) {
                q += 2;
                while (q + n < end && n < sizeof num - 1 &&
                       ((q[n] >= '0' && q[n] <= '9') || q[n] == '.'))
                    n++;
                while (n > 0 && q[n - 1] == '.') /* a full stop */
                    n--;
                memcpy(num, q, n);
                num[n] = '\0';
                if (n > 0 && !has_section(sections, num)) {
                    snprintf(msg, sizeof msg,
                             "%s:%zu: " MODELS_DOC " has no section '%s'",
                             where, line, num);
                    list_add(bad, msg);
                }
            }
        }
        if (why) {
            size_t a = i, b = i;

            while (a > 0 && text[a - 1] != '\n' && i - a < 60)
                a--;
            while (b < len && text[b] != '\n' && b - i < 60)
                b++;
            snprintf(msg, sizeof msg, "%s:%zu: refers outside (%s): %.*s",
                     where, line, why, (int)(b - a), text + a);
            list_add(bad, msg);
            i += skip - 1; /* one hit per reference */
        }
    }
}

static void report(const struct list *bad, const char *what)
{
    for (size_t i = 0; i < bad->n && i < 40; i++)
        cr_log_error("%s", bad->v[i]);
    cr_expect_eq(bad->n, 0, "%zu outside or dangling references in %s "
                 "(the first 40 above)", bad->n, what);
}

/* ---- the files of the repository ------------------------------------ */

static int git_lists(struct list *files)
{
    FILE *p;
    char buf[4096];
    size_t n = 0;
    int c;

    if (system("git rev-parse --is-inside-work-tree >/dev/null 2>&1") != 0)
        return 0;
    p = popen("git ls-files -z", "r");
    cr_assert(p, "popen git ls-files: %s", strerror(errno));
    while ((c = getc(p)) != EOF) {
        cr_assert(n < sizeof buf - 1, "a tracked path longer than %zu",
                  sizeof buf);
        buf[n++] = (char)c;
        if (c == '\0') {
            list_add(files, buf);
            n = 0;
        }
    }
    cr_assert_eq(pclose(p), 0, "git ls-files failed");
    return 1;
}

/* No git: every file under dir but .git and build outputs. */
static void walk(const char *dir, struct list *files)
{
    DIR *d = opendir(dir);
    struct dirent *e;

    cr_assert(d, "opendir %s: %s", dir, strerror(errno));
    while ((e = readdir(d))) {
        char path[4096];
        struct stat st;

        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        if (strcmp(dir, ".") == 0)
            snprintf(path, sizeof path, "%s", e->d_name);
        else
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (strcmp(path, ".git") == 0 || strcmp(path, BUILD_DIR) == 0 ||
            strcmp(path, "build") == 0 || strcmp(path, "build-san") == 0 ||
            strcmp(path, "out") == 0)
            continue;
        cr_assert_eq(lstat(path, &st), 0, "lstat %s: %s", path,
                     strerror(errno));
        if (S_ISDIR(st.st_mode))
            walk(path, files);
        else if (S_ISREG(st.st_mode))
            list_add(files, path);
    }
    closedir(d);
}

static int listed(const struct list *files, const char *path)
{
    for (size_t i = 0; i < files->n; i++)
        if (strcmp(files->v[i], path) == 0)
            return 1;
    return 0;
}

/* ---- tests ---------------------------------------------------------- */

Test(standalone, the_matcher_catches_each_kind)
{
    static const char *const planted[] = {
        "see .." "/shared" "/data/tires",
        "(shared" "/notes" "/x.md)",
        "from shared" "/data/tires",
        "the table in REFERENCE" ".md",
        "see notes" "/libraries.md",
        "path /wo" "rk/main/vehicles",
        "values of models" ".md \xc2\xa7" "4",
        "(models" ".md section 4)",
        "a comment citing " MODELS_DOC " \xc2\xa7" "9.9, which is not there",
    };
    static const char *const clean[] = {
        "the figures of " MODELS_DOC " \xc2\xa7" "4.3.",
        "Pacejka \xc2\xa7" "4.3.2 (a book, not ours)",
        "`" MODELS_DOC "` \xc2\xa7" "1.2, \xc2\xa7" "1.3",
        "data/shared and notes/shared, read the other way round",
    };
    struct list sections = {0}, bad = {0};

    read_sections(&sections);
    cr_assert(has_section(&sections, "4") && has_section(&sections, "4.3"),
              MODELS_DOC " should have sections 4 and 4.3");
    for (size_t i = 0; i < sizeof planted / sizeof planted[0]; i++) {
        scan("planted", planted[i], strlen(planted[i]), 0, &sections, &bad);
        cr_expect_eq(bad.n, i + 1, "missed: %s", planted[i]);
        if (bad.n != i + 1)
            break;
    }
    list_free(&bad);
    for (size_t i = 0; i < sizeof clean / sizeof clean[0]; i++) {
        scan("clean", clean[i], strlen(clean[i]), 0, &sections, &bad);
        cr_expect_eq(bad.n, 0, "flagged: %s (%s)", clean[i],
                     bad.n ? bad.v[0] : "");
        list_free(&bad);
    }
    list_free(&sections);
}

Test(standalone, no_file_refers_outside)
{
    struct list files = {0}, sections = {0}, bad = {0};
    int git = git_lists(&files);

    if (!git)
        walk(".", &files);
    /* Something to check, or the test would pass on nothing. */
    cr_assert(listed(&files, "README.md") && listed(&files, "Makefile") &&
              listed(&files, MODELS_DOC) && files.n > 50,
              "only %zu files found (%s)", files.n,
              git ? "git ls-files" : "walk");
    read_sections(&sections);
    for (size_t i = 0; i < files.n; i++) {
        size_t len = 0;
        /* NULL: deleted in the working tree but still tracked */
        char *text = cli_slurp(files.v[i], &len);

        if (text)
            scan(files.v[i], text, len, 0, &sections, &bad);
        free(text);
    }
    report(&bad, git ? "the tracked files" : "the files");
    list_free(&bad);
    list_free(&sections);
    list_free(&files);
}

Test(standalone, plugin_info_refers_inside)
{
    struct list sections = {0}, bad = {0};
    DIR *d = opendir("plugins");
    struct dirent *e;
    int models = 0;

    cr_assert(d, "opendir plugins: %s", strerror(errno));
    read_sections(&sections);
    while ((e = readdir(d))) {
        char cmd[1024], where[300], *text = NULL;
        size_t len = 0;
        FILE *p;

        /* The Makefile's list: every plugins/ folder but common/. */
        if (e->d_name[0] == '.' || strcmp(e->d_name, "common") == 0)
            continue;
        snprintf(cmd, sizeof cmd, MMD " plugin info " BUILD_DIR
                 "/plugins/%s.so 2>&1", e->d_name);
        p = popen(cmd, "r");
        cr_assert(p, "popen %s: %s", cmd, strerror(errno));
        {
            size_t cap = 0, got;
            do {
                if (cap - len < 4097) {
                    cap = cap ? 2 * cap : 65536;
                    text = realloc(text, cap);
                    cr_assert(text, "realloc");
                }
                got = fread(text + len, 1, cap - len, p);
                len += got;
            } while (got > 0);
        }
        cr_expect_eq(pclose(p), 0, "%s failed: %.*s", cmd, (int)len, text);
        /* It printed the model's parameters, not an error. */
        text[len] = '\0'; /* the loop leaves room */
        cr_expect(len > 500 && strstr(text, "vehicle."),
                  "%s printed little: %.*s", cmd, (int)len, text);
        snprintf(where, sizeof where, "mmd plugin info %s", e->d_name);
        /* It prints the plugin's own (absolute) file name: paths_ok. */
        scan(where, text, len, 1, &sections, &bad);
        free(text);
        models++;
    }
    closedir(d);
    cr_assert_geq(models, 3, "bicycle3dof, multibody14, template at least");
    report(&bad, "mmd plugin info");
    list_free(&bad);
    list_free(&sections);
}
