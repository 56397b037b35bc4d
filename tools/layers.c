/*
 * layers.c -- the host's one-way layer order (host/LAYERS), checked and
 * drawn from the code's own includes.
 *
 *   layers check [ROOT]   every `#include "..."` under ROOT/host against
 *                         ROOT/host/LAYERS: exit 0, or 1 with one line per
 *                         fault (file:line: what and why)
 *   layers svg [ROOT]     docs/architecture.svg: the folders as a stack,
 *                         top first, and the matrix of includes between them
 *                         (no line counts: the picture changes only when
 *                         the structure does)
 *   layers table [ROOT]   the same as a Markdown table
 *
 * A fault is: a source file in a folder LAYERS does not list; an include
 * not written as its path from host/ (or plugin-api.h, the contract at the
 * root); an include of a header that does not exist; an include of a
 * folder listed above the includer's own; a circle of headers that
 * include each other.  Standalone on purpose (libc only), so the check
 * needs nothing the host builds.
 */
#define _DEFAULT_SOURCE
#include <ctype.h>
#include <stdarg.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define MAX_DIRS 32
#define MAX_FILES 512
#define MAX_INCS 48
#define PATHLEN 1024

struct dir {
    char name[128];
    char says[256];
    int files, lines;
};

struct inc {
    int line;
    char path[PATHLEN]; /* as written */
    int to;             /* file index, or -1 */
};

struct file {
    char path[PATHLEN]; /* from host/, e.g. "base/log.c" */
    int dir;            /* index into dirs, or -1 */
    int lines;
    int n_inc;
    struct inc inc[MAX_INCS];
    int mark; /* cycle search: 0 new, 1 on the path, 2 done */
};

static struct dir dirs[MAX_DIRS];
static int n_dirs;
static struct file files[MAX_FILES];
static int n_files;
static int faults;
static char root[PATHLEN];

static void fault(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

static void fault(const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    putchar('\n');
    faults++;
}

static int dir_index(const char *name)
{
    for (int i = 0; i < n_dirs; i++)
        if (strcmp(dirs[i].name, name) == 0)
            return i;
    return -1;
}

static int file_index(const char *path)
{
    for (int i = 0; i < n_files; i++)
        if (strcmp(files[i].path, path) == 0)
            return i;
    return -1;
}

static void read_layers(void)
{
    char p[PATHLEN + 16], line[1024];
    FILE *f;
    int ln = 0;

    snprintf(p, sizeof p, "%s/host/LAYERS", root);
    f = fopen(p, "r");
    if (!f) {
        fault("%s: cannot open: the layer order is missing", p);
        return;
    }
    while (fgets(line, sizeof line, f)) {
        char *s = line, *e;

        ln++;
        while (isspace((unsigned char)*s))
            s++;
        if (*s == '#' || *s == '\0')
            continue;
        e = s;
        while (*e && !isspace((unsigned char)*e))
            e++;
        if (n_dirs == MAX_DIRS) {
            fault("host/LAYERS:%d: more than %d folders", ln, MAX_DIRS);
            break;
        }
        snprintf(dirs[n_dirs].name, sizeof dirs[n_dirs].name, "%.*s",
                 (int)(e - s), s);
        while (isspace((unsigned char)*e))
            e++;
        snprintf(dirs[n_dirs].says, sizeof dirs[n_dirs].says, "%.255s", e);
        dirs[n_dirs].says[strcspn(dirs[n_dirs].says, "\n")] = '\0';
        if (dir_index(dirs[n_dirs].name) >= 0)
            fault("host/LAYERS:%d: folder %s is listed twice", ln,
                  dirs[n_dirs].name);
        else
            n_dirs++;
    }
    fclose(f);
}

static void scan(const char *rel)
{
    char p[PATHLEN * 2];
    struct dirent **ents;
    int n;

    snprintf(p, sizeof p, "%s/host%s%s", root, *rel ? "/" : "", rel);
    n = scandir(p, &ents, NULL, alphasort);
    if (n < 0) {
        fault("%s: cannot read", p);
        return;
    }
    for (int i = 0; i < n; i++) {
        const char *name = ents[i]->d_name;
        char sub[PATHLEN], full[PATHLEN * 4];
        struct stat st;
        size_t len = strlen(name);

        if (name[0] == '.') {
            free(ents[i]);
            continue;
        }
        if ((size_t)snprintf(sub, sizeof sub, "%s%s%s", rel, *rel ? "/" : "",
                             name) >= sizeof sub) {
            fault("host/%s/%s: path too long", rel, name);
            free(ents[i]);
            continue;
        }
        snprintf(full, sizeof full, "%s/%s", p, name);
        if (stat(full, &st) == 0 && S_ISDIR(st.st_mode)) {
            scan(sub);
        } else if (len > 2 && (strcmp(name + len - 2, ".c") == 0 ||
                               strcmp(name + len - 2, ".h") == 0)) {
            if (n_files == MAX_FILES) {
                fault("host: more than %d source files", MAX_FILES);
            } else {
                struct file *f = &files[n_files++];

                memset(f, 0, sizeof *f);
                snprintf(f->path, sizeof f->path, "%s", sub);
                f->dir = dir_index(rel);
            }
        }
        free(ents[i]);
    }
    free(ents);
}

static void read_includes(struct file *f)
{
    char p[PATHLEN * 3], line[4096];
    FILE *in;
    int ln = 0;

    snprintf(p, sizeof p, "%s/host/%s", root, f->path);
    in = fopen(p, "r");
    if (!in) {
        fault("host/%s: cannot open", f->path);
        return;
    }
    while (fgets(line, sizeof line, in)) {
        const char *s = line, *q;

        ln++;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s != '#')
            continue;
        s++;
        while (*s == ' ' || *s == '\t')
            s++;
        if (strncmp(s, "include", 7) != 0)
            continue;
        s += 7;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s != '"' || !(q = strchr(s + 1, '"')))
            continue;
        if (f->n_inc == MAX_INCS) {
            fault("host/%s:%d: more than %d includes", f->path, ln, MAX_INCS);
            break;
        }
        f->inc[f->n_inc].line = ln;
        snprintf(f->inc[f->n_inc].path, PATHLEN, "%.*s", (int)(q - s - 1),
                 s + 1);
        f->inc[f->n_inc].to = -1;
        f->n_inc++;
    }
    f->lines = ln;
    fclose(in);
}

static void dirname_of(const char *path, char *out, size_t len)
{
    const char *slash = strrchr(path, '/');

    snprintf(out, len, "%.*s", slash ? (int)(slash - path) : 0, path);
}

/* Depth-first search for a circle of headers; stack holds the path. */
static int stack[MAX_FILES], depth;

static void circles(int i)
{
    struct file *f = &files[i];

    f->mark = 1;
    stack[depth++] = i;
    for (int k = 0; k < f->n_inc; k++) {
        int j = f->inc[k].to;

        if (j < 0)
            continue;
        if (files[j].mark == 1) {
            char msg[4096];
            size_t o = 0;
            int from = depth - 1;

            while (from > 0 && stack[from] != j)
                from--;
            for (int s = from; s < depth && o < sizeof msg - PATHLEN; s++)
                o += (size_t)snprintf(msg + o, sizeof msg - o, "host/%s -> ",
                                      files[stack[s]].path);
            snprintf(msg + o, sizeof msg - o, "host/%s", files[j].path);
            fault("host/%s:%d: includes \"%s\", which closes a circle: %s",
                  f->path, f->inc[k].line, f->inc[k].path, msg);
        } else if (files[j].mark == 0) {
            circles(j);
        }
    }
    depth--;
    f->mark = 2;
}

static void check(void)
{
    for (int i = 0; i < n_files; i++) {
        struct file *f = &files[i];
        char own[PATHLEN];

        dirname_of(f->path, own, sizeof own);
        if (f->dir < 0) {
            fault("host/%s:1: folder '%s' is not in host/LAYERS: add it "
                  "there in its place, or move the file into a listed folder",
                  f->path, own);
            continue;
        }
        for (int k = 0; k < f->n_inc; k++) {
            struct inc *c = &f->inc[k];
            char d[PATHLEN];
            int di;

            if (strcmp(c->path, "plugin-api.h") == 0)
                continue;
            dirname_of(c->path, d, sizeof d);
            di = dir_index(d);
            c->to = file_index(c->path);
            if (di < 0 || c->to < 0) {
                fault("host/%s:%d: includes \"%s\", which is no header "
                      "under host/: write a host header by its path from "
                      "host/ (e.g. \"base/log.h\")",
                      f->path, c->line, c->path);
                continue;
            }
            /* LAYERS lists the top first: a smaller index is higher. */
            if (di < f->dir)
                fault("host/%s:%d: includes \"%s\", but %s/ is above %s/ "
                      "in host/LAYERS: a folder may use only itself and "
                      "the folders below it",
                      f->path, c->line, c->path, d, own);
        }
    }
    for (int i = 0; i < n_files; i++)
        if (files[i].mark == 0)
            circles(i);
}

/* between[a][b]: includes from folder a into folder b (a != b). */
static int between[MAX_DIRS][MAX_DIRS];

static void count(void)
{
    for (int i = 0; i < n_files; i++) {
        struct file *f = &files[i];

        if (f->dir < 0)
            continue;
        dirs[f->dir].files++;
        dirs[f->dir].lines += f->lines;
        for (int k = 0; k < f->n_inc; k++) {
            int j = f->inc[k].to;

            if (j >= 0 && files[j].dir >= 0 && files[j].dir != f->dir)
                between[f->dir][files[j].dir]++;
        }
    }
}

static void xml(const char *s)
{
    for (; *s; s++) {
        if (*s == '&')
            fputs("&amp;", stdout);
        else if (*s == '<')
            fputs("&lt;", stdout);
        else if (*s == '>')
            fputs("&gt;", stdout);
        else
            putchar(*s);
    }
}

/* The stack on the left (one box per folder, top first, as in LAYERS)
 * and on the right the matrix: row = the folder that includes, column =
 * the folder included, the number of includes in the cell.  A one-way
 * order leaves every cell above the diagonal empty. */
static void svg(void)
{
    const int row = 34, box_w = 660, top = 70, left = 20;
    const int cell = 34, mx = left + box_w + 40 + 90;
    const int width = mx + n_dirs * cell + 30;
    const int height = top + n_dirs * row + 60;
    int total = 0;

    for (int a = 0; a < n_dirs; a++)
        for (int b = 0; b < n_dirs; b++)
            total += between[a][b];
    printf("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
           "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" "
           "height=\"%d\" viewBox=\"0 0 %d %d\" font-family=\"DejaVu Sans, "
           "sans-serif\" font-size=\"13\">\n",
           width, height, width, height);
    printf("<rect width=\"100%%\" height=\"100%%\" fill=\"#ffffff\"/>\n");
    printf("<text x=\"%d\" y=\"28\" font-size=\"17\" font-weight=\"bold\">"
           "host/: subsystems, top first (host/LAYERS)</text>\n", left);
    printf("<text x=\"%d\" y=\"50\" fill=\"#555555\">Each folder uses only "
           "the folders below it. Right: includes from the row's folder "
           "into the column's (%d in all); shaded cells, a folder above the "
           "row's, must stay empty.</text>\n", left, total);
    for (int i = 0; i < n_dirs; i++) {
        int y = top + i * row;
        int indent = strchr(dirs[i].name, '/') ? 24 : 0;

        printf("<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" rx=\"4\" "
               "fill=\"%s\" stroke=\"#0072b2\"/>\n",
               left + indent, y, box_w - indent, row - 6,
               i % 2 ? "#e8f1f8" : "#d4e6f1");
        printf("<text x=\"%d\" y=\"%d\" font-weight=\"bold\">", left + indent
               + 8, y + 19);
        xml(dirs[i].name);
        printf("/</text>\n<text x=\"%d\" y=\"%d\" fill=\"#333333\" "
               "font-size=\"11\">", left + indent + 110, y + 12);
        printf("%d files</text>\n", dirs[i].files);
        printf("<text x=\"%d\" y=\"%d\" fill=\"#333333\" font-size=\"11\">",
               left + indent + 110, y + 25);
        {
            char says[96];

            snprintf(says, sizeof says, "%s", dirs[i].says);
            if (strlen(dirs[i].says) >= sizeof says)
                memcpy(says + sizeof says - 4, "...", 4);
            xml(says);
        }
        printf("</text>\n");
        /* the matrix row */
        printf("<text x=\"%d\" y=\"%d\" text-anchor=\"end\">", mx - 6,
               y + 19);
        xml(dirs[i].name);
        printf("</text>\n");
        for (int j = 0; j < n_dirs; j++) {
            int x = mx + j * cell, n = between[i][j];
            const char *fill = i == j ? "#bbbbbb"
                               : n == 0 ? (j < i ? "#fbe3d6" : "#ffffff")
                               : j < i ? "#d55e00" : "#009e73";

            printf("<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" "
                   "fill=\"%s\" stroke=\"#dddddd\"/>\n",
                   x, y, cell - 2, row - 6, fill);
            if (n)
                printf("<text x=\"%d\" y=\"%d\" text-anchor=\"middle\" "
                       "fill=\"#ffffff\" font-size=\"12\">%d</text>\n",
                       x + cell / 2 - 1, y + 19, n);
        }
    }
    /* column heads, turned */
    for (int j = 0; j < n_dirs; j++) {
        int x = mx + j * cell + cell / 2, y = top + n_dirs * row + 6;

        printf("<text x=\"%d\" y=\"%d\" font-size=\"11\" "
               "transform=\"rotate(40 %d %d)\">", x - 4, y, x - 4, y);
        xml(dirs[j].name);
        printf("</text>\n");
    }
    printf("</svg>\n");
}

static void table(void)
{
    printf("| folder | files | lines | uses (includes) | what it is |\n"
           "|---|---:|---:|---|---|\n");
    for (int i = 0; i < n_dirs; i++) {
        int first = 1;

        printf("| `%s/` | %d | %d | ", dirs[i].name, dirs[i].files,
               dirs[i].lines);
        for (int j = 0; j < n_dirs; j++)
            if (between[i][j]) {
                printf("%s%s (%d)", first ? "" : ", ", dirs[j].name,
                       between[i][j]);
                first = 0;
            }
        printf("%s | %s |\n", first ? "none" : "", dirs[i].says);
    }
}

int main(int argc, char **argv)
{
    const char *verb = argc > 1 ? argv[1] : "";

    if (argc > 3 || (strcmp(verb, "check") && strcmp(verb, "svg") &&
                     strcmp(verb, "table"))) {
        fprintf(stderr, "usage: layers check|svg|table [ROOT]\n");
        return 2;
    }
    snprintf(root, sizeof root, "%s", argc == 3 ? argv[2] : ".");
    read_layers();
    scan("");
    for (int i = 0; i < n_files; i++)
        read_includes(&files[i]);
    check();
    if (strcmp(verb, "check") == 0) {
        if (faults)
            printf("%d fault%s against host/LAYERS\n", faults,
                   faults == 1 ? "" : "s");
        return faults ? 1 : 0;
    }
    if (faults) {
        fprintf(stderr, "layers: %d faults against host/LAYERS; run "
                        "`layers check` first\n", faults);
        return 1;
    }
    count();
    if (strcmp(verb, "svg") == 0)
        svg();
    else
        table();
    return 0;
}
