/*
 * fuzz_tir.c -- a Magic Formula .tir file (plugins/common/tir.c, the
 * entries read by tire_file.c), parsed from the fuzzer's bytes as they are
 * (not NUL-terminated, so a read past the end is seen).
 */
#include "fuzz.h"
#include "tire.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct tire_mf mf;
    char err[1024];

    memset(&mf, 0, sizeof mf);
    (void)tire_mf_parse(&mf, (const char *)data, size, "fuzz.tir", err,
                        sizeof err);
    return 0;
}
