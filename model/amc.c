/* amc: Acclaim motion reader (one pass over memory, hand-written scanner)
 * and writer. */
#include "model/amc.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/lex.h"
#include "core/path.h"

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

static int is_sp(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

static int is_eol(char c)
{
    return c == '\n' || c == '\r';
}

/* Shortened token for messages. */
#define TOKF(ts, te) (int)((te) - (ts) > 40 ? 40 : (te) - (ts)), (ts)

int amc_parse(const char *buf, size_t len, const char *name, const mr_skel *s,
              double fps, mr_motion *out, mr_err *err)
{
    int ret = 0;
    name_tab tab = {0};
    int *stamp = NULL;      /* frame index in which bone i was last seen, -1 never */
    double *data = NULL;
    size_t cap_frames = 0;
    int nframes = 0, first_num = 0, prev_num = 0, frame_line = 0;
    int radians = 0, nreq = 0, seen_req = 0;
    int line = 1;
    const char *p = buf, *end = buf + len;

    if (!name)
        name = "<amc>";
    if (out)
        memset(out, 0, sizeof *out);
    if (!out || !s || (!buf && len))
        return mr_err_set(err, MR_EARG, name, 0, "amc_parse: NULL argument");
    if (fps <= 0 || !isfinite(fps))
        fps = 120;
    if ((ret = lex_check_text(buf, len, name, "an AMC", err)) < 0)
        return ret;
    if (s->bvh)
        return mr_err_set(err, MR_ESKEL, name, 0,
                          "skeleton '%s' comes from a BVH file; an AMC motion needs its ASF skeleton",
                          s->name ? s->name : "?");
    const int nd = s->ndof;
    if (tab_build(&tab, s) < 0)
        return mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
    stamp = malloc(sizeof(int) * (size_t)s->nbones);
    if (!stamp)
        goto nomem;
    for (int i = 0; i < s->nbones; i++) {
        stamp[i] = -1;
        if (s->bones[i].ndof > 0)
            nreq++;
    }

    while (p < end) {
        const char *ls = p;
        while (p < end && is_sp(*p))
            p++;
        if (p == end)
            break;
        char c = *p;
        if (is_eol(c)) {
            /* blank line */
        } else if (c == '#') {
            while (p < end && !is_eol(*p))
                p++;
        } else if (c == ':') {
            const char *ts = p;
            while (p < end && !is_eol(*p) && !is_sp(*p))
                p++;
            const char *te = p;
            if (nframes > 0) {
                ret = mr_err_set(err, MR_ESYNTAX, name, line, "header '%.*s' after the first frame",
                                 TOKF(ts, te));
                goto fail;
            }
            if (te - ts == 8 && memcmp(ts, ":RADIANS", 8) == 0)
                radians = 1;
            else if (te - ts == 8 && memcmp(ts, ":DEGREES", 8) == 0)
                radians = 0;
            /* :FULLY-SPECIFIED and other header keywords carry nothing we need */
            while (p < end && !is_eol(*p))
                p++;
        } else {
            const char *ts = p;
            int alldig = 1;
            while (p < end && !is_eol(*p) && !is_sp(*p)) {
                if ((unsigned)(*p - '0') > 9)
                    alldig = 0;
                p++;
            }
            const char *te = p;
            const char *q = p;
            while (q < end && is_sp(*q))
                q++;
            if (alldig && (q == end || is_eol(*q))) {
                /* frame number line */
                p = q;
                long num = 0;
                if (te - ts > 9) {
                    ret = mr_err_set(err, MR_ERANGE, name, line, "frame number '%.*s' is too large",
                                     TOKF(ts, te));
                    goto fail;
                }
                for (const char *d = ts; d < te; d++)
                    num = num * 10 + (*d - '0');
                if (nframes > 0) {
                    if (seen_req != nreq) {
                        for (int b = 0; b < s->nbones; b++)
                            if (s->bones[b].ndof > 0 && stamp[b] != nframes - 1) {
                                if (nframes == 1)
                                    ret = mr_err_set(err, MR_ESKEL, name, frame_line,
                                                     "frame %d has no line for bone '%s' of skeleton '%s': "
                                                     "the motion does not fit this skeleton",
                                                     prev_num, s->bones[b].name, s->name);
                                else
                                    ret = mr_err_set(err, MR_EMISSBONE, name, frame_line,
                                                     "frame %d has no line for bone '%s'", prev_num,
                                                     s->bones[b].name);
                                goto fail;
                            }
                    }
                    if (num != (long)prev_num + 1) {
                        ret = mr_err_set(err, MR_EFRAME, name, line,
                                         "frame %ld follows frame %d (expected %d)", num, prev_num,
                                         prev_num + 1);
                        goto fail;
                    }
                } else {
                    first_num = (int)num;
                }
                if ((size_t)nframes == cap_frames) {
                    size_t ncap = cap_frames ? cap_frames * 2 : 256;
                    double *nd2 = realloc(data, sizeof(double) * ncap * (size_t)(nd ? nd : 1));
                    if (!nd2)
                        goto nomem;
                    data = nd2;
                    cap_frames = ncap;
                }
                memset(data + (size_t)nframes * nd, 0, sizeof(double) * (size_t)nd);
                nframes++;
                prev_num = (int)num;
                frame_line = line;
                seen_req = 0;
            } else {
                /* bone line */
                if (nframes == 0) {
                    ret = mr_err_set(err, MR_ESYNTAX, name, line,
                                     "'%.*s' before the first frame number", TOKF(ts, te));
                    goto fail;
                }
                int b = tab_find(&tab, s, ts, (size_t)(te - ts));
                if (b < 0) {
                    if (nframes == 1)
                        ret = mr_err_set(err, MR_ESKEL, name, line,
                                         "bone '%.*s' is not in skeleton '%s': the motion does not "
                                         "fit this skeleton", TOKF(ts, te), s->name);
                    else
                        ret = mr_err_set(err, MR_EUNKBONE, name, line, "unknown bone '%.*s'",
                                         TOKF(ts, te));
                    goto fail;
                }
                const mr_bone *bn = &s->bones[b];
                if (stamp[b] == nframes - 1) {
                    ret = mr_err_set(err, MR_EDUPBONE, name, line,
                                     "bone '%s' appears twice in frame %d", bn->name, prev_num);
                    goto fail;
                }
                stamp[b] = nframes - 1;
                if (bn->ndof > 0)
                    seen_req++;
                double *dst = data + (size_t)(nframes - 1) * nd + bn->dof_offset;
                int cnt = 0;
                p = te;
                for (;;) {
                    while (p < end && is_sp(*p))
                        p++;
                    if (p == end || is_eol(*p))
                        break;
                    double v;
                    const char *e = lex_scan_double(p, end, &v);
                    if (!e || (e < end && !is_sp(*e) && !is_eol(*e))) {
                        const char *we = p;
                        while (we < end && !is_sp(*we) && !is_eol(*we))
                            we++;
                        ret = mr_err_set(err, MR_ENUMBER, name, line,
                                         "bone '%s': '%.*s' is not a number", bn->name, TOKF(p, we));
                        goto fail;
                    }
                    if (!isfinite(v)) {
                        ret = mr_err_set(err, MR_ENONFINITE, name, line,
                                         "bone '%s': value %d ('%.*s') is not finite", bn->name,
                                         cnt + 1, TOKF(p, e));
                        goto fail;
                    }
                    /* the bound holds for the stored value: degrees (an angle
                     * given in radians is converted below) or length units */
                    double scale = radians && cnt < bn->ndof && skel_dof_is_rotation(bn->dof[cnt])
                                       ? RAD2DEG : 1.0;
                    if (fabs(v) * scale > LEX_MAX_ABS) {
                        ret = mr_err_set(err, MR_ERANGE, name, line,
                                         "bone '%s': value %d ('%.*s'%s) has an absurd magnitude "
                                         "(more than %g%s)", bn->name, cnt + 1, TOKF(p, e),
                                         scale != 1.0 ? " radians" : "", LEX_MAX_ABS,
                                         scale != 1.0 ? " degrees" : "");
                        goto fail;
                    }
                    if (cnt < bn->ndof)
                        dst[cnt] = v;
                    cnt++;
                    p = e;
                }
                if (cnt != bn->ndof) {
                    if (p == end && cnt < bn->ndof)
                        ret = mr_err_set(err, MR_ETRUNC, name, line,
                                         "input ends inside frame %d: bone '%s' has %d values, its dof "
                                         "line declares %d", prev_num, bn->name, cnt, bn->ndof);
                    else if (nframes == 1)
                        ret = mr_err_set(err, MR_ESKEL, name, line,
                                         "bone '%s' has %d values, its dof line in skeleton '%s' "
                                         "declares %d: the motion does not fit this skeleton",
                                         bn->name, cnt, s->name, bn->ndof);
                    else
                        ret = mr_err_set(err, MR_ECOUNT, name, line,
                                         "bone '%s' has %d values, its dof line declares %d",
                                         bn->name, cnt, bn->ndof);
                    goto fail;
                }
            }
        }
        /* consume the line terminator */
        (void)ls;
        if (p < end) {
            if (*p == '\r') {
                p++;
                if (p < end && *p == '\n')
                    p++;
            } else if (*p == '\n') {
                p++;
            }
            if (p < end)
                line++;
        }
    }
    if (nframes == 0) {
        ret = mr_err_set(err, MR_EEMPTY, name, 0, "no frames");
        goto fail;
    }
    if (seen_req != nreq) {
        for (int b = 0; b < s->nbones; b++)
            if (s->bones[b].ndof > 0 && stamp[b] != nframes - 1) {
                ret = mr_err_set(err, MR_ETRUNC, name, line,
                                 "input ends inside frame %d (line %d): no line for bone '%s'",
                                 prev_num, frame_line, s->bones[b].name);
                goto fail;
            }
    }
    if (radians) {
        for (int b = 0; b < s->nbones; b++) {
            const mr_bone *bn = &s->bones[b];
            for (int k = 0; k < bn->ndof; k++)
                if (skel_dof_is_rotation(bn->dof[k]))
                    for (int f = 0; f < nframes; f++)
                        data[(size_t)f * nd + bn->dof_offset + k] *= RAD2DEG;
        }
    }
    out->name = path_stem(name);
    if (!out->name)
        goto nomem;
    out->skel = s;
    out->nframes = nframes;
    out->fps = fps;
    out->first_frame = first_num;
    {
        double *shrunk = realloc(data, sizeof(double) * (size_t)nframes * (size_t)(nd ? nd : 1));
        out->data = shrunk ? shrunk : data;
    }
    data = NULL;
    free(stamp);
    free(tab.slot);
    return 0;
nomem:
    ret = mr_err_set(err, MR_ENOMEM, name, line, "out of memory");
fail:
    free(data);
    free(stamp);
    free(tab.slot);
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

typedef struct sbuf {
    char *b;
    size_t n, cap;
} sbuf;

static int sb_reserve(sbuf *sb, size_t extra)
{
    if (sb->n + extra + 1 <= sb->cap)
        return 0;
    size_t ncap = sb->cap ? sb->cap : 4096;
    while (ncap < sb->n + extra + 1)
        ncap *= 2;
    char *nb = realloc(sb->b, ncap);
    if (!nb)
        return -1;
    sb->b = nb;
    sb->cap = ncap;
    return 0;
}

static int sb_put(sbuf *sb, const char *s, size_t n)
{
    if (sb_reserve(sb, n) < 0)
        return -1;
    memcpy(sb->b + sb->n, s, n);
    sb->n += n;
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
    *len = sb.n;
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
