/*
 * vehicle_model.h -- what every model of the shared vehicle description
 * (vehicle.h) does the same way: its instance's parameters and derived
 * quantities, and the plugin-api.h entry points that only touch those
 * (create, destroy, set_param, get_param, get_constants), the common part
 * of setup (vehicle_derive and the tires), and messages to the host's log.
 *
 * A model's instance struct begins with a struct vehicle_model, so the
 * entry points below take the instance pointer as plugin-api.h passes it
 * and can stand in the descriptor as they are.
 */
#ifndef MMD_VEHICLE_MODEL_H
#define MMD_VEHICLE_MODEL_H

#include <stddef.h>

#include "plugin-api.h"
#include "vehicle.h"

struct vehicle_model {
    const struct mmd_host *host;
    const char *name;              /* the model's, for messages          */
    enum vehicle_user user;        /* which parameter table              */
    int pure_slip_only;            /* its tires give lateral pure slip   */
    struct vehicle_params pending; /* what set_param() writes            */
    struct vehicle_params p;       /* accepted by the last good setup()  */
    struct vehicle_derived d;
    int ready;                     /* setup() has succeeded              */
};

/* A zeroed instance of `size` bytes (>= sizeof(struct vehicle_model)), its
 * vehicle_model filled in and every parameter at its default.  NULL with
 * a message on failure. */
void *vehicle_model_create(size_t size, const struct mmd_host *host,
                           const char *name, enum vehicle_user user,
                           int pure_slip_only, char *err, size_t errlen);
void vehicle_model_destroy(void *instance);
int vehicle_model_set_param(void *instance, const char *name,
                            const char *value, char *err, size_t errlen);
int vehicle_model_get_param(void *instance, const char *name, char *buf,
                            size_t buflen);

/* The first part of every setup: the pending parameters into p, checked
 * together, with d derived from them and both tires set up (their
 * warnings to the host's log, naming the axle).  Nothing is accepted yet:
 * returns 0, or -1 with a message. */
int vehicle_model_prepare(const struct vehicle_model *v,
                          struct vehicle_params *p, struct vehicle_derived *d,
                          char *err, size_t errlen);
/* The last part: p and d become the instance's, which is then ready. */
void vehicle_model_accept(struct vehicle_model *v,
                          const struct vehicle_params *p,
                          const struct vehicle_derived *d);

int vehicle_model_get_constants(void *instance, struct mmd_constants *c);

/* plugin-api.h's param_inert(): the tire keys the chosen tire model does
 * not read (the linear stiffnesses under mf or pacejka89, the file, the
 * pressure and the MF scaling factors under linear or pacejka89, mu_scale
 * under linear).  The flags of the table cover the rest. */
int vehicle_model_param_inert(void *instance, const char *name, char *why,
                              size_t whylen);

/* A message to the host's log (dropped when the host gave none). */
void vehicle_model_log(const struct vehicle_model *v, int level,
                       const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
