/*
 * commands.h -- the subcommands of mmd.  Each takes the arguments after its
 * name (argv[0] is the subcommand) and returns an enum mmd_exit code.
 */
#ifndef MMD_COMMANDS_H
#define MMD_COMMANDS_H

int cmd_diagram(int argc, char **argv);  /* cmd_diagram.c  */
int cmd_plugin(int argc, char **argv);   /* cmd_plugin.c   */
int cmd_plot(int argc, char **argv);     /* cmd_plot.c     */
int cmd_compare(int argc, char **argv);  /* cmd_compare.c  */
int cmd_maneuver(int argc, char **argv); /* cmd_maneuver.c */
int cmd_sweep(int argc, char **argv);    /* cmd_sweep.c    */
int cmd_metrics(int argc, char **argv);  /* cmd_metrics.c  */
int cmd_optimize(int argc, char **argv); /* cmd_optimize.c */
int cmd_report(int argc, char **argv);   /* cmd_report.c   */

/* mmd compare's work: the MMDs in dirs[0..n-1] (shown[] as the user knows
 * them, for the tables) compared into write_dir, the folder `out` (for
 * messages) is written from.  Returns an enum mmd_exit code. */
#include <stddef.h>
int mmd_compare_dirs(const char *const *dirs, const char *const *shown,
                     size_t n, const char *out, const char *write_dir,
                     int allow_speed_mismatch, int plots);

#endif
