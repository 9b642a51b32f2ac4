/* dump: the feature matrices of a single run as NumPy files, for the scale
 * benchmark's scikit-learn side (bench/scale_big.sh, bench/scale_sklearn.py).
 *
 * A debug path, not a config key: when the environment variable
 * MR_DEBUG_MATRICES names a folder (which must exist), the first fold's
 * training and test matrices are written there as train.npy and test.npy,
 * float64 of shape (d, n): the column-major n x d matrix as it is in memory,
 * so numpy.load(...).T is the n x d matrix of poses (rows) and features.
 * Unset or empty: nothing is written.
 */
#ifndef MR_DUMP_H
#define MR_DUMP_H

#include "core/err.h"
#include "model/mmat.h"

/* Writes train.npy and test.npy (test only when te->n > 0) into
 * $MR_DEBUG_MATRICES when it is set; 0, or a negative code (MR_EIO). */
int dump_matrices(const mmat *tr, const mmat *te, mr_err *err);

#endif
