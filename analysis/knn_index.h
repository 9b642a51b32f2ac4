/* knn_index: candidate neighbours from a FLANN index (kd-trees), for knn.c.
 * Internal to the knn module: callers use knn_query / knn_graph (knn.h).
 */
#ifndef MR_KNN_INDEX_H
#define MR_KNN_INDEX_H

#include "analysis/knn.h"
#include "core/err.h"

/* For each of the m rows of Q, k candidate neighbours among the n rows of X
 * (both column-major) from a FLANN index built as d says (d->mode
 * KNN_FOREST or KNN_TREE), into idx (m x k, row-major, unsorted). self: Q
 * is X and row i's own index is left out (k <= n - 1). Returns 0 or a
 * negative code (MR_ENOMEM, MR_ERUNTIME when FLANN fails). */
int knn_index_candidates(const knn_desc *d, const double *X, int ldx, int n, int dim,
                         const double *Q, int ldq, int m, int k, int self, int *idx, mr_err *err);

#endif
