/* landmarks: which training poses the landmark methods (kernel PCA with
 * landmarks, analysis/kpca_nys.h; landmark Isomap, analysis/isomap.h) use.
 *
 * m of the n poses uniformly at random without replacement (partial
 * Fisher-Yates, xorshift64 from a fixed seed: the same n and m give the same
 * landmarks), sorted ascending; every pose (0 .. n-1) when m >= n.
 */
#ifndef MR_LANDMARKS_H
#define MR_LANDMARKS_H

/* idx[0 .. min(m, n) - 1]; returns 0, or a negative code (MR_ENOMEM). */
int landmarks_pick(int n, int m, int *idx);

#endif
