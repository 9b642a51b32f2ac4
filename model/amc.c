/* amc: Acclaim motion reader (line by line from memory over the shared
 * lexer: header, frame-number and bone lines) and writer. */
#include "model/amc.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/lex.h"
#include "core/path.h"
#include "core/vec.h"

#define RAD2DEG (180.0 / 3.14159265358979323846)

/* Open-addressing table from bone name to bone index. */
typedef struct name_tab {
    int *slot; /* bone index + 1, 0 = empty */
    uint32_t mask;
} name_tab;

static uint32_t hash_bytes(const char *s, size_t n)
{
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < n; i++)
        h = (h ^ (unsigned char)s[i]) * 16777619u;
    return h;
}

static int tab_build(name_tab *t, const mr_skel *s)
{
    uint32_t n = 16;
    while (n < (uint32_t)s->nbones * 2u)
        n <<= 1;
    t->slot = calloc(n, sizeof(int));
    if (!t->slot)
        return -1;
    t->mask = n - 1;
    for (int i = 0; i < s->nbones; i++) {
        const char *nm = s->bones[i].name;
        uint32_t h = hash_bytes(nm, strlen(nm)) & t->mask;
        while (t->slot[h])
            h = (h + 1) & t->mask;
        t->slot[h] = i + 1;
    }
    return 0;
}

static int tab_find(const name_tab *t, const mr_skel *s, const char *nm, size_t n)
{
    uint32_t h = hash_bytes(nm, n) & t->mask;
    while (t->slot[h]) {
        const char *bn = s->bones[t->slot[h] - 1].name;
        if (strncmp(bn, nm, n) == 0 && bn[n] == 0)
            return t->slot[h] - 1;
        h = (h + 1) & t->mask;
    }
    return -1;
}

typedef struct amc_state {
    const char *name;   /* for messages */
    mr_err *err;
    const mr_skel *s;
    name_tab tab;
    int *stamp;         /* frame index in which bone i was last seen, -1 never */
    double *data;       /* nframes x s->ndof values read so far */
    int cap_frames;
    int nframes, first_num, prev_num, frame_line;
    int radians;        /* :RADIANS seen */
    int nreq, seen_req; /* bones with DOFs; how many of them the current frame has */
    int line;           /* current 1-based line */
} amc_state;

/* The first bone with DOFs that the current frame has no line for, or -1. */
static int missing_bone(const amc_state *st)
{
    if (st->seen_req == st->nreq)
        return -1;
    for (int b = 0; b < st->s->nbones; b++)
        if (st->s->bones[b].ndof > 0 && st->stamp[b] != st->nframes - 1)
            return b;
    return -1;
}

/* A frame-number line (the digits [ts, te)): closes the previous frame,
 * which must be complete, and opens a new one. */
static int frame_start(amc_state *st, const char *ts, const char *te)
{
    const mr_skel *s = st->s;
    long num = 0;
    if (te - ts > 9)
        return mr_err_set(st->err, MR_ERANGE, st->name, st->line,
                          "frame number '%.*s' is too large", LEX_TOKF(ts, te));
    for (const char *d = ts; d < te; d++)
        num = num * 10 + (*d - '0');
    if (st->nframes > 0) {
        int b = missing_bone(st);
        if (b >= 0 && st->nframes == 1)
            return mr_err_set(st->err, MR_ESKEL, st->name, st->frame_line,
                              "frame %d has no line for bone '%s' of skeleton '%s': "
                              "the motion does not fit this skeleton",
                              st->prev_num, s->bones[b].name, s->name);
        if (b >= 0)
            return mr_err_set(st->err, MR_EMISSBONE, st->name, st->frame_line,
                              "frame %d has no line for bone '%s'", st->prev_num, s->bones[b].name);
        if (num != (long)st->prev_num + 1)
            return mr_err_set(st->err, MR_EFRAME, st->name, st->line,
                              "frame %ld follows frame %d (expected %d): AMC frame numbers "
                              "must be contiguous (they may start at any number)", num,
                              st->prev_num, st->prev_num + 1);
    } else {
        st->first_num = (int)num;
    }
    size_t fsize = sizeof(double) * (size_t)(s->ndof ? s->ndof : 1);
    if (vec_reserve(&st->data, &st->cap_frames, st->nframes + 1, fsize) < 0)
        return mr_err_set(st->err, MR_ENOMEM, st->name, st->line, "out of memory");
    memset(st->data + (size_t)st->nframes * s->ndof, 0, sizeof(double) * (size_t)s->ndof);
    st->nframes++;
    st->prev_num = (int)num;
    st->frame_line = st->line;
    st->seen_req = 0;
    return 0;
}

/* The values of bone bn from *pp to the line end into dst, in degrees or
 * length units. */
static int bone_values(amc_state *st, const mr_bone *bn, const char **pp, const char *end,
                       double *dst)
{
    const char *ns, *p = *pp;
    double v;
    int cnt = 0, r;
    while ((r = lex_number(&p, end, &v, &ns)) > 0) {
        if (!isfinite(v))
            return mr_err_set(st->err, MR_ENONFINITE, st->name, st->line,
                              "bone '%s': value %d ('%.*s') is not finite", bn->name, cnt + 1,
                              LEX_TOKF(ns, p));
        /* the bound holds for the stored value: degrees (an angle given in
         * radians is converted at the end) or length units */
        double scale = st->radians && cnt < bn->ndof && skel_dof_is_rotation(bn->dof[cnt])
                           ? RAD2DEG : 1.0;
        if (fabs(v) * scale > LEX_MAX_ABS)
            return mr_err_set(st->err, MR_ERANGE, st->name, st->line,
                              "bone '%s': value %d ('%.*s'%s) has an absurd magnitude "
                              "(more than %g%s)", bn->name, cnt + 1, LEX_TOKF(ns, p),
                              scale != 1.0 ? " radians" : "", LEX_MAX_ABS,
                              scale != 1.0 ? " degrees" : "");
        if (cnt < bn->ndof)
            dst[cnt] = v;
        cnt++;
    }
    if (r < 0)
        return lex_err_number(st->err, st->name, st->line, ns, lex_word_end(ns, end), "bone '%s'",
                              bn->name);
    *pp = p;
    if (cnt == bn->ndof)
        return 0;
    if (p == end && cnt < bn->ndof)
        return mr_err_set(st->err, MR_ETRUNC, st->name, st->line,
                          "input ends inside frame %d: bone '%s' has %d values, its dof "
                          "line declares %d", st->prev_num, bn->name, cnt, bn->ndof);
    if (st->nframes == 1)
        return mr_err_set(st->err, MR_ESKEL, st->name, st->line,
                          "bone '%s' has %d values, its dof line in skeleton '%s' "
                          "declares %d: the motion does not fit this skeleton",
                          bn->name, cnt, st->s->name, bn->ndof);
    return mr_err_set(st->err, MR_ECOUNT, st->name, st->line,
                      "bone '%s' has %d values, its dof line declares %d", bn->name, cnt,
                      bn->ndof);
}

/* A bone line: the bone named [ts, te), then its values from *pp on. */
static int bone_line(amc_state *st, const char *ts, const char *te, const char **pp,
                     const char *end)
{
    const mr_skel *s = st->s;
    if (st->nframes == 0)
        return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line,
                          "'%.*s' before the first frame number", LEX_TOKF(ts, te));
    int b = tab_find(&st->tab, s, ts, (size_t)(te - ts));
    if (b < 0 && st->nframes == 1)
        return mr_err_set(st->err, MR_ESKEL, st->name, st->line,
                          "bone '%.*s' is not in skeleton '%s': the motion does not "
                          "fit this skeleton", LEX_TOKF(ts, te), s->name);
    if (b < 0)
        return mr_err_set(st->err, MR_EUNKBONE, st->name, st->line, "unknown bone '%.*s'",
                          LEX_TOKF(ts, te));
    const mr_bone *bn = &s->bones[b];
    if (st->stamp[b] == st->nframes - 1)
        return mr_err_set(st->err, MR_EDUPBONE, st->name, st->line,
                          "bone '%s' appears twice in frame %d", bn->name, st->prev_num);
    st->stamp[b] = st->nframes - 1;
    if (bn->ndof > 0)
        st->seen_req++;
    double *dst = st->data + (size_t)(st->nframes - 1) * s->ndof + bn->dof_offset;
    return bone_values(st, bn, pp, end, dst);
}

/* The line at *pp (read up to where *pp is left; the caller skips the
 * rest): blank, '#' comment, ':' header, frame number or bone. */
static int amc_line(amc_state *st, const char **pp, const char *end)
{
    const char *ts, *te;
    if (!lex_word(pp, end, &ts, &te) || *ts == '#')
        return 0;
    if (*ts == ':') {
        if (st->nframes > 0)
            return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line,
                              "header '%.*s' after the first frame", LEX_TOKF(ts, te));
        if (lex_eq(ts, te, ":RADIANS"))
            st->radians = 1;
        else if (lex_eq(ts, te, ":DEGREES"))
            st->radians = 0;
        /* :FULLY-SPECIFIED and other header keywords carry nothing we need */
        return 0;
    }
    int alldig = 1;
    for (const char *d = ts; d < te && alldig; d++)
        alldig = (unsigned)(*d - '0') <= 9;
    const char *q = lex_skip_blanks(te, end);
    if (alldig && (q == end || lex_is_eol(*q)))
        return frame_start(st, ts, te);
    return bone_line(st, ts, te, pp, end);
}

/* After the last line: some frames, the last one complete; radians to
 * degrees. */
static int amc_finish(amc_state *st)
{
    const mr_skel *s = st->s;
    if (st->nframes == 0)
        return mr_err_set(st->err, MR_EEMPTY, st->name, 0, "no frames");
    int b = missing_bone(st);
    if (b >= 0)
        return mr_err_set(st->err, MR_ETRUNC, st->name, st->line,
                          "input ends inside frame %d (line %d): no line for bone '%s'",
                          st->prev_num, st->frame_line, s->bones[b].name);
    if (!st->radians)
        return 0;
    for (int i = 0; i < s->nbones; i++) {
        const mr_bone *bn = &s->bones[i];
        for (int k = 0; k < bn->ndof; k++)
            if (skel_dof_is_rotation(bn->dof[k]))
                for (int f = 0; f < st->nframes; f++)
                    st->data[(size_t)f * s->ndof + bn->dof_offset + k] *= RAD2DEG;
    }
    return 0;
}

int amc_parse(const char *buf, size_t len, const char *name, const mr_skel *s,
              double fps, mr_motion *out, mr_err *err)
{
    int ret = 0;
    amc_state st = {.err = err, .s = s, .line = 1};

    if (!name)
        name = "<amc>";
    st.name = name;
    if (out)
        memset(out, 0, sizeof *out);
    if (!out || !s || (!buf && len))
        return mr_err_set(err, MR_EARG, name, 0, "amc_parse: NULL argument");
    if (fps <= 0 || !isfinite(fps))
        fps = 120;
    lex_skip_bom(&buf, &len);
    if ((ret = lex_check_text(buf, len, name, "an AMC", err)) < 0)
        return ret;
    if (s->bvh)
        return mr_err_set(err, MR_ESKEL, name, 0,
                          "skeleton '%s' comes from a BVH file; an AMC motion needs its ASF skeleton",
                          s->name ? s->name : "?");
    if (tab_build(&st.tab, s) < 0)
        return mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
    if (!(st.stamp = malloc(sizeof(int) * (size_t)s->nbones)))
        goto nomem;
    for (int i = 0; i < s->nbones; i++) {
        st.stamp[i] = -1;
        st.nreq += s->bones[i].ndof > 0;
    }
    lex_cursor c = {buf, buf + len, 1};
    while (c.p < c.end) {
        st.line = c.line;
        if ((ret = amc_line(&st, &c.p, c.end)) < 0)
            goto fail;
        lex_cursor_end_line(&c);
    }
    if ((ret = amc_finish(&st)) < 0)
        goto fail;
    if (!(out->name = path_stem(name)))
        goto nomem;
    out->skel = s;
    out->nframes = st.nframes;
    out->fps = fps;
    out->first_frame = st.first_num;
    {
        size_t fsize = sizeof(double) * (size_t)(s->ndof ? s->ndof : 1);
        double *shrunk = realloc(st.data, fsize * (size_t)st.nframes);
        out->data = shrunk ? shrunk : st.data;
    }
    free(st.stamp);
    free(st.tab.slot);
    return 0;
nomem:
    ret = mr_err_set(err, MR_ENOMEM, name, st.line, "out of memory");
fail:
    free(st.data);
    free(st.stamp);
    free(st.tab.slot);
    if (out) {
        free(out->name);
        memset(out, 0, sizeof *out);
    }
    return ret;
}

int amc_load(const char *path, const mr_skel *s, double fps, mr_motion *out, mr_err *err)
{
    char *buf = NULL;
    size_t len = 0;
    if (out)
        memset(out, 0, sizeof *out);
    int ret = fio_read_file(path, &buf, &len, err);
    if (ret < 0)
        return ret;
    ret = amc_parse(buf, len, path, s, fps, out, err);
    free(buf);
    return ret;
}

/* The text being written: n bytes (NUL-terminated) in b of capacity cap. */
typedef struct sbuf {
    char *b;
    int n, cap;
} sbuf;

static int sb_put(sbuf *sb, const char *s, size_t n)
{
    if (n > (size_t)(INT_MAX - 1 - sb->n) || vec_reserve(&sb->b, &sb->cap, sb->n + (int)n + 1, 1) < 0)
        return -1;
    memcpy(sb->b + sb->n, s, n);
    sb->n += (int)n;
    sb->b[sb->n] = 0;
    return 0;
}

/* The bone order of CMU's AMC files (the same in all 16 vendored trials). */
static const char *const cmu_amc_order[] = {
    "root", "lowerback", "upperback", "thorax", "lowerneck", "upperneck", "head", "rclavicle",
    "rhumerus", "rradius", "rwrist", "rhand", "rfingers", "rthumb", "lclavicle", "lhumerus",
    "lradius", "lwrist", "lhand", "lfingers", "lthumb", "rfemur", "rtibia", "rfoot", "rtoes",
    "lfemur", "ltibia", "lfoot", "ltoes",
};

/* Order in which the writer lists bones: CMU's order for the bones with
 * those names, then every other bone with DOFs in skeleton order. */
static int *write_order(const mr_skel *s, int *n)
{
    int *ord = malloc(sizeof(int) * (size_t)(s->nbones ? s->nbones : 1));
    char *used = calloc((size_t)(s->nbones ? s->nbones : 1), 1);
    int k = 0;
    if (!ord || !used) {
        free(ord);
        free(used);
        return NULL;
    }
    for (size_t i = 0; i < sizeof cmu_amc_order / sizeof cmu_amc_order[0]; i++) {
        int b = skel_find_bone(s, cmu_amc_order[i]);
        if (b >= 0 && s->bones[b].ndof > 0 && !used[b]) {
            used[b] = 1;
            ord[k++] = b;
        }
    }
    for (int b = 0; b < s->nbones; b++)
        if (s->bones[b].ndof > 0 && !used[b])
            ord[k++] = b;
    free(used);
    *n = k;
    return ord;
}

int amc_format(const mr_motion *m, char **buf, size_t *len, mr_err *err)
{
    int ret = 0;
    sbuf sb = {0};
    char num[64];
    int *ord = NULL, nord = 0;

    if (buf)
        *buf = NULL;
    if (len)
        *len = 0;
    if (!m || !m->skel || !buf || !len || (m->nframes > 0 && !m->data))
        return mr_err_set(err, MR_EARG, NULL, 0, "amc_format: NULL argument");
    const mr_skel *s = m->skel;
    if (s->bvh)
        return mr_err_set(err, MR_ESKEL, m->name, 0,
                          "motion '%s' uses a BVH skeleton; AMC output needs an ASF skeleton",
                          m->name ? m->name : "?");
    ord = write_order(s, &nord);
    if (!ord)
        goto nomem;
    int n = snprintf(num, sizeof num, "# mocaprender AMC, skeleton %.40s\n", s->name ? s->name : "?");
    if (sb_put(&sb, num, (size_t)n) < 0 || sb_put(&sb, ":FULLY-SPECIFIED\n:DEGREES\n", 26) < 0)
        goto nomem;
    for (int f = 0; f < m->nframes; f++) {
        const double *fr = m->data + (size_t)f * s->ndof;
        n = snprintf(num, sizeof num, "%d\n", f + 1);
        if (sb_put(&sb, num, (size_t)n) < 0)
            goto nomem;
        for (int o = 0; o < nord; o++) {
            const mr_bone *bn = &s->bones[ord[o]];
            if (sb_put(&sb, bn->name, strlen(bn->name)) < 0)
                goto nomem;
            for (int k = 0; k < bn->ndof; k++) {
                double v = fr[bn->dof_offset + k];
                if (!isfinite(v)) {
                    ret = mr_err_set(err, MR_ENONFINITE, m->name, 0,
                                     "frame %d bone '%s' value %d is not finite", f + 1, bn->name, k + 1);
                    goto fail;
                }
                num[0] = ' ';
                n = lex_format_double(num + 1, sizeof num - 1, v, AMC_DIGITS);
                if (sb_put(&sb, num, (size_t)n + 1) < 0)
                    goto nomem;
            }
            if (sb_put(&sb, "\n", 1) < 0)
                goto nomem;
        }
    }
    free(ord);
    *buf = sb.b;
    *len = (size_t)sb.n;
    return 0;
nomem:
    ret = mr_err_set(err, MR_ENOMEM, m->name, 0, "out of memory formatting AMC");
fail:
    free(ord);
    free(sb.b);
    return ret;
}

int amc_save(const char *path, const mr_motion *m, mr_err *err)
{
    char *buf = NULL;
    size_t len = 0;
    int ret = amc_format(m, &buf, &len, err);
    if (ret < 0)
        return ret;
    ret = fio_write_atomic(path, buf, len, err);
    free(buf);
    return ret;
}
