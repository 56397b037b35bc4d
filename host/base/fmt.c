/*
 * fmt.c -- "%.Ng" without printf's multi-precision arithmetic (see fmt.h).
 *
 * The prec-digit significand of |v| is round(|v| * 10^k) for the k that
 * puts it in [10^(prec-1), 10^prec).  With 10^|k| exact (|k| <= 22) the
 * product or quotient p is rounded once, and fma gives the exact sign of
 * the rounding error.  p < 2^50, so its fraction d is a multiple of
 * ulp(p) <= 1/8, as is 0.5, while the error is at most ulp(p) / 2: d alone
 * decides the rounding unless d == 0.5, where the error's sign decides,
 * and an error of zero is an exact tie, which glibc rounds to even.  Every
 * other case (zero, inf, nan, magnitudes beyond 10^+-22 of the digits) is
 * rare in our tables and goes to snprintf.
 */
#include "base/fmt.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* 10^0 .. 10^22, each exactly representable. */
static const double pow10_exact[23] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* |v| = a > 0 rounded to prec significant digits: *n in [10^(prec-1),
 * 10^prec) and the decimal exponent *e of its first digit.  Returns 0
 * where this arithmetic cannot be sure of the result. */
static int round_digits(double a, int prec, uint64_t *n, int *e)
{
    const double lo = pow10_exact[prec - 1], hi = pow10_exact[prec];
    uint64_t bits;
    int x;

    memcpy(&bits, &a, sizeof bits);
    /* a >= 2^b with b the unbiased exponent (subnormals give b = -1023,
     * far outside the range handled here); 78913 / 2^18 is log10(2) to
     * 6e-7, so this is floor(log10 a) or one less for |b| < 1100. */
    x = ((int)(bits >> 52 & 0x7FF) - 1023) * 78913;
    x = x >= 0 ? x / (1 << 18) : -((-x + (1 << 18) - 1) / (1 << 18));
    for (int tries = 0; tries < 2; tries++) {
        int k = prec - 1 - x;
        double p, err;
        if (k > 22 || k < -22)
            return 0;
        if (k >= 0) {
            p = a * pow10_exact[k];
            err = fma(a, pow10_exact[k], -p);  /* exact: a 10^k - p */
        } else {
            p = a / pow10_exact[-k];
            err = fma(-p, pow10_exact[-k], a); /* exact: a - p 10^-k */
        }
        if (p >= hi) { /* x was one too small (or p rounded up to hi) */
            x++;
            continue;
        }
        if (p < lo)
            return 0;
        uint64_t q = (uint64_t)p; /* p >= 1: the floor */
        double d = p - (double)q;
        if (d > 0.5 || (d == 0.5 && (err > 0 || (err == 0 && (q & 1)))))
            q++;
        if (q == (uint64_t)hi) { /* 9.99...95 became 10.0...0 */
            q /= 10;
            x++;
        }
        *n = q;
        *e = x;
        return 1;
    }
    return 0;
}

size_t mmd_fmt_g(char *buf, double v, int prec)
{
    char dig[16], *p = buf;
    uint64_t n;
    int e, nd;

    prec = prec < 1 ? 1 : prec > 15 ? 15 : prec;
    if (v == 0) {
        if (signbit(v))
            *p++ = '-';
        *p++ = '0';
        *p = '\0';
        return (size_t)(p - buf);
    }
    if (!isfinite(v) || !round_digits(fabs(v), prec, &n, &e))
        return (size_t)snprintf(buf, MMD_FMT_G_MAX, "%.*g", prec, v);
    for (int i = prec - 1; i >= 0; i--) {
        uint64_t t = n / 10;
        dig[i] = (char)('0' + (n - 10 * t));
        n = t;
    }
    /* %g drops trailing zeros, and the point when nothing follows it. */
    for (nd = prec; nd > 1 && dig[nd - 1] == '0'; nd--)
        ;
    if (v < 0)
        *p++ = '-';
    if (e < -4 || e >= prec) {
        /* Here |e| <= 36 (|k| <= 22 above): two exponent digits. */
        int ae = e < 0 ? -e : e;
        *p++ = dig[0];
        if (nd > 1) {
            *p++ = '.';
            memcpy(p, dig + 1, (size_t)nd - 1);
            p += nd - 1;
        }
        *p++ = 'e';
        *p++ = e < 0 ? '-' : '+';
        *p++ = (char)('0' + ae / 10);
        *p++ = (char)('0' + ae % 10);
    } else if (e >= 0) {
        memcpy(p, dig, (size_t)e + 1);
        p += e + 1;
        if (nd > e + 1) {
            *p++ = '.';
            memcpy(p, dig + e + 1, (size_t)(nd - e - 1));
            p += nd - e - 1;
        }
    } else {
        *p++ = '0';
        *p++ = '.';
        for (int i = 0; i < -e - 1; i++)
            *p++ = '0';
        memcpy(p, dig, (size_t)nd);
        p += nd;
    }
    *p = '\0';
    return (size_t)(p - buf);
}
