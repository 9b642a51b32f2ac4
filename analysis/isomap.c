#include "analysis/isomap.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "analysis/knn.h"
#include "analysis/la.h"
#include "analysis/preimage.h"

struct iso_model {
    int n, dim, rank, k;
    double *X;    /* n x dim */
    double *D;    /* n x n geodesics */
    double *c;    /* n: column means of D^2 */
    double call;  /* mean of c */
    double *V;    /* n x rank eigenvectors */
    double *lam;  /* rank */
    double *Ytr;  /* n x rank */
    double trace; /* trace of B */
    double build_s, eig_s;
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Sparse symmetric graph, CSR. */
typedef struct graph {
    int n;
    int *start; /* n + 1 */
    int *adj;
    double *w;
} graph;

static void graph_free(graph *g)
{
    free(g->start);
    free(g->adj);
    free(g->w);
}

static int graph_build(int n, int k, const int *idx, const double *dist, graph *g, mr_err *err)
{
    int *deg = calloc((size_t)n + 1, sizeof *deg);
    g->n = n;
    g->start = malloc(((size_t)n + 1) * sizeof *g->start);
    g->adj = malloc(2 * (size_t)n * k * sizeof *g->adj);
    g->w = malloc(2 * (size_t)n * k * sizeof *g->w);
    if (!deg || !g->start || !g->adj || !g->w) {
        free(deg);
        graph_free(g);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "isomap: out of memory for the graph");
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < k; j++) {
            deg[i]++;
            deg[idx[(size_t)i * k + j]]++;
        }
    g->start[0] = 0;
    for (int i = 0; i < n; i++)
        g->start[i + 1] = g->start[i] + deg[i];
    for (int i = 0; i < n; i++)
        deg[i] = g->start[i];
    /* Both directions of every k-NN edge (a mutual pair appears twice; the
     * duplicate costs one extra relaxation and changes nothing). */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < k; j++) {
            int t = idx[(size_t)i * k + j];
            double wt = dist[(size_t)i * k + j];
            g->adj[deg[i]] = t;
            g->w[deg[i]++] = wt;
            g->adj[deg[t]] = i;
            g->w[deg[t]++] = wt;
        }
    free(deg);
    return 0;
}

/* Dijkstra with an indexed binary min-heap (decrease-key). */
typedef struct dj_ws {
    int *heap, *pos;
    double *dist;
} dj_ws;

static void heap_up(dj_ws *ws, int p)
{
    int *h = ws->heap;
    int v = h[p];
    double dv = ws->dist[v];
    while (p > 0) {
        int q = (p - 1) / 2;
        if (ws->dist[h[q]] <= dv)
            break;
        h[p] = h[q];
        ws->pos[h[p]] = p;
        p = q;
    }
    h[p] = v;
    ws->pos[v] = p;
}

static void heap_down(dj_ws *ws, int p, int size)
{
    int *h = ws->heap;
    int v = h[p];
    double dv = ws->dist[v];
    for (;;) {
        int c = 2 * p + 1;
        if (c >= size)
            break;
        if (c + 1 < size && ws->dist[h[c + 1]] < ws->dist[h[c]])
            c++;
        if (ws->dist[h[c]] >= dv)
            break;
        h[p] = h[c];
        ws->pos[h[p]] = p;
        p = c;
    }
    h[p] = v;
    ws->pos[v] = p;
}

static void dijkstra(const graph *g, int src, dj_ws *ws, double *out)
{
    int n = g->n, size = 0;
    for (int i = 0; i < n; i++) {
        ws->dist[i] = INFINITY;
        ws->pos[i] = -1; /* -1: not seen, -2: done */
    }
    ws->dist[src] = 0.0;
    ws->heap[size] = src;
    ws->pos[src] = size++;
    while (size > 0) {
        int u = ws->heap[0];
        ws->pos[u] = -2;
        size--;
        if (size > 0) {
            ws->heap[0] = ws->heap[size];
            ws->pos[ws->heap[0]] = 0;
            heap_down(ws, 0, size);
        }
        double du = ws->dist[u];
        for (int e = g->start[u]; e < g->start[u + 1]; e++) {
            int v = g->adj[e];
            if (ws->pos[v] == -2)
                continue;
            double nd = du + g->w[e];
            if (nd < ws->dist[v]) {
                ws->dist[v] = nd;
                if (ws->pos[v] == -1) {
                    ws->heap[size] = v;
                    ws->pos[v] = size++;
                }
                heap_up(ws, ws->pos[v]);
            }
        }
    }
    memcpy(out, ws->dist, (size_t)n * sizeof *out);
}

typedef struct dj_job {
    const graph *g;
    double *D;
    int s0, s1;
    int ok;
} dj_job;

static void *dj_run(void *p)
{
    dj_job *jb = p;
    int n = jb->g->n;
    dj_ws ws;
    ws.heap = malloc((size_t)n * sizeof *ws.heap);
    ws.pos = malloc((size_t)n * sizeof *ws.pos);
    ws.dist = malloc((size_t)n * sizeof *ws.dist);
    jb->ok = ws.heap && ws.pos && ws.dist;
    if (jb->ok)
        for (int s = jb->s0; s < jb->s1; s++)
            dijkstra(jb->g, s, &ws, jb->D + (size_t)s * n);
    free(ws.heap);
    free(ws.pos);
    free(ws.dist);
    return NULL;
}

static int all_pairs(const graph *g, double *D, int threads, mr_err *err)
{
    int n = g->n;
    if (threads < 1)
        threads = 1;
    if (threads > 8)
        threads = 8;
    dj_job jobs[8];
    pthread_t tid[8];
    int started[8] = {0};
    for (int t = 0; t < threads; t++)
        jobs[t] = (dj_job){g, D, (int)((long)n * t / threads), (int)((long)n * (t + 1) / threads), 0};
    for (int t = 1; t < threads; t++)
        started[t] = pthread_create(&tid[t], NULL, dj_run, &jobs[t]) == 0;
    dj_run(&jobs[0]);
    for (int t = 1; t < threads; t++) {
        if (started[t])
            pthread_join(tid[t], NULL);
        else
            dj_run(&jobs[t]);
    }
    for (int t = 0; t < threads; t++)
        if (!jobs[t].ok)
            return mr_err_set(err, MR_ENOMEM, NULL, 0, "isomap: out of memory in Dijkstra");
    return 0;
}

int iso_fit(const iso_desc *d, const double *X, int ldx, int n, int dim, iso_model **out,
            mr_err *err)
{
    int ret = 0;
    iso_model *m = NULL;
    int *idx = NULL;
    double *dist = NULL, *B = NULL, *U = NULL, *w = NULL;
    graph g = {0};
    iso_desc dd = d ? *d : (iso_desc){0};
    double t0 = now_s();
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
    idx = malloc((size_t)n * k * sizeof *idx);
    dist = malloc((size_t)n * k * sizeof *dist);
    if (!m->X || !m->c || !idx || !dist)
        goto nomem;
    for (int j = 0; j < dim; j++)
        memcpy(m->X + (size_t)j * n, X + (size_t)j * ldx, (size_t)n * sizeof *m->X);
    if ((ret = knn_graph(m->X, n, n, dim, k, idx, dist, err)) < 0)
        goto fail;
    int comps = knn_components(n, k, idx, NULL, err);
    if (comps < 0) {
        ret = comps;
        goto fail;
    }
    if (comps > 1) {
        int kmin = 0;
        if ((ret = knn_min_connecting_k(m->X, n, n, dim, &kmin, err)) < 0)
            goto fail;
        ret = mr_err_set(err, MR_EGRAPH, NULL, 0,
                         "isomap: the %d-nearest-neighbour graph of the %d training poses has %d "
                         "connected components; neighbors = %d would connect it", k, n, comps, kmin);
        goto fail;
    }
    if ((ret = graph_build(n, k, idx, dist, &g, err)) < 0)
        goto fail;
    m->D = malloc((size_t)n * n * sizeof *m->D);
    if (!m->D)
        goto nomem;
    if ((ret = all_pairs(&g, m->D, dd.threads > 0 ? dd.threads : 2, err)) < 0)
        goto fail;
    /* Column means of D^2 (D is symmetric up to rounding: use columns). */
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
    B = malloc((size_t)n * n * sizeof *B);
    if (!B)
        goto nomem;
    m->trace = 0.0;
    for (int j = 0; j < n; j++) {
        const double *col = m->D + (size_t)j * n;
        double *bc = B + (size_t)j * n;
        double cj = m->c[j] - m->call;
        for (int i = 0; i <= j; i++)
            bc[i] = -0.5 * (col[i] * col[i] - m->c[i] - cj);
        m->trace += bc[j];
    }
    double t1 = now_s();
    m->build_s = t1 - t0;
    U = malloc((size_t)n * r * sizeof *U);
    w = malloc((size_t)r * sizeof *w);
    if (!U || !w)
        goto nomem;
    la_eig_opts eo = {.tol = dd.eig_tol};
    if ((ret = la_eig_top(n, B, n, r, &eo, w, U, n, NULL, err)) < 0)
        goto fail;
    free(B);
    B = NULL;
    int rank = 0;
    while (rank < r && w[rank] > 0.0 && w[rank] > 1e-10 * w[0])
        rank++;
    if (rank == 0) {
        ret = mr_err_set(err, MR_ENUMERIC, NULL, 0, "isomap: MDS matrix has no positive eigenvalue");
        goto fail;
    }
    m->rank = rank;
    m->V = malloc((size_t)n * rank * sizeof *m->V);
    m->Ytr = malloc((size_t)n * rank * sizeof *m->Ytr);
    m->lam = malloc((size_t)rank * sizeof *m->lam);
    if (!m->V || !m->Ytr || !m->lam)
        goto nomem;
    for (int q = 0; q < rank; q++) {
        double sq = sqrt(w[q]);
        m->lam[q] = w[q];
        for (int i = 0; i < n; i++) {
            m->V[i + (size_t)q * n] = U[i + (size_t)q * n];
            m->Ytr[i + (size_t)q * n] = U[i + (size_t)q * n] * sq;
        }
    }
    m->eig_s = now_s() - t1;
    *out = m;
    m = NULL;
    goto fail;
nomem:
    ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "isomap: out of memory (n %d: %.0f MB per n x n "
                     "matrix)", n, (double)n * n * 8 / 1e6);
fail:
    iso_destroy(m);
    free(idx);
    free(dist);
    free(B);
    free(U);
    free(w);
    graph_free(&g);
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
    double *Bq = malloc((size_t)bs * n * sizeof *Bq);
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
    free(Bq);
    free(Vs);
    free(g);
    return ret;
}

int iso_reconstruct(const iso_model *md, preimage_method pm, int k, double ridge, int rr,
                    const double *Y, int ldy, int m, double *Xhat, int ldxh, mr_err *err)
{
    if (!md || !Y || !Xhat || m <= 0 || ldy < m || ldxh < m || rr < 1 || rr > md->rank)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "iso_reconstruct: bad arguments (n %d, rr %d, rank %d)", m, rr,
                          md ? md->rank : 0);
    if (k <= 0)
        k = 10;
    if (ridge <= 0)
        ridge = 1e-3;
    if (pm == PREIMAGE_DEFAULT || pm == PREIMAGE_BARYCENTRIC)
        return preimage_barycentric(md->Ytr, md->n, md->n, rr, md->X, md->n, md->dim, Y, ldy, m,
                                    k, ridge, Xhat, ldxh, err);
    if (pm == PREIMAGE_LEARNED)
        return preimage_learned(md->Ytr, md->n, md->n, rr, md->X, md->n, md->dim, Y, ldy, m,
                                ridge, Xhat, ldxh, err);
    return mr_err_set(err, MR_EARG, NULL, 0,
                      "Isomap has no '%s' pre-image (use barycentric or learned)",
                      preimage_method_name(pm));
}

int iso_explained_variance(const iso_model *m, double *ratio, int k)
{
    if (!m || !ratio || k < 0)
        return MR_EARG;
    int w = k < m->rank ? k : m->rank;
    for (int i = 0; i < k; i++)
        ratio[i] = (i < w && m->trace > 0) ? m->lam[i] / m->trace : 0.0;
    return w;
}

void iso_destroy(iso_model *m)
{
    if (!m)
        return;
    free(m->X);
    free(m->D);
    free(m->c);
    free(m->V);
    free(m->lam);
    free(m->Ytr);
    free(m);
}
