/*
 * cmd_optimize.c -- `mmd optimize STUDY.ini` (optimize/optimize.h).
 */
#include "cli/commands.h"
#include "core/status.h"

int cmd_optimize(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return MMD_EXIT_USAGE;
}
