/* knn_index: FLANN kd-tree candidates for knn.c (see knn_index.h). The only
 * file that includes flann.h. Each call builds its own index and frees it,
 * so calls on several threads share nothing of ours; FLANN itself sets its
 * global log level on every call (always the same value here), and only the
 * forest seeds the C library's rand(). */
#include "analysis/knn_index.h"

#include <flann/flann.h>
#include <stdlib.h>

/* Row-major copy of n rows of column-major A (FLANN wants rows contiguous). */
static double *rows_copy(const double *A, int lda, int n, int dim)
{
    double *R = malloc((size_t)n * dim * sizeof *R);
    if (!R)
        return NULL;
    for (int c = 0; c < dim; c++)
        for (int i = 0; i < n; i++)
            R[(size_t)i * dim + c] = A[i + (size_t)c * lda];
    return R;
}

static void index_params(const knn_desc *d, struct FLANNParameters *p)
{
    *p = DEFAULT_FLANN_PARAMETERS;
    p->log_level = FLANN_LOG_NONE;
    p->cores = d->cores > 0 ? d->cores : 1;
    p->eps = 0.0f;
    if (d->mode == KNN_TREE) { /* one kd-tree searched to the end: exact */
        p->algorithm = FLANN_INDEX_KDTREE_SINGLE;
        p->leaf_max_size = 10;
        p->checks = FLANN_CHECKS_UNLIMITED;
        p->random_seed = 0; /* no randomness: FLANN leaves the C library's rand() alone */
    } else { /* a forest of randomised kd-trees, `checks` leaves per query */
        p->algorithm = FLANN_INDEX_KDTREE;
        p->trees = d->trees > 0 ? d->trees : KNN_FOREST_TREES;
        p->checks = d->checks > 0 ? d->checks : KNN_FOREST_CHECKS;
        p->random_seed = 20261218; /* srand()s the C library: not thread-safe */
    }
}

/* Row qi's k candidates out of the kq FLANN returned (nb), leaving out qi
 * itself when self (FLANN may rank an identical pose before it). */
static void drop_self(const int *nb, int kq, int k, int self, int qi, int *out)
{
    int c = 0;
    for (int j = 0; j < kq && c < k; j++) {
        if (nb[j] < 0 || (self && nb[j] == qi))
            continue;
        out[c++] = nb[j];
    }
    /* FLANN found fewer than k (it should not with unlimited or enough
     * checks): pad with distinct rows so the caller still gets k valid ones. */
    for (int cand = 0; c < k; cand++) {
        int dup = (self && cand == qi);
        for (int j = 0; j < c && !dup; j++)
            dup = out[j] == cand;
        if (!dup)
            out[c++] = cand;
    }
}

int knn_index_candidates(const knn_desc *d, const double *X, int ldx, int n, int dim,
                         const double *Q, int ldq, int m, int k, int self, int *idx, mr_err *err)
{
    int ret = 0;
    int kq = self ? k + 1 : k;
    struct FLANNParameters p;
    index_params(d, &p);
    flann_index_t index = NULL;
    double *R = rows_copy(X, ldx, n, dim);
    double *RQ = self ? R : rows_copy(Q, ldq, m, dim);
    int *nb = malloc((size_t)m * kq * sizeof *nb);
    double *dd = malloc((size_t)m * kq * sizeof *dd);
    if (!R || !RQ || !nb || !dd) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "knn: out of memory (index of %d x %d)", n, dim);
        goto fail;
    }
    float speedup = 0.0f;
    index = flann_build_index_double(R, n, dim, &speedup, &p);
    if (!index || flann_find_nearest_neighbors_index_double(index, RQ, m, nb, dd, kq, &p) < 0) {
        ret = mr_err_set(err, MR_ENUMERIC, NULL, 0, "knn: FLANN search failed (%d x %d)", n, dim);
        goto fail;
    }
    for (int qi = 0; qi < m; qi++)
        drop_self(nb + (size_t)qi * kq, kq, k, self, qi, idx + (size_t)qi * k);
fail:
    if (index)
        flann_free_index_double(index, &p);
    if (RQ != R)
        free(RQ);
    free(R);
    free(nb);
    free(dd);
    return ret;
}
