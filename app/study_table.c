/* study_table: the study's rows, summary, tables and plots. See
 * study_table.h. */
#include "app/study_table.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/path.h"
#include "core/vec.h"
#include "render/plot.h"
#include "app/baseline.h"
#include "app/report.h"
#include "app/sbuf.h"
#include "app/table.h"

int study_table_add(study_table *t, const study_row *r, mr_err *err)
{
    if (vec_reserve(&t->rows, &t->cap, t->n + 1, sizeof *t->rows) < 0)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    t->rows[t->n++] = *r;
    return 0;
}

void study_table_free(study_table *t)
{
    free(t->rows);
    *t = (study_table){0};
}

static int row_cmp(const void *pa, const void *pb)
{
    const study_row *a = pa, *b = pb;
    int ka = a->method < 0 ? -1 - a->method : STUDY_NBASE + a->method;
    int kb = b->method < 0 ? -1 - b->method : STUDY_NBASE + b->method;
    if (a->enc != b->enc)
        return a->enc - b->enc;
    if (ka != kb)
        return ka - kb;
    if (a->dim != b->dim)
        return a->dim - b->dim;
    return a->fold - b->fold;
}

void study_table_sort(study_table *t)
{
    if (t->n)
        qsort(t->rows, (size_t)t->n, sizeof *t->rows, row_cmp);
}

/* ---- labels -------------------------------------------------------------- */

const char *study_table_encoding(const cfg *c, int enc)
{
    return c->study.encodings[enc] == CFG_ENC_SINCOS ? "sincos" : "euler";
}

static const char *row_id(const cfg *c, int method)
{
    return method < 0 ? baseline_name(-1 - method) : c->methods[method].id;
}

/* The row label with its parameters: "kernel PCA (sigma auto x median,
 * kwok_tsang, k auto)". */
static void row_label(const cfg *c, int method, char *buf, size_t cap)
{
    static const char *const base[STUDY_NBASE] = { "mean training pose",
                                                   "nearest training pose (features)",
                                                   "nearest training pose (joint positions)" };
    if (method < 0) {
        snprintf(buf, cap, "%s", base[-1 - method]);
        return;
    }
    const cfg_method *m = &c->methods[method];
    size_t o = 0;
#define ADD(...) (o += (size_t)snprintf(buf + o, o < cap ? cap - o : 0, __VA_ARGS__))
    if (m->type == CFG_PCA) {
        ADD("PCA%s", m->uncentered ? " (uncentred)" : "");
        return;
    }
    if (m->type == CFG_GPLVM) {
        if (m->auto_inducing)
            ADD("GP-LVM (inducing auto");
        else if (m->inducing > 0)
            ADD("GP-LVM (inducing %d", m->inducing);
        else
            ADD("GP-LVM (exact");
        if (m->auto_iterations)
            ADD(", iterations auto)");
        else
            ADD(", iterations %d)", m->iterations);
        return;
    }
    if (m->type == CFG_KPCA) {
        if (m->kernel_linear) {
            ADD("kernel PCA (linear)");
            return;
        }
        if (m->auto_sigma)
            ADD("kernel PCA (sigma auto");
        else if (m->sigma > 0)
            ADD("kernel PCA (sigma %g", m->sigma);
        else
            ADD("kernel PCA (sigma %g x median", m->sigma_scale);
    } else {
        if (m->auto_neighbors)
            ADD("Isomap (k auto");
        else
            ADD("Isomap (k %d", m->neighbors);
    }
    ADD(", %s", cfg_preimage_name(m->preimage));
    if (fold_uses_k(m)) {
        if (m->auto_k)
            ADD(" k auto");
        else
            ADD(" k %d", m->preimage_k);
    }
    if (fold_uses_ridge(m)) {
        if (m->auto_ridge)
            ADD(" ridge auto");
        else if (m->ridge > 0)
            ADD(" ridge %g", m->ridge);
    }
    ADD(")");
#undef ADD
}

/* The value row r chose for parameter `what` (0: sigma multiple or Isomap
 * k, 1: pre-image k, 2: ridge, 3: GP-LVM inducing inputs, 4: its iteration
 * cap) of method m. */
static double chosen_value(const cfg_method *m, int what, const study_row *r)
{
    if (what == 0)
        return m->type == CFG_KPCA ? r->fk.sigma_scale : r->fk.neighbors;
    if (what >= 3)
        return what == 3 ? r->fk.inducing : r->fk.iterations;
    return what == 1 ? r->pk.k : r->pk.ridge;
}

/* Whether method m's parameter `what` (as in chosen_value) is auto. */
static int chosen_on(const cfg_method *m, int what)
{
    switch (what) {
    case 0: return (m->type == CFG_KPCA && m->auto_sigma) ||
                   (m->type == CFG_ISOMAP && m->auto_neighbors);
    case 1: return m->auto_k && fold_uses_k(m);
    case 2: return m->auto_ridge && fold_uses_ridge(m);
    case 3: return m->type == CFG_GPLVM && m->auto_inducing;
    default: return m->type == CFG_GPLVM && m->auto_iterations;
    }
}

/* The values chosen over the folds of one summary cell, as text:
 * "sigma 1x median (7), 1.5x (4); k 10 (11)". Empty when nothing is auto. */
static void chosen_text(const cfg *c, const study_row *const *rs, int n, char *buf, size_t cap)
{
    buf[0] = 0;
    if (n < 1 || rs[0]->method < 0)
        return;
    const cfg_method *m = &c->methods[rs[0]->method];
    size_t o = 0;
    static const char *const names[5] = { "k", "preimage_k", "ridge", "inducing",
                                          "iterations" };
    for (int what = 0; what < 5; what++) {
        if (!chosen_on(m, what))
            continue;
        const char *name = what == 0 && m->type == CFG_KPCA ? "sigma" : names[what];
        o += (size_t)snprintf(buf + o, o < cap ? cap - o : 0, "%s%s", o ? "; " : "", name);
        double seen[64];
        int nseen = 0;
        for (int i = 0; i < n && nseen < 64; i++) {
            double v = chosen_value(m, what, rs[i]);
            int dup = 0;
            for (int j = 0; j < nseen; j++)
                dup |= seen[j] == v;
            if (dup)
                continue;
            seen[nseen++] = v;
            int cnt = 0;
            for (int j = 0; j < n; j++)
                cnt += chosen_value(m, what, rs[j]) == v;
            o += (size_t)snprintf(buf + o, o < cap ? cap - o : 0, " %g%s (%d)", v,
                                  what == 0 && m->type == CFG_KPCA ? "x median" : "", cnt);
        }
    }
}

/* ---- summary over the folds ---------------------------------------------- */

typedef struct cell {       /* one summary row */
    int enc, method, dim;
    int n;                  /* folds */
    double pos_mean, pos_std, ang_mean, ang_std, mpjpe_mean, time_s;
    char chosen[256];
} cell;

static double sd(const double *v, int n, double mean)
{
    if (n < 2)
        return 0;
    double s = 0;
    for (int i = 0; i < n; i++)
        s += (v[i] - mean) * (v[i] - mean);
    return sqrt(s / (n - 1));
}

/* Cell x over the rows from i on with row i's encoding, method and dim
 * (sel, pv, av: room for every row). */
static void fill_cell(const study_table *t, const cfg *c, int i, cell *x, const study_row **sel,
                      double *pv, double *av)
{
    const study_row *r = &t->rows[i];
    *x = (cell){ .enc = r->enc, .method = r->method, .dim = r->dim };
    double sp = 0, sa = 0, sm = 0, st = 0;
    for (int q = i; q < t->n; q++) {
        const study_row *y = &t->rows[q];
        if (y->enc != r->enc || y->method != r->method || y->dim != r->dim)
            continue;
        sel[x->n] = y;
        pv[x->n] = y->m.pos;
        av[x->n] = y->m.ang;
        sp += y->m.pos;
        sa += y->m.ang;
        sm += y->m.mpjpe;
        st += y->time_s;
        x->n++;
    }
    x->pos_mean = sp / x->n;
    x->ang_mean = sa / x->n;
    x->mpjpe_mean = sm / x->n;
    x->pos_std = sd(pv, x->n, x->pos_mean);
    x->ang_std = sd(av, x->n, x->ang_mean);
    x->time_s = st;
    chosen_text(c, sel, x->n, x->chosen, sizeof x->chosen);
}

/* Summary cells in row order of first appearance (encoding, baselines,
 * methods in file order, dims ascending). */
static int summarise(const study_table *t, const cfg *c, cell **out, int *nout, mr_err *err)
{
    cell *cs = calloc((size_t)t->n + 1, sizeof *cs);
    const study_row **sel = malloc(sizeof *sel * ((size_t)t->n + 1));
    double *pv = malloc(sizeof *pv * ((size_t)t->n + 1));
    double *av = malloc(sizeof *av * ((size_t)t->n + 1));
    int nc = 0, ret = 0;
    if (!cs || !sel || !pv || !av) {
        free(cs);
        cs = NULL;
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    for (int i = 0; cs && i < t->n; i++) {
        const study_row *r = &t->rows[i];
        int j;
        for (j = 0; j < nc; j++)
            if (cs[j].enc == r->enc && cs[j].method == r->method && cs[j].dim == r->dim)
                break;
        if (j == nc)
            fill_cell(t, c, i, &cs[nc++], sel, pv, av);
    }
    free(sel);
    free(pv);
    free(av);
    *out = cs;
    *nout = nc;
    return ret;
}

/* The summary table on out; its title and the study's time on log (either
 * NULL: nowhere). */
static void print_summary(const cfg *c, const cell *cs, int nc, double total_s, FILE *out,
                          FILE *log)
{
    char label[256];
    if (log)
        fprintf(log, "%s: study, %d folds (leave one motion out), %d inner folds\n", c->path,
                c->ntrain, c->study.inner_folds);
    if (out)
        fprintf(out, "%-7s %-52s %4s  %16s  %16s  %s\n", "enc", "method", "r", "position (cm)",
                "angle (deg)", "chosen");
    for (int i = 0; out && i < nc; i++) {
        const cell *x = &cs[i];
        row_label(c, x->method, label, sizeof label);
        char r[16] = "-";
        if (x->dim)
            snprintf(r, sizeof r, "%d", x->dim);
        fprintf(out, "%-7s %-52s %4s  %7.3f +- %5.3f  %7.3f +- %5.3f  %s\n",
                study_table_encoding(c, x->enc), label, r, x->pos_mean, x->pos_std, x->ang_mean,
                x->ang_std, x->chosen);
    }
    if (log)
        fprintf(log, "study %.2f s\n", total_s);
}

/* ---- tables -------------------------------------------------------------- */

/* study.csv and the summary of study.json: one row per cell. */
static const table_col summary_cols[] = {
    TABLE_STR_COL("encoding"), TABLE_STR_COL("method"), TABLE_QSTR_COL("label"),
    TABLE_INT_COL("dim"), TABLE_INT_COL("folds"),
    TABLE_NUM_COL("pos_rms_mean_cm", "%.6f"), TABLE_NUM_COL("pos_rms_std_cm", "%.6f"),
    TABLE_NUM_COL("angle_rms_mean_deg", "%.6f"), TABLE_NUM_COL("angle_rms_std_deg", "%.6f"),
    TABLE_NUM_COL("mpjpe_mean_cm", "%.6f"), TABLE_NUM_COL("time_s", "%.3f"),
    TABLE_QSTR_COL("chosen"),
};
enum { NSUMMARY = sizeof summary_cols / sizeof summary_cols[0] };

/* label: room for the row label, which the cells point at. */
static void summary_cells(const cfg *c, const cell *x, char *label, size_t cap, table_cell *v)
{
    row_label(c, x->method, label, cap);
    table_cell row[NSUMMARY] = {
        table_s(study_table_encoding(c, x->enc)), table_s(row_id(c, x->method)),
        table_s(label), table_n(x->dim), table_n(x->n),
        table_n(x->pos_mean), table_n(x->pos_std), table_n(x->ang_mean), table_n(x->ang_std),
        table_n(x->mpjpe_mean), table_n_if(!c->reproducible, x->time_s), table_s(x->chosen),
    };
    memcpy(v, row, sizeof row);
}

/* study_folds.csv and the folds_rows of study.json: one row per row. */
static const table_col folds_cols[] = {
    TABLE_STR_COL("encoding"), TABLE_STR_COL("method"),
    { "label", TABLE_QSTR, NULL, 1 }, /* CSV only */
    TABLE_INT_COL("dim"), TABLE_INT_COL("fold"), TABLE_STR_COL("motion"), TABLE_INT_COL("frames"),
    TABLE_NUM_COL("angle_rms_deg", "%.6f"), TABLE_NUM_COL("pos_rms_cm", "%.6f"),
    TABLE_NUM_COL("mpjpe_cm", "%.6f"),
    /* kpca (Gaussian): the width used and its multiple of the median (the
     * CSV's 0 when fixed); isomap's k; the pre-image's k and ridge when it
     * reads them */
    TABLE_NUM_COL("sigma", "%.6g"), TABLE_NUM_COL("sigma_scale", "%.6g"),
    TABLE_INT_COL("neighbors"), TABLE_INT_COL("preimage_k"), TABLE_NUM_COL("ridge", "%.6g"),
    TABLE_NUM_COL("time_s", "%.4f"),
};
enum { NFOLDS = sizeof folds_cols / sizeof folds_cols[0] };

static void folds_cells(const cfg *c, const study_row *r, char *label, size_t cap,
                        table_cell *v)
{
    const cfg_method *m = r->method >= 0 ? &c->methods[r->method] : NULL;
    int kp = m && m->type == CFG_KPCA && !m->kernel_linear;
    row_label(c, r->method, label, cap);
    table_cell scale = table_n_if(kp, r->fk.sigma_scale);
    if (kp && r->fk.sigma > 0) /* a fixed width: 0 in the CSV, no JSON key */
        scale = (table_cell){ TABLE_IN_CSV, NULL, 0 };
    table_cell row[NFOLDS] = {
        table_s(study_table_encoding(c, r->enc)), table_s(row_id(c, r->method)),
        table_s(label), table_n(r->dim), table_n(r->fold), table_s(r->motion),
        table_n(r->frames), table_n(r->m.ang), table_n(r->m.pos), table_n(r->m.mpjpe),
        table_n_if(kp, r->sigma_used), scale,
        table_n_if(m && m->type == CFG_ISOMAP, r->fk.neighbors),
        table_n_if(m && fold_uses_k(m), r->pk.k),
        table_n_if(m && fold_uses_ridge(m), r->pk.ridge),
        table_n_if(!c->reproducible, r->time_s),
    };
    memcpy(v, row, sizeof row);
}

/* study.json's settings; its summary and folds_rows arrays into *sum and
 * *rows. */
static cJSON *study_json(const cfg *c, double total_s, cJSON **sum, cJSON **rows)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "config", c->path);
    cJSON_AddNumberToObject(root, "fps", c->fps);
    cJSON_AddNumberToObject(root, "folds", c->ntrain);
    cJSON_AddNumberToObject(root, "inner_folds", c->study.inner_folds);
    cJSON_AddBoolToObject(root, "root_joint", c->study.root_joint);
    cJSON_AddBoolToObject(root, "root_y_feature", c->root_y);
    if (!c->reproducible)
        cJSON_AddNumberToObject(root, "time_s", total_s);
    *sum = cJSON_AddArrayToObject(root, "summary");
    *rows = cJSON_AddArrayToObject(root, "folds_rows");
    return root;
}

static int write_tables(const study_table *t, const cfg *c, const cell *cs, int nc,
                        double total_s, const char *dir, mr_err *err)
{
    static const char *const names[] = { "study.csv", "study_folds.csv", "study.json" };
    sbuf b[3] = {{0}};
    char label[256];
    cJSON *sum, *rows, *root = study_json(c, total_s, &sum, &rows);
    table_csv_header(&b[0], summary_cols, NSUMMARY);
    for (int i = 0; i < nc; i++) {
        table_cell v[NSUMMARY];
        summary_cells(c, &cs[i], label, sizeof label, v);
        table_csv_row(&b[0], summary_cols, v, NSUMMARY);
        cJSON_AddItemToArray(sum, table_json_row(summary_cols, v, NSUMMARY));
    }
    table_csv_header(&b[1], folds_cols, NFOLDS);
    for (int i = 0; i < t->n; i++) {
        table_cell v[NFOLDS];
        folds_cells(c, &t->rows[i], label, sizeof label, v);
        table_csv_row(&b[1], folds_cols, v, NFOLDS);
        cJSON_AddItemToArray(rows, table_json_row(folds_cols, v, NFOLDS));
    }
    sbuf_json(&b[2], root);
    cJSON_Delete(root);
    return sbuf_write_all(b, names, 3, dir, err);
}

/* ---- plots --------------------------------------------------------------- */

/* The series of encoding e into s (their points in buf, 3 * (nc + 2)
 * values each; their names in names): one per baseline and method with
 * cells, baselines as flat lines over the dims dlo .. dhi. Returns how many. */
static int encoding_series(const cfg *c, const cell *cs, int nc, int e, int dlo, int dhi,
                           plot_series *s, double *buf, char (*names)[96])
{
    int used = 0, k = 0;
    for (int q = 0; q < STUDY_NBASE + c->nmethods; q++) {
        int method = q < STUDY_NBASE ? -1 - q : q - STUDY_NBASE;
        plot_series *ps = &s[k];
        memset(ps, 0, sizeof *ps);
        double *x = buf + used, *y = x + nc + 2, *ye = y + nc + 2;
        for (int i = 0; i < nc; i++) {
            if (cs[i].enc != e || cs[i].method != method)
                continue;
            if (method < 0) { /* a flat line over the dims */
                x[0] = dlo;
                x[1] = dhi;
                y[0] = y[1] = cs[i].pos_mean;
                ye[0] = ye[1] = 0;
                ps->n = 2;
            } else {
                x[ps->n] = cs[i].dim;
                y[ps->n] = cs[i].pos_mean;
                ye[ps->n] = cs[i].pos_std;
                ps->n++;
            }
        }
        if (!ps->n)
            continue;
        used += 3 * (nc + 2);
        snprintf(names[k], sizeof names[k], "%s", row_id(c, method));
        ps->name = names[k];
        ps->x = x;
        ps->y = y;
        ps->yerr = method < 0 ? NULL : ye;
        k++;
    }
    return k;
}

/* study_<encoding>.png: mean position RMS against dim with +-1 std bars,
 * one line per method; baselines as flat lines over the dims range. */
static int write_plots(const cfg *c, const cell *cs, int nc, const char *dir, mr_err *err)
{
    int ret = 0;
    int ns = STUDY_NBASE + c->nmethods;
    plot_series *s = calloc((size_t)ns, sizeof *s);
    double *buf = calloc((size_t)ns * 3 * ((size_t)nc + 2), sizeof *buf);
    char (*names)[96] = calloc((size_t)ns, sizeof *names);
    if (!s || !buf || !names) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    int dlo = 1 << 30, dhi = 0;
    for (int i = 0; i < nc; i++)
        if (cs[i].dim > 0) {
            dlo = cs[i].dim < dlo ? cs[i].dim : dlo;
            dhi = cs[i].dim > dhi ? cs[i].dim : dhi;
        }
    for (int e = 0; e < c->study.nencodings && ret == 0; e++) {
        int k = encoding_series(c, cs, nc, e, dlo, dhi, s, buf, names);
        if (!k || dhi == 0)
            continue;
        char name[64], title[160];
        snprintf(name, sizeof name, "study_%s.png", study_table_encoding(c, e));
        snprintf(title, sizeof title, "Leave-one-motion-out, %d folds (%s): mean \u00b1 std",
                 c->ntrain, study_table_encoding(c, e));
        char *path = path_join(dir, name);
        if (!path) {
            ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            goto fail;
        }
        ret = plot_png(&(plot_desc){ .path = path, .title = title,
                                     .xlabel = "dimension r (components)",
                                     .ylabel = "joint position RMS error (cm)",
                                     .series = s, .nseries = k, .width = 1000, .height = 640 },
                       err);
        free(path);
    }
fail:
    free(s);
    free(buf);
    free(names);
    return ret;
}

int study_table_report(const study_table *t, const cfg *c, double total_s, FILE *out,
                       FILE *log, const char *dir, mr_err *err)
{
    cell *cs = NULL;
    int nc = 0;
    int ret = summarise(t, c, &cs, &nc, err);
    if (ret == 0 && (out || log))
        print_summary(c, cs, nc, total_s, out, log);
    if (ret == 0 && c->write_table)
        ret = write_tables(t, c, cs, nc, total_s, dir, err);
    if (ret == 0 && c->write_plot)
        ret = write_plots(c, cs, nc, dir, err);
    if (ret == 0 && c->write_report) /* the page shows the files above */
        ret = report_study(c, dir, err);
    free(cs);
    return ret;
}
