/*
 * args.h -- the command line's one grammar, the same for every command:
 * a long option takes its value as `--beta -9:9:1` or `--beta=-9:9:1`, a
 * short one as `-j 2` or `-j2` (`-j=2` is refused with that hint), and
 * `--jobs` is `-j`.  main() rewrites argv into the spaced form once, so
 * each command's parser sees one form only; and an unknown option is told
 * with the nearest known one, as an unknown key is.
 */
#ifndef MMD_ARGS_H
#define MMD_ARGS_H

#include <stddef.h>

/* argv[first..argc-1] in the spaced form, into a new argv (*out_argc
 * entries and a NULL, in memory mmd_args_free() releases; argv[0..first-1]
 * kept as they are), or argv itself when it is in that form already
 * (nothing to free).  NULL with the reason in err when an argument is
 * malformed (-j=2), or out of memory (err empty). */
char **mmd_args_normalise(int argc, char **argv, int first, int *out_argc,
                          char *err, size_t errlen);
void mmd_args_free(char **argv, int argc);

/* "mmd: error: unknown option ARG; did you mean --NEAR? (mmd CMD --help
 * lists the options)": the nearest of known[0..n-1], if one is near; for
 * an ARG among known (an option that takes a value, given none), "ARG
 * needs a value". */
void mmd_args_unknown(const char *cmd, const char *arg,
                      const char *const *known, size_t n);

#endif
