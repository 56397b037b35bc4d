/*
 * point_status.h -- why a grid point ended as it did: one enum, and one
 * table of the words that mmd.csv's status column, the summary and
 * maneuver.json show for it.
 *
 * To add a status: a member before MMD_POINT_NUM_STATUSES and its word in
 * point_status.c's table (a word is [a-z_]+, unique; the test of the table
 * checks both).  Words are part of the CSV format: never rename one.
 */
#ifndef MMD_POINT_STATUS_H
#define MMD_POINT_STATUS_H

enum mmd_point_status {
    MMD_POINT_NONE = 0,           /* not computed (a zeroed point)         */
    MMD_POINT_OK,                 /* every convergence test passed         */
    MMD_POINT_TIMEOUT,            /* not steady by controller.t_max        */
    MMD_POINT_TOO_MUCH_WORK,      /* the step limit per point was reached  */
    MMD_POINT_MODEL_ERROR,        /* the model returned an error           */
    MMD_POINT_MODEL_NAN,          /* the model's derivatives were not finite */
    MMD_POINT_INTEGRATOR_FAILURE, /* CVODE could not go on                 */
    MMD_POINT_SOLVER_FAILURE,     /* KINSOL could not be set up            */
    MMD_POINT_NO_CONVERGENCE,     /* KINSOL's Newton iteration failed      */
    MMD_POINT_RESIDUAL,           /* KINSOL stopped where the residual is
                                     above the acceptance tolerance        */
    MMD_POINT_NUM_STATUSES
};

/* The status's word ("ok", "timeout", ...); "unknown" for a value outside
 * the enum. */
const char *mmd_point_status_name(int status);

/* The status whose word is `word`.  Returns 0, or -1 if no status has it. */
int mmd_point_status_parse(const char *word, enum mmd_point_status *status);

#endif
