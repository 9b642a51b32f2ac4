/* npy: NumPy's .npy file format (version 1.0) for float64 arrays of any
 * shape, so that numbers leave the program in a form numpy.load reads.
 *
 *     size_t shape[3] = { nframes, njoints, 3 };
 *     if (npy_save("out/x/positions/07_01.npy", pos, shape, 3, &err) < 0) ...
 *
 * The file: the magic "\x93NUMPY", version bytes 1 0, the header length as
 * a little-endian uint16, the header (an ASCII Python dict
 * "{'descr': '<f8', 'fortran_order': False, 'shape': (F, J, 3), }" padded
 * with spaces and ended by '\n', so that magic + length + header is a
 * multiple of 64 bytes), then the values as little-endian IEEE doubles in
 * C (row-major) order: data[((i0 * s1) + i1) * s2 + i2] for shape (s0, s1,
 * s2). A 1-D shape is written "(n,)", a 0-D one "()" (one value).
 *
 * Errors: MR_EARG (NULL data with values, ndim outside 0 .. NPY_MAX_DIMS,
 * a size that overflows), MR_ENOMEM, MR_EIO (npy_save: fio_write_atomic,
 * the file appears complete or not at all). Nothing is kept between calls.
 */
#ifndef MR_NPY_H
#define MR_NPY_H

#include <stddef.h>

#include "core/err.h"

#define NPY_MAX_DIMS 32

/* The whole file for an ndim-dimensional array data of shape shape[0 ..
 * ndim - 1] into a new buffer *buf of *len bytes (caller frees). */
int npy_format(const double *data, const size_t *shape, int ndim, char **buf, size_t *len,
               mr_err *err);

/* npy_format written to path atomically. */
int npy_save(const char *path, const double *data, const size_t *shape, int ndim, mr_err *err);

#endif
