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
#include "analysis/landmarks.h"
#include "analysis/preimage.h"
#include "core/clock.h"

struct iso_model {
    int n, dim, rank, k;
    int lm;       /* landmarks (landmark Isomap), 0: exact */
    int nc;       /* geodesic columns: lm, or n */
    int *lidx;    /* lm landmark rows, ascending (NULL when exact) */
    double *X;    /* n x dim */
    double *D;    /* n x nc geodesics: column j from node j, or from landmark j */
    double *c;    /* nc: column means of D^2 over the landmark (every) rows */
    double call;  /* mean of c */
    double *V;    /* nc x rank eigenvectors */
    double *lam;  /* rank */
    double *Ytr;  /* n x rank */
    double *YL, *XL; /* landmark Isomap: the landmarks' rows of Ytr (lm x rank) and X */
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
    m->D = la_big_alloc((size_t)n * m->nc * sizeof *m->D);
    if (!m->D) {
        ret = fit_nomem(n, err);
        goto fail;
    }
    ret = m->lm ? geodesic_from_sources(n, k, idx, dist, m->lidx, m->lm, threads, m->D, err)
                : geodesic_all_pairs(n, k, idx, dist, threads, m->D, err);
fail:
    free(idx);
    free(dist);
    return ret;
}

/* Row i of the nc x nc MDS block: training row i, or landmark i's row. */
static int mds_row(const iso_model *m, int i) { return m->lm ? m->lidx[i] : i; }

/* The column means c_j of D^2 over the MDS rows and their mean (D is
 * symmetric up to rounding: columns are read). */
static void geodesic_means(iso_model *m)
{
    int n = m->n, nc = m->nc;
    double call = 0.0;
    for (int j = 0; j < nc; j++) {
        const double *col = m->D + (size_t)j * n;
        double s = 0.0;
        for (int i = 0; i < nc; i++) {
            double v = col[mds_row(m, i)];
            s += v * v;
        }
        m->c[j] = s / nc;
        call += m->c[j];
    }
    m->call = call / nc;
}

/* The MDS matrix B = -1/2 J D^2 J (nc x nc, upper triangle written) from
 * the geodesics among the MDS rows and their column means. */
static void mds_matrix(const iso_model *m, double *B)
{
    int n = m->n, nc = m->nc;
    for (int j = 0; j < nc; j++) {
        const double *col = m->D + (size_t)j * n;
        double *bc = B + (size_t)j * nc;
        double cj = m->c[j] - m->call;
        for (int i = 0; i <= j; i++) {
            double v = col[mds_row(m, i)];
            bc[i] = -0.5 * (v * v - m->c[i] - cj);
        }
    }
}

/* The top r eigenpairs of the MDS matrix B: the rank, the eigenvalues and
 * vectors, and the training embedding sqrt(lambda_k) v_k. */
static int mds_embed(iso_model *m, const double *B, int r, double eig_tol, mr_err *err)
{
    int n = m->n, nc = m->nc;
    m->V = malloc((size_t)nc * r * sizeof *m->V);
    m->Ytr = malloc((size_t)n * r * sizeof *m->Ytr);
    m->lam = malloc((size_t)r * sizeof *m->lam);
    if (!m->V || !m->Ytr || !m->lam)
        return fit_nomem(n, err);
    /* landmark Isomap: the landmarks' embedding is a scratch here; every
     * training pose is then placed by triangulation (landmark_embedding) */
    int rank = la_eig_embed(nc, B, nc, r, eig_tol, m->lam, m->V, nc, m->Ytr, nc, err);
    if (rank == 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "isomap: MDS matrix has no positive eigenvalue");
    if (rank < 0)
        return rank;
    m->rank = rank;
    return 0;
}

static int oos_embed(const iso_model *md, const int *idx, const double *dist, int m, double *Y,
                     int ldy, mr_err *err);

/* Landmark Isomap: every training pose placed by triangulation from its
 * geodesics to the landmarks (Ytr), and the landmarks' rows of Ytr and X
 * for the learned pre-image. */
static int landmark_embedding(iso_model *m, mr_err *err)
{
    int n = m->n, lm = m->lm, ret = oos_embed(m, NULL, NULL, n, m->Ytr, n, err);
    if (ret < 0)
        return ret;
    m->YL = malloc((size_t)lm * m->rank * sizeof *m->YL);
    m->XL = malloc((size_t)lm * m->dim * sizeof *m->XL);
    if (!m->YL || !m->XL)
        return fit_nomem(n, err);
    for (int l = 0; l < lm; l++) {
        for (int q = 0; q < m->rank; q++)
            m->YL[l + (size_t)q * lm] = m->Ytr[m->lidx[l] + (size_t)q * n];
        for (int j = 0; j < m->dim; j++)
            m->XL[l + (size_t)j * lm] = m->X[m->lidx[l] + (size_t)j * n];
    }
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
    m->lm = dd.landmarks > 0 ? (dd.landmarks < n ? dd.landmarks : n) : 0;
    m->nc = m->lm ? m->lm : n;
    if (r > m->nc - 1)
        r = m->nc - 1;
    if (r < 1) {
        ret = mr_err_set(err, MR_EARG, NULL, 0, "isomap: %d landmarks are too few", m->lm);
        goto fail;
    }
    m->X = malloc((size_t)n * dim * sizeof *m->X);
    m->c = calloc((size_t)m->nc, sizeof *m->c);
    if (m->lm && (!(m->lidx = malloc((size_t)m->lm * sizeof *m->lidx)) ||
                  landmarks_choose(dd.landmark_choice, X, ldx, n, dim, m->lm,
                                   m->lidx) < 0))
        goto nomem;
    if (!m->X || !m->c)
        goto nomem;
    for (int j = 0; j < dim; j++)
        memcpy(m->X + (size_t)j * n, X + (size_t)j * ldx, (size_t)n * sizeof *m->X);
    if ((ret = geodesics(m, dd.threads > 0 ? dd.threads : 2, err)) < 0)
        goto fail;
    geodesic_means(m);
    B = la_big_alloc((size_t)m->nc * m->nc * sizeof *B);
    if (!B)
        goto nomem;
    mds_matrix(m, B);
    double t1 = mr_now_s();
    m->build_s = t1 - t0;
    if ((ret = mds_embed(m, B, r, dd.eig_tol, err)) < 0)
        goto fail;
    la_big_free(B);
    B = NULL;
    if (m->lm && (ret = landmark_embedding(m, err)) < 0)
        goto fail;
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
int iso_landmarks(const iso_model *m) { return m ? m->lm : 0; }
const double *iso_train_embedding(const iso_model *m) { return m ? m->Ytr : NULL; }
const double *iso_geodesics(const iso_model *m) { return m ? m->D : NULL; }

void iso_timings(const iso_model *m, double *build_s, double *eig_s)
{
    if (build_s)
        *build_s = m ? m->build_s : 0.0;
    if (eig_s)
        *eig_s = m ? m->eig_s : 0.0;
}

/* Row of Bq (stride ldb) for one pose from its geodesics g[0..nc-1] to the
 * MDS columns (squared in place): b_j = 1/2 (c_j - g_j^2 + mean g^2 - c). */
static void b_row(const iso_model *md, double *g, double *Bq, int ldb)
{
    int nc = md->nc;
    double mg = 0.0;
    for (int j = 0; j < nc; j++) {
        g[j] *= g[j];
        mg += g[j];
    }
    mg /= nc;
    for (int j = 0; j < nc; j++)
        Bq[(size_t)j * ldb] = 0.5 * (md->c[j] - g[j] + mg - md->call);
}

/* The geodesics g (nc) of a pose whose k nearest training poses are nb at
 * distances dn: g_j = min_a (dn_a + D(nb_a, j)); nb NULL: of training pose
 * `row` itself (landmark Isomap's triangulation of the training poses).
 * DT: NULL, or D transposed (nc x n: row i's geodesics to the landmarks
 * contiguous), the same values read without a stride of n. */
static void pose_geodesics(const iso_model *md, const double *DT, const int *nb,
                           const double *dn, int k, int row, double *g)
{
    int n = md->n, nc = md->nc;
    if (!nb) {
        for (int j = 0; j < nc; j++)
            g[j] = md->D[row + (size_t)j * n];
        return;
    }
    for (int j = 0; j < nc; j++)
        g[j] = INFINITY;
    for (int a = 0; a < k; a++) {
        double e = dn[a];
        if (md->lm && DT) {
            const double *r = DT + (size_t)nb[a] * nc;
            for (int j = 0; j < nc; j++) {
                double v = e + r[j];
                if (v < g[j])
                    g[j] = v;
            }
            continue;
        }
        if (md->lm) { /* column j is from landmark j: row nb[a] of every column */
            for (int j = 0; j < nc; j++) {
                double v = e + md->D[nb[a] + (size_t)j * n];
                if (v < g[j])
                    g[j] = v;
            }
            continue;
        }
        /* D(nb[a], j) for all j: column nb[a] (D is symmetric). */
        const double *col = md->D + (size_t)nb[a] * n;
        for (int j = 0; j < n; j++) {
            double v = e + col[j];
            if (v < g[j])
                g[j] = v;
        }
    }
}

/* Y (m x rank) of m poses from their neighbour lists idx/dist (m x k), or
 * (idx NULL) of the first m training poses: y = Vs^T b (Bengio et al.'s
 * extension; de Silva and Tenenbaum's triangulation for landmarks). */
static int oos_embed(const iso_model *md, const int *idx, const double *dist, int m, double *Y,
                     int ldy, mr_err *err)
{
    int nc = md->nc, k = md->k, ret = 0;
    int bs = m < 256 ? m : 256;
    double *Bq = la_big_alloc((size_t)bs * nc * sizeof *Bq);
    double *Vs = malloc((size_t)nc * md->rank * sizeof *Vs);
    double *g = malloc((size_t)nc * sizeof *g);
    /* landmarks, new poses: D transposed once, so each neighbour's row is
     * read contiguously (a stride of n per value costs a cache miss each) */
    double *DT = md->lm && idx ? la_big_alloc((size_t)md->n * nc * sizeof *DT) : NULL;
    if (!Bq || !Vs || !g || (md->lm && idx && !DT)) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "iso_project: out of memory");
        goto fail;
    }
    for (int j = 0; DT && j < nc; j++)
        for (int i = 0; i < md->n; i++)
            DT[(size_t)i * nc + j] = md->D[i + (size_t)j * md->n];
    for (int q = 0; q < md->rank; q++) {
        double s = 1.0 / sqrt(md->lam[q]);
        for (int i = 0; i < nc; i++)
            Vs[i + (size_t)q * nc] = md->V[i + (size_t)q * nc] * s;
    }
    for (int b0 = 0; b0 < m; b0 += bs) {
        int cnt = m - b0 < bs ? m - b0 : bs;
        for (int q = 0; q < cnt; q++) {
            size_t o = (size_t)(b0 + q) * k;
            pose_geodesics(md, DT, idx ? idx + o : NULL, dist ? dist + o : NULL, k, b0 + q, g);
            b_row(md, g, Bq + q, cnt);
        }
        la_gemm('N', 'N', cnt, md->rank, nc, 1.0, Bq, cnt, Vs, nc, 0.0, Y + b0, ldy);
    }
fail:
    la_big_free(DT);
    la_big_free(Bq);
    free(Vs);
    free(g);
    return ret;
}

int iso_project(const iso_model *md, const double *X, int ldx, int m, double *Y, int ldy,
                mr_err *err)
{
    if (!md || !X || !Y || m <= 0 || ldx < m || ldy < m)
        return mr_err_set(err, MR_EARG, NULL, 0, "iso_project: bad arguments (n %d)", m);
    int k = md->k, ret;
    int *idx = malloc((size_t)m * k * sizeof *idx);
    double *dist = malloc((size_t)m * k * sizeof *dist);
    if (!idx || !dist)
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "iso_project: out of memory");
    else if ((ret = knn_query(md->X, md->n, md->n, md->dim, X, ldx, m, k, idx, dist, err)) == 0)
        ret = oos_embed(md, idx, dist, m, Y, ldy, err);
    free(idx);
    free(dist);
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
    if (md->lm)
        return preimage_learned(md->YL, md->lm, md->lm, rr, md->XL, md->lm, md->dim, Y, ldy, m,
                                ridge, Xhat, ldxh, err);
    return preimage_learned(md->Ytr, md->n, md->n, rr, md->X, md->n, md->dim, Y, ldy, m, ridge,
                            Xhat, ldxh, err);
}

int iso_explained_variance(const iso_model *m, double *ratio, int k)
{
    if (!m || !ratio || k < 0)
        return MR_EARG;
    int n = m->nc, ret;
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
    free(m->lidx);
    free(m->YL);
    free(m->XL);
    la_big_free(m->D);
    free(m->c);
    free(m->V);
    free(m->lam);
    free(m->Ytr);
    free(m);
}
