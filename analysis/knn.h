/* knn: brute-force k nearest neighbours between pose rows, and the k-NN graph.
 *
 * Candidates are found with the Gram trick (one dgemm per block of rows);
 * the returned distances of the chosen neighbours are then recomputed
 * directly as sqrt(sum (a - b)^2), so a pose's distance to an identical pose
 * is exactly 0 and the same pair gives the same bits in the graph and in a
 * query. Neighbour lists are row-major: neighbour j of point i is
 * idx[i * k + j], sorted by increasing distance. Matrices are column-major
 * (see analysis/reducer.h). Functions return 0 or a negative MR_E* code.
 */
#ifndef MR_KNN_H
#define MR_KNN_H

#include "core/err.h"

/* Exact Euclidean distance between row i of A and row j of B (dim values). */
double knn_dist(const double *A, int lda, int i, const double *B, int ldb, int j, int dim);

/* The k smallest of the n values row[0], row[ld], ..., row[(n - 1) * ld],
 * index skip left out (-1: none): val[0..k-1] ascending and their indices
 * idx (an equal value keeps the lower index first). Needs n >= k (n > k
 * with a skip). */
void knn_select(const double *row, int ld, int n, int k, int skip, int *idx, double *val);

/* For each of the m rows of Q, its k nearest rows of X (n x dim), self
 * matches included: idx (m x k) and Euclidean distances dist (m x k, may be
 * NULL). 1 <= k <= n. */
int knn_query(const double *X, int ldx, int n, int dim, const double *Q, int ldq, int m,
              int k, int *idx, double *dist, mr_err *err);

/* The k nearest OTHER rows of each row of X (n x dim): idx, dist as above
 * (n x k). 1 <= k <= n - 1. */
int knn_graph(const double *X, int ldx, int n, int dim, int k, int *idx, double *dist,
              mr_err *err);

/* Connected components of the symmetrised graph (i ~ idx[i*k+j]); labels
 * (n, may be NULL) receives 0..ncomp-1. Returns the component count, or a
 * negative code. */
int knn_components(int n, int k, const int *idx, int *labels, mr_err *err);

/* The smallest k >= 1 whose symmetrised k-NN graph of X is connected
 * (n - 1 at most), through *kmin. Cost O(n^2 log n) time and n^2 ints of
 * memory: meant for error messages. */
int knn_min_connecting_k(const double *X, int ldx, int n, int dim, int *kmin, mr_err *err);

#endif
