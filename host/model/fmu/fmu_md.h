/*
 * fmu_md.h -- what mmd reads from an FMU's modelDescription.xml (FMI 2.0
 * or 3.0).
 *
 * Parsed with libxml2 without network access (XML_PARSE_NONET), without
 * entity substitution or DTD loading; a document that declares a DTD is
 * refused, so no entity can be expanded later either.
 */
#ifndef MMD_FMU_MD_H
#define MMD_FMU_MD_H

#include <stddef.h>

enum mmd_fmu_type { MMD_FMU_REAL, MMD_FMU_INTEGER, MMD_FMU_BOOLEAN,
                    MMD_FMU_OTHER };
enum mmd_fmu_causality { MMD_FMU_LOCAL, MMD_FMU_PARAMETER,
                         MMD_FMU_CALCULATED, MMD_FMU_INPUT, MMD_FMU_OUTPUT,
                         MMD_FMU_INDEPENDENT };
enum mmd_fmu_variability { MMD_FMU_CONTINUOUS, MMD_FMU_CONSTANT,
                           MMD_FMU_FIXED, MMD_FMU_TUNABLE, MMD_FMU_DISCRETE };

struct mmd_fmu_var {
    char *name, *description, *unit;
    char *start_text;        /* the start attribute as written, or NULL */
    unsigned vr;             /* valueReference                           */
    int type, causality, variability;
    double start, min, max, nominal; /* min/max: +-DBL_MAX when absent;
                                        nominal 1 when absent            */
    size_t derivative;       /* 1-based index of the variable this is the
                                derivative of, 0 if none                 */
    unsigned long deriv_ref; /* as written: an index (FMI 2.0) or a value
                                reference (FMI 3.0); 0 if none           */
    int has_deriv;
    /* <ModelStructure> output dependencies: the variables (indices into
     * v[]) this output depends on; has_deps 0 when not declared */
    int has_deps;
    size_t *deps, n_deps;
};

/* What an interface element (<ModelExchange>, <CoSimulation>) says. */
struct mmd_fmu_iface {
    char *model_identifier;     /* NULL when the element is absent      */
    int once_per_process;       /* canBeInstantiatedOnlyOncePerProcess */
    int needs_execution_tool;
};

struct mmd_fmu_md {
    int fmi_major;              /* 2 or 3                               */
    char *model_name, *guid, *description, *version;
    char *generation_tool;      /* guid: instantiationToken in FMI 3.0  */
    int has_me, has_cs;         /* which interface elements there are   */
    struct mmd_fmu_iface me, cs;
    int cs_can_state;           /* canGetAndSetFMUstate                 */
    int cs_variable_step;       /* canHandleVariableCommunicationStepSize */
    int cs_serialize;           /* canSerializeFMUstate                 */
    double step_size;           /* DefaultExperiment stepSize, s; 0 none */
    /* The interface in use (mmd_fmu_md_use) and its element's values;
     * model_identifier points into me or cs. */
    int cosim;
    const char *model_identifier;
    int once_per_process;
    int needs_execution_tool;
    unsigned n_event_indicators;
    struct mmd_fmu_var *v;
    size_t nv;
    /* Continuous states in <ModelStructure><Derivatives> order: state[i]
     * and deriv[i] index v[]. */
    size_t *state, *deriv;
    size_t nx;
};

/* Read and check `path`.  Refused with a distinct reason: not well-formed
 * XML (with the line), a DTD, another root element, an fmiVersion other
 * than 2.0 or 3.0, neither <ModelExchange> nor <CoSimulation>,
 * an FMI 3.0 array variable, a modelIdentifier that is not a C identifier,
 * variables without name or valueReference, a derivative or state index
 * out of range.  Returns 0 or -1 with the reason in err. */
int mmd_fmu_md_read(struct mmd_fmu_md *md, const char *path, char *err,
                    size_t errlen);
void mmd_fmu_md_free(struct mmd_fmu_md *md);

/* Use the Co-Simulation interface (cosim != 0) or Model Exchange: the
 * model_identifier and flags become that element's.  The reader starts
 * with Model Exchange where the FMU has it. */
void mmd_fmu_md_use(struct mmd_fmu_md *md, int cosim);

/* The variable named `name`, or -1. */
long mmd_fmu_md_find(const struct mmd_fmu_md *md, const char *name);

#endif
