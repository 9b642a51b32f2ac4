/* Test helpers for the model wing (header-only, static): loading the
 * vendored CMU samples of tests/cmu_sample.h, for the tests that walk all
 * of them. */
#ifndef MR_TESTS_MODEL_HELPERS_H
#define MR_TESTS_MODEL_HELPERS_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>

#include "model/amc.h"
#include "model/asf.h"
#include "tests/cmu_sample.h"

/* Loads a vendored skeleton and motion, asf and amc named relative to
 * data/cmu/subjects/ as in cmu_sample: the skeleton in *s (caller
 * destroys), the motion at fps (0: the file's own rate) in *mo (caller
 * frees). Fails the running test with the loader's message when either
 * does not load. */
static inline void cmu_load(const char *asf, const char *amc, double fps, mr_skel **s, mr_motion *mo)
{
    char a[256], m[256];
    mr_err err = {0};
    snprintf(a, sizeof a, "data/cmu/subjects/%s", asf);
    snprintf(m, sizeof m, "data/cmu/subjects/%s", amc);
    *s = NULL;
    if (asf_load(a, s, &err) != 0)
        fail_msg("%s", err.msg);
    if (amc_load(m, *s, fps, mo, &err) != 0)
        fail_msg("%s", err.msg);
}

#endif
