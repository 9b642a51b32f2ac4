/* preimage: the method names and the pre-image building blocks shared by
 * kpca.c and isomap.c; see preimage.h. */
#include "analysis/preimage.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/knn.h"
#include "analysis/la.h"

const char *preimage_method_name(preimage_method p)
{
    switch (p) {
    case PREIMAGE_DEFAULT: return "default";
    case PREIMAGE_KWOK_TSANG: return "kwok_tsang";
    case PREIMAGE_FIXED_POINT: return "fixed_point";
    case PREIMAGE_LEARNED: return "learned";
    case PREIMAGE_BARYCENTRIC: return "barycentric";
    }
    return "?";
}

int preimage_local_linear(const double *X, int ldx, int dim, const int *nb, const double *d2,
                          int k, double *x, mr_err *err)
{
    int ret = 0;
    if (k < 1 || dim < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "preimage_local_linear: k %d, dim %d", k, dim);
    int p = dim < k ? dim : k;
    double *H = malloc((size_t)dim * k * sizeof *H);
    double *U = malloc((size_t)dim * p * sizeof *U);
    double *VT = malloc((size_t)p * k * sizeof *VT);
    double *s = malloc((size_t)p * sizeof *s);
    double *rhs = malloc((size_t)k * sizeof *rhs);
    double *z = malloc((size_t)p * sizeof *z);
    if (!H || !U || !VT || !s || !rhs || !z) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "preimage_local_linear: out of memory");
        goto fail;
    }
    for (int c = 0; c < dim; c++) {
        double mu = 0.0;
        for (int j = 0; j < k; j++)
            mu += X[nb[j] + (size_t)c * ldx];
        mu /= k;
        x[c] = mu;
        for (int j = 0; j < k; j++)
            H[c + (size_t)j * dim] = X[nb[j] + (size_t)c * ldx] - mu;
    }
    for (int j = 0; j < k; j++) {
        double n2 = 0.0;
        for (int c = 0; c < dim; c++)
            n2 += H[c + (size_t)j * dim] * H[c + (size_t)j * dim];
        rhs[j] = d2[j] - n2;
    }
    if (k == 1)
        goto fail; /* the single neighbour itself: x is already its pose */
    if ((ret = la_svd_thin(dim, k, H, dim, s, U, dim, VT, p, err)) < 0)
        goto fail;
    for (int i = 0; i < p; i++) {
        z[i] = 0.0;
        if (!(s[i] > 1e-10 * s[0]))
            continue;
        double t = 0.0;
        for (int j = 0; j < k; j++)
            t += VT[i + (size_t)j * p] * rhs[j];
        z[i] = -0.5 * t / s[i];
    }
    for (int c = 0; c < dim; c++) {
        double t = 0.0;
        for (int i = 0; i < p; i++)
            t += U[c + (size_t)i * dim] * z[i];
        x[c] += t;
    }
fail:
    free(H);
    free(U);
    free(VT);
    free(s);
    free(rhs);
    free(z);
    return ret;
}

/* One query's pre-image from its k nearest training poses nb and their
 * feature-space squared distances d2 (overwritten): Gaussian,
 * |phi(x) - phi(x_i)|^2 = 2 - 2 k(x, x_i), so the input-space distance is
 * -2 sigma^2 ln(1 - d~^2 / 2); then the local linear solve into row q of Xhat. */
static int kt_finish(const double *X, int ldx, int dim, const int *nb, double *d2, int k,
                     double s2, double *x, double *Xhat, int ldxh, int q, mr_err *err)
{
    for (int j = 0; j < k; j++) {
        double kv = 1.0 - 0.5 * d2[j];
        if (kv > 1.0)
            kv = 1.0;
        if (kv < 1e-300)
            kv = 1e-300;
        d2[j] = -s2 * log(kv);
    }
    int ret = preimage_local_linear(X, ldx, dim, nb, d2, k, x, err);
    for (int c2 = 0; ret == 0 && c2 < dim; c2++)
        Xhat[q + (size_t)c2 * ldxh] = x[c2];
    return ret;
}

/* The indexed search: |y|^2 + kcdiag_i - 2 y . y_i = |z - z_i|^2 with z_i =
 * (y_i, sqrt(kcdiag_i - |y_i|^2)) and z = (y, 0), so the k nearest in
 * feature space are the k nearest of n points in rr + 1 dimensions
 * (knn_query's kd-tree, exact); their distances are then computed by the
 * brute-force formula. */
static int kt_indexed(const double *X, int ldx, int n, int dim, const double *Ytr, int ldyt,
                      const double *kcdiag, double s2, int k, int rr, const double *Y, int ldy,
                      int m, double *Xhat, int ldxh, mr_err *err)
{
    int e = rr + 1, ret = 0;
    double *Z = malloc((size_t)n * e * sizeof *Z);
    double *Q = calloc((size_t)m * e, sizeof *Q);
    int *nb = malloc((size_t)m * k * sizeof *nb);
    double *d2 = malloc((size_t)k * sizeof *d2);
    double *x = malloc((size_t)dim * sizeof *x);
    if (!Z || !Q || !nb || !d2 || !x) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "kwok_tsang: out of memory");
        goto fail;
    }
    la_row_sqnorms(Ytr, ldyt, n, rr, Z + (size_t)rr * n);
    for (int i = 0; i < n; i++) {
        double t = kcdiag[i] - Z[i + (size_t)rr * n];
        Z[i + (size_t)rr * n] = t > 0.0 ? sqrt(t) : 0.0;
    }
    for (int c = 0; c < rr; c++) {
        memcpy(Z + (size_t)c * n, Ytr + (size_t)c * ldyt, (size_t)n * sizeof *Z);
        memcpy(Q + (size_t)c * m, Y + (size_t)c * ldy, (size_t)m * sizeof *Q);
    }
    if ((ret = knn_query_desc(&(knn_desc){ .mode = KNN_TREE }, Z, n, n, e, Q, m, m, k, nb, NULL,
                              err)) < 0)
        goto fail;
    for (int q = 0; q < m && ret == 0; q++) {
        const int *nq = nb + (size_t)q * k;
        double yq = 0.0;
        for (int c = 0; c < rr; c++)
            yq += Q[q + (size_t)c * m] * Q[q + (size_t)c * m];
        for (int j = 0; j < k; j++) {
            double dot = 0.0;
            for (int c = 0; c < rr; c++)
                dot += Q[q + (size_t)c * m] * Ytr[nq[j] + (size_t)c * ldyt];
            d2[j] = yq + kcdiag[nq[j]] - 2.0 * dot;
        }
        ret = kt_finish(X, ldx, dim, nq, d2, k, s2, x, Xhat, ldxh, q, err);
    }
fail:
    free(Z);
    free(Q);
    free(nb);
    free(d2);
    free(x);
    return ret;
}

int preimage_kwok_tsang_gauss(const double *X, int ldx, int n, int dim, const double *Ytr,
                              int ldyt, const double *kcdiag, double sigma, int k, int rr,
                              const double *Y, int ldy, int m, double *Xhat, int ldxh,
                              mr_err *err)
{
    return preimage_kwok_tsang_gauss_search(KNN_AUTO, X, ldx, n, dim, Ytr, ldyt, kcdiag, sigma,
                                            k, rr, Y, ldy, m, Xhat, ldxh, err);
}

int preimage_kwok_tsang_gauss_search(int search, const double *X, int ldx, int n, int dim,
                                     const double *Ytr, int ldyt, const double *kcdiag,
                                     double sigma, int k, int rr, const double *Y, int ldy,
                                     int m, double *Xhat, int ldxh, mr_err *err)
{
    int ret = 0;
    double s2 = 2.0 * sigma * sigma;
    if (search == KNN_AUTO ? knn_uses_index(NULL, n, m) : search != KNN_EXACT)
        return kt_indexed(X, ldx, n, dim, Ytr, ldyt, kcdiag, s2, k, rr, Y, ldy, m, Xhat, ldxh,
                          err);
    /* Blocks of queries: at most 256, and at most 2^22 / n so the scratch
     * stays near 32 MB whatever n is. */
    int cap = n > (1 << 14) ? (1 << 22) / n : 256;
    int bs = m < cap ? m : cap;
    double *S = malloc((size_t)bs * n * sizeof *S);
    double *yq = malloc((size_t)bs * sizeof *yq);
    int *nb = malloc((size_t)k * sizeof *nb);
    double *d2 = malloc((size_t)k * sizeof *d2);
    double *x = malloc((size_t)dim * sizeof *x);
    if (!S || !yq || !nb || !d2 || !x) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "kwok_tsang: out of memory");
        goto fail;
    }
    for (int b0 = 0; b0 < m; b0 += bs) {
        int cnt = m - b0 < bs ? m - b0 : bs;
        /* S = Yq Ytr^T over the first rr coordinates. */
        la_gemm('N', 'T', cnt, n, rr, 1.0, Y + b0, ldy, Ytr, ldyt, 0.0, S, cnt);
        la_row_sqnorms(Y + b0, ldy, cnt, rr, yq);
        /* Feature-space squared distances from the points z = P phi + mean
         * phi to phi(x_i): |y|^2 + Kc_ii - 2 y . y_i, in place of S. */
        for (int i = 0; i < n; i++)
            for (int q = 0; q < cnt; q++)
                S[q + (size_t)i * cnt] = yq[q] + kcdiag[i] - 2.0 * S[q + (size_t)i * cnt];
        for (int q = 0; q < cnt; q++) {
            knn_select(S + q, cnt, n, k, -1, nb, d2); /* the k nearest */
            if ((ret = kt_finish(X, ldx, dim, nb, d2, k, s2, x, Xhat, ldxh, b0 + q, err)) < 0)
                goto fail;
        }
    }
fail:
    free(S);
    free(yq);
    free(nb);
    free(d2);
    free(x);
    return ret;
}

int preimage_fixed_point(const double *X, int ldx, int n, int dim, const double *g,
                         double sigma, int max_iter, double tol, double *z, mr_err *err)
{
    int ret = 0, it = 0;
    double *num = malloc((size_t)dim * sizeof *num);
    double *kz = malloc((size_t)n * sizeof *kz);
    if (!num || !kz) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "preimage_fixed_point: out of memory");
        goto fail;
    }
    double inv2s2 = 1.0 / (2.0 * sigma * sigma);
    for (it = 0; it < max_iter; it++) {
        for (int i = 0; i < n; i++)
            kz[i] = 0.0;
        for (int c = 0; c < dim; c++) {
            const double *col = X + (size_t)c * ldx;
            double zc = z[c];
            for (int i = 0; i < n; i++) {
                double d = col[i] - zc;
                kz[i] += d * d;
            }
        }
        double den = 0.0, absden = 0.0;
        for (int i = 0; i < n; i++) {
            kz[i] = g[i] * exp(-kz[i] * inv2s2);
            den += kz[i];
            absden += fabs(kz[i]);
        }
        if (!(fabs(den) > 1e-12 * absden) || absden == 0.0)
            break; /* vanishing denominator: keep the last good iterate */
        double step2 = 0.0, z2 = 0.0;
        int finite = 1;
        for (int c = 0; c < dim; c++) {
            const double *col = X + (size_t)c * ldx;
            double t = 0.0;
            for (int i = 0; i < n; i++)
                t += kz[i] * col[i];
            num[c] = t / den;
            if (!isfinite(num[c]))
                finite = 0;
        }
        if (!finite)
            break;
        for (int c = 0; c < dim; c++) {
            double d = num[c] - z[c];
            step2 += d * d;
            z2 += num[c] * num[c];
            z[c] = num[c];
        }
        double zn = sqrt(z2);
        if (sqrt(step2) <= tol * (zn > 1e-12 ? zn : 1e-12)) {
            it++;
            break;
        }
    }
    ret = it;
fail:
    free(num);
    free(kz);
    return ret;
}

int preimage_fixed_point_batch(const double *X, int ldx, int n, int dim, const double *G,
                               int ldg, int m, double sigma, int max_iter, double tol,
                               double *Z, int ldz, mr_err *err)
{
    int ret = 0, steps = 0;
    if (m <= 0)
        return 0;
    int *act = malloc((size_t)m * sizeof *act);
    double *Zc = malloc((size_t)m * dim * sizeof *Zc);
    double *Nc = malloc((size_t)m * dim * sizeof *Nc);
    double *W = la_big_alloc((size_t)m * n * sizeof *W);
    double *xx = malloc((size_t)n * sizeof *xx);
    double *den = malloc((size_t)m * sizeof *den);
    double *absden = malloc((size_t)m * sizeof *absden);
    if (!act || !Zc || !Nc || !W || !xx || !den || !absden) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "preimage_fixed_point_batch: out of memory");
        goto fail;
    }
    la_row_sqnorms(X, ldx, n, dim, xx);
    double inv2s2 = 1.0 / (2.0 * sigma * sigma);
    int na = m;
    for (int q = 0; q < m; q++)
        act[q] = q;
    for (int it = 0; it < max_iter && na > 0; it++) {
        /* the active queries, compacted (ld na) */
        for (int c = 0; c < dim; c++)
            for (int a = 0; a < na; a++)
                Zc[a + (size_t)c * na] = Z[act[a] + (size_t)c * ldz];
        if ((ret = la_sqdist(Zc, na, na, X, ldx, n, dim, NULL, xx, W, na, err)) < 0)
            goto fail;
        for (int a = 0; a < na; a++)
            den[a] = absden[a] = 0.0;
        for (int i = 0; i < n; i++) {
            double *wc = W + (size_t)i * na;
            const double *gc = G + (size_t)i * ldg;
            for (int a = 0; a < na; a++) {
                double w = gc[act[a]] * exp(-wc[a] * inv2s2);
                wc[a] = w;
                den[a] += w;
                absden[a] += fabs(w);
            }
        }
        la_gemm('N', 'N', na, dim, n, 1.0, W, na, X, ldx, 0.0, Nc, na);
        int keep = 0;
        steps = it + 1;
        for (int a = 0; a < na; a++) {
            int q = act[a];
            /* vanishing denominator or a non-finite step: keep the last good iterate */
            int stop = !(fabs(den[a]) > 1e-12 * absden[a]) || absden[a] == 0.0;
            double step2 = 0.0, z2 = 0.0;
            if (!stop)
                for (int c = 0; c < dim; c++) {
                    double v = Nc[a + (size_t)c * na] / den[a];
                    if (!isfinite(v))
                        stop = 1;
                    Nc[a + (size_t)c * na] = v;
                }
            if (!stop) {
                for (int c = 0; c < dim; c++) {
                    double v = Nc[a + (size_t)c * na], d = v - Z[q + (size_t)c * ldz];
                    step2 += d * d;
                    z2 += v * v;
                    Z[q + (size_t)c * ldz] = v;
                }
                double zn = sqrt(z2);
                stop = sqrt(step2) <= tol * (zn > 1e-12 ? zn : 1e-12);
            }
            if (!stop)
                act[keep++] = q;
        }
        na = keep;
    }
    ret = steps;
fail:
    free(act);
    free(Zc);
    free(Nc);
    la_big_free(W);
    free(xx);
    free(den);
    free(absden);
    return ret;
}

int preimage_barycentric(const double *Ytr, int ldyt, int n, int rr, const double *Xtr, int ldxt,
                         int dim, const double *Yq, int ldyq, int m, int k, double ridge,
                         double *Xhat, int ldxh, mr_err *err)
{
    int ret = 0;
    if (k > n)
        k = n;
    int *idx = malloc((size_t)m * k * sizeof *idx);
    double *G = malloc((size_t)k * k * sizeof *G);
    double *w = malloc((size_t)k * sizeof *w);
    double *diff = malloc((size_t)k * rr * sizeof *diff);
    if (!idx || !G || !w || !diff) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "preimage_barycentric: out of memory");
        goto fail;
    }
    if ((ret = knn_query(Ytr, ldyt, n, rr, Yq, ldyq, m, k, idx, NULL, err)) < 0)
        goto fail;
    for (int q = 0; q < m; q++) {
        const int *nb = idx + (size_t)q * k;
        for (int a = 0; a < k; a++)
            for (int c = 0; c < rr; c++)
                diff[a + (size_t)c * k] = Yq[q + (size_t)c * ldyq] - Ytr[nb[a] + (size_t)c * ldyt];
        la_gemm('N', 'T', k, k, rr, 1.0, diff, k, diff, k, 0.0, G, k);
        double tr = 0.0;
        for (int a = 0; a < k; a++)
            tr += G[a + (size_t)a * k];
        double eps = tr > 0.0 ? ridge * tr : 1.0;
        for (int a = 0; a < k; a++) {
            G[a + (size_t)a * k] += eps;
            w[a] = 1.0;
        }
        if ((ret = la_solve_spd(k, 1, G, k, w, k, err)) < 0)
            goto fail;
        double sw = 0.0;
        for (int a = 0; a < k; a++)
            sw += w[a];
        for (int c = 0; c < dim; c++) {
            double t = 0.0;
            for (int a = 0; a < k; a++)
                t += w[a] * Xtr[nb[a] + (size_t)c * ldxt];
            Xhat[q + (size_t)c * ldxh] = t / sw;
        }
    }
fail:
    free(idx);
    free(G);
    free(w);
    free(diff);
    return ret;
}

int preimage_learned(const double *Ytr, int ldyt, int n, int rr, const double *Xtr, int ldxt,
                     int dim, const double *Yq, int ldyq, int m, double ridge, double *Xhat,
                     int ldxh, mr_err *err)
{
    int ret = 0;
    double *K = la_big_alloc((size_t)n * n * sizeof *K);
    double *B = malloc((size_t)n * dim * sizeof *B);
    double *yy = malloc((size_t)n * sizeof *yy);
    double *Kq = NULL;
    double *med = NULL;
    if (!K || !B || !yy) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "preimage_learned: out of memory (n %d)", n);
        goto fail;
    }
    la_row_sqnorms(Ytr, ldyt, n, rr, yy);
    if ((ret = la_sqdist(Ytr, ldyt, n, Ytr, ldyt, n, rr, yy, yy, K, n, err)) < 0)
        goto fail;
    double w2 = 0.0;
    size_t np = (size_t)n * (n - 1) / 2;
    if (np > 0) {
        med = la_big_alloc(np * sizeof *med);
        if (!med) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "preimage_learned: out of memory");
            goto fail;
        }
        size_t c = 0;
        for (int j = 0; j < n; j++)
            for (int i = 0; i < j; i++)
                med[c++] = K[i + (size_t)j * n];
        w2 = la_select(med, np, np / 2);
        la_big_free(med);
        med = NULL;
    }
    if (!(w2 > 0.0))
        w2 = 1.0;
    double inv = 1.0 / (2.0 * w2);
    for (int j = 0; j < n; j++)
        for (int i = 0; i <= j; i++)
            K[i + (size_t)j * n] = exp(-K[i + (size_t)j * n] * inv) + (i == j ? ridge : 0.0);
    for (int c = 0; c < dim; c++)
        memcpy(B + (size_t)c * n, Xtr + (size_t)c * ldxt, (size_t)n * sizeof *B);
    if ((ret = la_solve_spd(n, dim, K, n, B, n, err)) < 0)
        goto fail;
    la_big_free(K);
    K = NULL;
    Kq = malloc((size_t)m * n * sizeof *Kq);
    if (!Kq) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "preimage_learned: out of memory");
        goto fail;
    }
    if ((ret = la_sqdist(Yq, ldyq, m, Ytr, ldyt, n, rr, NULL, yy, Kq, m, err)) < 0)
        goto fail;
    for (size_t i = 0; i < (size_t)m * n; i++)
        Kq[i] = exp(-Kq[i] * inv);
    la_gemm('N', 'N', m, dim, n, 1.0, Kq, m, B, n, 0.0, Xhat, ldxh);
fail:
    la_big_free(K);
    free(B);
    free(yy);
    free(Kq);
    la_big_free(med);
    return ret;
}
