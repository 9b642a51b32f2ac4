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
#include "app/show.h"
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
        !cm ? none : table_s(pca ? "linear" : cm->type == CFG_GPLVM ? "gp_mean"
                                                 : cfg_preimage_name(cm->preimage)),
        table_n_if(cm != NULL, r->dim), table_n(r->fold), table_s(r->motion),
        table_n(r->angle_rms), table_n(r->pos_rms), table_n(r->mpjpe),
        table_n_if(cm != NULL && !c->reproducible, r->fit_s), table_n_if(pca && isfinite(r->evr), r->evr),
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

/* Method mi's curve over the rows of motion (NULL: every motion and fold):
 * for every dim it has rows for, in order of first appearance, the mean
 * of the position RMS (angle 0) or the angle RMS (angle 1) into y and
 * their standard deviation into sd. Returns the number of points. */
static int curve(const results *t, int mi, const char *motion, int angle, double *x, double *y,
                 double *sd)
{
    int n = 0;
    for (int i = 0; i < t->n; i++) {
        const result *r = &t->v[i];
        if (r->method != mi || (motion && strcmp(r->motion, motion) != 0))
            continue;
        int j;
        for (j = 0; j < n && x[j] != r->dim; j++)
            ;
        if (j < n)
            continue;
        double sum = 0, sq = 0;
        int cnt = 0;
        for (int q = 0; q < t->n; q++) {
            const result *o = &t->v[q];
            if (o->method != mi || o->dim != r->dim || (motion && strcmp(o->motion, motion) != 0))
                continue;
            double v = angle ? o->angle_rms : o->pos_rms;
            sum += v;
            sq += v * v;
            cnt++;
        }
        x[n] = r->dim;
        y[n] = sum / cnt;
        sd[n++] = cnt > 1 ? sqrt(fmax(0, (sq - sum * sum / cnt) / (cnt - 1))) : 0;
    }
    return n;
}

/* The distinct motions of the method rows, in order, into names (room for
 * t->n); returns their number. */
static int plot_motions(const results *t, const char **names)
{
    int n = 0;
    for (int i = 0; i < t->n; i++) {
        int j;
        for (j = 0; j < n && strcmp(names[j], t->v[i].motion) != 0; j++)
            ;
        if (t->v[i].method >= 0 && j == n)
            names[n++] = t->v[i].motion;
    }
    return n;
}

/* The most motions drawn as curves of their own; with more (or in
 * leave-one-out), each method's mean with a ±1 std band. */
#define PLOT_MAX_MOTION_CURVES 3

/* One plot (angle 0: position, 1: angle) as <stem>.png and <stem>.svg. */
static int write_one_plot(const results *t, const cfg *c, const char *only_test, const char *dir,
                          int angle, char (*names)[160], const char **mot, int nmot, mr_err *err)
{
    int ret = 0, per_motion = nmot > 1 && nmot <= PLOT_MAX_MOTION_CURVES && !c->leave_one_out;
    int ns = c->nmethods * (per_motion ? nmot : 1);
    plot_series *s = calloc((size_t)ns, sizeof *s);
    plot_key *keys = calloc((size_t)(c->nmethods + nmot), sizeof *keys);
    double *buf = calloc(3 * ((size_t)t->n + 1), sizeof *buf);
    const char *stem = angle ? "errors_angle" : "errors";
    char png[64], svg[64];
    snprintf(png, sizeof png, "%s.png", stem);
    snprintf(svg, sizeof svg, "%s.svg", stem);
    char *path = path_join(dir, png), *spath = path_join(dir, svg);
    if (!s || !keys || !buf || !path || !spath) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    int used = 0, nk = 0;
    double *xs = buf, *ys = buf + t->n + 1, *sd = buf + 2 * ((size_t)t->n + 1);
    for (int mi = 0; mi < c->nmethods; mi++) {
        for (int k = 0; k < (per_motion ? nmot : 1); k++) {
            plot_series *ps = &s[mi * (per_motion ? nmot : 1) + k];
            *ps = (plot_series){ .name = names[mi], .x = xs + used, .y = ys + used,
                                 .colour = mi + 1, .dash = k % 4, .no_legend = per_motion };
            ps->n = curve(t, mi, per_motion ? mot[k] : NULL, angle, xs + used, ys + used, sd + used);
            if (nmot > 1 && !per_motion)
                ps->band = sd + used;
            used += ps->n;
        }
        if (per_motion)
            keys[nk++] = (plot_key){ .name = names[mi], .colour = mi + 1 };
    }
    for (int k = 0; per_motion && k < nmot; k++)
        keys[nk++] = (plot_key){ .name = mot[k], .dash = k % 4 };
    char title[256];
    const char *what = angle ? "Angle error" : "Position error";
    if (per_motion)
        snprintf(title, sizeof title, "%s against dimension, per test motion", what);
    else if (nmot > 1 || c->leave_one_out)
        snprintf(title, sizeof title, "%s against dimension (mean \u00b1 1 std over %d %s)", what,
                 nmot, c->leave_one_out ? "held-out motions" : "test motions");
    else
        snprintf(title, sizeof title, "%s against dimension (%s)", what,
                 only_test ? only_test : nmot ? mot[0] : "");
    ret = plot_png(&(plot_desc){ .path = path, .svg_path = spath, .title = title,
                                 .xlabel = "dimension r (components)",
                                 .ylabel = angle ? "joint angle RMS error (\u00b0)"
                                                 : "joint position RMS error (cm)",
                                 .series = s, .nseries = ns, .keys = keys, .nkeys = nk }, err);
fail:
    free(path);
    free(spath);
    free(s);
    free(keys);
    free(buf);
    return ret;
}

int results_write_plot(const results *t, const cfg *c, const char *only_test, const char *dir,
                       mr_err *err)
{
    int ret = 0;
    char (*names)[160] = calloc((size_t)c->nmethods + 1, sizeof *names);
    const char **mot = calloc((size_t)t->n + 1, sizeof *mot);
    if (!names || !mot) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    for (int mi = 0; mi < c->nmethods; mi++) {
        show_method_label(&c->methods[mi], 0, names[mi], sizeof names[mi]);
        for (int o = 0; o < mi; o++) /* two methods read alike: their ids tell them apart */
            if (strcmp(names[o], names[mi]) == 0) {
                size_t l = strlen(names[mi]);
                snprintf(names[mi] + l, sizeof names[mi] - l, " [%s]", c->methods[mi].id);
                break;
            }
    }
    int nmot = plot_motions(t, mot);
    for (int angle = 0; ret == 0 && angle < 2; angle++)
        ret = write_one_plot(t, c, only_test, dir, angle, names, mot, nmot, err);
fail:
    free(names);
    free(mot);
    return ret;
}
