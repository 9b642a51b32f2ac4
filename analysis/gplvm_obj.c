/* gplvm_obj: the GP-LVM objective and its analytic gradient, exact and
 * variational DTC (see gplvm.h for the model).
 *
 * Both are written as dL/dK for every kernel matrix K the objective sees
 * (a matrix G with dL = sum_ij G_ij dK_ij), then one routine (rbf_grads)
 * carries G . K (element-wise) to the latent points, the inducing inputs,
 * log w and log s_f^2 with a few matrix products.
 *
 * Exact, K = K_nn + I/beta, Ki = K^-1, alpha = Ki Y:
 *     G = D/2 Ki - 1/2 alpha alpha^T,  dL/dlog beta = -tr(G)/beta.
 * DTC, Sigma = K_mm + beta Psi2 (Psi2 = K_mn K_nm), C = K_mn Y,
 * P = Sigma^-1 C, A = I + beta R^-T Psi2 R^-1 (K_mm = R^T R):
 *     L = nD/2 log 2pi - nD/2 log beta + D/2 log|A| + beta/2 tr(Y Y^T)
 *         - beta^2/2 tr(C^T P) + beta D/2 (n s_f^2 - tr(K_mm^-1 Psi2)) + prior,
 *     G_mm   = D/2 (Sigma^-1 - K_mm^-1) + beta^2/2 P P^T
 *              + beta D/2 K_mm^-1 Psi2 K_mm^-1,
 *     G_psi2 = beta D/2 (Sigma^-1 - K_mm^-1) + beta^3/2 P P^T,
 *     G_nm   = 2 K_nm G_psi2 - beta^2 Y P^T.
 */
#include "analysis/gplvm.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/gplvm_int.h"
#include "analysis/la.h"

#define LOG_2PI 1.8378770664093454836

struct gplvm_obj {
    int n, dim, q, m; /* m = 0: exact */
    double jitter;
    double *Y;        /* n x dim */
    double trYY;
    /* scratch */
    double *K, *alpha;                         /* exact: n x n, n x dim */
    double *Knm, *Gnm;                         /* sparse: n x m */
    double *Kmm, *Ri, *Kmmi, *psi2, *Am, *T, *Si, *PPt, *Gmm, *Gp; /* m x m */
    double *C, *P, *psi2P;                     /* m x dim */
    double *w, *gw;   /* q: the ARD weights, dL/dlog w */
    double *sa, *sb;  /* na x q and nb x q: G.K products */
    double *rs, *cs;  /* row and column sums of G.K */
};

void gplvm_rbf(const double *A, int lda, int na, const double *B, int ldb, int nb, int q,
               double sf2, const double *w, double *K, int ldk)
{
    int sym = A == B && lda == ldb && na == nb; /* upper triangle, then mirrored */
    for (int j = 0; j < nb; j++) {
        double *kc = K + (size_t)j * ldk;
        int ni = sym ? j + 1 : na;
        memset(kc, 0, (size_t)ni * sizeof *kc);
        for (int c = 0; c < q; c++) {
            const double *ac = A + (size_t)c * lda;
            double b = B[j + (size_t)c * ldb], wc = w[c];
            for (int i = 0; i < ni; i++) {
                double t = ac[i] - b;
                kc[i] += wc * t * t;
            }
        }
        for (int i = 0; i < ni; i++)
            kc[i] = sf2 * exp(-0.5 * kc[i]);
    }
    if (sym)
        la_mirror_upper(na, K, ldk);
}

/* With GK = G . K(A, B) (na x nb, element-wise; K = gplvm_rbf(A, B)), adds
 * dL/dA to gA (na x q, ld lda), dL/dB to gB (nb x q, ld ldb), dL/dlog w to
 * gw and dL/dlog s_f^2 to *gsf. A kernel of a set with itself is the call
 * with B = A and gB = gA. */
static void rbf_grads(gplvm_obj *o, const double *GK, int na, int nb, const double *A, int lda,
                      const double *B, int ldb, const double *w, double *gA, double *gB,
                      double *gsf)
{
    int q = o->q;
    double *GKB = o->sa, *GKtA = o->sb, *rs = o->rs, *cs = o->cs;
    la_gemm('N', 'N', na, q, nb, 1.0, GK, na, B, ldb, 0.0, GKB, na);
    la_gemm('T', 'N', nb, q, na, 1.0, GK, na, A, lda, 0.0, GKtA, nb);
    memset(rs, 0, (size_t)na * sizeof *rs);
    double tot = 0.0;
    for (int j = 0; j < nb; j++) {
        const double *g = GK + (size_t)j * na;
        double s = 0.0;
        for (int i = 0; i < na; i++) {
            rs[i] += g[i];
            s += g[i];
        }
        cs[j] = s;
        tot += s;
    }
    *gsf += tot;
    for (int c = 0; c < q; c++) {
        const double *a = A + (size_t)c * lda, *b = B + (size_t)c * ldb;
        const double *gkb = GKB + (size_t)c * na, *gka = GKtA + (size_t)c * nb;
        double sA = 0.0, sB = 0.0, cross = 0.0, wc = w[c];
        for (int i = 0; i < na; i++) {
            sA += rs[i] * a[i] * a[i];
            cross += a[i] * gkb[i];
        }
        for (int j = 0; j < nb; j++)
            sB += cs[j] * b[j] * b[j];
        o->gw[c] += -0.5 * wc * (sA + sB - 2.0 * cross);
        double *ga = gA + (size_t)c * lda, *gb = gB + (size_t)c * ldb;
        for (int i = 0; i < na; i++)
            ga[i] += -wc * (a[i] * rs[i] - gkb[i]);
        for (int j = 0; j < nb; j++)
            gb[j] += wc * (gka[j] - b[j] * cs[j]);
    }
}

int gplvm_obj_new(const double *Y, int ldy, int n, int dim, int q, int m, gplvm_obj **out,
                  mr_err *err)
{
    if (out)
        *out = NULL;
    if (!Y || !out || n < 2 || dim < 1 || q < 1 || ldy < n || m < 0)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "gplvm_obj_new: bad arguments (n %d, dim %d, q %d, m %d)", n, dim, q, m);
    gplvm_obj *o = calloc(1, sizeof *o);
    if (!o)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "gplvm: out of memory");
    o->n = n;
    o->dim = dim;
    o->q = q;
    o->m = m;
    o->jitter = GPLVM_JITTER;
    size_t nn = (size_t)n, mm = (size_t)o->m, D = (size_t)dim, nb = o->m ? mm : nn;
    int bad = !(o->Y = malloc(nn * D * sizeof *o->Y)) || !(o->gw = malloc((size_t)q * sizeof(double))) ||
              !(o->w = malloc((size_t)q * sizeof(double))) ||
              !(o->sa = malloc(nn * (size_t)q * sizeof(double))) ||
              !(o->sb = malloc(nb * (size_t)q * sizeof(double))) ||
              !(o->rs = malloc(nn * sizeof(double))) || !(o->cs = malloc(nb * sizeof(double)));
    if (!bad && !o->m)
        bad = !(o->K = la_big_alloc(nn * nn * sizeof(double))) ||
              !(o->alpha = malloc(nn * D * sizeof(double)));
    double **mx[] = { &o->Kmm, &o->Ri, &o->Kmmi, &o->psi2, &o->Am, &o->T, &o->Si, &o->PPt,
                      &o->Gmm, &o->Gp };
    for (size_t i = 0; !bad && o->m && i < sizeof mx / sizeof mx[0]; i++)
        bad = !(*mx[i] = malloc(mm * mm * sizeof(double)));
    if (!bad && o->m)
        bad = !(o->Knm = malloc(nn * mm * sizeof(double))) ||
              !(o->Gnm = malloc(nn * mm * sizeof(double))) ||
              !(o->C = malloc(mm * D * sizeof(double))) ||
              !(o->P = malloc(mm * D * sizeof(double))) ||
              !(o->psi2P = malloc(mm * D * sizeof(double)));
    if (bad) {
        gplvm_obj_free(o);
        return mr_err_set(err, MR_ENOMEM, NULL, 0,
                          "gplvm: out of memory for the objective (n %d, m %d)", n, m);
    }
    o->trYY = 0.0;
    for (int j = 0; j < dim; j++)
        for (int i = 0; i < n; i++) {
            double v = Y[i + (size_t)j * ldy];
            o->Y[i + (size_t)j * nn] = v;
            o->trYY += v * v;
        }
    *out = o;
    return 0;
}

int gplvm_obj_nparams(const gplvm_obj *o)
{
    return o ? (o->n + o->m) * o->q + o->q + 2 : 0;
}

void gplvm_obj_set_jitter(gplvm_obj *o, double jitter)
{
    if (o && jitter >= 0)
        o->jitter = jitter;
}

void gplvm_obj_free(gplvm_obj *o)
{
    if (!o)
        return;
    la_big_free(o->K);
    double *p[] = { o->Y, o->alpha, o->Knm, o->Gnm, o->Kmm, o->Ri, o->Kmmi, o->psi2, o->Am,
                    o->T, o->Si, o->PPt, o->Gmm, o->Gp, o->C, o->P, o->psi2P, o->w, o->gw, o->sa,
                    o->sb, o->rs, o->cs };
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++)
        free(p[i]);
    free(o);
}

static double dot(const double *a, const double *b, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* 1/2 |X|^2 + nq/2 log 2pi, and its gradient X into gX. */
static double prior(const gplvm_obj *o, const double *X, double *gX)
{
    size_t nq = (size_t)o->n * o->q;
    memcpy(gX, X, nq * sizeof *gX);
    return 0.5 * dot(X, X, nq) + 0.5 * (double)nq * LOG_2PI;
}

/* G (upper triangle of K) times K_nn (its strict lower triangle; diagonal
 * sf2), element-wise, into the whole of K, symmetric. In 64 x 64 tiles, so
 * the transposed reads stay in cache. */
static void hadamard_sym(double *K, int n, double sf2)
{
    enum { T = 64 };
    for (int jb = 0; jb < n; jb += T)
        for (int ib = 0; ib <= jb; ib += T)
            for (int j = jb; j < jb + T && j < n; j++)
                for (int i = ib; i < ib + T && i < j; i++) {
                    double p = K[i + (size_t)j * n] * K[j + (size_t)i * n];
                    K[i + (size_t)j * n] = p;
                    K[j + (size_t)i * n] = p;
                }
    for (int i = 0; i < n; i++)
        K[i + (size_t)i * n] *= sf2;
}

/* One n x n buffer: K_nn whole, then K = K_nn + I/beta factorised and
 * inverted in the upper triangle while the lower keeps K_nn, then G there. */
static int eval_exact(gplvm_obj *o, const double *X, double sf2, const double *w, double beta,
                      double *f, double *grad, mr_err *err)
{
    int n = o->n, D = o->dim, q = o->q;
    double logdet, *K = o->K;
    gplvm_rbf(X, n, n, X, n, n, q, sf2, w, K, n);
    for (int i = 0; i < n; i++)
        K[i + (size_t)i * n] += 1.0 / beta;
    int ret = la_spd_inverse_upper(n, K, n, &logdet, err);
    if (ret < 0)
        return ret;
    la_symm_upper(n, D, 1.0, K, n, o->Y, n, 0.0, o->alpha, n);
    double yKy = dot(o->Y, o->alpha, (size_t)n * D);
    *f = 0.5 * (double)n * D * LOG_2PI + 0.5 * D * logdet + 0.5 * yKy + prior(o, X, grad);
    /* G = D/2 K^-1 - 1/2 alpha alpha^T (upper), then G . K_nn */
    for (int j = 0; j < n; j++)
        for (int i = 0; i <= j; i++)
            K[i + (size_t)j * n] *= 0.5 * D;
    la_syrk_upper('N', n, D, -0.5, o->alpha, n, 1.0, K, n);
    double trG = 0.0;
    for (int i = 0; i < n; i++)
        trG += K[i + (size_t)i * n];
    hadamard_sym(K, n, sf2);
    double *gsf = grad + (size_t)n * q;
    memset(gsf, 0, (size_t)(q + 2) * sizeof *gsf);
    memset(o->gw, 0, (size_t)q * sizeof *o->gw);
    rbf_grads(o, K, n, n, X, n, X, n, w, grad, grad, gsf);
    memcpy(gsf + 1, o->gw, (size_t)q * sizeof *gsf);
    gsf[q + 1] = -trG / beta;
    return 0;
}

/* The DTC bound's value and its derivatives by the matrices it is made of
 * (o->Gmm, o->Gnm, dL/dlog beta into *gbeta). K_mm and K_nm are in place. */
static int dtc_terms(gplvm_obj *o, double sf2, double beta, double *f, double *gbeta,
                     mr_err *err)
{
    int n = o->n, m = o->m, D = o->dim;
    size_t mm = (size_t)m * m, mD = (size_t)m * D;
    double logdetA;
    memcpy(o->Ri, o->Kmm, mm * sizeof *o->Ri);
    int ret = la_chol_inv_upper(m, o->Ri, m, err);
    if (ret < 0)
        return ret;
    la_gemm('N', 'T', m, m, m, 1.0, o->Ri, m, o->Ri, m, 0.0, o->Kmmi, m);
    la_syrk_upper('T', m, n, 1.0, o->Knm, n, 0.0, o->psi2, m);
    la_mirror_upper(m, o->psi2, m);
    la_gemm('T', 'N', m, D, n, 1.0, o->Knm, n, o->Y, n, 0.0, o->C, m);
    /* A = I + beta R^-T Psi2 R^-1 */
    la_gemm('N', 'N', m, m, m, 1.0, o->psi2, m, o->Ri, m, 0.0, o->T, m);
    la_gemm('T', 'N', m, m, m, beta, o->Ri, m, o->T, m, 0.0, o->Am, m);
    for (int i = 0; i < m; i++)
        o->Am[i + (size_t)i * m] += 1.0;
    if ((ret = la_spd_inverse(m, o->Am, m, &logdetA, err)) < 0)
        return ret;
    /* Sigma^-1 = R^-1 A^-1 R^-T, P = Sigma^-1 C */
    la_gemm('N', 'N', m, m, m, 1.0, o->Ri, m, o->Am, m, 0.0, o->T, m);
    la_gemm('N', 'T', m, m, m, 1.0, o->T, m, o->Ri, m, 0.0, o->Si, m);
    la_gemm('N', 'N', m, D, m, 1.0, o->Si, m, o->C, m, 0.0, o->P, m);
    la_gemm('N', 'N', m, D, m, 1.0, o->psi2, m, o->P, m, 0.0, o->psi2P, m);
    double CtP = dot(o->C, o->P, mD), PpP = dot(o->P, o->psi2P, mD);
    double trSiP = dot(o->Si, o->psi2, mm), trKiP = dot(o->Kmmi, o->psi2, mm);
    double psi0 = n * sf2, nD = (double)n * D;
    *f = 0.5 * nD * LOG_2PI - 0.5 * nD * log(beta) + 0.5 * D * logdetA + 0.5 * beta * o->trYY -
         0.5 * beta * beta * CtP + 0.5 * beta * D * (psi0 - trKiP);
    *gbeta = beta * (-0.5 * nD / beta + 0.5 * D * trSiP + 0.5 * o->trYY - beta * CtP +
                     0.5 * beta * beta * PpP + 0.5 * D * psi0 - 0.5 * D * trKiP);
    la_syrk_upper('N', m, D, 1.0, o->P, m, 0.0, o->PPt, m);
    la_mirror_upper(m, o->PPt, m);
    /* T = K_mm^-1 Psi2 K_mm^-1 */
    la_gemm('N', 'N', m, m, m, 1.0, o->Kmmi, m, o->psi2, m, 0.0, o->Am, m);
    la_gemm('N', 'N', m, m, m, 1.0, o->Am, m, o->Kmmi, m, 0.0, o->T, m);
    double b2 = beta * beta;
    for (size_t i = 0; i < mm; i++) {
        double d = o->Si[i] - o->Kmmi[i];
        o->Gmm[i] = 0.5 * D * d + 0.5 * b2 * o->PPt[i] + 0.5 * beta * D * o->T[i];
        o->Gp[i] = 0.5 * beta * D * d + 0.5 * b2 * beta * o->PPt[i];
    }
    la_gemm('N', 'N', n, m, m, 2.0, o->Knm, n, o->Gp, m, 0.0, o->Gnm, n);
    la_gemm('N', 'T', n, m, D, -b2, o->Y, n, o->P, m, 1.0, o->Gnm, n);
    return 0;
}

static int eval_sparse(gplvm_obj *o, const double *X, const double *Z, double sf2,
                       const double *w, double beta, double *f, double *grad, mr_err *err)
{
    int n = o->n, m = o->m, q = o->q, D = o->dim;
    gplvm_rbf(Z, m, m, Z, m, m, q, sf2, w, o->Kmm, m);
    for (int i = 0; i < m; i++)
        o->Kmm[i + (size_t)i * m] += o->jitter * sf2;
    gplvm_rbf(X, n, n, Z, m, m, q, sf2, w, o->Knm, n);
    double gbeta;
    int ret = dtc_terms(o, sf2, beta, f, &gbeta, err);
    if (ret < 0)
        return ret;
    *f += prior(o, X, grad);
    double *gZ = grad + (size_t)n * q, *gsf = gZ + (size_t)m * q;
    memset(gZ, 0, (size_t)(m * q + q + 2) * sizeof *gZ);
    memset(o->gw, 0, (size_t)q * sizeof *o->gw);
    for (size_t i = 0; i < (size_t)n * m; i++)
        o->Gnm[i] *= o->Knm[i];
    for (size_t i = 0; i < (size_t)m * m; i++)
        o->Gmm[i] *= o->Kmm[i]; /* the jitter scales with s_f^2 too */
    rbf_grads(o, o->Gnm, n, m, X, n, Z, m, w, grad, gZ, gsf);
    rbf_grads(o, o->Gmm, m, m, Z, m, Z, m, w, gZ, gZ, gsf);
    *gsf += 0.5 * beta * D * n * sf2; /* the trace term's n s_f^2 */
    memcpy(gsf + 1, o->gw, (size_t)q * sizeof *gsf);
    gsf[q + 1] = gbeta;
    return 0;
}

int gplvm_obj_eval(gplvm_obj *o, const double *theta, double *f, double *grad, mr_err *err)
{
    if (!o || !theta || !f || !grad)
        return mr_err_set(err, MR_EARG, NULL, 0, "gplvm_obj_eval: NULL argument");
    int q = o->q;
    const double *X = theta, *Z = theta + (size_t)o->n * q, *hp = Z + (size_t)o->m * q;
    double *w = o->w;
    for (int c = 0; c < q; c++)
        w[c] = exp(hp[1 + c]);
    double sf2 = exp(hp[0]), beta = exp(hp[q + 1]);
    if (!isfinite(sf2) || !isfinite(beta) || sf2 <= 0 || beta <= 0)
        return mr_err_set(err, MR_ENUMERIC, NULL, 0, "gplvm: hyper-parameters out of range");
    return o->m ? eval_sparse(o, X, Z, sf2, w, beta, f, grad, err)
                : eval_exact(o, X, sf2, w, beta, f, grad, err);
}
