/*
 * fuzz_study_plan.c -- what `mmd sweep collect` and `mmd sweep --resume`
 * read back from a study folder: study-plan.json (study/study_plan.c)
 * and a case's case.json (study_case.c).
 *
 * The first byte chooses: even, the rest is DIR/study-plan.json, read
 * and, if it reads and has few cases, collected into the study's tables
 * (study.csv, study.json, sensitivity.csv; no plots) as `sweep collect`
 * does, every case missing; odd, the rest is DIR/cases/ID/case.json of
 * case ID = 0123456789abcdef, read as a result and asked whether
 * --resume keeps it.
 */
#include "fuzz.h"
#include "study/study.h"

#define ID "0123456789abcdef"
#define COLLECT_MAX 64

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char dir[600], path[700], err[4400];
    struct mmd_study s;
    struct mmd_study_result r;
    size_t missing, failed;

    if (size < 1)
        return 0;
    fuzz_path(dir, sizeof dir, "study");
    mkdir(dir, 0700);
    if (data[0] % 2 == 0) {
        snprintf(path, sizeof path, "%s/study-plan.json", dir);
        fuzz_write(path, data + 1, size - 1);
        if (mmd_study_read_plan(&s, dir, err, sizeof err) == 0) {
            if (s.n_cases <= COLLECT_MAX)
                (void)mmd_study_finish(&s, dir, 0, &missing, &failed, err,
                                       sizeof err);
            mmd_study_free(&s);
        }
    } else {
        snprintf(path, sizeof path, "%s/cases", dir);
        mkdir(path, 0700);
        snprintf(path, sizeof path, "%s/cases/" ID, dir);
        mkdir(path, 0700);
        snprintf(path, sizeof path, "%s/cases/" ID "/case.json", dir);
        fuzz_write(path, data + 1, size - 1);
        (void)mmd_study_read_case(dir, ID, &r);
        (void)mmd_study_case_done(dir, ID);
    }
    fuzz_rm_tree(dir);
    return 0;
}
