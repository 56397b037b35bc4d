/*
 * status.h -- the exit codes of mmd, which scripts may rely on.
 * Documented in `mmd --help` and docs/commands.md; never renumber.
 */
#ifndef MMD_STATUS_H
#define MMD_STATUS_H

enum mmd_exit {
    MMD_EXIT_OK = 0,       /* done; outputs written                        */
    MMD_EXIT_USAGE = 1,    /* bad command line                              */
    MMD_EXIT_CONFIG = 2,   /* bad scenario/vehicle file or parameter value  */
    MMD_EXIT_PLUGIN = 3,   /* the model failed to load or is malformed      */
    MMD_EXIT_MODEL = 4,    /* the model failed while running (fatal return,
                              NaN/Inf) or too few points converged          */
    MMD_EXIT_IO = 5,       /* an output could not be written                */
    MMD_EXIT_MISMATCH = 6, /* inputs that must agree do not (compare, --mmd)*/
    MMD_EXIT_NOMEM = 7     /* out of memory                                 */
};

#endif
