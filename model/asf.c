/* asf: Acclaim skeleton file parser (line based, from memory). */
#include "model/asf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/lex.h"
#include "core/path.h"

#define RAD2DEG (180.0 / 3.14159265358979323846)

typedef struct asf_state {
    const char *name;   /* for messages */
    mr_err *err;
    int line;           /* current 1-based line */
    mr_bone *bones;     /* bones[0] is the root */
    int *bone_line;     /* line where each bone began */
    int nbones, cap;
} asf_state;

static int is_ws(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

/* Next whitespace-separated token in [*q, le). */
static int next_tok(const char **q, const char *le, const char **ts, const char **te)
{
    const char *p = *q;
    while (p < le && is_ws(*p))
        p++;
    if (p >= le) {
        *q = p;
        return 0;
    }
    *ts = p;
    while (p < le && !is_ws(*p))
        p++;
    *te = p;
    *q = p;
    return 1;
}

static int tok_eq(const char *ts, const char *te, const char *w)
{
    size_t n = strlen(w);
    if ((size_t)(te - ts) != n)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char a = ts[i], b = w[i];
        if (a >= 'A' && a <= 'Z')
            a = (char)(a + 32);
        if (a != b)
            return 0;
    }
    return 1;
}

static char *tok_dup(const char *ts, const char *te)
{
    size_t n = (size_t)(te - ts);
    char *s = malloc(n + 1);
    if (s) {
        memcpy(s, ts, n);
        s[n] = 0;
    }
    return s;
}

/* Parses a whole token as a finite number. */
static int tok_num(asf_state *st, const char *ts, const char *te, double *v, const char *what)
{
    const char *e = lex_scan_double(ts, te, v);
    if (!e || e != te)
        return mr_err_set(st->err, MR_ENUMBER, st->name, st->line, "%s: '%.*s' is not a number",
                          what, (int)(te - ts > 40 ? 40 : te - ts), ts);
    if (!isfinite(*v))
        return mr_err_set(st->err, MR_ENONFINITE, st->name, st->line, "%s: value '%.*s' is not finite",
                          what, (int)(te - ts > 40 ? 40 : te - ts), ts);
    if (fabs(*v) > LEX_MAX_ABS && strcmp(what, "id") != 0) /* ids have their own check */
        return mr_err_set(st->err, MR_ERANGE, st->name, st->line,
                          "%s: value '%.*s' has an absurd magnitude (more than %g)", what,
                          (int)(te - ts > 40 ? 40 : te - ts), ts, LEX_MAX_ABS);
    return 0;
}

/* Reads exactly n numbers from the rest of the line. */
static int read_nums(asf_state *st, const char **q, const char *le, double *v, int n,
                     const char *what)
{
    const char *ts, *te;
    for (int i = 0; i < n; i++) {
        if (!next_tok(q, le, &ts, &te))
            return mr_err_set(st->err, MR_ECOUNT, st->name, st->line,
                              "%s needs %d values, found %d", what, n, i);
        int r = tok_num(st, ts, te, &v[i], what);
        if (r < 0)
            return r;
    }
    return 0;
}

static int no_more(asf_state *st, const char **q, const char *le, const char *what)
{
    const char *ts, *te;
    if (next_tok(q, le, &ts, &te))
        return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line,
                          "unexpected '%.*s' after %s", (int)(te - ts > 40 ? 40 : te - ts), ts, what);
    return 0;
}

static int parse_order(asf_state *st, const char *ts, const char *te, int order[3])
{
    if (te - ts != 3)
        goto bad;
    int seen = 0;
    for (int i = 0; i < 3; i++) {
        char c = ts[i];
        if (c >= 'a' && c <= 'z')
            c = (char)(c - 32);
        if (c < 'X' || c > 'Z')
            goto bad;
        order[i] = c - 'X';
        if (seen & (1 << order[i]))
            goto bad;
        seen |= 1 << order[i];
    }
    return 0;
bad:
    return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line,
                      "rotation order '%.*s' is not a permutation of XYZ",
                      (int)(te - ts > 40 ? 40 : te - ts), ts);
}

static int parse_dof(asf_state *st, const char *ts, const char *te, mr_dof *d)
{
    static const char *const names[] = {"rx", "ry", "rz", "tx", "ty", "tz", "l"};
    for (int i = 0; i < 7; i++)
        if (tok_eq(ts, te, names[i])) {
            *d = (mr_dof)i;
            return 0;
        }
    return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line, "unknown dof '%.*s'",
                      (int)(te - ts > 40 ? 40 : te - ts), ts);
}

/* Reads a dof list into b (no repeats, at most 7). */
static int read_dofs(asf_state *st, const char **q, const char *le, mr_bone *b)
{
    const char *ts, *te;
    b->ndof = 0;
    while (next_tok(q, le, &ts, &te)) {
        mr_dof d = MR_RX;
        int r = parse_dof(st, ts, te, &d);
        if (r < 0)
            return r;
        for (int k = 0; k < b->ndof; k++)
            if (b->dof[k] == d)
                return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line,
                                  "dof '%s' listed twice for bone '%s'", skel_dof_name(d),
                                  b->name ? b->name : "?");
        if (b->ndof >= 7)
            return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line, "more than 7 dofs");
        b->dof[b->ndof++] = d;
    }
    return 0;
}

/* Limits: "(min max)" pairs, any spacing, possibly several per line. Reads
 * the pairs on [*q, le) into b. */
static int read_limit_pairs(asf_state *st, const char *q, const char *le, mr_bone *b)
{
    for (;;) {
        while (q < le && is_ws(*q))
            q++;
        if (q >= le)
            return 0;
        if (*q != '(')
            return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line,
                              "expected '(' in limits of bone '%s'", b->name ? b->name : "?");
        q++;
        double v[2];
        for (int i = 0; i < 2; i++) {
            while (q < le && is_ws(*q))
                q++;
            const char *e = lex_scan_double(q, le, &v[i]);
            if (!e || (e < le && !is_ws(*e) && *e != ')'))
                return mr_err_set(st->err, MR_ENUMBER, st->name, st->line,
                                  "limits of bone '%s': not a number", b->name ? b->name : "?");
            if (isnan(v[i]))
                return mr_err_set(st->err, MR_ENONFINITE, st->name, st->line,
                                  "limits of bone '%s': NaN", b->name ? b->name : "?");
            q = e;
        }
        while (q < le && is_ws(*q))
            q++;
        if (q >= le || *q != ')')
            return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line,
                              "expected ')' in limits of bone '%s'", b->name ? b->name : "?");
        q++;
        if (b->nlimits >= 7)
            return mr_err_set(st->err, MR_ECOUNT, st->name, st->line,
                              "bone '%s' has more than 7 limit pairs", b->name ? b->name : "?");
        b->limits[b->nlimits][0] = v[0];
        b->limits[b->nlimits][1] = v[1];
        b->nlimits++;
    }
}

static int add_bone(asf_state *st)
{
    if (st->nbones == st->cap) {
        int ncap = st->cap ? st->cap * 2 : 32;
        mr_bone *nb = realloc(st->bones, sizeof(mr_bone) * (size_t)ncap);
        if (!nb)
            return mr_err_set(st->err, MR_ENOMEM, st->name, st->line, "out of memory");
        st->bones = nb;
        int *nl = realloc(st->bone_line, sizeof(int) * (size_t)ncap);
        if (!nl)
            return mr_err_set(st->err, MR_ENOMEM, st->name, st->line, "out of memory");
        st->bone_line = nl;
        st->cap = ncap;
    }
    mr_bone *b = &st->bones[st->nbones];
    memset(b, 0, sizeof *b);
    b->parent = -1;
    b->axis_order[0] = 0;
    b->axis_order[1] = 1;
    b->axis_order[2] = 2;
    st->bone_line[st->nbones] = st->line;
    st->nbones++;
    return 0;
}

static int find_in(const asf_state *st, const char *ts, const char *te)
{
    size_t n = (size_t)(te - ts);
    for (int i = 0; i < st->nbones; i++)
        if (st->bones[i].name && strlen(st->bones[i].name) == n && memcmp(st->bones[i].name, ts, n) == 0)
            return i;
    return -1;
}

enum { SEC_NONE, SEC_UNITS, SEC_DOC, SEC_ROOT, SEC_BONEDATA, SEC_HIER, SEC_OTHER };

static int append_doc(char **doc, size_t *dlen, const char *ls, const char *le)
{
    while (ls < le && is_ws(*ls))
        ls++;
    while (le > ls && is_ws(le[-1]))
        le--;
    size_t n = (size_t)(le - ls);
    char *nd = realloc(*doc, *dlen + n + 2);
    if (!nd)
        return -1;
    if (*dlen)
        nd[(*dlen)++] = '\n';
    memcpy(nd + *dlen, ls, n);
    *dlen += n;
    nd[*dlen] = 0;
    *doc = nd;
    return 0;
}

int asf_parse(const char *buf, size_t len, const char *name, mr_skel **out, mr_err *err)
{
    int ret = 0;
    asf_state st = {0};
    mr_skel *s = NULL;
    char *doc = NULL;
    size_t dlen = 0;
    int sec = SEC_NONE, in_bone = 0, in_hier = 0, hier_done = 0, in_limits = 0;
    int saw_root = 0, saw_bonedata = 0, radians = 0;
    int *order = NULL, *emitted = NULL, *newidx = NULL;
    const char *p, *end, *ls, *le;

    if (out)
        *out = NULL;
    if (!name)
        name = "<asf>";
    st.name = name;
    st.err = err;
    if (!out || (!buf && len))
        return mr_err_set(err, MR_EARG, name, 0, "asf_parse: NULL argument");
    if ((ret = lex_check_text(buf, len, name, "an ASF", err)) < 0)
        return ret;
    s = calloc(1, sizeof *s);
    if (!s)
        return mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
    s->mass = 1;
    s->length_unit = 1;
    if ((ret = add_bone(&st)) < 0)
        goto fail;
    st.bones[0].name = strdup("root");
    if (!st.bones[0].name) {
        ret = mr_err_set(err, MR_ENOMEM, name, 0, "out of memory");
        goto fail;
    }

    p = buf;
    end = buf + len;
    while (lex_next_line(&p, end, &ls, &le)) {
        const char *q, *ts, *te;
        st.line++;
        /* '#' starts a comment everywhere except inside :documentation */
        if (sec != SEC_DOC || (ls < le && *ls == '#')) {
            const char *h = memchr(ls, '#', (size_t)(le - ls));
            if (h)
                le = h;
        }
        q = ls;
        if (!next_tok(&q, le, &ts, &te))
            continue;
        if (*ts == ':') {
            if (in_bone) {
                ret = mr_err_set(err, MR_ETRUNC, name, st.line,
                                 "section '%.*s' starts inside a bone block (missing 'end')",
                                 (int)(te - ts > 40 ? 40 : te - ts), ts);
                goto fail;
            }
            in_limits = 0;
            if (tok_eq(ts, te, ":version")) {
                sec = SEC_NONE;
                if (next_tok(&q, le, &ts, &te)) {
                    free(s->version);
                    if (!(s->version = tok_dup(ts, te)))
                        goto nomem;
                }
            } else if (tok_eq(ts, te, ":name")) {
                sec = SEC_NONE;
                if (next_tok(&q, le, &ts, &te)) {
                    free(s->asf_name);
                    if (!(s->asf_name = tok_dup(ts, te)))
                        goto nomem;
                }
            } else if (tok_eq(ts, te, ":units")) {
                sec = SEC_UNITS;
            } else if (tok_eq(ts, te, ":documentation")) {
                sec = SEC_DOC;
                if (next_tok(&q, le, &ts, &te) && append_doc(&doc, &dlen, ts, le) < 0)
                    goto nomem;
                continue;
            } else if (tok_eq(ts, te, ":root")) {
                sec = SEC_ROOT;
                saw_root = 1;
            } else if (tok_eq(ts, te, ":bonedata")) {
                sec = SEC_BONEDATA;
                saw_bonedata = 1;
            } else if (tok_eq(ts, te, ":hierarchy")) {
                sec = SEC_HIER;
            } else {
                sec = SEC_OTHER; /* e.g. :skin: ignored */
                continue;
            }
            /* keys may follow the section keyword on the same line */
            if (sec != SEC_UNITS && sec != SEC_ROOT)
                continue;
            if (!next_tok(&q, le, &ts, &te))
                continue;
        }
        switch (sec) {
        case SEC_NONE:
            ret = mr_err_set(err, MR_ESYNTAX, name, st.line, "'%.*s' outside any section",
                             (int)(te - ts > 40 ? 40 : te - ts), ts);
            goto fail;
        case SEC_OTHER:
            break;
        case SEC_DOC:
            if (append_doc(&doc, &dlen, ls, le) < 0)
                goto nomem;
            break;
        case SEC_UNITS:
            do {
                double v;
                const char *ks = ts, *ke = te;
                if (!next_tok(&q, le, &ts, &te)) {
                    ret = mr_err_set(err, MR_ESYNTAX, name, st.line, "units '%.*s' has no value",
                                     (int)(ke - ks > 40 ? 40 : ke - ks), ks);
                    goto fail;
                }
                if (tok_eq(ks, ke, "angle")) {
                    if (tok_eq(ts, te, "deg"))
                        radians = 0;
                    else if (tok_eq(ts, te, "rad"))
                        radians = 1;
                    else {
                        ret = mr_err_set(err, MR_ESYNTAX, name, st.line,
                                         "angle unit '%.*s' is neither deg nor rad",
                                         (int)(te - ts > 40 ? 40 : te - ts), ts);
                        goto fail;
                    }
                } else if (tok_eq(ks, ke, "mass") || tok_eq(ks, ke, "length")) {
                    if ((ret = tok_num(&st, ts, te, &v, "units")) < 0)
                        goto fail;
                    if (tok_eq(ks, ke, "length")) {
                        if (!(v > 0)) {
                            ret = mr_err_set(err, MR_ERANGE, name, st.line,
                                             "units length must be positive, got %g", v);
                            goto fail;
                        }
                        s->length_unit = v;
                    } else {
                        s->mass = v;
                    }
                } /* other unit keys are ignored */
            } while (next_tok(&q, le, &ts, &te));
            break;
        case SEC_ROOT: {
            mr_bone *r = &st.bones[0];
            do {
                if (tok_eq(ts, te, "order")) {
                    r->ndof = 0;
                    if ((ret = read_dofs(&st, &q, le, r)) < 0)
                        goto fail;
                } else if (tok_eq(ts, te, "axis")) {
                    if (!next_tok(&q, le, &ts, &te)) {
                        ret = mr_err_set(err, MR_ESYNTAX, name, st.line, "root axis has no order");
                        goto fail;
                    }
                    if ((ret = parse_order(&st, ts, te, r->axis_order)) < 0)
                        goto fail;
                } else if (tok_eq(ts, te, "position")) {
                    if ((ret = read_nums(&st, &q, le, s->root_position, 3, "root position")) < 0)
                        goto fail;
                } else if (tok_eq(ts, te, "orientation")) {
                    if ((ret = read_nums(&st, &q, le, s->root_orientation, 3, "root orientation")) < 0)
                        goto fail;
                } else {
                    ret = mr_err_set(err, MR_ESYNTAX, name, st.line, "unknown :root key '%.*s'",
                                     (int)(te - ts > 40 ? 40 : te - ts), ts);
                    goto fail;
                }
            } while (next_tok(&q, le, &ts, &te));
            break;
        }
        case SEC_BONEDATA: {
            if (!in_bone) {
                if (!tok_eq(ts, te, "begin")) {
                    ret = mr_err_set(err, MR_ESYNTAX, name, st.line,
                                     "expected 'begin' in :bonedata, found '%.*s'",
                                     (int)(te - ts > 40 ? 40 : te - ts), ts);
                    goto fail;
                }
                if ((ret = add_bone(&st)) < 0)
                    goto fail;
                in_bone = 1;
                in_limits = 0;
                if ((ret = no_more(&st, &q, le, "begin")) < 0)
                    goto fail;
                break;
            }
            mr_bone *b = &st.bones[st.nbones - 1];
            if (in_limits && *ts == '(') {
                if ((ret = read_limit_pairs(&st, ts, le, b)) < 0)
                    goto fail;
                break;
            }
            in_limits = 0;
            if (tok_eq(ts, te, "end")) {
                if (!b->name) {
                    ret = mr_err_set(err, MR_ESYNTAX, name, st.line, "bone block without a name");
                    goto fail;
                }
                in_bone = 0;
            } else if (tok_eq(ts, te, "id")) {
                double v;
                if ((ret = read_nums(&st, &q, le, &v, 1, "id")) < 0)
                    goto fail;
                if (v != floor(v) || v < -2147483647.0 || v > 2147483647.0) {
                    ret = mr_err_set(err, MR_ERANGE, name, st.line, "bone id %g is not an integer id", v);
                    goto fail;
                }
                b->id = (int)v;
            } else if (tok_eq(ts, te, "name")) {
                if (!next_tok(&q, le, &ts, &te)) {
                    ret = mr_err_set(err, MR_ESYNTAX, name, st.line, "name without a value");
                    goto fail;
                }
                if (find_in(&st, ts, te) >= 0) {
                    ret = mr_err_set(err, MR_EDUPBONE, name, st.line, "bone '%.*s' defined twice",
                                     (int)(te - ts > 60 ? 60 : te - ts), ts);
                    goto fail;
                }
                free(b->name);
                b->name = tok_dup(ts, te);
                if (!b->name)
                    goto nomem;
            } else if (tok_eq(ts, te, "direction")) {
                if ((ret = read_nums(&st, &q, le, b->dir, 3, "direction")) < 0)
                    goto fail;
            } else if (tok_eq(ts, te, "length")) {
                if ((ret = read_nums(&st, &q, le, &b->length, 1, "length")) < 0)
                    goto fail;
            } else if (tok_eq(ts, te, "axis")) {
                if ((ret = read_nums(&st, &q, le, b->axis, 3, "axis")) < 0)
                    goto fail;
                if (next_tok(&q, le, &ts, &te) && (ret = parse_order(&st, ts, te, b->axis_order)) < 0)
                    goto fail;
            } else if (tok_eq(ts, te, "dof")) {
                if ((ret = read_dofs(&st, &q, le, b)) < 0)
                    goto fail;
            } else if (tok_eq(ts, te, "limits")) {
                in_limits = 1;
                b->nlimits = 0;
                if ((ret = read_limit_pairs(&st, q, le, b)) < 0)
                    goto fail;
            } else if (tok_eq(ts, te, "bodymass") || tok_eq(ts, te, "cofmass")) {
                /* not used */
            } else {
                ret = mr_err_set(err, MR_ESYNTAX, name, st.line, "unknown bone key '%.*s'",
                                 (int)(te - ts > 40 ? 40 : te - ts), ts);
                goto fail;
            }
            if (!in_limits && !tok_eq(ts, te, "axis") && (ret = no_more(&st, &q, le, "bone key")) < 0)
                goto fail;
            break;
        }
        case SEC_HIER: {
            if (!in_hier) {
                if (hier_done || !tok_eq(ts, te, "begin")) {
                    ret = mr_err_set(err, MR_ESYNTAX, name, st.line,
                                     "expected 'begin' in :hierarchy, found '%.*s'",
                                     (int)(te - ts > 40 ? 40 : te - ts), ts);
                    goto fail;
                }
                in_hier = 1;
                break;
            }
            if (tok_eq(ts, te, "end")) {
                in_hier = 0;
                hier_done = 1;
                break;
            }
            int par = find_in(&st, ts, te);
            if (par < 0) {
                ret = mr_err_set(err, MR_EUNKBONE, name, st.line,
                                 "hierarchy names unknown bone '%.*s'",
                                 (int)(te - ts > 60 ? 60 : te - ts), ts);
                goto fail;
            }
            int nchild = 0;
            while (next_tok(&q, le, &ts, &te)) {
                int c = find_in(&st, ts, te);
                if (c < 0) {
                    ret = mr_err_set(err, MR_EUNKBONE, name, st.line,
                                     "hierarchy names unknown bone '%.*s'",
                                     (int)(te - ts > 60 ? 60 : te - ts), ts);
                    goto fail;
                }
                if (c == 0 || c == par) {
                    ret = mr_err_set(err, MR_ESKEL, name, st.line,
                                     "bone '%s' cannot be a child of '%s'", st.bones[c].name,
                                     st.bones[par].name);
                    goto fail;
                }
                if (st.bones[c].parent >= 0) {
                    ret = mr_err_set(err, MR_EDUPBONE, name, st.line,
                                     "bone '%s' is given a second parent", st.bones[c].name);
                    goto fail;
                }
                st.bones[c].parent = par;
                nchild++;
            }
            if (!nchild) {
                ret = mr_err_set(err, MR_ESYNTAX, name, st.line, "hierarchy line without children");
                goto fail;
            }
            break;
        }
        }
    }
    if (in_bone) {
        ret = mr_err_set(err, MR_ETRUNC, name, st.line, "input ends inside a bone block");
        goto fail;
    }
    if (in_hier) {
        ret = mr_err_set(err, MR_ETRUNC, name, st.line, "input ends inside :hierarchy");
        goto fail;
    }
    if (!saw_root && !saw_bonedata) {
        ret = mr_err_set(err, MR_ESYNTAX, name, st.line ? 1 : 0,
                         "no :root or :bonedata section: not an ASF file");
        goto fail;
    }
    if (st.nbones < 2) {
        ret = mr_err_set(err, MR_ETRUNC, name, st.line,
                         "no bones: the :bonedata section is %s (truncated file?)",
                         saw_bonedata ? "empty" : "missing");
        goto fail;
    }

    /* Order bones so parents come first (stable: :bonedata order kept). */
    order = malloc(sizeof(int) * (size_t)st.nbones);
    emitted = calloc((size_t)st.nbones, sizeof(int));
    newidx = malloc(sizeof(int) * (size_t)st.nbones);
    if (!order || !emitted || !newidx)
        goto nomem;
    for (int i = 1; i < st.nbones; i++)
        if (st.bones[i].parent < 0) {
            ret = mr_err_set(err, MR_ESKEL, name, st.bone_line[i],
                             "bone '%s' has no parent in :hierarchy", st.bones[i].name);
            goto fail;
        }
    {
        int n = 0;
        order[n++] = 0;
        emitted[0] = 1;
        newidx[0] = 0;
        while (n < st.nbones) {
            int progress = 0;
            for (int i = 1; i < st.nbones; i++)
                if (!emitted[i] && emitted[st.bones[i].parent]) {
                    emitted[i] = 1;
                    newidx[i] = n;
                    order[n++] = i;
                    progress = 1;
                }
            if (!progress) {
                for (int i = 1; i < st.nbones; i++)
                    if (!emitted[i]) {
                        ret = mr_err_set(err, MR_ESKEL, name, st.bone_line[i],
                                         "bone '%s' is in a parent cycle", st.bones[i].name);
                        goto fail;
                    }
            }
        }
    }
    s->bones = malloc(sizeof(mr_bone) * (size_t)st.nbones);
    if (!s->bones)
        goto nomem;
    for (int k = 0; k < st.nbones; k++) {
        s->bones[k] = st.bones[order[k]];
        if (k > 0)
            s->bones[k].parent = newidx[s->bones[k].parent];
    }
    s->nbones = st.nbones;
    free(st.bones);
    st.bones = NULL;
    st.nbones = 0;

    /* Root axis: C from orientation in the root axis order. */
    memcpy(s->bones[0].axis, s->root_orientation, sizeof s->root_orientation);
    s->bones[0].id = 0;
    s->bones[0].length = 0;
    if (radians) {
        s->file_radians = 1;
        for (int i = 0; i < s->nbones; i++) {
            mr_bone *b = &s->bones[i];
            for (int a = 0; a < 3; a++)
                b->axis[a] *= RAD2DEG;
            for (int k = 0; k < b->nlimits && k < b->ndof; k++)
                if (skel_dof_is_rotation(b->dof[k])) {
                    b->limits[k][0] *= RAD2DEG;
                    b->limits[k][1] *= RAD2DEG;
                }
        }
        for (int a = 0; a < 3; a++)
            s->root_orientation[a] *= RAD2DEG;
    }
    s->cm_per_unit = 2.54 / s->length_unit;
    s->documentation = doc;
    doc = NULL;
    s->name = path_stem(name);
    if (!s->name)
        goto nomem;
    if ((ret = skel_finalize(s, name, err)) < 0)
        goto fail;
    free(order);
    free(emitted);
    free(newidx);
    free(st.bone_line);
    *out = s;
    return 0;
nomem:
    ret = mr_err_set(err, MR_ENOMEM, name, st.line, "out of memory");
fail:
    for (int i = 0; i < st.nbones; i++)
        free(st.bones[i].name);
    free(st.bones);
    free(st.bone_line);
    free(order);
    free(emitted);
    free(newidx);
    free(doc);
    skel_destroy(s);
    return ret;
}

int asf_load(const char *path, mr_skel **out, mr_err *err)
{
    char *buf = NULL;
    size_t len = 0;
    if (out)
        *out = NULL;
    int ret = fio_read_file(path, &buf, &len, err);
    if (ret < 0)
        return ret;
    ret = asf_parse(buf, len, path, out, err);
    free(buf);
    return ret;
}
