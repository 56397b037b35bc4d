/*
 * fuzz_fmu_map.c -- a mapping file (model/fmu/fmu_map.c) and what it says
 * resolved against an FMU (fmu_bind.c): the fuzzer's bytes are in/map.ini
 * beside copies of the test FMUs (in/vendorcar.fmu, in/bicycle.fmu,
 * in/bicycle3.fmu), opened as `mmd plugin info map.ini` would, with the
 * binary's dlopen stubbed out (fuzz_fmu.h).  The FMUs unpack once; the
 * same invariant as fuzz_fmu_archive holds after every input.
 */
#include "fuzz_fmu.h"
#include "model/fmu/fmu.h"

#ifndef FUZZ_FMU_DIR
#error "FUZZ_FMU_DIR: the folder of the built test FMUs"
#endif

static const char *const fmus[] = {"vendorcar.fmu", "bicycle.fmu",
                                   "bicycle3.fmu"};

static void copy_in(const char *name)
{
    char from[700], to[700], *buf;
    FILE *f;
    long n;

    snprintf(from, sizeof from, "%s/%s", FUZZ_FMU_DIR, name);
    fuzz_path(to, sizeof to, "in");
    mkdir(to, 0700);
    snprintf(to, sizeof to, "%s/in/%s", fuzz_scratch(), name);
    if (!(f = fopen(from, "rb")) || fseek(f, 0, SEEK_END) < 0 ||
        (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) < 0 ||
        !(buf = malloc((size_t)n + 1)) ||
        fread(buf, 1, (size_t)n, f) != (size_t)n) {
        perror(from);
        abort();
    }
    fclose(f);
    fuzz_write(to, (const uint8_t *)buf, (size_t)n);
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const inputs[] = {"map.ini", "vendorcar.fmu",
                                         "bicycle.fmu", "bicycle3.fmu", NULL};
    static int ready;
    const struct mmd_model *model;
    struct mmd_fmu *f;
    char path[700], err[4400];

    fuzz_fmu_init();
    if (!ready) {
        for (size_t i = 0; i < sizeof fmus / sizeof fmus[0]; i++)
            copy_in(fmus[i]);
        ready = 1;
    }
    fuzz_path(path, sizeof path, "in/map.ini");
    fuzz_write(path, data, size);
    if (mmd_fmu_open(&f, path, &model, err, sizeof err) == 0)
        mmd_fmu_close(f);
    fuzz_fmu_check(inputs);
    return 0;
}
