/* knn: k nearest neighbours between pose rows, and the k-NN graph.
 *
 * Two exact searches. Brute force: candidates from the Gram trick (one
 * dgemm per block of rows), O(n m d) time. Indexed: one kd-tree (FLANN's
 * single kd-tree, searched without a check limit, so its neighbours are the
 * exact ones), built per call. knn_query and knn_graph choose (KNN_AUTO):
 * the tree when the searched set has at least KNN_INDEX_MIN_N rows and there
 * are at least KNN_INDEX_MIN_Q queries, brute force otherwise, so every run
 * below that size (the shipped configs: N <= 4,106) is searched exactly as
 * before, byte for byte. On CMU poses at d = 60 (bench/bench_knn.c; figures
 * in bench/README.md, "Scale") the tree takes about a third of brute
 * force's CPU time at 20,000 poses and less at 70,000; both give the same
 * neighbours (recall 1), except that among poses at exactly the same
 * distance at the k-th place the two may keep different ones. FLANN's
 * forest of randomised kd-trees (KNN_FOREST) is faster still but
 * approximate (recall 0.91 at 128 checks, 20,000 poses) and its trees
 * differ from one build to the next, so nothing uses it by default.
 * Either way the returned distances of the chosen neighbours are then recomputed
 * directly as sqrt(sum (a - b)^2), so a pose's distance to an identical pose
 * is exactly 0 and the same pair gives the same bits in the graph and in a
 * query. Neighbour lists are row-major: neighbour j of point i is
 * idx[i * k + j], sorted by increasing distance. Matrices are column-major
 * (see analysis/reducer.h). Functions return 0 or a negative MR_E* code.
 */
#ifndef MR_KNN_H
#define MR_KNN_H

#include "core/err.h"

/* The search: KNN_AUTO picks (see above); KNN_EXACT brute force; KNN_TREE
 * one kd-tree searched exhaustively (exact); KNN_FOREST the randomised
 * kd-tree forest (approximate, for measurements). */
enum knn_mode { KNN_AUTO = 0, KNN_EXACT, KNN_FOREST, KNN_TREE };

/* Rows (searched set) and queries from which KNN_AUTO uses the tree. */
#define KNN_INDEX_MIN_N 10000
#define KNN_INDEX_MIN_Q 1000
#define KNN_FOREST_TREES 4
#define KNN_FOREST_CHECKS 128

/* How to search; zero fields mean the defaults (KNN_AUTO, the forest's
 * trees and checks, one core). */
typedef struct knn_desc {
    int mode;   /* enum knn_mode */
    int trees;  /* KNN_FOREST: randomised trees */
    int checks; /* KNN_FOREST: leaves visited per query (more: slower, closer to exact) */
    int cores;  /* threads for the index's queries */
} knn_desc;

/* 1 when d (NULL: defaults) would search n rows for m queries with an index,
 * 0 when brute force. */
int knn_uses_index(const knn_desc *d, int n, int m);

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

/* knn_query and knn_graph with a chosen search (d NULL: KNN_AUTO). */
int knn_query_desc(const knn_desc *d, const double *X, int ldx, int n, int dim, const double *Q,
                   int ldq, int m, int k, int *idx, double *dist, mr_err *err);
int knn_graph_desc(const knn_desc *d, const double *X, int ldx, int n, int dim, int k, int *idx,
                   double *dist, mr_err *err);

/* Connected components of the symmetrised graph (i ~ idx[i*k+j]); labels
 * (n, may be NULL) receives 0..ncomp-1. Returns the component count, or a
 * negative code. */
int knn_components(int n, int k, const int *idx, int *labels, mr_err *err);

/* The smallest k >= 1 whose symmetrised k-NN graph of X (knn_graph's, so
 * indexed above the threshold) is connected (n - 1 at most), through
 * *kmin. One neighbour list of kmax = 16, 32, 64, ... neighbours (doubled
 * until it connects), its j-th neighbours added for j = 1, 2, ... into a
 * union-find: memory O(n kmax), not n^2. Meant for error messages. */
int knn_min_connecting_k(const double *X, int ldx, int n, int dim, int *kmin, mr_err *err);

#endif
