/*
 * model.h -- one live instance of a loaded model, with its parameters set
 * from settings and its constants read back.
 *
 * Host-side sections of the settings (scenario, grid, controller, ...) are
 * skipped; every other key must be a parameter of the model, else it is an
 * error at the file:line that set it, with the nearest parameter name
 * suggested.  PATH parameters are made absolute against that file.
 */
#ifndef MMD_MODEL_H
#define MMD_MODEL_H

#include <stddef.h>

#include "core/reserved.h"
#include "model/loader.h"
#include "core/settings.h"

struct mmd_instance {
    const struct mmd_model *m;
    void *inst;
    struct mmd_host host;
    struct mmd_constants k;
    size_t nx;   /* states                         */
    size_t ny;   /* standard + extra outputs       */
};

/* Create, apply every model setting, setup, read constants and check them
 * (finite, positive where they must be).  Returns 0, or -1 with a message;
 * *exit_code tells whether it was the configuration (MMD_EXIT_CONFIG) or the
 * plugin (MMD_EXIT_PLUGIN). */
int mmd_instance_create(struct mmd_instance *mi, const struct mmd_plugin *pl,
                        struct mmd_settings *settings,
                        const char *const *host_sections, int *exit_code,
                        char *err, size_t errlen);
void mmd_instance_destroy(struct mmd_instance *mi);

#endif
