/* regress: this run against a baseline folder's errors.csv; results.xml.
 * See regress.h. */
#include "app/regress.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/path.h"
#include "app/baseline.h"
#include "app/sbuf.h"

static const char *const metric_names[REGRESS_NMETRICS] = { "angle_rms_deg", "pos_rms_cm",
                                                            "mpjpe_cm" };

const char *regress_metric(int k)
{
    return k >= 0 && k < REGRESS_NMETRICS ? metric_names[k] : "?";
}

const char *regress_method_name(const cfg *c, const result *r)
{
    return r->method >= 0 ? c->methods[r->method].id : baseline_name(-1 - r->method);
}

static double metric(const result *r, int k)
{
    return k == 0 ? r->angle_rms : k == 1 ? r->pos_rms : r->mpjpe;
}

void regress_xml_escape(sbuf *b, const char *s)
{
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        switch (ch) {
        case '&': sbuf_printf(b, "&amp;"); break;
        case '<': sbuf_printf(b, "&lt;"); break;
        case '>': sbuf_printf(b, "&gt;"); break;
        case '"': sbuf_printf(b, "&quot;"); break;
        case '\'': sbuf_printf(b, "&#39;"); break;
        default:
            sbuf_printf(b, "%c", ch < 0x20 && ch != '\t' && ch != '\n' && ch != '\r' ? '?'
                                                                                   : (char)ch);
        }
    }
}

/* The baseline's rows from its CSV; MR_EUSAGE when a column is missing. */
static int base_rows(regress *g, const char *csvpath, mr_err *err)
{
    const char *need[4 + REGRESS_NMETRICS] = { "method", "dim", "fold", "motion",
                                               metric_names[0], metric_names[1],
                                               metric_names[2] };
    int col[4 + REGRESS_NMETRICS];
    for (int k = 0; k < 4 + REGRESS_NMETRICS; k++)
        if ((col[k] = csvread_col(&g->csv, need[k])) < 0)
            return mr_err_set(err, MR_EUSAGE, "mocaprender", 0,
                              "--baseline %s: %s has no column '%s': not a results table",
                              g->dir, csvpath, need[k]);
    g->nbase = g->csv.nrows;
    g->base = calloc((size_t)g->nbase + 1, sizeof *g->base);
    g->base_used = calloc((size_t)g->nbase + 1, sizeof *g->base_used);
    if (!g->base || !g->base_used)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < g->nbase; i++) {
        regress_row *b = &g->base[i];
        b->method = csvread_cell(&g->csv, i, col[0]);
        b->dim = atoi(csvread_cell(&g->csv, i, col[1]));
        b->fold = atoi(csvread_cell(&g->csv, i, col[2]));
        b->motion = csvread_cell(&g->csv, i, col[3]);
        for (int k = 0; k < REGRESS_NMETRICS; k++) {
            const char *v = csvread_cell(&g->csv, i, col[4 + k]);
            char *end;
            b->m[k] = strtod(v, &end);
            if (!*v || *end)
                return mr_err_set(err, MR_EUSAGE, "mocaprender", 0,
                                  "--baseline %s: %s row %d: %s '%s' is not a number", g->dir,
                                  csvpath, i + 2, metric_names[k], v);
        }
    }
    return 0;
}

int regress_load(regress *g, const char *dir, mr_err *err)
{
    memset(g, 0, sizeof *g);
    g->dir = dir;
    char *path = path_join(dir, "errors.csv"), *text = NULL;
    size_t len = 0;
    mr_err e = {0};
    int ret;
    if (!path)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    if ((ret = fio_read_file(path, &text, &len, &e)) < 0)
        ret = ret == MR_ENOMEM ? mr_err_set(err, ret, NULL, 0, "out of memory")
                               : mr_err_set(err, MR_EUSAGE, "mocaprender", 0,
                                            "--baseline %s: cannot read its errors.csv (%s)",
                                            dir, e.msg);
    else if (csvread_parse(text, len, &g->csv) < 0)
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    else
        ret = base_rows(g, path, err);
    free(text);
    free(path);
    return ret;
}

/* The baseline row of (method, dim, fold, motion) not yet matched, or -1. */
static int find_base(const regress *g, const char *method, int dim, int fold,
                     const char *motion)
{
    for (int i = 0; i < g->nbase; i++) {
        const regress_row *b = &g->base[i];
        if (!g->base_used[i] && b->dim == dim && b->fold == fold &&
            !strcmp(b->method, method) && !strcmp(b->motion, motion))
            return i;
    }
    return -1;
}

int regress_compare(regress *g, const results *t, const cfg *c, double tol_abs,
                    double tol_rel, mr_err *err)
{
    g->n = t->n;
    g->tol_abs = tol_abs;
    g->tol_rel = tol_rel;
    g->match = calloc((size_t)t->n + 1, sizeof *g->match);
    g->delta = calloc((size_t)t->n + 1, sizeof *g->delta);
    g->worse = calloc((size_t)t->n + 1, sizeof *g->worse);
    if (!g->match || !g->delta || !g->worse)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < t->n; i++) {
        const result *r = &t->v[i];
        int b = find_base(g, regress_method_name(c, r), r->method >= 0 ? r->dim : 0, r->fold,
                          r->motion);
        g->match[i] = b;
        if (b < 0) {
            g->nnew++;
            continue;
        }
        g->base_used[b] = 1;
        for (int k = 0; k < REGRESS_NMETRICS; k++) {
            double old = g->base[b].m[k], now = metric(r, k);
            g->delta[i][k] = now - old;
            /* a NaN (never in a finished run) counts as worse */
            if (!(now - old <= tol_abs + tol_rel * fabs(old))) {
                g->worse[i] |= 1u << k;
                g->nworse++;
            }
        }
    }
    for (int b = 0; b < g->nbase; b++)
        g->nmissing += !g->base_used[b];
    return 0;
}

/* "r=5 07_01" / "r=5 07_01 fold 3"; a baseline method has no r. */
static void case_name(char *s, size_t cap, const char *motion, int dim, int fold)
{
    char r[32] = "";
    if (dim > 0)
        snprintf(r, sizeof r, "r=%d ", dim);
    if (fold > 0)
        snprintf(s, cap, "%s%s fold %d", r, motion, fold);
    else
        snprintf(s, cap, "%s%s", r, motion);
}

/* One <testcase>; fail: the failure's message, or NULL. */
static void junit_case(sbuf *b, const char *cls, const char *name, const char *fail)
{
    sbuf_printf(b, "    <testcase classname=\"");
    regress_xml_escape(b, cls);
    sbuf_printf(b, "\" name=\"");
    regress_xml_escape(b, name);
    if (!fail) {
        sbuf_printf(b, "\"/>\n");
        return;
    }
    sbuf_printf(b, "\">\n      <failure message=\"");
    regress_xml_escape(b, fail);
    sbuf_printf(b, "\" type=\"regression\">");
    regress_xml_escape(b, fail);
    sbuf_printf(b, "</failure>\n    </testcase>\n");
}

/* The worse metrics of row i: "pos_rms_cm 7.320000 -> 7.500000 (+0.180000 >
 * 0.156400); ...". */
static void worse_text(const regress *g, const result *r, int i, char *s, size_t cap)
{
    size_t o = 0;
    s[0] = 0;
    for (int k = 0; k < REGRESS_NMETRICS && o < cap; k++) {
        if (!(g->worse[i] >> k & 1))
            continue;
        double old = g->base[g->match[i]].m[k];
        o += (size_t)snprintf(s + o, cap - o, "%s%s %.6f -> %.6f (%+.6f, tolerance %.6f)",
                              o ? "; " : "", metric_names[k], old, metric(r, k),
                              g->delta[i][k], g->tol_abs + g->tol_rel * fabs(old));
    }
}

int regress_junit(const regress *g, const results *t, const cfg *c, const char *dir,
                  mr_err *err)
{
    int have = g && g->dir, nfail = have ? g->nmissing : 0;
    for (int i = 0; have && i < t->n; i++)
        nfail += g->worse[i] != 0;
    sbuf b = {0};
    char name[512], text[1024];
    sbuf_printf(&b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n"
                    "  <testsuite name=\"");
    regress_xml_escape(&b, c->path);
    sbuf_printf(&b, "\" tests=\"%d\" failures=\"%d\" errors=\"0\">\n",
                t->n + (have ? g->nmissing : 0), nfail);
    for (int i = 0; i < t->n; i++) {
        const result *r = &t->v[i];
        case_name(name, sizeof name, r->motion, r->method >= 0 ? r->dim : 0, r->fold);
        if (have && g->worse[i])
            worse_text(g, r, i, text, sizeof text);
        junit_case(&b, regress_method_name(c, r), name, have && g->worse[i] ? text : NULL);
    }
    for (int k = 0; have && k < g->nbase; k++) {
        if (g->base_used[k])
            continue;
        const regress_row *br = &g->base[k];
        case_name(name, sizeof name, br->motion, br->dim, br->fold);
        junit_case(&b, br->method, name, "in the baseline, missing in this run");
    }
    sbuf_printf(&b, "  </testsuite>\n</testsuites>\n");
    int ret = sbuf_write(&b, dir, REGRESS_XML, err);
    sbuf_free(&b);
    return ret;
}

void regress_print(const regress *g, const results *t, const cfg *c, FILE *out)
{
    if (!out || !g || !g->dir)
        return;
    fprintf(out, "\nchange against %s (this run minus the baseline):\n", g->dir);
    fprintf(out, "%-14s %4s  %-8s %12s %12s %12s\n", "method", "r", "motion", "angle(deg)",
            "pos RMS", "MPJPE(cm)");
    for (int i = 0; i < t->n; i++) {
        const result *r = &t->v[i];
        char dim[16] = "-";
        if (r->method >= 0)
            snprintf(dim, sizeof dim, "%d", r->dim);
        fprintf(out, "%-14s %4s  %-8s", regress_method_name(c, r), dim, r->motion);
        for (int k = 0; k < REGRESS_NMETRICS; k++) {
            if (g->match[i] < 0)
                fprintf(out, " %12s", k ? "" : "new");
            else /* no "-0.000" for a change below the printed digits */
                fprintf(out, " %+11.3f%s", fabs(g->delta[i][k]) < 5e-4 ? 0.0 : g->delta[i][k],
                        g->worse[i] >> k & 1 ? "!" : " ");
        }
        fprintf(out, "\n");
    }
    for (int b = 0; b < g->nbase; b++)
        if (!g->base_used[b])
            fprintf(out, "%-14s %4d  %-8s %12s (fold %d)\n", g->base[b].method, g->base[b].dim,
                    g->base[b].motion, "missing", g->base[b].fold);
}

int regress_status(const regress *g, const results *t, const cfg *c, FILE *log, mr_err *err)
{
    if (!g || !g->dir || (!g->nworse && !g->nmissing))
        return 0;
    char name[512], text[1024];
    for (int i = 0; log && i < t->n; i++) {
        if (!g->worse[i])
            continue;
        const result *r = &t->v[i];
        case_name(name, sizeof name, r->motion, r->method >= 0 ? r->dim : 0, r->fold);
        worse_text(g, r, i, text, sizeof text);
        fprintf(log, "mocaprender: regression: %s %s: %s\n", regress_method_name(c, r), name,
                text);
    }
    for (int k = 0; log && k < g->nbase; k++)
        if (!g->base_used[k]) {
            case_name(name, sizeof name, g->base[k].motion, g->base[k].dim, g->base[k].fold);
            fprintf(log, "mocaprender: regression: %s %s: in the baseline, missing in this run\n",
                    g->base[k].method, name);
        }
    return mr_err_set(err, MR_EREGRESS, "mocaprender", 0,
                      "results worse than the baseline %s: %d metric%s beyond the tolerance "
                      "(%g + %g x the baseline's value), %d row%s of the baseline missing "
                      "(exit status 3; the outputs are written)", g->dir, g->nworse,
                      g->nworse == 1 ? "" : "s", g->tol_abs, g->tol_rel, g->nmissing,
                      g->nmissing == 1 ? "" : "s");
}

void regress_free(regress *g)
{
    csvread_free(&g->csv);
    free(g->base);
    free(g->base_used);
    free(g->match);
    free(g->delta);
    free(g->worse);
    memset(g, 0, sizeof *g);
}
