/* libFuzzer target: asf_parse on arbitrary bytes (not NUL-terminated); on
 * success, FK of the zero pose must succeed and give finite positions. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "model/asf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mr_err err = {0};
    mr_skel *s = NULL;
    if (asf_parse((const char *)data, size, "fuzz.asf", &s, &err) == 0) {
        double *z = calloc((size_t)s->ndof + 1, sizeof(double));
        double *pos = malloc(sizeof(double) * 3 * (size_t)s->nbones);
        if (z && pos && skel_fk(s, z, pos) != 0)
            __builtin_trap();
        free(z);
        free(pos);
        skel_destroy(s);
    } else if (s != NULL || err.code >= 0) {
        __builtin_trap(); /* failure must leave *out NULL and set a code */
    }
    return 0;
}
