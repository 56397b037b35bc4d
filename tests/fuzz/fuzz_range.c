/*
 * fuzz_range.c -- the ranges of --steer/--beta and the grid keys
 * ("FROM:TO:STEP", core/settings.c) and the number readers they are made
 * of (base/num.c), on a NUL-terminated copy of the fuzzer's bytes.
 */
#include "fuzz.h"
#include "base/num.h"
#include "core/settings.h"

#include <math.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *s = malloc(size + 1), err[512];
    struct mmd_range r;
    double v;
    long l;

    if (!s)
        return 0;
    memcpy(s, data, size);
    s[size] = '\0';
    if (mmd_range_parse(s, &r, err, sizeof err) == 0) {
        size_t n = mmd_range_count(&r);
        /* The first, last and a middle value: every index is in range. */
        if (n > 0) {
            v = mmd_range_value(&r, 0) + mmd_range_value(&r, n - 1) +
                mmd_range_value(&r, n / 2);
            (void)v;
        }
    }
    (void)mmd_num_parse(s, &v);
    (void)mmd_num_parse_long(s, -1000000, 1000000, &l);
    for (const char *p = s; p && *p;) {
        const char *q = mmd_num_scan(p, &v);
        if (!q || q == p)
            break;
        if (q < p || q > s + size)
            abort();
        p = q;
    }
    free(s);
    return 0;
}
