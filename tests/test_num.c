/*
 * test_num.c -- mmd_num_parse and its variants: what a number is (the
 * whole string, decimal, finite, whatever the locale) and what is not.
 */
#include <criterion/criterion.h>

#include <errno.h>
#include <float.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <string.h>

#include "base/num.h"

static void refused(const char *s)
{
    double v = 42.0;

    cr_expect_eq(mmd_num_parse(s, &v), -1, "'%s' should be refused", s);
    cr_expect_eq(v, 42.0, "'%s' refused but *v changed", s);
}

static void reads(const char *s, double want)
{
    double v = 42.0;

    cr_expect_eq(mmd_num_parse(s, &v), 0, "'%s' should be a number", s);
    cr_expect_eq(v, want, "'%s' read as %.17g, not %.17g", s, v, want);
}

Test(num, plain_numbers)
{
    reads("0", 0.0);
    reads("1", 1.0);
    reads("-2.5", -2.5);
    reads("+3", 3.0);
    reads("1.", 1.0);
    reads(".5", 0.5);
    reads("1e3", 1000.0);
    reads("1E-3", 1e-3);
    reads("2.5e+2", 250.0);
    reads("0.1", 0.1);
    reads("1.7976931348623157e308", DBL_MAX);
    reads("007", 7.0);
}

Test(num, minus_zero_is_negative_zero)
{
    double v = 1.0;

    cr_assert_eq(mmd_num_parse("-0", &v), 0);
    cr_expect_eq(v, 0.0);
    cr_expect(signbit(v));
}

Test(num, not_numbers)
{
    refused("");
    refused(" 1");
    refused("1 ");
    refused("\t1");
    refused("1\n");
    refused("-");
    refused("+");
    refused(".");
    refused("e5");
    refused("1e");
    refused("1e+");
    refused("1.2.3");
    refused("1,5");
    refused("0x10");
    refused("0x1p3");
    refused("1x");
    refused("12abc");
    refused("1e5e5");
    refused("--1");
    refused("one");
}

Test(num, non_finite_refused)
{
    refused("nan");
    refused("NaN");
    refused("-nan");
    refused("nan(123)");
    refused("inf");
    refused("-inf");
    refused("Infinity");
}

Test(num, beyond_the_largest_double_refused)
{
    refused("1e400");
    refused("-1e400");
    refused("1e99999999999999999999");
    refused("1.8e308");
}

Test(num, below_the_smallest_reads_as_nearest)
{
    double v = 1.0;

    cr_assert_eq(mmd_num_parse("1e-400", &v), 0);
    cr_expect_eq(v, 0.0);
    cr_assert_eq(mmd_num_parse("1e-99999999999999999999", &v), 0);
    cr_expect_eq(v, 0.0);
    cr_assert_eq(mmd_num_parse("4.9406564584124654e-324", &v), 0);
    cr_expect_eq(v, 4.9406564584124654e-324);
}

Test(num, blanks_when_allowed)
{
    double v = 0.0;

    cr_expect_eq(mmd_num_parse_as(" 1", MMD_NUM_BLANKS, &v), 0);
    cr_expect_eq(v, 1.0);
    cr_expect_eq(mmd_num_parse_as("2 \t", MMD_NUM_BLANKS, &v), 0);
    cr_expect_eq(v, 2.0);
    cr_expect_eq(mmd_num_parse_as("\t 3 ", MMD_NUM_BLANKS, &v), 0);
    cr_expect_eq(v, 3.0);
    v = 42.0;
    cr_expect_eq(mmd_num_parse_as("", MMD_NUM_BLANKS, &v), -1);
    cr_expect_eq(mmd_num_parse_as("   ", MMD_NUM_BLANKS, &v), -1);
    cr_expect_eq(mmd_num_parse_as("1 2", MMD_NUM_BLANKS, &v), -1);
    cr_expect_eq(mmd_num_parse_as("1\n", MMD_NUM_BLANKS, &v), -1);
    cr_expect_eq(mmd_num_parse_as(" inf", MMD_NUM_BLANKS, &v), -1);
    cr_expect_eq(v, 42.0);
}

Test(num, non_finite_when_allowed)
{
    const unsigned nf = MMD_NUM_NONFINITE;
    double v = 0.0;

    cr_expect_eq(mmd_num_parse_as("nan", nf, &v), 0);
    cr_expect(isnan(v));
    cr_expect_eq(mmd_num_parse_as("-nan", nf, &v), 0);
    cr_expect(isnan(v));
    cr_expect_eq(mmd_num_parse_as("inf", nf, &v), 0);
    cr_expect(isinf(v) && v > 0);
    cr_expect_eq(mmd_num_parse_as("-inf", nf, &v), 0);
    cr_expect(isinf(v) && v < 0);
    cr_expect_eq(mmd_num_parse_as("+Infinity", nf, &v), 0);
    cr_expect(isinf(v) && v > 0);
    cr_expect_eq(mmd_num_parse_as("1.5", nf, &v), 0);
    cr_expect_eq(v, 1.5);
    v = 42.0;
    cr_expect_eq(mmd_num_parse_as("nan(1)", nf, &v), -1);
    cr_expect_eq(mmd_num_parse_as("infx", nf, &v), -1);
    cr_expect_eq(mmd_num_parse_as("in", nf, &v), -1);
    cr_expect_eq(mmd_num_parse_as("1e400", nf, &v), -1);
    cr_expect_eq(mmd_num_parse_as("", nf, &v), -1);
    cr_expect_eq(v, 42.0);
}

/* A locale with a decimal comma changes nothing: "1.5" is 1.5, "1,5"
 * is no number.  Skipped where no such locale is installed. */
Test(num, locale_independent)
{
    static const char *const comma[] = {"de_DE.UTF-8", "de_DE.utf8",
                                        "fr_FR.UTF-8", "fr_FR.utf8",
                                        "nl_NL.UTF-8"};
    const char *got = NULL;
    double v = 0.0;

    for (size_t i = 0; i < sizeof comma / sizeof comma[0] && !got; i++)
        got = setlocale(LC_NUMERIC, comma[i]);
    if (!got || strcmp(localeconv()->decimal_point, ",") != 0) {
        setlocale(LC_NUMERIC, "C");
        cr_skip_test("no locale with a decimal comma installed");
    }
    cr_expect_eq(mmd_num_parse("1.5", &v), 0);
    cr_expect_eq(v, 1.5);
    cr_expect_eq(mmd_num_parse("1,5", &v), -1);
    setlocale(LC_NUMERIC, "C");
}

Test(num, integers)
{
    long v = 0;

    cr_expect_eq(mmd_num_parse_long("0", 0, 10, &v), 0);
    cr_expect_eq(v, 0);
    cr_expect_eq(mmd_num_parse_long("-7", -10, 10, &v), 0);
    cr_expect_eq(v, -7);
    cr_expect_eq(mmd_num_parse_long("+8", 0, 10, &v), 0);
    cr_expect_eq(v, 8);
    cr_expect_eq(mmd_num_parse_long("10", 0, 10, &v), 0);
    cr_expect_eq(v, 10);
    v = 42;
    cr_expect_eq(mmd_num_parse_long("11", 0, 10, &v), -1);
    cr_expect_eq(mmd_num_parse_long("-1", 0, 10, &v), -1);
    cr_expect_eq(mmd_num_parse_long("", 0, 10, &v), -1);
    cr_expect_eq(mmd_num_parse_long(" 1", 0, 10, &v), -1);
    cr_expect_eq(mmd_num_parse_long("1 ", 0, 10, &v), -1);
    cr_expect_eq(mmd_num_parse_long("1.0", 0, 10, &v), -1);
    cr_expect_eq(mmd_num_parse_long("1e1", 0, 100, &v), -1);
    cr_expect_eq(mmd_num_parse_long("0x1", 0, 10, &v), -1);
    cr_expect_eq(mmd_num_parse_long("-", 0, 10, &v), -1);
    cr_expect_eq(mmd_num_parse_long("99999999999999999999999", LONG_MIN,
                                    LONG_MAX, &v), -1);
    cr_expect_eq(mmd_num_parse_long("-99999999999999999999999", LONG_MIN,
                                    LONG_MAX, &v), -1);
    cr_expect_eq(v, 42);
}

/* A caller may look at errno after reading a number (outdir's lock). */
Test(num, errno_is_left_alone)
{
    double v;
    long n;

    errno = EWOULDBLOCK;
    mmd_num_parse("1e400", &v);
    cr_expect_eq(errno, EWOULDBLOCK);
    mmd_num_parse("1.5", &v);
    cr_expect_eq(errno, EWOULDBLOCK);
    mmd_num_parse_long("99999999999999999999999", 0, 10, &n);
    cr_expect_eq(errno, EWOULDBLOCK);
    mmd_num_parse_long("5", 0, 10, &n);
    cr_expect_eq(errno, EWOULDBLOCK);
}

Test(num, scan_reads_the_number_at_the_start)
{
    static const struct {
        const char *text;
        double want;
        size_t len;
    } ok[] = {
        {"2.5*x", 2.5, 3},   {"1e3 + y", 1e3, 3}, {"0x10", 0.0, 1},
        {"7", 7.0, 1},       {".5x", 0.5, 2},     {"1e+", 1.0, 1},
        {"3e-2)", 3e-2, 4},  {"-4 y", -4.0, 2},   {"1,5", 1.0, 1},
    };
    double v;

    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        const char *end = mmd_num_scan(ok[i].text, &v);
        cr_assert_not_null(end, "'%s'", ok[i].text);
        cr_expect_eq(v, ok[i].want, "'%s': %.17g", ok[i].text, v);
        cr_expect_eq((size_t)(end - ok[i].text), ok[i].len, "'%s'",
                     ok[i].text);
    }
    v = 42.0;
    cr_expect_null(mmd_num_scan("", &v));
    cr_expect_null(mmd_num_scan("x1", &v));
    cr_expect_null(mmd_num_scan(" 1", &v));
    cr_expect_null(mmd_num_scan("inf", &v));
    cr_expect_null(mmd_num_scan(".", &v));
    cr_expect_null(mmd_num_scan("1e400*x", &v));
    cr_expect_eq(v, 42.0);
}

/* A number longer than any buffer: read whole, followed or not. */
Test(num, long_numbers)
{
    char text[3000];
    double v = 0.0;

    memset(text, '0', sizeof text);
    text[0] = '0';
    text[1] = '.';
    text[2998] = '5';
    text[2999] = '\0';
    cr_expect_eq(mmd_num_parse(text, &v), 0);
    cr_expect_eq(v, 0.0); /* 5e-2997: below the smallest double */
    text[1] = '0';
    memcpy(text + 2990, "123456789", 9);
    text[2999] = '\0';
    cr_expect_eq(mmd_num_parse(text, &v), 0);
    cr_expect_eq(v, 123456789.0);
    text[2999] = '*';
    {
        char buf[3002];
        memcpy(buf, text, 3000);
        buf[3000] = 'x';
        buf[3001] = '\0';
        cr_expect_eq(mmd_num_scan(buf, &v), buf + 2999);
        cr_expect_eq(v, 123456789.0);
    }
}

Test(num, scan_long)
{
    const char *t = "12 34", *u = "-3x", *end;
    long v = 0;

    end = mmd_num_scan_long(t, 0, 100, &v);
    cr_assert_eq(end, t + 2);
    cr_expect_eq(v, 12);
    end = mmd_num_scan_long(u, -5, 5, &v);
    cr_assert_eq(end, u + 2);
    cr_expect_eq(v, -3);
    v = 42;
    cr_expect_null(mmd_num_scan_long(" 1", 0, 10, &v));
    cr_expect_null(mmd_num_scan_long("x1", 0, 10, &v));
    cr_expect_null(mmd_num_scan_long("-", 0, 10, &v));
    cr_expect_null(mmd_num_scan_long("11 ", 0, 10, &v));
    cr_expect_null(mmd_num_scan_long("4294967296", 0, MMD_NUM_U32_MAX, &v));
    cr_expect_eq(v, 42);
    cr_expect_not_null(mmd_num_scan_long("4294967295", 0, MMD_NUM_U32_MAX,
                                         &v));
    cr_expect_eq(v, 4294967295L);
}
