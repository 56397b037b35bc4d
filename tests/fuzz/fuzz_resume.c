/*
 * fuzz_resume.c -- `mmd diagram --resume DIR`'s DIR/run.json
 * (run/resume.c): the interrupted run's command line read back and parsed
 * as the diagram command's arguments (run/run.c), as cmd_diagram.c does.
 */
#include "fuzz.h"
#include "run/run.h"

static void usage(FILE *out)
{
    (void)out;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct mmd_run_options opt;
    char dir[600], path[700];
    char **argv = NULL;
    int argc = 0;

    fuzz_path(dir, sizeof dir, "run");
    mkdir(dir, 0700);
    snprintf(path, sizeof path, "%s/run.json", dir);
    fuzz_write(path, data, size);
    if (mmd_run_resume_args(dir, &argc, &argv) == 0) {
        if (mmd_run_parse_args(&opt, argc, argv, usage, NULL, NULL, NULL) < 0)
            mmd_settings_free(&opt.cli);
        for (int i = 0; i < argc; i++)
            free(argv[i]);
        free(argv);
        mmd_log_set_verbosity(MMD_LOG_ERROR); /* a -v in the input */
    }
    return 0;
}
