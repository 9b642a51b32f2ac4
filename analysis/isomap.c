/* isomap: the fit (neighbour graph, geodesics, MDS matrix, eigen step),
 * the out-of-sample projection through the geodesics, and the pre-images
 * (barycentric, learned); see isomap.h. */
#include "analysis/isomap.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/geodesic.h"
#include "analysis/knn.h"
#include "analysis/la.h"
#include "analysis/la_eig.h"
#include "analysis/preimage.h"
#include "core/clock.h"

struct iso_model {
    int n, dim, rank, k;
    double *X;    /* n x dim */
    double *D;    /* n x n geodesics */
    double *c;    /* n: column means of D^2 */
    double call;  /* mean of c */
    double *V;    /* n x rank eigenvectors */
    double *lam;  /* rank */
    double *Ytr;  /* n x rank */
    double build_s, eig_s;
};

/* Out of memory anywhere in the fit: one message, naming the n x n size. */
static int fit_nomem(int n, mr_err *err)
{
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "isomap: out of memory (n %d: %.0f MB per n x n "
                      "matrix)", n, (double)n * n * 8 / 1e6);
}

/* The geodesics m->D of the training poses along their symmetrised k-NN
 * graph; MR_EGRAPH, naming the smallest k that would connect it, when the
 * graph is disconnected. */
static int geodesics(iso_model *m, int threads, mr_err *err)
{
    int n = m->n, k = m->k, ret = 0;
    int *idx = malloc((size_t)n * k * sizeof *idx);
    double *dist = malloc((size_t)n * k * sizeof *dist);
    if (!idx || !dist) {
        ret = fit_nomem(n, err);
        goto fail;
    }
    if ((ret = knn_graph(m->X, n, n, m->dim, k, idx, dist, err)) < 0)
        goto fail;
    int comps = knn_components(n, k, idx, NULL, err);
    if (comps < 0) {
        ret = comps;
        goto fail;
    }
    if (comps > 1) {
        int kmin = 0;
        if ((ret = knn_min_connecting_k(m->X, n, n, m->dim, &kmin, err)) < 0)
            goto fail;
        ret = mr_err_set(err, MR_EGRAPH, NULL, 0,
                         "isomap: the %d-nearest-neighbour graph of the %d training poses has %d "
                         "connected components; neighbors = %d would connect it", k, n, comps, kmin);
        goto fail;
    }
    m->D = la_big_alloc((size_t)n * n * sizeof *m->D);
    if (!m->D) {
        ret = fit_nomem(n, err);
        goto fail;
    }
    ret = geodesic_all_pairs(n, k, idx, dist, threads, m->D, err);
fail:
    free(idx);
    free(dist);
    return ret;
}

/* The column means c_j of D^2 and their mean (D is symmetric up to
 * rounding: columns are read). */
static void geodesic_means(iso_model *m)
{
    int n = m->n;
    double call = 0.0;
    for (int j = 0; j < n; j++) {
        const double *col = m->D + (size_t)j * n;
        double s = 0.0;
        for (int i = 0; i < n; i++)
            s += col[i] * col[i];
        m->c[j] = s / n;
        call += m->c[j];
    }
    m->call = call / n;
}

/* The MDS matrix B = -1/2 J D^2 J (n x n, upper triangle written) from the
 * geodesics and their column means. */
static void mds_matrix(const iso_model *m, double *B)
{
    int n = m->n;
    for (int j = 0; j < n; j++) {
        const double *col = m->D + (size_t)j * n;
        double *bc = B + (size_t)j * n;
        double cj = m->c[j] - m->call;
        for (int i = 0; i <= j; i++)
            bc[i] = -0.5 * (col[i] * col[i] - m->c[i] - cj);
    }
}

/* The top r eigenpairs of the MDS matrix B: the rank, the eigenvalues and
 * vectors, and the training embedding sqrt(lambda_k) v_k. */
static int mds_embed(iso_model *m, const double *B, int r, double eig_tol, mr_err *err)
{
    int n = m->n;
    m->V = malloc((size_t)n * r * sizeof *m->V);
    m->Ytr = malloc((size_t)n * r * sizeof *m->Ytr);
    m->lam = malloc((size_t)r * sizeof *m->lam);
    if (!m->V || !m->Ytr || !m->lam)
        return fit_nomem(n, err);
    int rank = la_eig_embed(n, B, n, r, eig_tol, m->lam, m->V, n, m->Ytr, n, err);
    if (rank == 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "isomap: MDS matrix has no positive eigenvalue");
    if (rank < 0)
        return rank;
    m->rank = rank;
    return 0;
}

int iso_fit(const iso_desc *d, const double *X, int ldx, int n, int dim, iso_model **out,
            mr_err *err)
{
    int ret = 0;
    iso_model *m = NULL;
    double *B = NULL;
    iso_desc dd = d ? *d : (iso_desc){0};
    double t0 = mr_now_s();
    if (out)
        *out = NULL;
    if (!X || !out || n < 3 || dim < 1 || ldx < n || dd.r < 0 || dd.neighbors < 0)
        return mr_err_set(err, MR_EARG, NULL, 0, "iso_fit: bad arguments (n %d, dim %d, r %d, k %d)",
                          n, dim, dd.r, dd.neighbors);
    int k = dd.neighbors ? dd.neighbors : 10;
    if (k > n - 1)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "isomap: %d neighbours asked for but only %d training poses", k, n);
    int r = dd.r ? dd.r : 20;
    if (r > n - 1)
        r = n - 1;
    m = calloc(1, sizeof *m);
    if (!m)
        goto nomem;
    m->n = n;
    m->dim = dim;
    m->k = k;
    m->X = malloc((size_t)n * dim * sizeof *m->X);
    m->c = calloc((size_t)n, sizeof *m->c);
    if (!m->X || !m->c)
        goto nomem;
    for (int j = 0; j < dim; j++)
        memcpy(m->X + (size_t)j * n, X + (size_t)j * ldx, (size_t)n * sizeof *m->X);
    if ((ret = geodesics(m, dd.threads > 0 ? dd.threads : 2, err)) < 0)
        goto fail;
    geodesic_means(m);
    B = la_big_alloc((size_t)n * n * sizeof *B);
    if (!B)
        goto nomem;
    mds_matrix(m, B);
    double t1 = mr_now_s();
    m->build_s = t1 - t0;
    if ((ret = mds_embed(m, B, r, dd.eig_tol, err)) < 0)
        goto fail;
    la_big_free(B);
    B = NULL;
    m->eig_s = mr_now_s() - t1;
    *out = m;
    m = NULL;
    goto fail;
nomem:
    ret = fit_nomem(n, err);
fail:
    iso_destroy(m);
    la_big_free(B);
    return ret;
}

int iso_rank(const iso_model *m) { return m ? m->rank : 0; }
int iso_dim(const iso_model *m) { return m ? m->dim : 0; }
int iso_neighbors(const iso_model *m) { return m ? m->k : 0; }
const double *iso_train_embedding(const iso_model *m) { return m ? m->Ytr : NULL; }
const double *iso_geodesics(const iso_model *m) { return m ? m->D : NULL; }

void iso_timings(const iso_model *m, double *build_s, double *eig_s)
{
    if (build_s)
        *build_s = m ? m->build_s : 0.0;
    if (eig_s)
        *eig_s = m ? m->eig_s : 0.0;
}

int iso_project(const iso_model *md, const double *X, int ldx, int m, double *Y, int ldy,
                mr_err *err)
{
    if (!md || !X || !Y || m <= 0 || ldx < m || ldy < m)
        return mr_err_set(err, MR_EARG, NULL, 0, "iso_project: bad arguments (n %d)", m);
    int n = md->n, k = md->k, ret = 0;
    int bs = m < 256 ? m : 256;
    int *idx = malloc((size_t)m * k * sizeof *idx);
    double *dist = malloc((size_t)m * k * sizeof *dist);
    double *Bq = la_big_alloc((size_t)bs * n * sizeof *Bq);
    double *Vs = malloc((size_t)n * md->rank * sizeof *Vs);
    double *g = malloc((size_t)n * sizeof *g);
    if (!idx || !dist || !Bq || !Vs || !g) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "iso_project: out of memory");
        goto fail;
    }
    if ((ret = knn_query(md->X, n, n, md->dim, X, ldx, m, k, idx, dist, err)) < 0)
        goto fail;
    for (int q = 0; q < md->rank; q++) {
        double s = 1.0 / sqrt(md->lam[q]);
        for (int i = 0; i < n; i++)
            Vs[i + (size_t)q * n] = md->V[i + (size_t)q * n] * s;
    }
    for (int b0 = 0; b0 < m; b0 += bs) {
        int cnt = m - b0 < bs ? m - b0 : bs;
        for (int q = 0; q < cnt; q++) {
            const int *nb = idx + (size_t)(b0 + q) * k;
            const double *dn = dist + (size_t)(b0 + q) * k;
            for (int j = 0; j < n; j++)
                g[j] = INFINITY;
            for (int a = 0; a < k; a++) {
                /* D(nb[a], j) for all j: column nb[a] (D is symmetric). */
                const double *col = md->D + (size_t)nb[a] * n;
                double e = dn[a];
                for (int j = 0; j < n; j++) {
                    double v = e + col[j];
                    if (v < g[j])
                        g[j] = v;
                }
            }
            double mg = 0.0;
            for (int j = 0; j < n; j++) {
                g[j] *= g[j];
                mg += g[j];
            }
            mg /= n;
            for (int j = 0; j < n; j++)
                Bq[q + (size_t)j * cnt] = 0.5 * (md->c[j] - g[j] + mg - md->call);
        }
        la_gemm('N', 'N', cnt, md->rank, n, 1.0, Bq, cnt, Vs, n, 0.0, Y + b0, ldy);
    }
fail:
    free(idx);
    free(dist);
    la_big_free(Bq);
    free(Vs);
    free(g);
    return ret;
}

int iso_check_preimage(preimage_method pm, mr_err *err)
{
    if (pm == PREIMAGE_DEFAULT || pm == PREIMAGE_BARYCENTRIC || pm == PREIMAGE_LEARNED)
        return 0;
    return mr_err_set(err, MR_EARG, NULL, 0,
                      "Isomap has no '%s' pre-image (use barycentric or learned)",
                      preimage_method_name(pm));
}

int iso_reconstruct(const iso_model *md, preimage_method pm, int k, double ridge, int rr,
                    const double *Y, int ldy, int m, double *Xhat, int ldxh, mr_err *err)
{
    if (!md || !Y || !Xhat || m <= 0 || ldy < m || ldxh < m || rr < 1 || rr > md->rank)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "iso_reconstruct: bad arguments (n %d, rr %d, rank %d)", m, rr,
                          md ? md->rank : 0);
    int ret = iso_check_preimage(pm, err);
    if (ret < 0)
        return ret;
    if (k <= 0)
        k = 10;
    if (pm == PREIMAGE_DEFAULT || pm == PREIMAGE_BARYCENTRIC) {
        if (ridge <= 0)
            ridge = 1e-2;
        return preimage_barycentric(md->Ytr, md->n, md->n, rr, md->X, md->n, md->dim, Y, ldy, m,
                                    k, ridge, Xhat, ldxh, err);
    }
    if (ridge <= 0)
        ridge = 1e-3;
    return preimage_learned(md->Ytr, md->n, md->n, rr, md->X, md->n, md->dim, Y, ldy, m, ridge,
                            Xhat, ldxh, err);
}

int iso_explained_variance(const iso_model *m, double *ratio, int k)
{
    if (!m || !ratio || k < 0)
        return MR_EARG;
    int n = m->n, ret;
    /* The sum of the positive eigenvalues of B needs the whole spectrum:
     * rebuild B from D (the fit freed it) and take its eigenvalues. */
    double *B = la_big_alloc((size_t)n * n * sizeof *B);
    double *ev = malloc((size_t)n * sizeof *ev);
    if (!B || !ev) {
        la_big_free(B);
        free(ev);
        return MR_ENOMEM;
    }
    mds_matrix(m, B);
    ret = la_eigvals_sym(n, B, n, ev, NULL);
    double pos = 0.0;
    if (ret == 0)
        for (int i = 0; i < n; i++)
            if (ev[i] > 0)
                pos += ev[i];
    la_big_free(B);
    free(ev);
    if (ret < 0)
        return ret;
    int w = k < m->rank ? k : m->rank;
    for (int i = 0; i < k; i++)
        ratio[i] = (i < w && pos > 0) ? m->lam[i] / pos : 0.0;
    return w;
}

void iso_destroy(iso_model *m)
{
    if (!m)
        return;
    free(m->X);
    la_big_free(m->D);
    free(m->c);
    free(m->V);
    free(m->lam);
    free(m->Ytr);
    free(m);
}
