/*
 * fuzz_fmu_md.c -- an FMU's modelDescription.xml (model/fmu/fmu_md.c,
 * FMI 2.0 and 3.0, libxml2 without DTDs, entities or network), read from a
 * file as the bridge reads it; every variable it keeps is looked up by
 * name again.
 */
#include "fuzz.h"
#include "model/fmu/fmu_md.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct mmd_fmu_md md;
    char path[600], err[4400];

    fuzz_write(fuzz_path(path, sizeof path, "modelDescription.xml"), data,
               size);
    memset(&md, 0, sizeof md);
    if (mmd_fmu_md_read(&md, path, err, sizeof err) == 0) {
        for (size_t i = 0; i < md.nv; i++)
            if (md.v[i].name && mmd_fmu_md_find(&md, md.v[i].name) < 0)
                abort();
        for (size_t i = 0; i < md.nx; i++)
            if (md.state[i] >= md.nv || md.deriv[i] >= md.nv)
                abort();
        for (size_t i = 0; i < md.nv; i++)
            for (size_t k = 0; k < md.v[i].n_deps; k++)
                if (md.v[i].deps[k] >= md.nv)
                    abort();
        mmd_fmu_md_free(&md);
    }
    return 0;
}
