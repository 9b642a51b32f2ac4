/* landmarks: which training poses the landmark methods (kernel PCA with
 * landmarks, analysis/kpca_nys.h; landmark Isomap, analysis/isomap.h) use.
 *
 * Three choices, each deterministic (the same poses and m give the same
 * landmarks), the indices returned sorted ascending, every pose (0 .. n-1)
 * when m >= n:
 *
 * - LANDMARKS_RANDOM: m of the n poses uniformly at random without
 *   replacement (partial Fisher-Yates, xorshift64 from a fixed seed).
 * - LANDMARKS_KMEANSPP: k-means++ seeding (Arthur & Vassilvitskii 2007): the
 *   first landmark drawn uniformly, each next one with probability
 *   proportional to its squared distance to the nearest landmark so far
 *   (xorshift64 from a fixed seed).
 * - LANDMARKS_FARTHEST: farthest-point sampling: the first landmark is the
 *   pose farthest from the mean pose, each next one the pose farthest from
 *   the landmarks so far (ties: the lowest index).
 *
 * The last two cost O(c m dim) for c candidate poses: all n when n <=
 * LANDMARKS_CAND_PER_M * m, else that many drawn at random as for
 * LANDMARKS_RANDOM (so a large set costs what 16 m poses cost).
 */
#ifndef MR_LANDMARKS_H
#define MR_LANDMARKS_H

enum landmarks_choice { LANDMARKS_RANDOM = 0, LANDMARKS_KMEANSPP, LANDMARKS_FARTHEST };

#define LANDMARKS_CAND_PER_M 16

/* "random", "kmeans++", "farthest" (NULL for an unknown value). */
const char *landmarks_choice_name(int choice);

/* Random: idx[0 .. min(m, n) - 1]; returns 0, or a negative code (MR_ENOMEM). */
int landmarks_pick(int n, int m, int *idx);

/* choice (enum landmarks_choice) over the n poses of X (n x dim,
 * column-major, leading dimension ldx): idx[0 .. min(m, n) - 1]; returns 0,
 * or a negative code (MR_ENOMEM, MR_EARG for an unknown choice). */
int landmarks_choose(int choice, const double *X, int ldx, int n, int dim, int m, int *idx);

#endif
