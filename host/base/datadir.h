/*
 * datadir.h -- the shipped scenarios and vehicle files, found by name.
 *
 * `mmd diagram paper-70kph` or `--vehicle bigcar` names a file that mmd
 * ships: a name without '/' that is no file in the working folder is looked
 * for, as NAME and NAME.ini, in <dir of mmd>/../share/mmd/KIND (the
 * installed layout of `make install`) and then <dir of mmd>/../KIND (the
 * build tree: build/mmd next to scenarios/ and vehicles/).  Relative paths
 * inside those files (a scenario's vehicle, a vehicle file's tire file)
 * are relative to the file, so they resolve within the same tree.
 */
#ifndef MMD_DATADIR_H
#define MMD_DATADIR_H

#include <stddef.h>

/* The directory holding the running executable into buf, or "". */
void mmd_datadir_exe_dir(char *buf, size_t len);

/* arg as given when it holds a '/' or names an existing file or no
 * shipped file; else the path of the shipped file of KIND ("scenarios"
 * or "vehicles").  Into out (len bytes); returns out. */
const char *mmd_datadir_find(const char *kind, const char *arg, char *out,
                             size_t len);

#endif
