/* dump: the feature matrices as NumPy files; see dump.h. */
#include "app/dump.h"

#include <stdio.h>
#include <stdlib.h>

#include "core/npy.h"

static int save(const char *dir, const char *name, const mmat *a, mr_err *err)
{
    char path[4096];
    if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path)
        return mr_err_set(err, MR_EARG, NULL, 0, "MR_DEBUG_MATRICES: path too long");
    size_t shape[2] = { (size_t)a->d, (size_t)a->n };
    return npy_save(path, a->X, shape, 2, err);
}

int dump_matrices(const mmat *tr, const mmat *te, mr_err *err)
{
    const char *dir = getenv("MR_DEBUG_MATRICES");
    if (!dir || !*dir)
        return 0;
    int ret = save(dir, "train.npy", tr, err);
    if (ret == 0 && te && te->n > 0)
        ret = save(dir, "test.npy", te, err);
    return ret;
}
