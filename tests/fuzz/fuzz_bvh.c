/* libFuzzer target: bvh_parse on arbitrary bytes (not NUL-terminated); a
 * file that parses must run through FK on its first frames. */
#include <stdint.h>
#include <stdlib.h>

#include "model/bvh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mr_err err = {0};
    mr_skel *s = NULL;
    mr_motion m;
    if (bvh_parse((const char *)data, size, "fuzz.bvh", &s, &m, &err) == 0) {
        double *pos = malloc(sizeof(double) * 3 * (size_t)s->nbones);
        for (int f = 0; pos && f < m.nframes && f < 50; f++)
            if (skel_fk(s, m.data + (size_t)f * s->ndof, pos) != 0)
                __builtin_trap();
        free(pos);
        motion_free(&m);
        skel_destroy(s);
    } else if (s != NULL || m.data != NULL || err.code >= 0) {
        __builtin_trap();
    }
    return 0;
}
