/*
 * point_status.h -- why a grid point ended as it did: one enum, and one
 * table of the words that mmd.csv's status column, the summary and
 * maneuver.json show for it.
 *
 * To add a status: a member before MMD_POINT_NUM_STATUSES and its word in
 * point_status.c's table (a word is [a-z_]+, or [a-z_]+:[A-Z0-9]+ for a
 * kind with a detail such as the signal, unique; the test of the table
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
    /* What a misbehaving model costs (isolate.h, sweep.c). */
    MMD_POINT_CRASHED_SIGSEGV,    /* its worker died of SIGSEGV (a bad
                                     pointer, a stack overflow)            */
    MMD_POINT_CRASHED_SIGBUS,
    MMD_POINT_CRASHED_SIGFPE,
    MMD_POINT_CRASHED_SIGILL,
    MMD_POINT_CRASHED_SIGABRT,    /* abort(), a failed assert()            */
    MMD_POINT_CRASHED_SIGKILL,    /* killed from outside (out of memory)   */
    MMD_POINT_CRASHED_OTHER,      /* another signal                        */
    MMD_POINT_EXITED_0,           /* the model called exit(0)              */
    MMD_POINT_EXITED_1,           /* exit(1)                               */
    MMD_POINT_EXITED_OTHER,       /* exit() with another code              */
    MMD_POINT_HUNG,               /* no model call returned within the
                                     point timeout: the worker was killed  */
    MMD_POINT_MODEL_RETRIES,      /* the model kept returning > 0          */
    MMD_POINT_OVERWROTE_OUTPUTS,  /* it wrote past its outputs             */
    MMD_POINT_ABANDONED,          /* the rest of a line after too many
                                     failed points in a row                */
    MMD_POINT_INTERRUPTED,        /* the run was stopped (SIGINT, SIGTERM)
                                     before this point was done            */
    MMD_POINT_NUM_STATUSES
};

/* The status's word ("ok", "timeout", ...); "unknown" for a value outside
 * the enum. */
const char *mmd_point_status_name(int status);

/* 1 for the statuses that say the model misbehaved (crashed, exited,
 * hung, wrote past its outputs): a run with one of them failed. */
int mmd_point_status_misconduct(int status);

/* The status whose word is `word`.  Returns 0, or -1 if no status has it. */
int mmd_point_status_parse(const char *word, enum mmd_point_status *status);

#endif
