/* geodesic: the symmetrised neighbour graph (CSR), Dijkstra from each
 * source, the Bellman rows, and the threaded passes over the sources. */
#include "analysis/geodesic.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "core/par.h"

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
    int by_position;   /* 1: the distances from list[i] go to column i, 0: to column list[i] */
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
                dijkstra(dp->g, s, &ws, dp->D + (size_t)(dp->by_position ? i : s) * n);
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

/* Every column of D: Dijkstra from the nodes outside a greedy independent
 * set, then the Bellman rows of the set from theirs. */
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

int geodesic_all_pairs(int n, int k, const int *idx, const double *dist, int threads, double *D,
                       mr_err *err)
{
    if (!idx || !dist || !D || n < 1 || k < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "geodesic_all_pairs: bad arguments (n %d, k %d)",
                          n, k);
    graph g = {0};
    int ret = graph_build(n, k, idx, dist, &g, err);
    if (ret == 0)
        ret = all_pairs(&g, D, threads, err);
    graph_free(&g);
    return ret;
}

int geodesic_from_sources(int n, int k, const int *idx, const double *dist, const int *src,
                          int ns, int threads, double *D, mr_err *err)
{
    if (!idx || !dist || !src || !D || n < 1 || k < 1 || ns < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "geodesic_from_sources: bad arguments (n %d, "
                          "k %d, %d sources)", n, k, ns);
    graph g = {0};
    int ret = graph_build(n, k, idx, dist, &g, err);
    if (ret == 0) {
        dj_pass dp = {.g = &g, .D = D, .list = src, .cnt = ns, .by_position = 1};
        atomic_init(&dp.next, 0);
        atomic_init(&dp.failed, 0);
        par_run(threads, dj_part, &dp);
        if (atomic_load(&dp.failed))
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "isomap: out of memory in Dijkstra");
    }
    graph_free(&g);
    return ret;
}
