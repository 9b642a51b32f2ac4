/* geodesic: shortest-path distances between every pair of nodes of a
 * k-nearest-neighbour graph (Isomap's geodesic distances).
 *
 *     knn_graph(X, n, n, dim, k, idx, dist, &err);      // analysis/knn.h
 *     geodesic_all_pairs(n, k, idx, dist, 2, D, &err);  // D: n x n
 *
 * The graph is the symmetrised one of the neighbour lists: node i and
 * idx[i * k + j] are joined by an edge of length dist[i * k + j] (a pair
 * listed both ways is one edge; both entries carry the same exact distance,
 * as knn_graph gives them). Dijkstra (indexed 4-ary heap) runs from every
 * node outside a greedy independent set of the graph, the sources drawn by
 * `threads` threads (core/par.h); the rows of the independent set then
 * follow exactly from the Bellman equation over their neighbours' rows. The
 * result is the same, bit for bit, whatever the thread count.
 */
#ifndef MR_GEODESIC_H
#define MR_GEODESIC_H

#include "core/err.h"

/* Fills D (n x n, leading dimension n; column s holds the distances from
 * node s, INFINITY to nodes it cannot reach) from the n x k neighbour lists
 * idx (entries in 0 .. n - 1) and their distances dist, both row-major as
 * knn_graph writes them. threads is clamped to 1 .. PAR_MAX_THREADS.
 * Returns 0, MR_EARG for NULL arrays or n, k < 1, or MR_ENOMEM. */
int geodesic_all_pairs(int n, int k, const int *idx, const double *dist, int threads, double *D,
                       mr_err *err);

/* Dijkstra from the ns nodes src[0..ns-1] only (landmark Isomap): D (n x ns,
 * leading dimension n), column i the distances from src[i]. Same arguments,
 * graph and results otherwise as geodesic_all_pairs. */
int geodesic_from_sources(int n, int k, const int *idx, const double *dist, const int *src,
                          int ns, int threads, double *D, mr_err *err);

#endif
