#include "analysis/isomap.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "analysis/knn.h"
#include "analysis/la.h"
#include "analysis/preimage.h"
#include "core/clock.h"
#include "core/par.h"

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

/* Sparse symmetric graph, CSR; each edge stored once per direction. */
typedef struct edge {
    int v;
    double w;
} edge;

typedef struct graph {
    int n;
    int *start; /* n + 1 */
    edge *e;
} graph;

static void graph_free(graph *g)
{
    free(g->start);
    free(g->e);
    g->start = NULL; /* graph_build frees on failure, and so may its caller */
    g->e = NULL;
}

static int edge_cmp(const void *a, const void *b)
{
    const edge *x = a, *y = b;
    return (x->v > y->v) - (x->v < y->v);
}

static int graph_build(int n, int k, const int *idx, const double *dist, graph *g, mr_err *err)
{
    int *deg = calloc((size_t)n + 1, sizeof *deg);
    g->n = n;
    g->start = malloc(((size_t)n + 1) * sizeof *g->start);
    g->e = malloc(2 * (size_t)n * k * sizeof *g->e);
    if (!deg || !g->start || !g->e) {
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
    for (int i = 0; i < n; i++)
        for (int j = 0; j < k; j++) {
            int t = idx[(size_t)i * k + j];
            double wt = dist[(size_t)i * k + j];
            g->e[deg[i]++] = (edge){t, wt};
            g->e[deg[t]++] = (edge){i, wt};
        }
    /* A mutual pair (i in j's list and j in i's) appears twice: sort each
     * list and keep one copy (both copies carry the same exact distance),
     * compacting in place. */
    int out = 0;
    for (int i = 0; i < n; i++) {
        int s0 = g->start[i], s1 = g->start[i + 1];
        qsort(g->e + s0, (size_t)(s1 - s0), sizeof *g->e, edge_cmp);
        g->start[i] = out;
        for (int e = s0; e < s1; e++)
            if (e == s0 || g->e[e].v != g->e[e - 1].v)
                g->e[out++] = g->e[e];
    }
    g->start[n] = out;
    free(deg);
    return 0;
}

/* Dijkstra with an indexed 4-ary min-heap of (distance, node) pairs: keys
 * sit inline (sifting does not chase pointers), pos[] gives each queued
 * node's slot for decrease-key, so every node is popped exactly once and the
 * heap never holds more than the frontier. 4-ary: half the depth of a binary
 * heap. */
typedef struct hitem {
    double d;
    int v;
} hitem;

typedef struct dj_ws {
    hitem *heap; /* n slots */
    int *pos;    /* n: slot in heap, -1 not yet queued, -2 settled */
} dj_ws;

static void dijkstra(const graph *g, int src, dj_ws *ws, double *out)
{
    int n = g->n;
    double *dist = out; /* distances are written straight into D's column */
    int *pos = ws->pos;
    hitem *h = ws->heap;
    for (int i = 0; i < n; i++) {
        dist[i] = INFINITY;
        pos[i] = -1;
    }
    size_t size = 0;
    dist[src] = 0.0;
    h[size] = (hitem){0.0, src};
    pos[src] = (int)size++;
    while (size > 0) {
        hitem top = h[0];
        pos[top.v] = -2;
        hitem last = h[--size];
        if (size > 0) { /* move the last item down from the root */
            size_t p = 0;
            for (;;) {
                size_t c = 4 * p + 1;
                if (c >= size)
                    break;
                size_t best = c;
                double bd = h[c].d;
                size_t ce = c + 4 < size ? c + 4 : size;
                for (size_t q = c + 1; q < ce; q++)
                    if (h[q].d < bd) {
                        bd = h[q].d;
                        best = q;
                    }
                if (bd >= last.d)
                    break;
                h[p] = h[best];
                pos[h[p].v] = (int)p;
                p = best;
            }
            h[p] = last;
            pos[last.v] = (int)p;
        }
        int u = top.v;
        double du = top.d;
        for (int e = g->start[u]; e < g->start[u + 1]; e++) {
            int v = g->e[e].v;
            double nd = du + g->e[e].w;
            if (nd < dist[v]) { /* settled nodes never pass: nd >= du >= dist[v] */
                dist[v] = nd;
                size_t q = pos[v] >= 0 ? (size_t)pos[v] : size++;
                while (q > 0) { /* sift up (insert or decrease-key) */
                    size_t par = (q - 1) / 4;
                    if (h[par].d <= nd)
                        break;
                    h[q] = h[par];
                    pos[h[q].v] = (int)q;
                    q = par;
                }
                h[q] = (hitem){nd, v};
                pos[v] = (int)q;
            }
        }
    }
}

/* Rows of D whose every neighbour's row is already known follow exactly from
 * the Bellman equation D(s, t) = min over neighbours u of (w(s, u) + D(u, t))
 * (a shortest path from s leaves through one of its neighbours), at n
 * operations per edge instead of a Dijkstra run. The nodes so treated must
 * form an independent set of the graph; a greedy one (low degree first)
 * holds roughly a quarter to a third of the nodes. */
static void bellman_row(const graph *g, int s, double *D)
{
    int n = g->n;
    double *row = D + (size_t)s * n;
    int e0 = g->start[s], e1 = g->start[s + 1];
    {
        const double *col = D + (size_t)g->e[e0].v * n;
        double w = g->e[e0].w;
        for (int t = 0; t < n; t++)
            row[t] = w + col[t];
    }
    for (int e = e0 + 1; e < e1; e++) {
        const double *col = D + (size_t)g->e[e].v * n;
        double w = g->e[e].w;
        for (int t = 0; t < n; t++) {
            double v = w + col[t];
            row[t] = v < row[t] ? v : row[t];
        }
    }
    row[s] = 0.0;
}

/* One pass over a list of sources, split dynamically over threads: each
 * draws chunks of DJ_CHUNK sources from a shared cursor, so a descheduled
 * thread does not hold up the others. */
typedef struct dj_pass {
    const graph *g;
    double *D;
    const int *list;   /* sources */
    int cnt;           /* entries in list */
    atomic_int next;   /* cursor into list */
    int bellman;       /* 1: rows by the Bellman equation, 0: Dijkstra */
    atomic_int failed; /* a part could not get its Dijkstra workspace */
} dj_pass;

#define DJ_CHUNK 8

static void dj_part(void *arg, int t, int nt)
{
    dj_pass *dp = arg;
    int n = dp->g->n;
    dj_ws ws = {0};
    (void)t;
    (void)nt;
    if (!dp->bellman) {
        ws.heap = malloc((size_t)n * sizeof *ws.heap);
        ws.pos = malloc((size_t)n * sizeof *ws.pos);
        if (!ws.heap || !ws.pos)
            atomic_store(&dp->failed, 1);
    }
    while (dp->bellman || (ws.heap && ws.pos)) {
        int i0 = atomic_fetch_add(&dp->next, DJ_CHUNK);
        if (i0 >= dp->cnt)
            break;
        int i1 = i0 + DJ_CHUNK < dp->cnt ? i0 + DJ_CHUNK : dp->cnt;
        for (int i = i0; i < i1; i++) {
            int s = dp->list[i];
            if (dp->bellman)
                bellman_row(dp->g, s, dp->D);
            else
                dijkstra(dp->g, s, &ws, dp->D + (size_t)s * n);
        }
    }
    free(ws.heap);
    free(ws.pos);
}

/* Rows of D for the cnt sources of list; -1 when out of memory. */
static int run_pass(const graph *g, double *D, const int *list, int cnt, int bellman, int threads)
{
    dj_pass dp = {.g = g, .D = D, .list = list, .cnt = cnt, .bellman = bellman};
    atomic_init(&dp.next, 0);
    atomic_init(&dp.failed, 0);
    par_run(threads, dj_part, &dp);
    return atomic_load(&dp.failed) ? -1 : 0;
}

static int all_pairs(const graph *g, double *D, int threads, mr_err *err)
{
    int n = g->n, ret = 0;
    int *order = malloc((size_t)n * sizeof *order);
    int *cnt = calloc((size_t)n + 2, sizeof *cnt);
    char *indep = calloc((size_t)n, 1);
    int *list = malloc((size_t)n * sizeof *list);
    if (!order || !cnt || !indep || !list) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "isomap: out of memory in shortest paths");
        goto fail;
    }
    /* Greedy independent set, lowest degree first (counting sort). */
    for (int i = 0; i < n; i++)
        cnt[g->start[i + 1] - g->start[i] + 1]++;
    for (int dgr = 1; dgr <= n + 1; dgr++)
        cnt[dgr] += cnt[dgr - 1];
    for (int i = 0; i < n; i++)
        order[cnt[g->start[i + 1] - g->start[i]]++] = i;
    for (int a = 0; a < n; a++) {
        int v = order[a], free_ = 1;
        for (int e = g->start[v]; e < g->start[v + 1] && free_; e++)
            if (indep[g->e[e].v])
                free_ = 0;
        if (free_ && g->start[v + 1] > g->start[v])
            indep[v] = 1;
    }
    int nd = 0, nb = 0;
    for (int i = 0; i < n; i++)
        if (!indep[i])
            list[nd++] = i;
    for (int i = 0; i < n; i++)
        if (indep[i])
            list[nd + nb++] = i;
    if (run_pass(g, D, list, nd, 0, threads) < 0 ||
        run_pass(g, D, list + nd, nb, 1, threads) < 0)
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "isomap: out of memory in Dijkstra");
fail:
    free(order);
    free(cnt);
    free(indep);
    free(list);
    return ret;
}

/* Out of memory anywhere in the fit: one message, naming the n x n size. */
static int fit_nomem(int n, mr_err *err)
{
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "isomap: out of memory (n %d: %.0f MB per n x n "
                      "matrix)", n, (double)n * n * 8 / 1e6);
}

/* The symmetrised k-NN graph of the training poses into g; MR_EGRAPH, naming
 * the smallest k that would connect it, when it is disconnected. */
static int neighbour_graph(const iso_model *m, graph *g, mr_err *err)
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
    ret = graph_build(n, k, idx, dist, g, err);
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
    graph g = {0};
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
    if ((ret = neighbour_graph(m, &g, err)) < 0)
        goto fail;
    m->D = la_big_alloc((size_t)n * n * sizeof *m->D);
    if (!m->D)
        goto nomem;
    if ((ret = all_pairs(&g, m->D, dd.threads > 0 ? dd.threads : 2, err)) < 0)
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

int iso_reconstruct(const iso_model *md, preimage_method pm, int k, double ridge, int rr,
                    const double *Y, int ldy, int m, double *Xhat, int ldxh, mr_err *err)
{
    if (!md || !Y || !Xhat || m <= 0 || ldy < m || ldxh < m || rr < 1 || rr > md->rank)
        return mr_err_set(err, MR_EARG, NULL, 0,
                          "iso_reconstruct: bad arguments (n %d, rr %d, rank %d)", m, rr,
                          md ? md->rank : 0);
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
