/*
 * fuzz_fmu_archive.c -- an FMU archive (a zip file) to a parsed model:
 * unpacked into the cache (model/fmu/fmu_unpack.c), its
 * modelDescription.xml read (fmu_md.c) and bound to mmd's names
 * (fmu_bind.c), with the binary's dlopen stubbed out (fuzz_fmu.h).
 *
 * Invariant, checked after every input: nothing is written outside the
 * cache (XDG_CACHE_HOME in the scratch folder), and the cache holds only
 * complete unpacked folders.
 */
#include "fuzz_fmu.h"
#include "model/fmu/fmu.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const inputs[] = {"x.fmu", NULL};
    const struct mmd_model *model;
    struct mmd_fmu *f;
    char path[700], err[4400];

    fuzz_fmu_init();
    fuzz_path(path, sizeof path, "in");
    mkdir(path, 0700);
    fuzz_path(path, sizeof path, "in/x.fmu");
    fuzz_write(path, data, size);
    if (mmd_fmu_open(&f, path, &model, err, sizeof err) == 0)
        mmd_fmu_close(f);
    fuzz_fmu_check(inputs);
    fuzz_fmu_clear();
    return 0;
}
