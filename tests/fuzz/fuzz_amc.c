/* libFuzzer target: amc_parse on arbitrary bytes against the subject-07
 * skeleton (data/cmu/subjects/07/07.asf, read once; run from the repository
 * root as `make fuzz` does). A motion that parses must write back as AMC and
 * parse again to the same shape. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "model/amc.h"
#include "model/asf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static mr_skel *skel07;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mr_err err = {0};
    mr_motion m, m2;
    if (!skel07 && asf_load("data/cmu/subjects/07/07.asf", &skel07, &err) < 0)
        __builtin_trap(); /* run from the repository root */
    if (amc_parse((const char *)data, size, "fuzz.amc", skel07, 120, &m, &err) == 0) {
        char *t = NULL;
        size_t n = 0;
        if (amc_format(&m, &t, &n, &err) != 0)
            __builtin_trap();
        if (amc_parse(t, n, "again.amc", skel07, 120, &m2, &err) != 0 || m2.nframes != m.nframes)
            __builtin_trap();
        motion_free(&m2);
        free(t);
        motion_free(&m);
    } else if (m.data != NULL || err.code >= 0) {
        __builtin_trap();
    }
    return 0;
}
