/* npy: float64 arrays as NumPy .npy files (format 1.0). See npy.h. */
#include "core/npy.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"

#define NPY_PREFIX 10 /* magic (6), version (2), header length (2) */

/* The header dict, padded: its length in *hlen; 0 or -1 when it does not
 * fit hdr (cap bytes). */
static int header(const size_t *shape, int ndim, char *hdr, size_t cap, size_t *hlen)
{
    size_t n = 0;
    int w = snprintf(hdr, cap, "{'descr': '<f8', 'fortran_order': False, 'shape': (");
    for (int i = 0; w >= 0 && (size_t)w < cap - n && i <= ndim; i++) {
        n += (size_t)w;
        if (i == ndim) /* numpy writes (n,) for one dimension */
            w = snprintf(hdr + n, cap - n, "%s), }", ndim == 1 ? "," : "");
        else
            w = snprintf(hdr + n, cap - n, "%s%zu", i ? ", " : "", shape[i]);
    }
    if (w < 0 || (size_t)w >= cap - n)
        return -1;
    n += (size_t)w;
    size_t total = (NPY_PREFIX + n + 1 + 63) / 64 * 64; /* + '\n', to a multiple of 64 */
    if (total - NPY_PREFIX > cap || total - NPY_PREFIX > 65535)
        return -1;
    memset(hdr + n, ' ', total - NPY_PREFIX - n - 1);
    hdr[total - NPY_PREFIX - 1] = '\n';
    *hlen = total - NPY_PREFIX;
    return 0;
}

int npy_format(const double *data, const size_t *shape, int ndim, char **buf, size_t *len,
               mr_err *err)
{
    if (buf)
        *buf = NULL;
    if (len)
        *len = 0;
    if (!buf || !len || ndim < 0 || ndim > NPY_MAX_DIMS || (ndim && !shape))
        return mr_err_set(err, MR_EARG, NULL, 0, "npy_format: bad arguments");
    size_t count = 1;
    for (int i = 0; i < ndim; i++) {
        if (shape[i] && count > SIZE_MAX / 8 / shape[i])
            return mr_err_set(err, MR_EARG, NULL, 0, "npy_format: the array is too large");
        count *= shape[i];
    }
    if (count && !data)
        return mr_err_set(err, MR_EARG, NULL, 0, "npy_format: NULL data");
    char hdr[2048];
    size_t hlen = 0;
    if (header(shape, ndim, hdr, sizeof hdr, &hlen) < 0)
        return mr_err_set(err, MR_EARG, NULL, 0, "npy_format: the header does not fit");
    if (count > (SIZE_MAX - NPY_PREFIX - hlen) / 8)
        return mr_err_set(err, MR_EARG, NULL, 0, "npy_format: the array is too large");
    size_t n = NPY_PREFIX + hlen + 8 * count;
    unsigned char *b = malloc(n);
    if (!b)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory for a %zu-byte .npy file", n);
    memcpy(b, "\x93NUMPY\x01\x00", 8);
    b[8] = (unsigned char)(hlen & 0xff);
    b[9] = (unsigned char)(hlen >> 8);
    memcpy(b + NPY_PREFIX, hdr, hlen);
    unsigned char *p = b + NPY_PREFIX + hlen;
    for (size_t i = 0; i < count; i++) { /* little-endian whatever the host */
        uint64_t u;
        memcpy(&u, &data[i], 8);
        for (int k = 0; k < 8; k++)
            *p++ = (unsigned char)(u >> (8 * k));
    }
    *buf = (char *)b;
    *len = n;
    return 0;
}

int npy_save(const char *path, const double *data, const size_t *shape, int ndim, mr_err *err)
{
    char *buf = NULL;
    size_t len = 0;
    int ret = npy_format(data, shape, ndim, &buf, &len, err);
    if (ret < 0)
        return ret;
    ret = fio_write_atomic(path, buf, len, err);
    free(buf);
    return ret;
}
