/*
 * fmt.h -- "%.Ng" for big tables, without the cost of printf.
 *
 * glibc formats every double through multi-precision arithmetic; a CSV of
 * 200 000 numbers spends most of its time there.  mmd_fmt_g writes exactly
 * what snprintf("%.*g", prec, v) writes (same digits, rounding, exponent
 * form, "-0", "inf", "nan"), computing the digits in double arithmetic
 * where the result is provably correct and asking snprintf otherwise.
 */
#ifndef MMD_FMT_H
#define MMD_FMT_H

#include <stddef.h>

/* Room for any result of mmd_fmt_g, the terminating '\0' included. */
#define MMD_FMT_G_MAX 32

/* Write v as "%.*g" with 1 <= prec <= 15 (other values are clamped into
 * that range) into buf, which holds MMD_FMT_G_MAX bytes; '\0'-terminated.
 * Returns the length. */
size_t mmd_fmt_g(char *buf, double v, int prec);

#endif
