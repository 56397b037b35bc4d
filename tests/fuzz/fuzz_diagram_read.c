/*
 * fuzz_diagram_read.c -- what `mmd plot`, `mmd compare` and
 * `mmd maneuver --mmd` read back from a diagram's folder
 * (core/diagram_read.c): DIR/mmd.csv and DIR/run.json.  The fuzzer's bytes
 * up to the first line "==> run.json <==" are mmd.csv, the rest run.json.
 */
#include "fuzz.h"
#include "core/diagram.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct mmd_diagram d;
    char dir[600], path[700], err[4400];
    const uint8_t *json;
    size_t csv_len, json_len;

    fuzz_split(data, size, "\n==> run.json <==\n", &csv_len, &json,
               &json_len);
    fuzz_path(dir, sizeof dir, "diagram");
    mkdir(dir, 0700);
    snprintf(path, sizeof path, "%s/mmd.csv", dir);
    fuzz_write(path, data, csv_len);
    snprintf(path, sizeof path, "%s/run.json", dir);
    fuzz_write(path, json, json_len);
    memset(&d, 0, sizeof d);
    if (mmd_diagram_read(&d, dir, err, sizeof err) == 0)
        mmd_diagram_free(&d);
    return 0;
}
