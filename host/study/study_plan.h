/*
 * study_plan.h -- between reading a study file (study_file.c), expanding
 * it into cases (study_plan.c) and the plan on disk (study_planfile.c);
 * inside study/ only.
 */
#ifndef MMD_STUDY_PLAN_H
#define MMD_STUDY_PLAN_H

#include <stddef.h>

#include "core/settings.h"
#include "study/study.h"

/* The product of the varied keys' values, which product cases read their
 * values from (struct mmd_study_case): a zip group is one dimension, the
 * last dimension fastest.  Owned by the study (s->product), on the heap,
 * so that a copy of struct mmd_study still points to it. */
struct mmd_study_product {
    size_t n_keys;
    char key[MMD_STUDY_MAX_KEYS][128];       /* the settings              */
    const char (*values[MMD_STUDY_MAX_KEYS])[64]; /* s->keys[k].values    */
    size_t dim[MMD_STUDY_MAX_KEYS];          /* key k's dimension         */
    size_t n_dim;
    size_t count[MMD_STUDY_MAX_KEYS];        /* values along dimension d  */
    size_t stride[MMD_STUDY_MAX_KEYS];       /* its digit: index / stride
                                                % count                   */
    size_t total;                            /* combinations              */
};

/* s->product from s->keys.  Returns 0, or -1 with a message (out of
 * memory, more than a million combinations). */
int mmd_study_product_make(struct mmd_study *s, char *err, size_t errlen);

/* Key k's value in combination `index` of the product. */
const char *mmd_study_product_value(const struct mmd_study_product *p,
                                    size_t k, size_t index);

/* The settings under every case's own values into *base (empty on
 * entry): the vehicle file < s->scenario < the study's overrides
 * (s->over), grid.steer and grid.handwheel replacing each other as on
 * the command line.  Returns 0, or -1 with a message. */
int mmd_study_plan_base(struct mmd_study *s, struct mmd_settings *base,
                        char *err, size_t errlen);

/* A case for every combination of the varied keys' values (a zip group
 * one dimension), the last key fastest, each in the table.  Returns 0,
 * or -1 with a message (out of memory, more than a million cases). */
int mmd_study_plan_product(struct mmd_study *s,
                           const struct mmd_settings *base, char *err,
                           size_t errlen);

/* The base, minus and plus cases of sensitivity key *z (its key, base
 * value and relative step filled in), their indices into z; a case
 * already planned is shared.  Returns 0, or -1 out of memory. */
int mmd_study_plan_sens(struct mmd_study *s, const struct mmd_settings *base,
                        struct mmd_study_sens *z);

/* n pairs (keys[i], values[i]) packed into one allocation, a case's own
 * values (struct mmd_study_case.kv), or NULL out of memory. */
const char **mmd_study_pack(size_t n, const char *const *keys,
                            const char *const *values);

/* Room for one more case in s->cases: the room doubles at each power of
 * two from 64 on, so appending n cases copies O(n) of them, not O(n^2).
 * Returns 0, or -1 out of memory. */
int mmd_study_case_room(struct mmd_study *s);

#endif
