/*
 * fuzz_settings.c -- a scenario or vehicle INI file read into settings
 * (core/settings.c through inih), each setting then read as a number and as
 * a range, and as a --set KEY=VALUE argument.
 */
#include "fuzz.h"
#include "core/settings.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct mmd_settings s = {0};
    char path[600], err[4400], where[2200];
    struct mmd_range r;
    double v;

    fuzz_write(fuzz_path(path, sizeof path, "scenario.ini"), data, size);
    if (mmd_settings_read_ini(&s, path, err, sizeof err) == 0) {
        for (size_t i = 0; i < s.n; i++) {
            mmd_setting_where(&s.v[i], where, sizeof where);
            (void)mmd_setting_number(&s.v[i], -1e9, 1e9, &v, err, sizeof err);
            (void)mmd_range_parse(s.v[i].value, &r, err, sizeof err);
        }
    }
    mmd_settings_free(&s);
    if (size < 2048) {
        char *arg = malloc(size + 1);
        if (arg) {
            memcpy(arg, data, size);
            arg[size] = '\0';
            (void)mmd_settings_put_arg(&s, arg, err, sizeof err);
            mmd_settings_free(&s);
            free(arg);
        }
    }
    return 0;
}
