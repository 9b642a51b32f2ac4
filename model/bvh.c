/* bvh: Biovision hierarchy reader (from memory) into mr_skel/mr_motion. */
#include "model/bvh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/lex.h"
#include "core/path.h"

typedef struct bvh_lex {
    const char *p, *end;
    const char *name;
    mr_err *err;
    int line;
    const char *ts, *te; /* current token */
    int tline;           /* line of the current token */
} bvh_lex;

#define TOKF(ts, te) (int)((te) - (ts) > 40 ? 40 : (te) - (ts)), (ts)

static int is_sp(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

/* Advance to the next token across lines; '{' and '}' are tokens of their
 * own. Returns 0 at end of input. */
static int lex_next(bvh_lex *lx)
{
    const char *p = lx->p;
    for (;;) {
        while (p < lx->end && is_sp(*p))
            p++;
        if (p >= lx->end) {
            lx->p = p;
            return 0;
        }
        if (*p == '\r') {
            p++;
            if (p < lx->end && *p == '\n')
                p++;
            lx->line++;
            continue;
        }
        if (*p == '\n') {
            p++;
            lx->line++;
            continue;
        }
        break;
    }
    lx->ts = p;
    lx->tline = lx->line;
    if (*p == '{' || *p == '}') {
        p++;
    } else {
        while (p < lx->end && !is_sp(*p) && *p != '\n' && *p != '\r' && *p != '{' && *p != '}')
            p++;
    }
    lx->te = p;
    lx->p = p;
    return 1;
}

static int tok_is(const bvh_lex *lx, const char *w)
{
    size_t n = strlen(w);
    return (size_t)(lx->te - lx->ts) == n && memcmp(lx->ts, w, n) == 0;
}

static int expect_tok(bvh_lex *lx, const char *w)
{
    if (!lex_next(lx))
        return mr_err_set(lx->err, MR_ETRUNC, lx->name, lx->line, "input ends where '%s' was expected", w);
    if (!tok_is(lx, w))
        return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "expected '%s', found '%.*s'", w,
                          TOKF(lx->ts, lx->te));
    return 0;
}

static int lex_num(bvh_lex *lx, double *v, const char *what)
{
    if (!lex_next(lx))
        return mr_err_set(lx->err, MR_ETRUNC, lx->name, lx->line, "input ends inside %s", what);
    const char *e = lex_scan_double(lx->ts, lx->te, v);
    if (!e || e != lx->te)
        return mr_err_set(lx->err, MR_ENUMBER, lx->name, lx->tline, "%s: '%.*s' is not a number", what,
                          TOKF(lx->ts, lx->te));
    if (!isfinite(*v))
        return mr_err_set(lx->err, MR_ENONFINITE, lx->name, lx->tline, "%s: '%.*s' is not finite", what,
                          TOKF(lx->ts, lx->te));
    return 0;
}

typedef struct bone_vec {
    mr_bone *b;
    int n, cap;
} bone_vec;

static int add_bone(bone_vec *v, bvh_lex *lx, int parent, const char *nm, size_t nlen)
{
    for (int i = 0; i < v->n; i++)
        if (strlen(v->b[i].name) == nlen && !memcmp(v->b[i].name, nm, nlen))
            return mr_err_set(lx->err, MR_EDUPBONE, lx->name, lx->tline, "joint '%.*s' appears twice",
                              (int)(nlen > 60 ? 60 : nlen), nm);
    if (v->n == v->cap) {
        int ncap = v->cap ? v->cap * 2 : 32;
        mr_bone *nb = realloc(v->b, sizeof(mr_bone) * (size_t)ncap);
        if (!nb)
            return mr_err_set(lx->err, MR_ENOMEM, lx->name, lx->line, "out of memory");
        v->b = nb;
        v->cap = ncap;
    }
    mr_bone *b = &v->b[v->n];
    memset(b, 0, sizeof *b);
    b->name = malloc(nlen + 1);
    if (!b->name)
        return mr_err_set(lx->err, MR_ENOMEM, lx->name, lx->line, "out of memory");
    memcpy(b->name, nm, nlen);
    b->name[nlen] = 0;
    b->parent = parent;
    b->id = v->n;
    b->axis_order[0] = 0;
    b->axis_order[1] = 1;
    b->axis_order[2] = 2;
    v->n++;
    return v->n - 1;
}

static int set_offset(mr_bone *b, const double o[3])
{
    double l = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    b->length = l;
    for (int a = 0; a < 3; a++)
        b->dir[a] = l > 0 ? o[a] / l : 0;
    return 0;
}

static int parse_channel(bvh_lex *lx, mr_dof *d)
{
    static const char *const names[] = {"Xrotation", "Yrotation", "Zrotation",
                                        "Xposition", "Yposition", "Zposition"};
    for (int i = 0; i < 6; i++) {
        size_t n = strlen(names[i]);
        if ((size_t)(lx->te - lx->ts) == n) {
            int ok = 1;
            for (size_t k = 0; k < n && ok; k++) {
                char a = lx->ts[k], b = names[i][k];
                if (a >= 'A' && a <= 'Z')
                    a = (char)(a + 32);
                if (b >= 'A' && b <= 'Z')
                    b = (char)(b + 32);
                ok = a == b;
            }
            if (ok) {
                *d = (mr_dof)i; /* MR_RX..MR_RZ = 0..2, MR_TX..MR_TZ = 3..5 */
                return 0;
            }
        }
    }
    return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "unknown channel '%.*s'",
                      TOKF(lx->ts, lx->te));
}

/* Parses "{ OFFSET .. CHANNELS .. JOINT .. End Site .. }" for bone `self`
 * (the opening brace has not been read). Iterative over a parent chain
 * (no recursion, so no depth cap and no stack overflow on deep input). */
static int parse_hierarchy(bvh_lex *lx, bone_vec *v, int root)
{
    int ret;
    int cur = root;
    int end_site = 0; /* current block is an End Site */
    if ((ret = expect_tok(lx, "{")) < 0)
        return ret;
    for (;;) {
        if (!lex_next(lx))
            return mr_err_set(lx->err, MR_ETRUNC, lx->name, lx->line, "input ends inside the hierarchy");
        if (tok_is(lx, "}")) {
            if (cur == root)
                return 0;
            cur = v->b[cur].parent;
            end_site = 0;
            continue;
        }
        if (tok_is(lx, "OFFSET")) {
            double o[3];
            for (int a = 0; a < 3; a++) {
                if ((ret = lex_num(lx, &o[a], "OFFSET")) < 0)
                    return ret;
                if (fabs(o[a]) > LEX_MAX_ABS)
                    return mr_err_set(lx->err, MR_ERANGE, lx->name, lx->tline,
                                      "OFFSET: '%.*s' has an absurd magnitude (more than %g)",
                                      TOKF(lx->ts, lx->te), LEX_MAX_ABS);
            }
            set_offset(&v->b[cur], o);
        } else if (tok_is(lx, "CHANNELS")) {
            double n;
            if (end_site)
                return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "CHANNELS inside an End Site");
            if ((ret = lex_num(lx, &n, "CHANNELS count")) < 0)
                return ret;
            if (n < 0 || n > 6 || n != floor(n))
                return mr_err_set(lx->err, MR_ECOUNT, lx->name, lx->tline,
                                  "CHANNELS count %g is not 0..6", n);
            mr_bone *b = &v->b[cur];
            b->ndof = 0;
            for (int k = 0; k < (int)n; k++) {
                mr_dof d = MR_RX;
                if (!lex_next(lx))
                    return mr_err_set(lx->err, MR_ETRUNC, lx->name, lx->line, "input ends inside CHANNELS");
                if ((ret = parse_channel(lx, &d)) < 0)
                    return ret;
                for (int j = 0; j < b->ndof; j++)
                    if (b->dof[j] == d)
                        return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline,
                                          "channel '%.*s' listed twice", TOKF(lx->ts, lx->te));
                b->dof[b->ndof++] = d;
            }
        } else if (tok_is(lx, "JOINT")) {
            if (end_site)
                return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "JOINT inside an End Site");
            if (!lex_next(lx) || tok_is(lx, "{") || tok_is(lx, "}"))
                return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "JOINT without a name");
            int nb = add_bone(v, lx, cur, lx->ts, (size_t)(lx->te - lx->ts));
            if (nb < 0)
                return nb;
            cur = nb;
            if ((ret = expect_tok(lx, "{")) < 0)
                return ret;
        } else if (tok_is(lx, "End")) {
            if (end_site)
                return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "End Site inside an End Site");
            if ((ret = expect_tok(lx, "Site")) < 0)
                return ret;
            const char *pn = v->b[cur].name;
            size_t pl = strlen(pn);
            char *nm = malloc(pl + 5);
            if (!nm)
                return mr_err_set(lx->err, MR_ENOMEM, lx->name, lx->line, "out of memory");
            memcpy(nm, pn, pl);
            memcpy(nm + pl, "_End", 5);
            int nb = add_bone(v, lx, cur, nm, pl + 4);
            free(nm);
            if (nb < 0)
                return nb;
            cur = nb;
            end_site = 1;
            if ((ret = expect_tok(lx, "{")) < 0)
                return ret;
        } else {
            return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "unexpected '%.*s' in the hierarchy",
                              TOKF(lx->ts, lx->te));
        }
    }
}

int bvh_parse_ex(const char *buf, size_t len, const char *name, double cm_per_unit,
                 mr_skel **skel, mr_motion *out, mr_err *err)
{
    int ret = 0;
    bvh_lex lx = {0};
    bone_vec v = {0};
    mr_skel *s = NULL;
    double *data = NULL;
    double nfr_d = 0, ft = 0;

    if (!name)
        name = "<bvh>";
    if (skel)
        *skel = NULL;
    if (out)
        memset(out, 0, sizeof *out);
    if (!skel || !out || (!buf && len))
        return mr_err_set(err, MR_EARG, name, 0, "bvh_parse: NULL argument");
    if ((ret = lex_check_text(buf, len, name, "a BVH", err)) < 0)
        return ret;
    if (!(cm_per_unit > 0) || !isfinite(cm_per_unit))
        cm_per_unit = BVH_CGSPEED_CM_PER_UNIT;
    lx.p = buf;
    lx.end = buf + len;
    lx.name = name;
    lx.err = err;
    lx.line = 1;

    if (!lex_next(&lx)) {
        ret = mr_err_set(err, MR_EEMPTY, name, 0, "no content");
        goto fail;
    }
    if (!tok_is(&lx, "HIERARCHY")) {
        ret = mr_err_set(err, MR_ESYNTAX, name, lx.tline, "expected 'HIERARCHY', found '%.*s'",
                         TOKF(lx.ts, lx.te));
        goto fail;
    }
    if ((ret = expect_tok(&lx, "ROOT")) < 0)
        goto fail;
    if (!lex_next(&lx) || tok_is(&lx, "{")) {
        ret = mr_err_set(err, MR_ESYNTAX, name, lx.line, "ROOT without a name");
        goto fail;
    }
    if ((ret = add_bone(&v, &lx, -1, lx.ts, (size_t)(lx.te - lx.ts))) < 0)
        goto fail;
    if ((ret = parse_hierarchy(&lx, &v, 0)) < 0)
        goto fail;
    if ((ret = expect_tok(&lx, "MOTION")) < 0)
        goto fail;
    if ((ret = expect_tok(&lx, "Frames:")) < 0)
        goto fail;
    if ((ret = lex_num(&lx, &nfr_d, "Frames")) < 0)
        goto fail;
    if (nfr_d < 0 || nfr_d != floor(nfr_d) || nfr_d > 1e8) {
        ret = mr_err_set(err, MR_ERANGE, name, lx.tline, "Frames: %g is not a frame count", nfr_d);
        goto fail;
    }
    if ((ret = expect_tok(&lx, "Frame")) < 0 || (ret = expect_tok(&lx, "Time:")) < 0)
        goto fail;
    if ((ret = lex_num(&lx, &ft, "Frame Time")) < 0)
        goto fail;
    if (!(ft > 0)) {
        ret = mr_err_set(err, MR_ERANGE, name, lx.tline, "Frame Time %g is not positive", ft);
        goto fail;
    }

    s = calloc(1, sizeof *s);
    if (!s) {
        ret = mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
        goto fail;
    }
    s->bones = v.b;
    s->nbones = v.n;
    v.b = NULL;
    v.n = 0;
    s->bvh = 1;
    s->cm_per_unit = cm_per_unit;
    s->mass = 1;
    s->length_unit = 1;
    s->name = path_stem(name);
    if (!s->name) {
        ret = mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
        goto fail;
    }
    if ((ret = skel_finalize(s, name, err)) < 0)
        goto fail;

    {
        int nfr = (int)nfr_d, nd = s->ndof, f = 0;
        const char *p = lx.p, *end = lx.end;
        int line = lx.line;
        /* Reserve by what the remaining bytes can hold (a frame needs at
         * least two bytes per value), so a lying Frames: count cannot make
         * us allocate gigabytes; grow if needed. */
        size_t room = (size_t)(end - p) / (size_t)(nd > 0 ? 2 * nd : 1) + 1;
        size_t cap = (size_t)nfr < room ? (size_t)nfr : room;
        data = malloc(sizeof(double) * (cap * (size_t)nd + 1));
        if (!data) {
            ret = mr_err_set(err, MR_ENOMEM, name, line, "out of memory for %d frames", nfr);
            goto fail;
        }
        /* rest of the Frame Time line must be empty */
        while (p < end && is_sp(*p))
            p++;
        if (p < end && *p != '\n' && *p != '\r') {
            ret = mr_err_set(err, MR_ESYNTAX, name, line, "unexpected text after Frame Time");
            goto fail;
        }
        while (p < end) {
            /* p at a line terminator or start of a line */
            if (*p == '\r') {
                p++;
                if (p < end && *p == '\n')
                    p++;
                line++;
                continue;
            }
            if (*p == '\n') {
                p++;
                line++;
                continue;
            }
            while (p < end && is_sp(*p))
                p++;
            if (p == end || *p == '\n' || *p == '\r')
                continue;
            if (f >= nfr) {
                ret = mr_err_set(err, MR_ECOUNT, name, line,
                                 "more motion lines than the %d frames declared", nfr);
                goto fail;
            }
            if ((size_t)f == cap) {
                size_t ncap = cap * 2 > (size_t)nfr ? (size_t)nfr : cap * 2;
                double *nd2 = realloc(data, sizeof(double) * (ncap * (size_t)nd + 1));
                if (!nd2) {
                    ret = mr_err_set(err, MR_ENOMEM, name, line, "out of memory for %d frames", nfr);
                    goto fail;
                }
                data = nd2;
                cap = ncap;
            }
            double *dst = data + (size_t)f * nd;
            int cnt = 0;
            for (;;) {
                while (p < end && is_sp(*p))
                    p++;
                if (p == end || *p == '\n' || *p == '\r')
                    break;
                double val;
                const char *e = lex_scan_double(p, end, &val);
                if (!e || (e < end && !is_sp(*e) && *e != '\n' && *e != '\r')) {
                    const char *we = p;
                    while (we < end && !is_sp(*we) && *we != '\n' && *we != '\r')
                        we++;
                    ret = mr_err_set(err, MR_ENUMBER, name, line, "frame %d: '%.*s' is not a number",
                                     f + 1, TOKF(p, we));
                    goto fail;
                }
                if (!isfinite(val)) {
                    ret = mr_err_set(err, MR_ENONFINITE, name, line, "frame %d: value %d is not finite",
                                     f + 1, cnt + 1);
                    goto fail;
                }
                if (fabs(val) > LEX_MAX_ABS) {
                    ret = mr_err_set(err, MR_ERANGE, name, line,
                                     "frame %d: value %d has an absurd magnitude (more than %g)",
                                     f + 1, cnt + 1, LEX_MAX_ABS);
                    goto fail;
                }
                if (cnt < nd)
                    dst[cnt] = val;
                cnt++;
                p = e;
            }
            if (cnt != nd) {
                if (p == end && cnt < nd)
                    ret = mr_err_set(err, MR_ETRUNC, name, line,
                                     "input ends inside frame %d (%d of %d values)", f + 1, cnt, nd);
                else
                    ret = mr_err_set(err, MR_ECOUNT, name, line,
                                     "frame %d has %d values, the hierarchy declares %d channels",
                                     f + 1, cnt, nd);
                goto fail;
            }
            f++;
        }
        if (f < nfr) {
            ret = mr_err_set(err, MR_ETRUNC, name, line, "Frames: declares %d frames, the file has %d",
                             nfr, f);
            goto fail;
        }
        if (nfr == 0) {
            ret = mr_err_set(err, MR_EEMPTY, name, line, "no frames");
            goto fail;
        }
        double fps = 1.0 / ft, r = floor(fps + 0.5);
        /* "Frame Time: .0083333" is 1/120 rounded: snap to the integer rate */
        if (r > 0 && fabs(ft * r - 1.0) < 1e-4)
            fps = r;
        out->name = path_stem(name);
        if (!out->name) {
            ret = mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
            goto fail;
        }
        out->skel = s;
        out->nframes = nfr;
        out->fps = fps;
        out->data = data;
        out->first_frame = 1;
        data = NULL;
    }
    *skel = s;
    return 0;
fail:
    for (int i = 0; i < v.n; i++)
        free(v.b[i].name);
    free(v.b);
    free(data);
    skel_destroy(s);
    if (out) {
        free(out->name);
        memset(out, 0, sizeof *out);
    }
    return ret;
}

int bvh_parse(const char *buf, size_t len, const char *name, mr_skel **skel, mr_motion *out,
              mr_err *err)
{
    return bvh_parse_ex(buf, len, name, 0, skel, out, err);
}

int bvh_load(const char *path, mr_skel **skel, mr_motion *out, mr_err *err)
{
    char *buf = NULL;
    size_t len = 0;
    if (skel)
        *skel = NULL;
    if (out)
        memset(out, 0, sizeof *out);
    int ret = fio_read_file(path, &buf, &len, err);
    if (ret < 0)
        return ret;
    ret = bvh_parse(buf, len, path, skel, out, err);
    free(buf);
    return ret;
}
