/*
 * test_fmt.c -- mmd_fmt_g against the C library's own "%.*g": random bit
 * patterns (every magnitude, subnormals, inf, nan), table-like values of
 * every decimal scale, exact decimal ties (integers and dyadic fractions,
 * where glibc rounds half to even), the neighbours of powers of ten and of
 * the values that round up to one, and every precision.
 */
#include <criterion/criterion.h>

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/fmt.h"

/* xorshift64*: reproducible without depending on the C library's rand. */
static uint64_t rng = 0x9E3779B97F4A7C15u;

static uint64_t next(void)
{
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return rng * 0x2545F4914F6CDD1Du;
}

static double uniform(void)
{
    return (double)(next() >> 11) * 0x1p-53;
}

static double from_bits(uint64_t b)
{
    double v;
    memcpy(&v, &b, sizeof v);
    return v;
}

static size_t failures;

static void check(double v, int prec)
{
    char want[64], got[MMD_FMT_G_MAX + 8];
    int n = snprintf(want, sizeof want, "%.*g", prec, v);
    size_t len = mmd_fmt_g(got, v, prec);

    if ((size_t)n != len || strcmp(want, got) != 0) {
        if (failures++ < 10)
            cr_log_error("%%.%dg of %a: snprintf \"%s\", mmd_fmt_g \"%s\" (%zu)",
                         prec, v, want, got, len);
    }
}

static void check_both_signs(double v, int prec)
{
    check(v, prec);
    check(-v, prec);
}

Test(fmt, random_bit_patterns)
{
    failures = 0;
    for (int k = 0; k < 1000000; k++)
        check(from_bits(next()), 10);
    cr_assert_eq(failures, 0, "%zu of 1e6 differ", failures);
}

Test(fmt, table_like_values_of_every_scale)
{
    failures = 0;
    for (int k = 0; k < 600000; k++) {
        /* 1 .. 10 times a power of ten from 1e-30 to 1e40 */
        double v = (1 + 9 * uniform()) * pow(10, floor(uniform() * 71) - 30);
        check_both_signs(v, 10);
        check(v, 6);
    }
    cr_assert_eq(failures, 0, "%zu differ", failures);
}

Test(fmt, exact_ties_round_half_to_even)
{
    failures = 0;
    for (int k = 0; k < 200000; k++) {
        /* An integer below 2^53 ending in 5, 50, 500...: a tie at some
         * precision. */
        uint64_t q = next() % (UINT64_C(1) << 53) / 10 * 10 + 5;
        for (uint64_t s = 1; s <= 1000 && q * s < (UINT64_C(1) << 53); s *= 10)
            check((double)(q * s), (int)(1 + next() % 15));
        /* A dyadic fraction m / 2^j, an exact tie at its last digit. */
        double d = ldexp((double)(next() % 100000 + 1), -(int)(next() % 24));
        for (int prec = 1; prec <= 15; prec++)
            check(d, prec);
    }
    /* The classic ones: 0.125 -> 0.12, 0.375 -> 0.38, 2.5 -> 2, 3.5 -> 4. */
    check(0.125, 2);
    check(0.375, 2);
    check(2.5, 1);
    check(3.5, 1);
    check(12345678905.0, 10);
    check(12345678915.0, 10);
    cr_assert_eq(failures, 0, "%zu differ", failures);
}

Test(fmt, neighbours_of_rounding_boundaries)
{
    char s[64];

    failures = 0;
    for (int prec = 1; prec <= 15; prec++)
        for (int e = -40; e <= 45; e++) {
            /* 10^e, and 9.99..95e(e-1) which rounds up to it at prec. */
            double b[2];
            snprintf(s, sizeof s, "1e%d", e);
            b[0] = strtod(s, NULL);
            snprintf(s, sizeof s, "%.*s95e%d", prec + 1, "9.99999999999999999", e - 1);
            b[1] = strtod(s, NULL);
            for (int w = 0; w < 2; w++) {
                double up = b[w], down = b[w];
                check_both_signs(b[w], prec);
                for (int k = 0; k < 4; k++) {
                    up = nextafter(up, INFINITY);
                    down = nextafter(down, 0);
                    check_both_signs(up, prec);
                    check_both_signs(down, prec);
                }
            }
        }
    cr_assert_eq(failures, 0, "%zu differ", failures);
}

Test(fmt, every_precision)
{
    failures = 0;
    for (int prec = 0; prec <= 16; prec++) /* 0 and 16 are clamped */
        for (int k = 0; k < 60000; k++) {
            int p = prec < 1 ? 1 : prec > 15 ? 15 : prec;
            double v = (1 + 9 * uniform()) * pow(10, floor(uniform() * 50) - 20);
            char a[MMD_FMT_G_MAX], b[MMD_FMT_G_MAX];
            mmd_fmt_g(a, v, prec);
            mmd_fmt_g(b, v, p);
            if (strcmp(a, b) != 0)
                failures++;
            check(v, p);
            check(from_bits(next()), p);
        }
    cr_assert_eq(failures, 0, "%zu differ", failures);
}

Test(fmt, special_values)
{
    static const double v[] = {0.0, -0.0, INFINITY, -INFINITY, NAN, -NAN,
                               DBL_MIN, DBL_MAX, 4.9e-324, 1.0, 0.1, 1e-5,
                               1e-4, 9.9999999995e-5, 123456789.0, 1e15};
    failures = 0;
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
        for (int prec = 1; prec <= 15; prec++)
            check_both_signs(v[k], prec);
    cr_assert_eq(failures, 0, "%zu differ", failures);
}
