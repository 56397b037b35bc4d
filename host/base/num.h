/*
 * num.h -- reading numbers out of text: the one way every reader of mmd
 * (settings, study files, plugin descriptors, FMU parameters, mmd.csv,
 * command-line options) turns a string into a number.
 *
 * A number is the whole string, in C-locale decimal notation whatever the
 * process's locale: an optional sign, digits with an optional decimal
 * point (at least one digit), an optional exponent ("e" or "E", optional
 * sign, digits).  Hexadecimal, "inf", "nan", a decimal comma, blanks and
 * anything trailing are refused, as is a magnitude beyond the largest
 * double ("1e400"); one below the smallest reads as the nearest double
 * (possibly 0).  "-0" is -0.0.  errno is left as it was.
 */
#ifndef MMD_NUM_H
#define MMD_NUM_H

#include <limits.h>
#include <stdint.h>

/* How mmd_num_parse_as() reads, or'ed together. */
#define MMD_NUM_BLANKS 1u    /* spaces and tabs before and after allowed */
#define MMD_NUM_NONFINITE 2u /* also nan, inf, infinity (any case, signed),
                              * the way a table of results writes them */

/* A finite number (see above) into *v.  Returns 0, or -1 (*v untouched). */
int mmd_num_parse(const char *s, double *v);

/* The same with the MMD_NUM_* allowances in `how`. */
int mmd_num_parse_as(const char *s, unsigned how, double *v);

/* The number (finite, the same notation) at the start of s, for a reader
 * of numbers inside longer text: the end of it, or NULL if s does not
 * start with one (*v untouched).  "2.5*x" gives 2.5 and "*x", "0x10"
 * gives 0 and "x10". */
const char *mmd_num_scan(const char *s, double *v);

/* A decimal integer (optional sign, digits, nothing else) in [lo, hi]
 * into *v.  Returns 0, or -1 (*v untouched). */
int mmd_num_parse_long(const char *s, long lo, long hi, long *v);

/* The decimal integer in [lo, hi] at the start of s: the end of it, or
 * NULL (*v untouched). */
const char *mmd_num_scan_long(const char *s, long lo, long hi, long *v);

/* The largest value reference, index or count of 32 bits a long holds. */
#define MMD_NUM_U32_MAX (UINT32_MAX <= LONG_MAX ? (long)UINT32_MAX : LONG_MAX)

#endif
