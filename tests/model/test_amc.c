/* Tests for model/amc: every vendored AMC file parses against its ASF; a
 * table of malformed inputs (each a mutation of the first three frames of
 * the real 07_01.amc) asserts its error code and reported line; bones in
 * any order, CRLF, :RADIANS, other first frame numbers; the writer's round
 * trip, precision and byte stability. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/amc.h"
#include "tests/model/helpers.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "core/fileio.h"
#include "core/lex.h"
#include "tests/common/testutil.h"

/* ---- a text as an editable array of lines -------------------------------- */
typedef struct lines {
    char **l;
    int n;
} lines;

static lines split_lines(const char *buf, size_t len, int maxlines)
{
    lines L = {calloc((size_t)maxlines + 8, sizeof(char *)), 0};
    const char *p = buf, *end = buf + len, *ls, *le;
    while (L.n < maxlines && lex_next_line(&p, end, &ls, &le)) {
        L.l[L.n] = malloc((size_t)(le - ls) + 1);
        memcpy(L.l[L.n], ls, (size_t)(le - ls));
        L.l[L.n][le - ls] = 0;
        L.n++;
    }
    return L;
}

static lines copy_lines(const lines *a)
{
    lines L = {calloc((size_t)a->n + 8, sizeof(char *)), a->n};
    for (int i = 0; i < a->n; i++)
        L.l[i] = strdup(a->l[i]);
    return L;
}

static void free_lines(lines *L)
{
    for (int i = 0; i < L->n; i++)
        free(L->l[i]);
    free(L->l);
    L->l = NULL;
    L->n = 0;
}

/* Line number is 1-based as in error messages. */
static void set_line(lines *L, int lineno, const char *text)
{
    free(L->l[lineno - 1]);
    L->l[lineno - 1] = strdup(text);
}

static void del_line(lines *L, int lineno)
{
    free(L->l[lineno - 1]);
    memmove(L->l + lineno - 1, L->l + lineno, sizeof(char *) * (size_t)(L->n - lineno));
    L->n--;
}

static char *join(const lines *L, const char *eol, size_t *len)
{
    size_t n = 0, el = strlen(eol);
    for (int i = 0; i < L->n; i++)
        n += strlen(L->l[i]) + el;
    char *b = malloc(n + 1), *q = b;
    for (int i = 0; i < L->n; i++) {
        size_t k = strlen(L->l[i]);
        memcpy(q, L->l[i], k);
        q += k;
        memcpy(q, eol, el);
        q += el;
    }
    *q = 0;
    *len = n;
    return b;
}

/* 1-based line number of the first line starting with "<bone> " at or after `from`. */
static int find_bone_line(const lines *L, int from, const char *bone)
{
    size_t k = strlen(bone);
    for (int i = from - 1; i < L->n; i++)
        if (strncmp(L->l[i], bone, k) == 0 && L->l[i][k] == ' ')
            return i + 1;
    return -1;
}

typedef struct fixture {
    mr_skel *s07;
    char *amc;       /* 07_01.amc */
    size_t amc_len;
    lines base;      /* its first 93 lines: header + frames 1..3 */
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    mr_err err = {0};
    if (!f || asf_load("data/cmu/subjects/07/07.asf", &f->s07, &err) < 0 ||
        fio_read_file("data/cmu/subjects/07/07_01.amc", &f->amc, &f->amc_len, &err) < 0)
        return -1;
    f->base = split_lines(f->amc, f->amc_len, 93);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    skel_destroy(f->s07);
    free(f->amc);
    free_lines(&f->base);
    free(f);
    return 0;
}

static void test_every_vendored_file(void **state)
{
    (void)state;
    for (int i = 0; i < CMU_SAMPLE_N; i++) {
        mr_skel *s;
        mr_motion mo;
        cmu_load(cmu_sample[i].asf, cmu_sample[i].amc, 0, &s, &mo);
        assert_int_equal(mo.nframes, cmu_sample[i].frames);
        assert_int_equal(s->ndof, 62);
        assert_true(mo.fps == 120);
        assert_int_equal(mo.first_frame, 1);
        for (int k = 0; k < mo.nframes * s->ndof; k++)
            assert_true(isfinite(mo.data[k]));
        motion_free(&mo);
        skel_destroy(s);
    }
}

static void test_values_land_by_dof_offset(void **state)
{
    fixture *f = *state;
    mr_motion m;
    mr_err err = {0};
    assert_int_equal(amc_parse(f->amc, f->amc_len, "07_01.amc", f->s07, 120, &m, &err), 0);
    assert_string_equal(m.name, "07_01");
    const mr_skel *s = f->s07;
    /* frame 1: "root 8.87208 15.7511 -31.7081 5.5217 4.9122 3.70117" */
    assert_true(m.data[skel_dof_index(s, 0, MR_TX)] == 8.87208);
    assert_true(m.data[skel_dof_index(s, 0, MR_RZ)] == 3.70117);
    int lf = skel_find_bone(s, "lfemur");
    /* frame 2 line "lfemur 25.3387 9.46516 -20.9951" */
    assert_true(m.data[s->ndof + skel_dof_index(s, lf, MR_RY)] == 9.46516);
    int lt = skel_find_bone(s, "ltibia");
    assert_true(m.data[s->ndof + skel_dof_index(s, lt, MR_RX)] == 6.99722e-14);
    motion_free(&m);
}

enum { MUT_SET, MUT_DEL, MUT_CUT_TAIL, MUT_RAW };

typedef struct bad_case {
    const char *what;
    int code;
    int line;            /* expected reported line */
    const char *msg;     /* expected substring of the message */
} bad_case;

static void expect_bad(const fixture *f, const mr_skel *s, const char *buf, size_t len,
                       const bad_case *c)
{
    mr_motion m;
    mr_err err = {0};
    int rc = amc_parse(buf, len, "07_01.amc", s, 120, &m, &err);
    if (rc != c->code || err.line != c->line || !strstr(err.msg, c->msg))
        fail_msg("%s: got %s line %d '%s', want %s line %d '%s'", c->what, mr_err_name(rc), err.line,
                 err.msg, mr_err_name(c->code), c->line, c->msg);
    assert_null(m.data);
    assert_int_equal(m.nframes, 0);
    char loc[64];
    if (c->line > 0) {
        snprintf(loc, sizeof loc, "07_01.amc:%d: error: ", c->line);
        assert_memory_equal(err.msg, loc, strlen(loc));
    }
    (void)f;
}

static void test_malformed_table(void **state)
{
    fixture *f = *state;
    const lines *B = &f->base;
    size_t len;
    char *buf;

    /* the base itself parses: 3 frames */
    {
        mr_motion m;
        mr_err err = {0};
        buf = join(B, "\n", &len);
        assert_int_equal(amc_parse(buf, len, "07_01.amc", f->s07, 120, &m, &err), 0);
        assert_int_equal(m.nframes, 3);
        motion_free(&m);
        free(buf);
    }
    int f2 = 34, f3 = 64; /* frame header lines */
    assert_string_equal(B->l[f2 - 1], "2");
    assert_string_equal(B->l[f3 - 1], "3");

    struct {
        bad_case c;
        int op, lineno;
        const char *text;
    } T[] = {
        /* truncated: the last two bone lines of frame 3 missing */
        {{"truncated", MR_ETRUNC, 91, "input ends inside frame 3 (line 64): no line for bone 'lfoot'"},
         MUT_CUT_TAIL, 2, NULL},
        /* truncated inside the last line: "ltoes -16.8976" cut to "ltoes" */
        {{"truncated mid-line", MR_ETRUNC, 93, "bone 'ltoes' has 0 values"}, MUT_RAW, 93, "ltoes"},
        {{"missing bone", MR_EMISSBONE, 34, "frame 2 has no line for bone 'lhumerus'"},
         MUT_DEL, -1, "lhumerus"},
        {{"unknown bone", MR_EUNKBONE, -1, "unknown bone 'lradiusx'"}, MUT_SET, -1, "lradius"},
        {{"duplicate bone", MR_EDUPBONE, -1, "bone 'rradius' appears twice in frame 2"},
         MUT_SET, -1, "lradius"},
        {{"wrong count", MR_ECOUNT, -1, "bone 'lfemur' has 2 values, its dof line declares 3"},
         MUT_SET, -1, "lfemur"},
        {{"too many values", MR_ECOUNT, -1, "bone 'ltibia' has 2 values, its dof line declares 1"},
         MUT_SET, -1, "ltibia"},
        {{"non-numeric", MR_ENUMBER, -1, "bone 'lhumerus': '12x4' is not a number"},
         MUT_SET, -1, "lhumerus"},
        {{"NaN", MR_ENONFINITE, -1, "bone 'lhumerus': value 2 ('nan') is not finite"},
         MUT_SET, -1, "lhumerus"},
        {{"inf", MR_ENONFINITE, -1, "value 1 ('-inf') is not finite"}, MUT_SET, -1, "rfoot"},
        {{"frame gap", MR_EFRAME, 64, "frame 4 follows frame 2 (expected 3)"}, MUT_SET, 64, "4"},
        {{"bone before a frame", MR_ESYNTAX, 4, "'root' before the first frame number"},
         MUT_DEL, 4, NULL},
    };
    for (size_t i = 0; i < sizeof T / sizeof T[0]; i++) {
        lines L = copy_lines(B);
        bad_case c = T[i].c;
        int ln = T[i].lineno;
        const char *w = c.what;
        if (T[i].op == MUT_CUT_TAIL) {
            for (int k = 0; k < ln; k++)
                del_line(&L, L.n);
        } else if (T[i].op == MUT_RAW) {
            set_line(&L, ln, T[i].text);
        } else if (T[i].op == MUT_DEL) {
            if (ln < 0)
                ln = find_bone_line(&L, f2, T[i].text);
            del_line(&L, ln);
        } else {
            int at = ln > 0 ? ln : find_bone_line(&L, strcmp(w, "wrong count") ? f2 : f3, T[i].text);
            char text[256];
            if (!strcmp(w, "unknown bone"))
                snprintf(text, sizeof text, "lradiusx 47.7499");
            else if (!strcmp(w, "duplicate bone"))
                snprintf(text, sizeof text, "%s", L.l[find_bone_line(&L, f2, "rradius") - 1]);
            else if (!strcmp(w, "wrong count"))
                snprintf(text, sizeof text, "lfemur 26.0713 9.29612");
            else if (!strcmp(w, "too many values"))
                snprintf(text, sizeof text, "ltibia 1 2");
            else if (!strcmp(w, "non-numeric"))
                snprintf(text, sizeof text, "lhumerus 12x4 1 2");
            else if (!strcmp(w, "NaN"))
                snprintf(text, sizeof text, "lhumerus 1 nan 2");
            else if (!strcmp(w, "inf"))
                snprintf(text, sizeof text, "rfoot -inf 0");
            else
                snprintf(text, sizeof text, "%s", T[i].text);
            set_line(&L, at, text);
            if (c.line < 0)
                c.line = at;
        }
        if (T[i].op == MUT_RAW) {
            /* no final newline: the input really ends inside the line */
            buf = join(&L, "\n", &len);
            len--;
        } else {
            buf = join(&L, "\n", &len);
        }
        expect_bad(f, f->s07, buf, len, &c);
        free(buf);
        free_lines(&L);
    }

    /* empty input, header only, binary garbage */
    {
        bad_case c = {"empty", MR_EEMPTY, 0, "empty file"};
        expect_bad(f, f->s07, "", 0, &c);
        bad_case c2 = {"header only", MR_EEMPTY, 0, "no frames"};
        const char *h = ":FULLY-SPECIFIED\n:DEGREES\n";
        expect_bad(f, f->s07, h, strlen(h), &c2);
        lines L = copy_lines(B);
        buf = join(&L, "\n", &len);
        char *at = strstr(buf, "rhumerus");
        at[3] = 0;
        at[4] = (char)0xff;
        at[5] = 1;
        bad_case c3 = {"binary", MR_EBINARY, find_bone_line(B, 4, "rhumerus"),
                       "binary data (byte 0x00"};
        expect_bad(f, f->s07, buf, len, &c3);
        free(buf);
        free_lines(&L);
    }
}

static char *asf_without(const char *bone, const char *dof_from, const char *dof_to, size_t *len)
{
    char *a = NULL;
    mr_err err = {0};
    assert_int_equal(fio_read_file("data/cmu/subjects/07/07.asf", &a, len, &err), 0);
    lines L = split_lines(a, *len, 100000);
    free(a);
    for (int i = 0; i < L.n; i++) {
        if (bone) {
            char nm[64];
            snprintf(nm, sizeof nm, "name %s", bone);
            char *h = strstr(L.l[i], nm);
            if (h && h[strlen(nm)] == 0) {
                /* delete the bone block: from its begin to its end */
                int b = i;
                while (!strstr(L.l[b], "begin"))
                    b--;
                int e = i;
                while (!strstr(L.l[e], "end"))
                    e++;
                for (int k = e; k >= b; k--)
                    del_line(&L, k + 1);
                i = b - 1;
                continue;
            }
            /* and its mention in the hierarchy */
            char *w = strstr(L.l[i], bone);
            if (w && i > 300 && w[strlen(bone)] == 0 && w > L.l[i] && w[-1] == ' ')
                w[-1] = 0;
        }
        if (dof_from && !strcmp(L.l[i], dof_from)) {
            free(L.l[i]);
            L.l[i] = strdup(dof_to);
        }
    }
    char *out = join(&L, "\n", len);
    free_lines(&L);
    return out;
}

static void test_wrong_skeleton(void **state)
{
    fixture *f = *state;
    size_t alen, len;
    mr_err err = {0};
    mr_skel *s = NULL;
    char *buf = join(&f->base, "\n", &len);

    /* a skeleton without lthumb: the motion's frame 1 names it */
    char *a = asf_without("lthumb", NULL, NULL, &alen);
    assert_int_equal(asf_parse(a, alen, "07-nothumb.asf", &s, &err), 0);
    assert_int_equal(skel_find_bone(s, "lthumb"), -1);
    assert_int_equal(s->nbones, 30);
    bad_case c = {"skeleton lacks a bone", MR_ESKEL, find_bone_line(&f->base, 4, "lthumb"),
                  "bone 'lthumb' is not in skeleton '07-nothumb': the motion does not fit"};
    expect_bad(f, s, buf, len, &c);
    skel_destroy(s);
    free(a);

    /* a skeleton whose lfemur has two DOFs */
    a = asf_without(NULL, "    dof rx ry rz", "    dof rx ry", &alen);
    s = NULL;
    assert_int_equal(asf_parse(a, alen, "07-odd.asf", &s, &err), 0);
    assert_true(s->ndof < 62); /* every "    dof rx ry rz" bone lost one */
    assert_int_equal(s->bones[skel_find_bone(s, "lfemur")].ndof, 2);
    {
        mr_motion m;
        int rc = amc_parse(buf, len, "07_01.amc", s, 120, &m, &err);
        assert_int_equal(rc, MR_ESKEL);
        /* the first 3-DOF bone line of frame 1 is lowerback, line 6 */
        assert_int_equal(err.line, 6);
        assert_non_null(strstr(err.msg, "bone 'lowerback' has 3 values, its dof line in skeleton "
                                        "'07-odd' declares 2: the motion does not fit this skeleton"));
    }
    skel_destroy(s);
    free(a);

    /* a BVH skeleton */
    mr_skel *bs = NULL;
    mr_motion bm;
    assert_int_equal(bvh_load("data/cmu/bvh/131_01.bvh", &bs, &bm, &err), 0);
    bad_case c3 = {"bvh skeleton", MR_ESKEL, 0, "comes from a BVH file"};
    expect_bad(f, bs, buf, len, &c3);
    /* and the writer refuses BVH motions */
    char *out = NULL;
    size_t olen = 0;
    assert_int_equal(amc_format(&bm, &out, &olen, &err), MR_ESKEL);
    assert_null(out);
    motion_free(&bm);
    skel_destroy(bs);
    free(buf);
}

static void test_order_endings_radians_numbering(void **state)
{
    fixture *f = *state;
    const mr_skel *s = f->s07;
    int nd = s->ndof;
    mr_err err = {0};
    mr_motion ref, m;
    size_t len;
    char *buf = join(&f->base, "\n", &len);
    assert_int_equal(amc_parse(buf, len, "07_01.amc", s, 120, &ref, &err), 0);
    free(buf);

    /* bones of frame 2 in reverse order */
    lines L = copy_lines(&f->base);
    for (int a = 35, b = 63; a < b; a++, b--) {
        char *t = L.l[a - 1];
        L.l[a - 1] = L.l[b - 1];
        L.l[b - 1] = t;
    }
    buf = join(&L, "\n", &len);
    assert_int_equal(amc_parse(buf, len, "x.amc", s, 120, &m, &err), 0);
    assert_memory_equal(m.data, ref.data, sizeof(double) * 3 * (size_t)nd);
    motion_free(&m);
    free(buf);
    free_lines(&L);

    /* CRLF, and CR-only, line endings */
    const char *eols[] = {"\r\n", "\r"};
    for (int e = 0; e < 2; e++) {
        buf = join(&f->base, eols[e], &len);
        assert_int_equal(amc_parse(buf, len, "x.amc", s, 120, &m, &err), 0);
        assert_int_equal(m.nframes, 3);
        assert_memory_equal(m.data, ref.data, sizeof(double) * 3 * (size_t)nd);
        motion_free(&m);
        free(buf);
    }
    /* the error line is right with CRLF too */
    L = copy_lines(&f->base);
    set_line(&L, 64, "5");
    buf = join(&L, "\r\n", &len);
    assert_int_equal(amc_parse(buf, len, "x.amc", s, 120, &m, &err), MR_EFRAME);
    assert_int_equal(err.line, 64);
    free(buf);
    free_lines(&L);

    /* frames numbered from 5 */
    L = copy_lines(&f->base);
    set_line(&L, 4, "5");
    set_line(&L, 34, "6");
    set_line(&L, 64, "7");
    buf = join(&L, "\n", &len);
    assert_int_equal(amc_parse(buf, len, "x.amc", s, 0, &m, &err), 0);
    assert_int_equal(m.first_frame, 5);
    assert_true(m.fps == 120);
    assert_memory_equal(m.data, ref.data, sizeof(double) * 3 * (size_t)nd);
    motion_free(&m);
    free(buf);
    free_lines(&L);

    /* :RADIANS: write the same frames in radians, read back degrees */
    {
        size_t cap = 1 << 16, n = 0;
        char *t = malloc(cap);
        n += (size_t)snprintf(t + n, cap - n, ":FULLY-SPECIFIED\n:RADIANS\n");
        for (int fr = 0; fr < 3; fr++) {
            n += (size_t)snprintf(t + n, cap - n, "%d\n", fr + 1);
            for (int b = 0; b < s->nbones; b++) {
                const mr_bone *bn = &s->bones[b];
                if (!bn->ndof)
                    continue;
                n += (size_t)snprintf(t + n, cap - n, "%s", bn->name);
                for (int k = 0; k < bn->ndof; k++) {
                    double v = ref.data[fr * nd + bn->dof_offset + k];
                    if (skel_dof_is_rotation(bn->dof[k]))
                        v *= 3.14159265358979323846 / 180;
                    n += (size_t)snprintf(t + n, cap - n, " %.17g", v);
                }
                n += (size_t)snprintf(t + n, cap - n, "\n");
            }
        }
        assert_int_equal(amc_parse(t, n, "rad.amc", s, 120, &m, &err), 0);
        for (int i = 0; i < 3 * nd; i++)
            assert_true(fabs(m.data[i] - ref.data[i]) <= 1e-12 * (1 + fabs(ref.data[i])));
        motion_free(&m);
        free(t);
    }
    motion_free(&ref);
}

static void test_writer_round_trip(void **state)
{
    (void)state;
    static const char *const pairs[][2] = {
        {"data/cmu/subjects/07/07.asf", "data/cmu/subjects/07/07_01.amc"},
        {"data/cmu/subjects/135/135.asf", "data/cmu/subjects/135/135_06.amc"},
    };
    for (size_t i = 0; i < 2; i++) {
        mr_err err = {0};
        mr_skel *s = NULL;
        mr_motion a, b, c;
        assert_int_equal(asf_load(pairs[i][0], &s, &err), 0);
        assert_int_equal(amc_load(pairs[i][1], s, 120, &a, &err), 0);
        /* perturb to values with more digits than the file had */
        for (int k = 0; k < a.nframes * s->ndof; k++)
            a.data[k] += 1.234567890123e-3 * sin(k);
        char *t1 = NULL, *t2 = NULL, *t3 = NULL;
        size_t n1, n2, n3;
        assert_int_equal(amc_format(&a, &t1, &n1, &err), 0);
        assert_int_equal(amc_format(&a, &t2, &n2, &err), 0);
        assert_int_equal(n1, n2);
        assert_memory_equal(t1, t2, n1); /* writing twice: identical bytes */
        assert_int_equal(amc_parse(t1, n1, "w.amc", s, 120, &b, &err), 0);
        assert_int_equal(b.nframes, a.nframes);
        assert_int_equal(b.first_frame, 1);
        double worst = 0;
        for (int k = 0; k < a.nframes * s->ndof; k++) {
            double e = fabs(a.data[k] - b.data[k]), tol = 5e-6 * fabs(a.data[k]);
            if (e > tol)
                fail_msg("value %d: %.17g written as %.17g", k, a.data[k], b.data[k]);
            if (a.data[k] != 0 && e / fabs(a.data[k]) > worst)
                worst = e / fabs(a.data[k]);
        }
        assert_true(worst > 1e-8); /* the tolerance was really exercised */
        /* bones are listed in the file's own (CMU) order: frame 1 of the
         * output names the same bones in the same order as the input */
        {
            char *orig = NULL;
            size_t olen;
            assert_int_equal(fio_read_file(pairs[i][1], &orig, &olen, &err), 0);
            lines A = split_lines(orig, olen, 40), W = split_lines(t1, n1, 40);
            int ia = 0, iw = 0;
            while (strcmp(A.l[ia], "1"))
                ia++;
            while (strcmp(W.l[iw], "1"))
                iw++;
            for (int k = 1; k <= 29; k++) {
                size_t la = strcspn(A.l[ia + k], " "), lw = strcspn(W.l[iw + k], " ");
                assert_int_equal(la, lw);
                assert_memory_equal(A.l[ia + k], W.l[iw + k], la);
            }
            free_lines(&A);
            free_lines(&W);
            free(orig);
        }
        /* the re-parsed motion writes the same bytes again */
        assert_int_equal(amc_format(&b, &t3, &n3, &err), 0);
        assert_int_equal(n3, n1);
        assert_memory_equal(t3, t1, n1);
        /* amc_save writes the same bytes through a temp-and-rename */
        char path[512];
        snprintf(path, sizeof path, "%s/amc_rt_%zu.amc", tmpdir(), i);
        mr_err e2 = {0};
        fio_mkdirs(tmpdir(), &e2);
        assert_int_equal(amc_save(path, &a, &err), 0);
        assert_int_equal(amc_load(path, s, 120, &c, &err), 0);
        assert_memory_equal(c.data, b.data, sizeof(double) * (size_t)(a.nframes * s->ndof));
        free(t1);
        free(t2);
        free(t3);
        motion_free(&a);
        motion_free(&b);
        motion_free(&c);
        skel_destroy(s);
    }
}

static void test_not_nul_terminated(void **state)
{
    fixture *f = *state;
    size_t len;
    char *buf = join(&f->base, "\n", &len);
    /* cut in the middle of a number: the parser must stop at len */
    char *heap = malloc(len);
    memcpy(heap, buf, len);
    mr_motion m;
    mr_err err = {0};
    size_t cut = (size_t)(strstr(buf, "-16.8976") - buf) + 4; /* "ltoes -16." */
    assert_int_equal(amc_parse(heap, cut, "x.amc", f->s07, 120, &m, &err), 0);
    int lt = skel_find_bone(f->s07, "ltoes");
    assert_true(m.data[2 * f->s07->ndof + f->s07->bones[lt].dof_offset] == -16.0);
    motion_free(&m);
    free(heap);
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_vendored_file),
        cmocka_unit_test(test_values_land_by_dof_offset),
        cmocka_unit_test(test_malformed_table),
        cmocka_unit_test(test_wrong_skeleton),
        cmocka_unit_test(test_order_endings_radians_numbering),
        cmocka_unit_test(test_writer_round_trip),
        cmocka_unit_test(test_not_nul_terminated),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
