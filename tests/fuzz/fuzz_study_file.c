/*
 * fuzz_study_file.c -- a study file (study/study_file.c, expanded into
 * cases by study_plan.c) on a fixed scenario, in/scen.ini: the bicycle3dof
 * plugin (FUZZ_PLUGIN, a plain build of it) at 70 km/h on a 5 x 5 grid.
 * A study that loads is written as study-plan.json and read back, as
 * `mmd sweep` and `sweep collect` do, and must give the same cases.
 */
#include "fuzz.h"
#include "study/study.h"

#ifndef FUZZ_PLUGIN
#error "FUZZ_PLUGIN: the plugin the fixed scenario names"
#endif

/* The round trip through study-plan.json for studies up to this many cases
 * (the plan of a larger one costs more time than it finds). */
#define ROUND_TRIP_MAX 200

static void init(void)
{
    static int done;
    char path[700], text[2048], plugins[700];
    size_t n;

    if (done)
        return;
    done = 1;
    fuzz_path(path, sizeof path, "in");
    mkdir(path, 0700);
    n = (size_t)snprintf(text, sizeof text,
                         "[scenario]\nmodel = %s\nspeed_kph = 70\n"
                         "[grid]\nsteer = -2:2:1\nbeta = -2:2:1\n",
                         FUZZ_PLUGIN);
    fuzz_write(fuzz_path(path, sizeof path, "in/scen.ini"),
               (const uint8_t *)text, n);
    /* A study that names a model by name finds the plain plugins. */
    snprintf(plugins, sizeof plugins, "%s", FUZZ_PLUGIN);
    *strrchr(plugins, '/') = '\0';
    setenv("MMD_PLUGIN_PATH", plugins, 1);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct mmd_study s, back;
    char path[700], out[700], err[4400];
    int code;

    init();
    fuzz_write(fuzz_path(path, sizeof path, "in/study.ini"), data, size);
    memset(&s, 0, sizeof s);
    if (mmd_study_load(&s, path, &code, err, sizeof err) < 0)
        return 0;
    if (s.n_cases <= ROUND_TRIP_MAX) {
        fuzz_path(out, sizeof out, "out");
        mkdir(out, 0700);
        memset(&back, 0, sizeof back);
        if (mmd_study_write_plan(&s, out, err, sizeof err) == 0) {
            if (mmd_study_read_plan(&back, out, err, sizeof err) < 0) {
                fprintf(stderr, "fuzz: a written plan does not read back: "
                        "%s\n", err);
                abort();
            }
            if (back.n_cases != s.n_cases) {
                fprintf(stderr, "fuzz: %zu cases written, %zu read back\n",
                        s.n_cases, back.n_cases);
                abort();
            }
            for (size_t i = 0; i < s.n_cases; i++)
                if (strcmp(s.cases[i].id, back.cases[i].id) != 0) {
                    fprintf(stderr, "fuzz: case %zu: id %s written, %s read "
                            "back\n", i, s.cases[i].id, back.cases[i].id);
                    abort();
                }
            mmd_study_free(&back);
        }
        fuzz_rm_tree(out);
    }
    mmd_study_free(&s);
    return 0;
}
