/*
 * plugin_info.h -- `mmd plugin info`: a loaded model's descriptor as text.
 */
#ifndef MMD_PLUGIN_INFO_H
#define MMD_PLUGIN_INFO_H

#include <stdio.h>

#include "model/loader.h"

/* Print the descriptor for `mmd plugin info`: identity, ABI version,
 * file, states (name, unit, nominal, description), parameters (name,
 * unit, default, range or choices, flags, doc), standard and extra
 * outputs. */
void mmd_plugin_print_info(const struct mmd_plugin *pl, FILE *out);

#endif
