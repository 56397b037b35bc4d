/*
 * test_point_status.c -- the table of point status words (point_status.c):
 * every status has a word of its own, [a-z_]+, that reads back as it.
 */
#include <criterion/criterion.h>

#include <string.h>

#include "core/point_status.h"

Test(point_status, every_status_has_a_unique_word_that_reads_back)
{
    for (int k = 0; k < MMD_POINT_NUM_STATUSES; k++) {
        const char *w = mmd_point_status_name(k);
        enum mmd_point_status back;
        cr_assert_str_neq(w, "unknown", "status %d has no word", k);
        cr_expect_gt(strlen(w), 0);
        size_t kind = strspn(w, "abcdefghijklmnopqrstuvwxyz_");
        cr_expect(kind == strlen(w) ||
                      (kind > 0 && w[kind] == ':' && w[kind + 1] &&
                       strspn(w + kind + 1, "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                            "0123456789") ==
                           strlen(w + kind + 1)),
                  "'%s' is not [a-z_]+(:[A-Z0-9]+)?", w);
        for (int j = 0; j < k; j++)
            cr_expect_str_neq(w, mmd_point_status_name(j), "%d and %d", j, k);
        cr_assert_eq(mmd_point_status_parse(w, &back), 0, "%s", w);
        cr_expect_eq((int)back, k);
    }
}

/* The words mmd.csv has always used stay as they were. */
Test(point_status, csv_words_are_stable)
{
    cr_expect_str_eq(mmd_point_status_name(MMD_POINT_OK), "ok");
    cr_expect_str_eq(mmd_point_status_name(MMD_POINT_NONE), "none");
    cr_expect_str_eq(mmd_point_status_name(MMD_POINT_TIMEOUT), "timeout");
    cr_expect_str_eq(mmd_point_status_name(MMD_POINT_TOO_MUCH_WORK),
                     "too_much_work");
    cr_expect_str_eq(mmd_point_status_name(MMD_POINT_MODEL_ERROR),
                     "model_error");
}

Test(point_status, outside_the_enum)
{
    enum mmd_point_status s = MMD_POINT_OK;

    cr_expect_str_eq(mmd_point_status_name(-1), "unknown");
    cr_expect_str_eq(mmd_point_status_name(MMD_POINT_NUM_STATUSES), "unknown");
    cr_expect_eq(mmd_point_status_parse("timed_out", &s), -1);
    cr_expect_eq(s, MMD_POINT_OK, "a failed parse leaves the value alone");
}
