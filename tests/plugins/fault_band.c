/*
 * fault_band.c -- a test plugin that fails (returns -1 after logging why)
 * only where 5 < |beta| < 5.5 deg: a hole in a tire table.  A line that
 * walks through the band must lose only the points inside it.
 */
#define FAULT_NAME fault_band
struct bicycle;
static int band(const struct bicycle *s, const double *x);
#define BICYCLE_AFTER_DERIVATIVES(s, t, x, xdot) band(s, x)
#include "fault.h"

static int band(const struct bicycle *s, const double *x)
{
    double b = fault_beta_deg(x);

    if (b > 5.0 && b < 5.5) {
        if (s->host && s->host->log)
            s->host->log(s->host->host_data, MMD_LOG_ERROR,
                         "sideslip in the hole of the tire table");
        return -1;
    }
    return 0;
}
