/* libFuzzer target: cfg_parse (inih over our own line reader) on arbitrary
 * bytes, not NUL-terminated. Seeds: the configs in configs/ (`make fuzz`). A config
 * that parses must satisfy the invariants cfg.h promises; one that fails
 * must report a negative code and leave the cfg zeroed. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "app/cfg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mr_err err = {0};
    cfg c;
    /* a copy of exactly size bytes, so reading past the end is caught */
    char *text = malloc(size ? size : 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    int rc = cfg_parse(text, size, "fuzz.ini", "base", &c, &err);
    if (rc == 0) {
        if (c.ntrain < 1 || c.nmethods < 1 || !c.out_dir)
            __builtin_trap();
        for (int i = 0; i < c.nmethods; i++) {
            const cfg_method *m = &c.methods[i];
            for (int j = 1; j < m->ndims; j++)
                if (m->dims[j] <= m->dims[j - 1] || m->dims[0] < 1)
                    __builtin_trap();
        }
        if (c.video.enabled && (c.video.npanels < 1 || c.video.npanels > 12 || !c.video.motion))
            __builtin_trap();
        cfg_free(&c);
    } else {
        static const cfg zero;
        if (rc >= 0 || err.code != rc || memcmp(&c, &zero, sizeof c) != 0)
            __builtin_trap();
    }
    free(text);
    return 0;
}
