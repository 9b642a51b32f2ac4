/* results: the single run's table and plot. See results.h. */
#include "app/results.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/path.h"
#include "core/vec.h"
#include "render/plot.h"
#include "app/baseline.h"
#include "app/sbuf.h"
#include "app/table.h"

int results_add(results *t, const result *r, mr_err *err)
{
    int ret = vec_reserve(&t->v, &t->cap, t->n + 1, sizeof *t->v);
    if (ret == 0)
        t->v[t->n++] = *r;
    return ret < 0 ? mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory") : 0;
}

void results_free(results *t)
{
    free(t->v);
    *t = (results){0};
}

void results_print(const results *t, const cfg *c, FILE *log)
{
    if (!log)
        return;
    fprintf(log, "%-14s %4s  %-8s %10s %10s %10s %8s\n", "method", "r", "motion", "angle(deg)",
            "pos RMS", "MPJPE(cm)", "fit(s)");
    for (int i = 0; i < t->n; i++) {
        const result *r = &t->v[i];
        if (r->method < 0) /* a baseline: no dim, no fit */
            fprintf(log, "%-14s %4s  %-8s %10.3f %10.3f %10.3f %8s\n",
                    baseline_name(-1 - r->method), "-", r->motion, r->angle_rms, r->pos_rms,
                    r->mpjpe, "-");
        else
            fprintf(log, "%-14s %4d  %-8s %10.3f %10.3f %10.3f %8.3f\n",
                    c->methods[r->method].id, r->dim, r->motion, r->angle_rms, r->pos_rms,
                    r->mpjpe, r->fit_s);
    }
}

/* errors.csv and the rows of errors.json. */
static const table_col cols[] = {
    TABLE_STR_COL("method"), TABLE_STR_COL("type"), TABLE_STR_COL("preimage"),
    TABLE_INT_COL("dim"), TABLE_INT_COL("fold"), TABLE_STR_COL("motion"),
    TABLE_NUM_COL("angle_rms_deg", "%.6f"), TABLE_NUM_COL("pos_rms_cm", "%.6f"),
    TABLE_NUM_COL("mpjpe_cm", "%.6f"), TABLE_NUM_COL("fit_s", "%.6f"),
    TABLE_NUM_COL("explained_variance", "%.6f"), /* PCA only */
};
enum { NCOLS = sizeof cols / sizeof cols[0] };

/* A baseline's row: type "baseline", no pre-image, dim, fit time or
 * explained variance. */
static void row_cells(const cfg *c, const result *r, table_cell *v)
{
    const cfg_method *cm = r->method >= 0 ? &c->methods[r->method] : NULL;
    int pca = cm && cm->type == CFG_PCA;
    table_cell none = table_n_if(0, 0);
    table_cell row[NCOLS] = {
        table_s(cm ? cm->id : baseline_name(-1 - r->method)),
        table_s(cm ? cfg_method_type_name(cm->type) : "baseline"),
        !cm ? none : table_s(pca ? "linear" : cfg_preimage_name(cm->preimage)),
        table_n_if(cm != NULL, r->dim), table_n(r->fold), table_s(r->motion),
        table_n(r->angle_rms), table_n(r->pos_rms), table_n(r->mpjpe),
        table_n_if(cm != NULL, r->fit_s), table_n_if(pca && isfinite(r->evr), r->evr),
    };
    memcpy(v, row, sizeof row);
}

int results_write_table(const results *t, const cfg *c, double fps, int nfeatures,
                        const char *dir, mr_err *err)
{
    sbuf b[2] = {{0}}; /* errors.csv, errors.json */
    table_csv_header(&b[0], cols, NCOLS);
    cJSON *root = cJSON_CreateObject();
    cJSON *rows = cJSON_AddArrayToObject(root, "results");
    cJSON_AddStringToObject(root, "config", c->path);
    cJSON_AddNumberToObject(root, "fps", fps);
    cJSON_AddNumberToObject(root, "features", nfeatures);
    cJSON_AddBoolToObject(root, "leave_one_out", c->leave_one_out);
    for (int i = 0; i < t->n; i++) {
        table_cell v[NCOLS];
        row_cells(c, &t->v[i], v);
        table_csv_row(&b[0], cols, v, NCOLS);
        cJSON_AddItemToArray(rows, table_json_row(cols, v, NCOLS));
    }
    sbuf_json(&b[1], root);
    cJSON_Delete(root);
    return sbuf_write_all(b, (const char *const[]){ "errors.csv", "errors.json" }, 2, dir, err);
}

/* Method mi's line: the mean position RMS of every dim it has rows for, in
 * order of first appearance, into x and y. Returns the number of points. */
static int mean_by_dim(const results *t, int mi, double *x, double *y)
{
    int n = 0;
    for (int i = 0; i < t->n; i++) {
        if (t->v[i].method != mi)
            continue;
        int dim = t->v[i].dim, j;
        for (j = 0; j < n && x[j] != dim; j++)
            ;
        if (j < n)
            continue;
        double sum = 0;
        int cnt = 0;
        for (int q = 0; q < t->n; q++)
            if (t->v[q].method == mi && t->v[q].dim == dim) {
                sum += t->v[q].pos_rms;
                cnt++;
            }
        x[n] = dim;
        y[n++] = sum / cnt;
    }
    return n;
}

int results_write_plot(const results *t, const cfg *c, const char *only_test, const char *dir,
                       mr_err *err)
{
    int ret = 0;
    plot_series *s = calloc((size_t)c->nmethods, sizeof *s);
    double *xs = calloc((size_t)t->n + 1, sizeof *xs);
    double *ys = calloc((size_t)t->n + 1, sizeof *ys);
    char *path = path_join(dir, "errors.png");
    if (!s || !xs || !ys || !path) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    int used = 0;
    for (int mi = 0; mi < c->nmethods; mi++) {
        s[mi] = (plot_series){ .name = c->methods[mi].id, .x = xs + used, .y = ys + used };
        s[mi].n = mean_by_dim(t, mi, xs + used, ys + used);
        used += s[mi].n;
    }
    char title[256];
    snprintf(title, sizeof title, "Reconstruction error against dimension (%s%s)",
             only_test || c->leave_one_out ? "" : "mean over test motions",
             c->leave_one_out ? "leave-one-motion-out mean" : only_test ? only_test : "");
    ret = plot_png(&(plot_desc){ .path = path, .title = title,
                                 .xlabel = "dimension r (components)",
                                 .ylabel = "joint position RMS error (cm)",
                                 .series = s, .nseries = c->nmethods }, err);
fail:
    free(path);
    free(s);
    free(xs);
    free(ys);
    return ret;
}
