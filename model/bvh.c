/* bvh: Biovision hierarchy reader (from memory) into mr_skel/mr_motion: a
 * token reader over the shared lexer for the hierarchy (header, joints,
 * End Sites), then the motion header and one line of values per frame. */
#include "model/bvh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/lex.h"
#include "core/path.h"
#include "core/strmap.h"
#include "core/vec.h"

/* The plausible Frame Time range, seconds per frame (10000 to 0.1 fps):
 * outside it a rate is a typo, and a duration computed from it (the
 * video's frame count) would not fit an int. README, "File format". */
#define BVH_MIN_FRAME_TIME 1e-4
#define BVH_MAX_FRAME_TIME 10.0

typedef struct bvh_lex {
    lex_cursor c;        /* read position and its line */
    const char *name;    /* for messages */
    mr_err *err;
    const char *ts, *te; /* current token */
    int tline;           /* line of the current token */
} bvh_lex;

/* Advances to the next token across lines ('{' and '}' are tokens of their
 * own). Returns 0 at end of input. */
static int next_tok(bvh_lex *lx)
{
    int line = lex_cursor_token(&lx->c, "{}", &lx->ts, &lx->te);
    if (line)
        lx->tline = line;
    return line != 0;
}

static int tok_is(const bvh_lex *lx, const char *w)
{
    return lex_eq(lx->ts, lx->te, w);
}

static int expect_tok(bvh_lex *lx, const char *w)
{
    if (!next_tok(lx))
        return mr_err_set(lx->err, MR_ETRUNC, lx->name, lx->c.line,
                          "input ends where '%s' was expected", w);
    if (!tok_is(lx, w))
        return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "expected '%s', found '%.*s'", w,
                          LEX_TOKF(lx->ts, lx->te));
    return 0;
}

/* The next token as a finite number. */
static int lex_num(bvh_lex *lx, double *v, const char *what)
{
    if (!next_tok(lx))
        return mr_err_set(lx->err, MR_ETRUNC, lx->name, lx->c.line, "input ends inside %s", what);
    if (lex_word_double(lx->ts, lx->te, v) < 0)
        return lex_err_number(lx->err, lx->name, lx->tline, lx->ts, lx->te, "%s", what);
    if (!isfinite(*v))
        return mr_err_set(lx->err, MR_ENONFINITE, lx->name, lx->tline, "%s: '%.*s' is not finite",
                          what, LEX_TOKF(lx->ts, lx->te));
    return 0;
}

typedef struct bone_vec {
    mr_bone *b;
    int n, cap;
    strmap names; /* joint name -> index in b, so a repeat is found in O(1) */
} bone_vec;

/* A new bone named [nm, nm + nlen) under parent; returns its index. */
static int add_bone(bone_vec *v, bvh_lex *lx, int parent, const char *nm, size_t nlen)
{
    if (strmap_get(&v->names, nm, nlen) >= 0)
        return mr_err_set(lx->err, MR_EDUPBONE, lx->name, lx->tline, "joint '%.*s' appears twice",
                          LEX_TOKF_N(nm, nm + nlen, 60));
    int i = skel_bone_push(&v->b, &v->n, &v->cap);
    if (i < 0 || !(v->b[i].name = lex_dup(nm, nm + nlen)) || strmap_put(&v->names, nm, nlen, i) < 0)
        return mr_err_set(lx->err, MR_ENOMEM, lx->name, lx->c.line, "out of memory");
    v->b[i].parent = parent;
    v->b[i].id = i;
    return i;
}

/* "OFFSET x y z": the bone's direction and length. */
static int read_offset(bvh_lex *lx, mr_bone *b)
{
    double o[3];
    for (int a = 0; a < 3; a++) {
        int ret = lex_num(lx, &o[a], "OFFSET");
        if (ret < 0)
            return ret;
        if (fabs(o[a]) > LEX_MAX_ABS)
            return mr_err_set(lx->err, MR_ERANGE, lx->name, lx->tline,
                              "OFFSET: '%.*s' has an absurd magnitude (more than %g)",
                              LEX_TOKF(lx->ts, lx->te), LEX_MAX_ABS);
    }
    double l = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    b->length = l;
    for (int a = 0; a < 3; a++)
        b->dir[a] = l > 0 ? o[a] / l : 0;
    return 0;
}

/* "CHANNELS n name..." (n 0..6, no repeats): the bone's DOF list. */
static int read_channels(bvh_lex *lx, mr_bone *b)
{
    /* in mr_dof order: MR_RX..MR_RZ = 0..2, MR_TX..MR_TZ = 3..5 */
    static const char *const names[] = {"Xrotation", "Yrotation", "Zrotation",
                                        "Xposition", "Yposition", "Zposition"};
    double n;
    int ret = lex_num(lx, &n, "CHANNELS count");
    if (ret < 0)
        return ret;
    if (n < 0 || n > 6 || n != floor(n))
        return mr_err_set(lx->err, MR_ECOUNT, lx->name, lx->tline, "CHANNELS count %g is not 0..6", n);
    b->ndof = 0;
    for (int k = 0; k < (int)n; k++) {
        if (!next_tok(lx))
            return mr_err_set(lx->err, MR_ETRUNC, lx->name, lx->c.line, "input ends inside CHANNELS");
        int d = lex_find(lx->ts, lx->te, names, 6);
        if (d < 0)
            return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "unknown channel '%.*s'",
                              LEX_TOKF(lx->ts, lx->te));
        for (int j = 0; j < b->ndof; j++)
            if (b->dof[j] == (mr_dof)d)
                return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline,
                                  "channel '%.*s' listed twice", LEX_TOKF(lx->ts, lx->te));
        b->dof[b->ndof++] = (mr_dof)d;
    }
    return 0;
}

/* "JOINT name {" under cur: returns the new joint's index. */
static int open_joint(bvh_lex *lx, bone_vec *v, int cur)
{
    if (!next_tok(lx) || tok_is(lx, "{") || tok_is(lx, "}"))
        return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "JOINT without a name");
    int nb = add_bone(v, lx, cur, lx->ts, (size_t)(lx->te - lx->ts));
    if (nb < 0)
        return nb;
    int ret = expect_tok(lx, "{");
    return ret < 0 ? ret : nb;
}

/* "End Site {" under cur: a bone "<cur>_End" without DOFs; returns its index. */
static int open_end_site(bvh_lex *lx, bone_vec *v, int cur)
{
    int ret = expect_tok(lx, "Site");
    if (ret < 0)
        return ret;
    const char *pn = v->b[cur].name;
    size_t pl = strlen(pn);
    char *nm = malloc(pl + 5);
    if (!nm)
        return mr_err_set(lx->err, MR_ENOMEM, lx->name, lx->c.line, "out of memory");
    memcpy(nm, pn, pl);
    memcpy(nm + pl, "_End", 5);
    int nb = add_bone(v, lx, cur, nm, pl + 4);
    free(nm);
    if (nb < 0)
        return nb;
    ret = expect_tok(lx, "{");
    return ret < 0 ? ret : nb;
}

/* Parses "{ OFFSET .. CHANNELS .. JOINT .. End Site .. }" for bone `root`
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
        if (!next_tok(lx))
            return mr_err_set(lx->err, MR_ETRUNC, lx->name, lx->c.line,
                              "input ends inside the hierarchy");
        if (tok_is(lx, "}")) {
            if (cur == root)
                return 0;
            cur = v->b[cur].parent;
            end_site = 0;
            continue;
        }
        int is_end = tok_is(lx, "End");
        if (tok_is(lx, "OFFSET")) {
            ret = read_offset(lx, &v->b[cur]);
        } else if (!is_end && !tok_is(lx, "CHANNELS") && !tok_is(lx, "JOINT")) {
            return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline,
                              "unexpected '%.*s' in the hierarchy", LEX_TOKF(lx->ts, lx->te));
        } else if (end_site) {
            return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline, "%s inside an End Site",
                              is_end ? "End Site" : tok_is(lx, "JOINT") ? "JOINT" : "CHANNELS");
        } else if (tok_is(lx, "CHANNELS")) {
            ret = read_channels(lx, &v->b[cur]);
        } else {
            ret = is_end ? open_end_site(lx, v, cur) : open_joint(lx, v, cur);
            if (ret >= 0) {
                cur = ret;
                end_site = is_end;
            }
        }
        if (ret < 0)
            return ret;
    }
}

/* "HIERARCHY ROOT name { ... }" into v. */
static int read_header(bvh_lex *lx, bone_vec *v)
{
    int ret;
    if (!next_tok(lx))
        return mr_err_set(lx->err, MR_EEMPTY, lx->name, 0, "no content");
    if (!tok_is(lx, "HIERARCHY"))
        return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->tline,
                          "expected 'HIERARCHY', found '%.*s'", LEX_TOKF(lx->ts, lx->te));
    if ((ret = expect_tok(lx, "ROOT")) < 0)
        return ret;
    if (!next_tok(lx) || tok_is(lx, "{"))
        return mr_err_set(lx->err, MR_ESYNTAX, lx->name, lx->c.line, "ROOT without a name");
    if ((ret = add_bone(v, lx, -1, lx->ts, (size_t)(lx->te - lx->ts))) < 0)
        return ret;
    return parse_hierarchy(lx, v, 0);
}

/* "MOTION Frames: n Frame Time: t". */
static int read_motion_header(bvh_lex *lx, int *nfr, double *ft)
{
    double n;
    int ret;
    if ((ret = expect_tok(lx, "MOTION")) < 0 || (ret = expect_tok(lx, "Frames:")) < 0 ||
        (ret = lex_num(lx, &n, "Frames")) < 0)
        return ret;
    if (n < 0 || n != floor(n) || n > 1e8)
        return mr_err_set(lx->err, MR_ERANGE, lx->name, lx->tline,
                          "Frames: %g is not a frame count", n);
    *nfr = (int)n;
    if ((ret = expect_tok(lx, "Frame")) < 0 || (ret = expect_tok(lx, "Time:")) < 0 ||
        (ret = lex_num(lx, ft, "Frame Time")) < 0)
        return ret;
    if (!(*ft >= BVH_MIN_FRAME_TIME && *ft <= BVH_MAX_FRAME_TIME))
        return mr_err_set(lx->err, MR_ERANGE, lx->name, lx->tline,
                          "Frame Time %g s is outside %g to %g s per frame (%g to %g fps)", *ft,
                          BVH_MIN_FRAME_TIME, BVH_MAX_FRAME_TIME, 1 / BVH_MIN_FRAME_TIME,
                          1 / BVH_MAX_FRAME_TIME);
    return 0;
}

/* The skeleton of the bones in v (which it takes over). */
static int make_skel(bone_vec *v, const char *name, double cm_per_unit, mr_skel **out,
                     mr_err *err)
{
    mr_skel *s = *out = calloc(1, sizeof *s);
    if (!s)
        return mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
    s->bones = v->b;
    s->nbones = v->n;
    v->b = NULL;
    v->n = 0;
    s->bvh = 1;
    s->cm_per_unit = cm_per_unit;
    s->mass = 1;
    s->length_unit = 1;
    if (!(s->name = path_stem(name)))
        return mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
    return skel_finalize(s, name, err);
}

/* One frame line from *pp (at its first value) into dst (nd values). */
static int read_frame(bvh_lex *lx, const char **pp, int f, int nd, double *dst)
{
    const char *p = *pp, *end = lx->c.end, *ns;
    int line = lx->c.line, cnt = 0, r;
    double val;
    while ((r = lex_number(&p, end, &val, &ns)) > 0) {
        if (!isfinite(val))
            return mr_err_set(lx->err, MR_ENONFINITE, lx->name, line,
                              "frame %d: value %d is not finite", f + 1, cnt + 1);
        if (fabs(val) > LEX_MAX_ABS)
            return mr_err_set(lx->err, MR_ERANGE, lx->name, line,
                              "frame %d: value %d has an absurd magnitude (more than %g)", f + 1,
                              cnt + 1, LEX_MAX_ABS);
        if (cnt < nd)
            dst[cnt] = val;
        cnt++;
    }
    if (r < 0)
        return lex_err_number(lx->err, lx->name, line, ns, lex_word_end(ns, end), "frame %d", f + 1);
    *pp = p;
    if (cnt == nd)
        return 0;
    if (p == end && cnt < nd)
        return mr_err_set(lx->err, MR_ETRUNC, lx->name, line,
                          "input ends inside frame %d (%d of %d values)", f + 1, cnt, nd);
    return mr_err_set(lx->err, MR_ECOUNT, lx->name, line,
                      "frame %d has %d values, the hierarchy declares %d channels", f + 1, cnt, nd);
}

/* The motion block after "Frame Time: t": exactly nfr lines of nd values
 * (blank lines skipped) into *data (nfr x nd, allocated here). */
static int read_frames(bvh_lex *lx, int nfr, int nd, double **data)
{
    lex_cursor *c = &lx->c;
    size_t fsize = sizeof(double) * (size_t)(nd > 0 ? nd : 1);
    /* Reserve by what the remaining bytes can hold (a frame needs at least
     * two bytes per value), so a lying Frames: count cannot make us
     * allocate gigabytes; grow if needed. */
    size_t room = (size_t)(c->end - c->p) / (size_t)(nd > 0 ? 2 * nd : 1) + 1;
    int cap = 0, f = 0;
    if (vec_reserve(data, &cap, (size_t)nfr < room ? nfr : (int)room, fsize) < 0)
        return mr_err_set(lx->err, MR_ENOMEM, lx->name, c->line, "out of memory for %d frames", nfr);
    /* rest of the Frame Time line must be empty */
    const char *p = lex_skip_blanks(c->p, c->end);
    if (p < c->end && !lex_is_eol(*p))
        return mr_err_set(lx->err, MR_ESYNTAX, lx->name, c->line, "unexpected text after Frame Time");
    c->p = p;
    lex_cursor_end_line(c);
    while (c->p < c->end) {
        p = lex_skip_blanks(c->p, c->end);
        if (p < c->end && !lex_is_eol(*p)) { /* not a blank line */
            if (f >= nfr)
                return mr_err_set(lx->err, MR_ECOUNT, lx->name, c->line,
                                  "more motion lines than the %d frames declared", nfr);
            if (vec_reserve(data, &cap, f + 1, fsize) < 0)
                return mr_err_set(lx->err, MR_ENOMEM, lx->name, c->line,
                                  "out of memory for %d frames", nfr);
            int ret = read_frame(lx, &p, f, nd, *data + (size_t)f * nd);
            if (ret < 0)
                return ret;
            f++;
        }
        c->p = p;
        lex_cursor_end_line(c);
    }
    if (f < nfr)
        return mr_err_set(lx->err, MR_ETRUNC, lx->name, c->line,
                          "Frames: declares %d frames, the file has %d", nfr, f);
    if (nfr == 0)
        return mr_err_set(lx->err, MR_EEMPTY, lx->name, c->line, "no frames");
    return 0;
}

int bvh_parse_ex(const char *buf, size_t len, const char *name, double cm_per_unit,
                 mr_skel **skel, mr_motion *out, mr_err *err)
{
    int ret = 0, nfr = 0;
    bone_vec v = {0};
    mr_skel *s = NULL;
    double *data = NULL, ft = 0;

    if (!name)
        name = "<bvh>";
    if (skel)
        *skel = NULL;
    if (out)
        memset(out, 0, sizeof *out);
    if (!skel || !out || (!buf && len))
        return mr_err_set(err, MR_EARG, name, 0, "bvh_parse: NULL argument");
    lex_skip_bom(&buf, &len);
    if ((ret = lex_check_text(buf, len, name, "a BVH", err)) < 0)
        return ret;
    if (!(cm_per_unit > 0) || !isfinite(cm_per_unit))
        cm_per_unit = BVH_CGSPEED_CM_PER_UNIT;
    bvh_lex lx = {.c = {buf, buf + len, 1}, .name = name, .err = err};
    if ((ret = read_header(&lx, &v)) < 0 || (ret = read_motion_header(&lx, &nfr, &ft)) < 0 ||
        (ret = make_skel(&v, name, cm_per_unit, &s, err)) < 0 ||
        (ret = read_frames(&lx, nfr, s->ndof, &data)) < 0)
        goto fail;
    strmap_free(&v.names);
    double fps = 1.0 / ft, r = floor(fps + 0.5);
    /* "Frame Time: .0083333" is 1/120 rounded: snap to the integer rate */
    if (r > 0 && fabs(ft * r - 1.0) < 1e-4)
        fps = r;
    if (!(out->name = path_stem(name))) {
        ret = mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
        goto fail;
    }
    out->skel = s;
    out->nframes = nfr;
    out->fps = fps;
    out->data = data;
    out->first_frame = 1;
    *skel = s;
    return 0;
fail:
    for (int i = 0; i < v.n; i++)
        free(v.b[i].name);
    free(v.b);
    strmap_free(&v.names);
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
    return bvh_load_ex(path, 0, skel, out, err);
}

int bvh_load_ex(const char *path, double cm_per_unit, mr_skel **skel, mr_motion *out,
                mr_err *err)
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
    ret = bvh_parse_ex(buf, len, path, cm_per_unit, skel, out, err);
    free(buf);
    return ret;
}

/* ---- units ------------------------------------------------------------------ */

static const struct {
    const char *name;
    double cm;
} units[BVH_NUNITS] = {
    [BVH_UNIT_CGSPEED] = {"cgspeed", BVH_CGSPEED_CM_PER_UNIT},
    [BVH_UNIT_CM] = {"cm", 1.0},
    [BVH_UNIT_MM] = {"mm", 0.1},
    [BVH_UNIT_M] = {"m", 100.0},
    [BVH_UNIT_INCH] = {"inch", 2.54},
};

double bvh_unit_cm(bvh_unit u)
{
    return (int)u >= 0 && u < BVH_NUNITS ? units[u].cm : 0;
}

const char *bvh_unit_name(bvh_unit u)
{
    return (int)u >= 0 && u < BVH_NUNITS ? units[u].name : "?";
}

int bvh_rest_height(const mr_skel *s, double *h)
{
    if (h)
        *h = 0;
    if (!s || !h || !(s->cm_per_unit > 0) || s->nbones < 1)
        return MR_EARG;
    double *zero = calloc((size_t)s->ndof + 1, sizeof *zero);
    double *pos = malloc(sizeof *pos * 3 * (size_t)s->nbones);
    if (!zero || !pos) {
        free(zero);
        free(pos);
        return MR_ENOMEM;
    }
    skel_fk(s, zero, pos);
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++)
        lo[a] = hi[a] = pos[a];
    for (int i = 1; i < s->nbones; i++)
        for (int a = 0; a < 3; a++) {
            double v = pos[3 * i + a];
            lo[a] = v < lo[a] ? v : lo[a];
            hi[a] = v > hi[a] ? v : hi[a];
        }
    double ext = 0;
    for (int a = 0; a < 3; a++)
        ext = hi[a] - lo[a] > ext ? hi[a] - lo[a] : ext;
    *h = ext / s->cm_per_unit;
    free(zero);
    free(pos);
    return 0;
}
