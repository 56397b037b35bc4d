/*
 * num.c -- numbers out of text (see num.h).
 *
 * The grammar is checked here, character by character, so that what is
 * refused does not depend on the C library's strtod (which also takes
 * hexadecimal, "inf", "nan(...)" and leading white space); strtod then
 * converts the checked text, under the C locale of this thread only
 * (uselocale), so a decimal point is '.' even where the process's locale
 * says ','.
 */
#include "base/num.h"
#include "base/mem.h"

#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static locale_t c_locale;
static pthread_once_t c_locale_once = PTHREAD_ONCE_INIT;

static void make_c_locale(void)
{
    c_locale = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

static int is_blank(char c)
{
    return c == ' ' || c == '\t';
}

/* The end of a decimal number starting at p, or p if there is none. */
static const char *scan_decimal(const char *p)
{
    const char *q = p;
    int digits = 0;

    if (*q == '+' || *q == '-')
        q++;
    while (is_digit(*q))
        q++, digits++;
    if (*q == '.') {
        q++;
        while (is_digit(*q))
            q++, digits++;
    }
    if (!digits)
        return p;
    if (*q == 'e' || *q == 'E') {
        const char *x = q + 1;
        if (*x == '+' || *x == '-')
            x++;
        if (!is_digit(*x))
            return q; /* "1e" or "1e+": the number is "1" */
        while (is_digit(*x))
            x++;
        q = x;
    }
    return q;
}

/* The end of nan, inf or infinity (signed, any case) at p, or p. */
static const char *scan_nonfinite(const char *p, double *v)
{
    const char *q = p + (*p == '+' || *p == '-');
    double sign = *p == '-' ? -1.0 : 1.0;

    if (strncasecmp(q, "infinity", 8) == 0) {
        *v = sign * HUGE_VAL;
        return q + 8;
    }
    if (strncasecmp(q, "inf", 3) == 0) {
        *v = sign * HUGE_VAL;
        return q + 3;
    }
    if (strncasecmp(q, "nan", 3) == 0) {
        *v = sign * (double)NAN;
        return q + 3;
    }
    return p;
}

/* strtod of the n characters at s, already checked to be a decimal
 * number, in the C locale.  They are copied out where more follows:
 * strtod would read "0x10" on, where the number is "0".  Returns -1 on
 * overflow (or no memory for a copy). */
static int convert(const char *s, size_t n, double *v)
{
    locale_t old = (locale_t)0;
    char small[128], *copy = NULL;
    const char *text = s;
    double x;
    char *end;
    int e, saved = errno;

    if (s[n] != '\0') {
        copy = n < sizeof small ? small : mmd_xmalloc(n + 1);
        if (!copy)
            return -1;
        memcpy(copy, s, n);
        copy[n] = '\0';
        text = copy;
    }
    pthread_once(&c_locale_once, make_c_locale);
    if (c_locale)
        old = uselocale(c_locale);
    errno = 0;
    x = strtod(text, &end);
    e = errno;
    if (c_locale)
        uselocale(old);
    if (copy != small)
        free(copy);
    errno = saved;
    if (e == ERANGE && isinf(x))
        return -1;
    *v = x;
    return 0;
}

int mmd_num_parse_as(const char *s, unsigned how, double *v)
{
    const char *p = s, *end;
    double x = 0.0;
    int finite = 1;

    if (!s)
        return -1;
    if (how & MMD_NUM_BLANKS)
        while (is_blank(*p))
            p++;
    end = scan_decimal(p);
    if (end == p && (how & MMD_NUM_NONFINITE)) {
        end = scan_nonfinite(p, &x);
        finite = 0;
    }
    if (end == p)
        return -1;
    {
        const char *t = end;
        if (how & MMD_NUM_BLANKS)
            while (is_blank(*t))
                t++;
        if (*t != '\0')
            return -1;
    }
    if (finite && convert(p, (size_t)(end - p), &x) < 0)
        return -1;
    *v = x;
    return 0;
}

const char *mmd_num_scan(const char *s, double *v)
{
    const char *end = s ? scan_decimal(s) : s;
    double x;

    if (!s || end == s || convert(s, (size_t)(end - s), &x) < 0)
        return NULL;
    *v = x;
    return end;
}

int mmd_num_parse(const char *s, double *v)
{
    return mmd_num_parse_as(s, 0, v);
}

const char *mmd_num_scan_long(const char *s, long lo, long hi, long *v)
{
    const char *p = s;
    long x;
    char *end;
    int saved, e;

    if (!s)
        return NULL;
    if (*p == '+' || *p == '-')
        p++;
    if (!is_digit(*p))
        return NULL;
    saved = errno;
    errno = 0;
    x = strtol(s, &end, 10); /* decimal digits after the sign: no blanks, no
                              * 0x, and it stops where they stop */
    e = errno;
    errno = saved;
    if (e == ERANGE || x < lo || x > hi)
        return NULL;
    *v = x;
    return end;
}

int mmd_num_parse_long(const char *s, long lo, long hi, long *v)
{
    long x;
    const char *end = mmd_num_scan_long(s, lo, hi, &x);

    if (!end || *end != '\0')
        return -1;
    *v = x;
    return 0;
}
