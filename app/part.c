/* part: a shard's part.tsv, written and read back. See part.h. */
#include "app/part.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/path.h"
#include "core/vec.h"
#include "app/baseline.h"
#include "app/sbuf.h"
#include "app/units.h"

#define FORMAT "mocaprender-part-2"
#define G "\t%.17g"

int part_write(const char *dir, const cfg *c, const part *p, mr_err *err)
{
    sbuf b = {0};
    sbuf_printf(&b, FORMAT "\nshard\t%d\t%d\nunits\t%d", p->k, p->n, units_count(c));
    for (int i = 0; i < p->nunits; i++)
        sbuf_printf(&b, "\t%d", p->units[i]);
    sbuf_printf(&b, "\nseconds" G "\n", p->seconds);
    for (int i = 0; i < p->study.n; i++) {
        const study_row *r = &p->study.rows[i];
        sbuf_printf(&b, "study\t%d\t%d\t%d\t%d\t%s\t%d" G G G G G "\t%d\t%d" G G G
                    "\t%d\t%d\n", r->enc, r->method, r->dim, r->fold, r->motion, r->frames,
                    r->m.ang, r->m.pos, r->m.mpjpe, r->fk.sigma, r->fk.sigma_scale,
                    r->fk.neighbors, r->pk.k, r->pk.ridge, r->sigma_used, r->time_s,
                    r->fk.inducing, r->fk.iterations);
    }
    for (int i = 0; i < p->res.n; i++) {
        const result *r = &p->res.v[i];
        sbuf_printf(&b, "result\t%d\t%d\t%d\t%s" G G G G G "\n", r->method, r->dim, r->fold,
                    r->motion, r->angle_rms, r->pos_rms, r->mpjpe, r->fit_s, r->evr);
    }
    if (!c->study.enabled)
        sbuf_printf(&b, "features\t%d\n", p->nfeatures);
    for (int i = 0; i < p->npanels; i++) {
        const part_panel *q = &p->panels[i];
        sbuf_printf(&b, "panel\t%d\t%d\t%d" G G "\n", q->p, q->src, q->dim, q->err, q->ang);
    }
    int ret = sbuf_write(&b, dir, PART_NAME, err);
    sbuf_free(&b);
    return ret;
}

void part_free(part *p)
{
    free(p->units);
    study_table_free(&p->study);
    results_free(&p->res);
    free(p->panels);
    *p = (part){0};
}

/* ---- reading ------------------------------------------------------------- */

enum { MAXF = 24 };

typedef struct line {
    char *f[MAXF];  /* the fields (NUL-terminated, in the file's copy) */
    int n;
    int no;         /* line number */
    const char *shown;
    const cfg *c;
} line;

static int bad(const line *L, mr_err *err, const char *what)
{
    return mr_err_set(err, MR_ECONFIG, L->shown, L->no,
                      "%s: not a part written by this version for this config (rerun the "
                      "shard)", what);
}

static int num(const line *L, int i, double *v)
{
    char *end;
    *v = strtod(L->f[i], &end);
    return end != L->f[i] && !*end ? 0 : -1;
}

static int integer(const line *L, int i, int lo, int hi, int *v)
{
    char *end;
    long x = strtol(L->f[i], &end, 10);
    if (end == L->f[i] || *end || x < lo || x > hi)
        return -1;
    *v = (int)x;
    return 0;
}

/* The config's name of the motion called s (held out or tested), or NULL. */
static const char *motion(const cfg *c, const char *s)
{
    for (int i = 0; i < c->ntrain; i++)
        if (!strcmp(c->train[i].stem, s))
            return c->train[i].stem;
    for (int i = 0; i < c->ntest; i++)
        if (!strcmp(c->test[i].stem, s))
            return c->test[i].stem;
    return NULL;
}

static int read_study(const line *L, part *p, mr_err *err)
{
    const cfg *c = L->c;
    study_row r = {0};
    int ok = L->n == 19 && integer(L, 1, 0, c->study.nencodings - 1, &r.enc) == 0 &&
             integer(L, 2, -STUDY_NBASE, c->nmethods - 1, &r.method) == 0 &&
             integer(L, 3, 0, 1 << 20, &r.dim) == 0 &&
             integer(L, 4, 1, c->ntrain, &r.fold) == 0 && (r.motion = motion(c, L->f[5])) &&
             integer(L, 6, 0, 1 << 30, &r.frames) == 0 && num(L, 7, &r.m.ang) == 0 &&
             num(L, 8, &r.m.pos) == 0 && num(L, 9, &r.m.mpjpe) == 0 &&
             num(L, 10, &r.fk.sigma) == 0 && num(L, 11, &r.fk.sigma_scale) == 0 &&
             integer(L, 12, 0, 1 << 30, &r.fk.neighbors) == 0 &&
             integer(L, 13, 0, 1 << 30, &r.pk.k) == 0 && num(L, 14, &r.pk.ridge) == 0 &&
             num(L, 15, &r.sigma_used) == 0 && num(L, 16, &r.time_s) == 0 &&
             integer(L, 17, 0, 1 << 30, &r.fk.inducing) == 0 &&
             integer(L, 18, 0, 1 << 30, &r.fk.iterations) == 0;
    return ok ? study_table_add(&p->study, &r, err) : bad(L, err, "a study row");
}

static int read_result(const line *L, part *p, mr_err *err)
{
    const cfg *c = L->c;
    result r = {0};
    int ok = L->n == 10 && integer(L, 1, -BASELINE_N, c->nmethods - 1, &r.method) == 0 &&
             integer(L, 2, 0, 1 << 20, &r.dim) == 0 &&
             integer(L, 3, 0, c->ntrain, &r.fold) == 0 && (r.motion = motion(c, L->f[4])) &&
             num(L, 5, &r.angle_rms) == 0 && num(L, 6, &r.pos_rms) == 0 &&
             num(L, 7, &r.mpjpe) == 0 && num(L, 8, &r.fit_s) == 0 && num(L, 9, &r.evr) == 0;
    return ok ? results_add(&p->res, &r, err) : bad(L, err, "a result row");
}

/* A panel line: its numbers, src no later than p. */
static int read_panel(const line *L, part *p, mr_err *err)
{
    part_panel q = {0};
    int np = L->c->video.enabled ? L->c->video.npanels : 0;
    if (L->n != 6 || integer(L, 1, 0, np - 1, &q.p) < 0 || integer(L, 2, 0, q.p, &q.src) < 0 ||
        integer(L, 3, 0, 1 << 20, &q.dim) < 0 || num(L, 4, &q.err) < 0 || num(L, 5, &q.ang) < 0)
        return bad(L, err, "a panel line");
    if (vec_reserve(&p->panels, &p->cap_panels, p->npanels + 1, sizeof *p->panels) < 0)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    p->panels[p->npanels++] = q;
    return 0;
}

/* The units line, unsplit (it holds as many fields as the shard has
 * units): the total, then this part's units, ascending. */
static int read_units(const line *L, const char *text, part *p, mr_err *err)
{
    char *end;
    const char *q = text + strlen("units");
    long total = *q == '\t' ? strtol(q + 1, &end, 10) : -1;
    if (total < 0 || total > 1 << 30 || (q = end, *q && *q != '\t'))
        return bad(L, err, "the units line");
    p->total = (int)total;
    int n = 0;
    for (const char *t = q; *t; t++)
        n += *t == '\t';
    if (!(p->units = malloc(sizeof *p->units * ((size_t)n + 1))))
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < n; i++) {
        long u = q[0] == '\t' && q[1] >= '0' && q[1] <= '9' ? strtol(q + 1, &end, 10) : -1;
        if (u < 0 || u >= total || (*end && *end != '\t') || (i && u <= p->units[i - 1]))
            return bad(L, err, "the units line");
        p->units[i] = (int)u;
        q = end;
    }
    p->nunits = n;
    return 0;
}

/* One line after the format's and other than the units line, its fields
 * split at the tabs into L. */
static int read_line(line *L, part *p, mr_err *err)
{
    const char *k = L->f[0];
    if (!strcmp(k, "shard"))
        return L->n == 3 && integer(L, 1, 0, 1 << 30, &p->k) == 0 &&
                       integer(L, 2, 1, 1 << 30, &p->n) == 0 && p->k < p->n
                   ? 0 : bad(L, err, "the shard line");
    if (!strcmp(k, "seconds"))
        return L->n == 2 && num(L, 1, &p->seconds) == 0 ? 0 : bad(L, err, "the seconds line");
    if (!strcmp(k, "features") && !L->c->study.enabled)
        return L->n == 2 && integer(L, 1, 0, 1 << 30, &p->nfeatures) == 0
                   ? 0 : bad(L, err, "the features line");
    if (!strcmp(k, "panel") && !L->c->study.enabled)
        return read_panel(L, p, err);
    if (!strcmp(k, "study") && L->c->study.enabled)
        return read_study(L, p, err);
    if (!strcmp(k, "result") && !L->c->study.enabled)
        return read_result(L, p, err);
    return bad(L, err, "an unknown line");
}

static void split(char *s, line *L)
{
    L->n = 0;
    for (char *q = s; L->n < MAXF;) {
        L->f[L->n++] = q;
        char *t = strchr(q, '\t');
        if (!t)
            break;
        *t = 0;
        q = t + 1;
    }
}

int part_read(const char *dir, const char *shown_dir, const cfg *c, part *p, mr_err *err)
{
    *p = (part){ .n = 0 };
    char *path = path_join(dir, PART_NAME), *shown = path_join(shown_dir, PART_NAME), *buf = NULL;
    size_t len = 0;
    int ret = path && shown ? 0 : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    if (ret == 0 && (ret = fio_read_file(path, &buf, &len, err)) < 0 && ret == MR_ENOENT)
        ret = mr_err_set(err, MR_ECONFIG, shown_dir, 0,
                         "no " PART_NAME ": not a part folder written by --shard");
    line L = { .shown = shown, .c = c };
    char *s = buf, *end = buf + len;
    for (int seen = 0; ret == 0 && s < end; seen++) {
        char *nl = memchr(s, '\n', (size_t)(end - s));
        if (!nl || memchr(s, 0, (size_t)(nl - s))) {
            L.no = seen + 1;
            ret = bad(&L, err, "a line");
            break;
        }
        *nl = 0;
        L.no = seen + 1;
        if (seen == 0)
            ret = strcmp(s, FORMAT) ? bad(&L, err, "the first line") : 0;
        else if (!strncmp(s, "units\t", 6)) /* as many fields as units: read unsplit */
            ret = p->units ? bad(&L, err, "a second units line") : read_units(&L, s, p, err);
        else {
            split(s, &L);
            ret = read_line(&L, p, err);
        }
        s = nl + 1;
    }
    if (ret == 0 && (!p->n || !p->units)) {
        L.no = 0;
        ret = bad(&L, err, "no shard or units line");
    }
    free(buf);
    free(path);
    free(shown);
    return ret;
}
