/* gplvm_int: what gplvm.c and gplvm_obj.c share (not a public interface). */
#ifndef MR_GPLVM_INT_H
#define MR_GPLVM_INT_H

/* K (na x nb, ldk >= na) = sf2 exp(-1/2 sum_j w_j (a_ij - b_kj)^2) between
 * the rows of A (na x q) and B (nb x q); direct differences (no Gram trick),
 * so K(x, x) is exactly sf2. A kernel of a set with itself (A == B) is
 * computed on one triangle and mirrored. */
void gplvm_rbf(const double *A, int lda, int na, const double *B, int ldb, int nb, int q,
               double sf2, const double *w, double *K, int ldk);

#endif
