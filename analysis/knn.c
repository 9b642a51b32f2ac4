/* knn: candidate neighbours from Gram-trick distance blocks, refined with
 * exact distances; connected components by union-find; see knn.h. */
#include "analysis/knn.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/knn_index.h"
#include "analysis/la.h"

/* Rows of the distance block computed at once: bounds scratch memory to
 * KNN_BLOCK x n doubles. */
#define KNN_BLOCK 256

double knn_dist(const double *A, int lda, int i, const double *B, int ldb, int j, int dim)
{
    double s = 0.0;
    for (int c = 0; c < dim; c++) {
        double d = A[i + (size_t)c * lda] - B[j + (size_t)c * ldb];
        s += d * d;
    }
    return sqrt(s);
}

/* Insertion into a sorted list of k: fine for the small k used here. */
void knn_select(const double *row, int ld, int n, int k, int skip, int *idx, double *val)
{
    int cnt = 0;
    for (int j = 0; j < n; j++) {
        if (j == skip)
            continue;
        double v = row[(size_t)j * ld];
        if (cnt == k && v >= val[k - 1])
            continue;
        int p = cnt < k ? cnt++ : k - 1;
        while (p > 0 && val[p - 1] > v) {
            val[p] = val[p - 1];
            idx[p] = idx[p - 1];
            p--;
        }
        val[p] = v;
        idx[p] = j;
    }
}

/* Exact distances for the chosen neighbours, then re-sort (the exact values
 * can reorder near-ties). */
static void refine(const double *X, int ldx, const double *Q, int ldq, int qi, int dim, int k,
                   int *idx, double *d)
{
    for (int j = 0; j < k; j++)
        d[j] = knn_dist(Q, ldq, qi, X, ldx, idx[j], dim);
    for (int a = 1; a < k; a++) {
        double v = d[a];
        int id = idx[a];
        int p = a;
        while (p > 0 && (d[p - 1] > v || (d[p - 1] == v && idx[p - 1] > id))) {
            d[p] = d[p - 1];
            idx[p] = idx[p - 1];
            p--;
        }
        d[p] = v;
        idx[p] = id;
    }
}

static int knn_common(const double *X, int ldx, int n, int dim, const double *Q, int ldq,
                      int m, int k, int self, int *idx, double *dist, mr_err *err)
{
    int ret = 0;
    double *xx = malloc((size_t)n * sizeof *xx);
    double *qq = malloc((size_t)m * sizeof *qq);
    int bs = m < KNN_BLOCK ? m : KNN_BLOCK;
    double *D = la_big_alloc((size_t)bs * n * sizeof *D);
    double *tmp = malloc((size_t)k * sizeof *tmp);
    if (!xx || !qq || !D || !tmp) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "knn: out of memory (%d x %d)", m, n);
        goto fail;
    }
    la_row_sqnorms(X, ldx, n, dim, xx);
    la_row_sqnorms(Q, ldq, m, dim, qq);
    for (int b0 = 0; b0 < m; b0 += bs) {
        int nb = m - b0 < bs ? m - b0 : bs;
        if ((ret = la_sqdist(Q + b0, ldq, nb, X, ldx, n, dim, qq + b0, xx, D, nb, err)) < 0)
            goto fail;
        for (int i = 0; i < nb; i++) {
            int qi = b0 + i;
            int *id = idx + (size_t)qi * k;
            double *dd = dist ? dist + (size_t)qi * k : tmp;
            knn_select(D + i, nb, n, k, self ? qi : -1, id, dd);
            refine(X, ldx, Q, ldq, qi, dim, k, id, dd);
        }
    }
fail:
    free(xx);
    free(qq);
    la_big_free(D);
    free(tmp);
    return ret;
}

int knn_uses_index(const knn_desc *d, int n, int m)
{
    int mode = d ? d->mode : KNN_AUTO;
    if (mode == KNN_AUTO)
        return n >= KNN_INDEX_MIN_N && m >= KNN_INDEX_MIN_Q;
    return mode == KNN_FOREST || mode == KNN_TREE;
}

/* Candidates from the index, then the exact distances and order of refine. */
static int knn_indexed(const knn_desc *d, const double *X, int ldx, int n, int dim,
                       const double *Q, int ldq, int m, int k, int self, int *idx, double *dist,
                       mr_err *err)
{
    static const knn_desc dflt = {0};
    knn_desc dd = d ? *d : dflt;
    if (dd.mode == KNN_AUTO)
        dd.mode = KNN_TREE;
    int ret = knn_index_candidates(&dd, X, ldx, n, dim, Q, ldq, m, k, self, idx, err);
    double *tmp = dist ? NULL : malloc((size_t)k * sizeof *tmp);
    if (ret == 0 && !dist && !tmp)
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "knn: out of memory");
    for (int qi = 0; ret == 0 && qi < m; qi++)
        refine(X, ldx, Q, ldq, qi, dim, k, idx + (size_t)qi * k,
               dist ? dist + (size_t)qi * k : tmp);
    free(tmp);
    return ret;
}

int knn_query_desc(const knn_desc *d, const double *X, int ldx, int n, int dim, const double *Q,
                   int ldq, int m, int k, int *idx, double *dist, mr_err *err)
{
    if (!X || !Q || !idx || n <= 0 || m <= 0 || dim <= 0 || ldx < n || ldq < m || k < 1 || k > n)
        return mr_err_set(err, MR_EARG, NULL, 0, "knn_query: bad arguments (n %d, m %d, k %d)",
                          n, m, k);
    if (knn_uses_index(d, n, m))
        return knn_indexed(d, X, ldx, n, dim, Q, ldq, m, k, 0, idx, dist, err);
    return knn_common(X, ldx, n, dim, Q, ldq, m, k, 0, idx, dist, err);
}

int knn_graph_desc(const knn_desc *d, const double *X, int ldx, int n, int dim, int k, int *idx,
                   double *dist, mr_err *err)
{
    if (!X || !idx || n <= 1 || dim <= 0 || ldx < n || k < 1 || k > n - 1)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "knn_graph: bad arguments (n %d, k %d; need 1 <= k <= n - 1)", n, k);
    if (knn_uses_index(d, n, n))
        return knn_indexed(d, X, ldx, n, dim, X, ldx, n, k, 1, idx, dist, err);
    return knn_common(X, ldx, n, dim, X, ldx, n, k, 1, idx, dist, err);
}

int knn_query(const double *X, int ldx, int n, int dim, const double *Q, int ldq, int m,
              int k, int *idx, double *dist, mr_err *err)
{
    return knn_query_desc(NULL, X, ldx, n, dim, Q, ldq, m, k, idx, dist, err);
}

int knn_graph(const double *X, int ldx, int n, int dim, int k, int *idx, double *dist,
              mr_err *err)
{
    return knn_graph_desc(NULL, X, ldx, n, dim, k, idx, dist, err);
}

static int uf_find(int *par, int x)
{
    while (par[x] != x) {
        par[x] = par[par[x]];
        x = par[x];
    }
    return x;
}

/* Returns 1 when a merge happened. */
static int uf_union(int *par, int a, int b)
{
    a = uf_find(par, a);
    b = uf_find(par, b);
    if (a == b)
        return 0;
    if (a < b)
        par[b] = a;
    else
        par[a] = b;
    return 1;
}

int knn_components(int n, int k, const int *idx, int *labels, mr_err *err)
{
    int *par = malloc((size_t)n * sizeof *par);
    if (!par)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "knn_components: out of memory");
    for (int i = 0; i < n; i++)
        par[i] = i;
    int comps = n;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < k; j++)
            comps -= uf_union(par, i, idx[(size_t)i * k + j]);
    if (labels) {
        int next = 0;
        for (int i = 0; i < n; i++)
            labels[i] = -1;
        for (int i = 0; i < n; i++) {
            int r = uf_find(par, i);
            if (labels[r] < 0)
                labels[r] = next++;
            labels[i] = labels[r];
        }
    }
    free(par);
    return comps;
}

/* Adds the j-th neighbours (j = 1, 2, ...) of every point of a kk-list to
 * the union-find par; the j at which one component is left, or 0. */
static int connect_by_rank(int n, int kk, const int *idx, int *par)
{
    int comps = n;
    for (int i = 0; i < n; i++)
        par[i] = i;
    for (int j = 0; j < kk; j++) {
        for (int i = 0; i < n; i++)
            comps -= uf_union(par, i, idx[(size_t)i * kk + j]);
        if (comps == 1)
            return j + 1;
    }
    return 0;
}

int knn_min_connecting_k(const double *X, int ldx, int n, int dim, int *kmin, mr_err *err)
{
    int ret = 0;
    if (!X || !kmin || n <= 0 || dim <= 0 || ldx < n)
        return mr_err_set(err, MR_EARG, NULL, 0, "knn_min_connecting_k: bad arguments");
    *kmin = 1;
    if (n <= 1)
        return 0;
    int *par = malloc((size_t)n * sizeof *par);
    int *idx = NULL;
    if (!par)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "knn_min_connecting_k: out of memory (n %d)", n);
    for (int kk = 16;; kk *= 2) {
        if (kk > n - 1)
            kk = n - 1;
        free(idx);
        idx = malloc((size_t)n * kk * sizeof *idx);
        if (!idx) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0,
                             "knn_min_connecting_k: out of memory (n %d, k %d)", n, kk);
            break;
        }
        if ((ret = knn_graph(X, ldx, n, dim, kk, idx, NULL, err)) < 0)
            break;
        int j = connect_by_rank(n, kk, idx, par);
        if (j > 0 || kk == n - 1) {
            *kmin = j > 0 ? j : n - 1;
            break;
        }
    }
    free(idx);
    free(par);
    return ret;
}
