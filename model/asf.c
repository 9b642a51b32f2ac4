/* asf: Acclaim skeleton file parser, line by line from memory: a driver
 * (asf_parse) feeds each line to the reader of the current section
 * (:version, :name, :units, :documentation, :root, :bonedata, :hierarchy),
 * then orders the bones parents first and finishes the skeleton. */
#include "model/asf.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/lex.h"
#include "core/path.h"
#include "core/strmap.h"
#include "core/vec.h"

#define RAD2DEG (180.0 / 3.14159265358979323846)

enum { SEC_NONE, SEC_UNITS, SEC_DOC, SEC_ROOT, SEC_BONEDATA, SEC_HIER, SEC_OTHER };

typedef struct asf_state {
    const char *name;   /* for messages */
    mr_err *err;
    int line;           /* current 1-based line */
    mr_skel *s;         /* the skeleton being filled; its bones come at the end */
    mr_bone *bones;     /* bones[0] is the root, then :bonedata order */
    int *bone_line;     /* line where each bone began */
    int nbones, cap, line_cap;
    strmap names;       /* bone name -> index in bones (see find_in) */
    char *doc;          /* :documentation lines joined with '\n' (NUL-terminated) */
    int doc_len, doc_cap;
    int sec;            /* SEC_* of the section being read */
    int in_bone;        /* inside a bonedata begin ... end block */
    int in_limits;      /* the last bone key was limits: "(min max)" lines may follow */
    int in_hier, hier_done;
    int saw_root, saw_bonedata, radians;
} asf_state;

/* One line, its '#' comment cut, with a read position and the current word. */
typedef struct asf_line {
    const char *ls, *le;
    const char *q;
    const char *ts, *te;
} asf_line;

static int next_word(asf_line *l)
{
    return lex_word(&l->q, l->le, &l->ts, &l->te);
}

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static int fail(asf_state *st, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int r = mr_err_setv(st->err, code, st->name, st->line, fmt, ap);
    va_end(ap);
    return r;
}

static int nomem(asf_state *st)
{
    return fail(st, MR_ENOMEM, "out of memory");
}

static const char *bname(const mr_bone *b)
{
    return b->name ? b->name : "?";
}

/* ---- values ------------------------------------------------------------- */

/* Parses the current word as a finite number, bounded by LEX_MAX_ABS except
 * for an id (which has its own check). */
static int word_num(asf_state *st, const asf_line *l, double *v, const char *what)
{
    if (lex_word_double(l->ts, l->te, v) < 0)
        return lex_err_number(st->err, st->name, st->line, l->ts, l->te, "%s", what);
    if (!isfinite(*v))
        return fail(st, MR_ENONFINITE, "%s: value '%.*s' is not finite", what,
                    LEX_TOKF(l->ts, l->te));
    if (fabs(*v) > LEX_MAX_ABS && strcmp(what, "id") != 0)
        return fail(st, MR_ERANGE, "%s: value '%.*s' has an absurd magnitude (more than %g)", what,
                    LEX_TOKF(l->ts, l->te), LEX_MAX_ABS);
    return 0;
}

/* Reads exactly n numbers from the rest of the line. */
static int read_nums(asf_state *st, asf_line *l, double *v, int n, const char *what)
{
    for (int i = 0; i < n; i++) {
        if (!next_word(l))
            return fail(st, MR_ECOUNT, "%s needs %d values, found %d", what, n, i);
        int r = word_num(st, l, &v[i], what);
        if (r < 0)
            return r;
    }
    return 0;
}

static int no_more(asf_state *st, asf_line *l, const char *what)
{
    if (next_word(l))
        return fail(st, MR_ESYNTAX, "unexpected '%.*s' after %s", LEX_TOKF(l->ts, l->te), what);
    return 0;
}

/* An axis order word such as XYZ or zyx into order[0..2]. */
static int parse_order(asf_state *st, const char *ts, const char *te, int order[3])
{
    if (skel_order_parse(ts, te, order) < 0)
        return fail(st, MR_ESYNTAX, "rotation order '%.*s' is not a permutation of XYZ",
                    LEX_TOKF(ts, te));
    return 0;
}

/* Reads a dof list (rx ry rz tx ty tz l, no repeats) into b. */
static int read_dofs(asf_state *st, asf_line *l, mr_bone *b)
{
    b->ndof = 0;
    while (next_word(l)) {
        int d = skel_dof_parse(l->ts, l->te);
        if (d < 0)
            return fail(st, MR_ESYNTAX, "unknown dof '%.*s'", LEX_TOKF(l->ts, l->te));
        for (int k = 0; k < b->ndof; k++)
            if (b->dof[k] == (mr_dof)d)
                return fail(st, MR_ESYNTAX, "dof '%s' listed twice for bone '%s'",
                            skel_dof_name((mr_dof)d), bname(b));
        if (b->ndof >= 7)
            return fail(st, MR_ESYNTAX, "more than 7 dofs");
        b->dof[b->ndof++] = (mr_dof)d;
    }
    return 0;
}

/* One number of a limit pair at *q, ending at a blank, ')' or the line end. */
static int limit_value(asf_state *st, const char **q, const char *le, const mr_bone *b, double *v)
{
    const char *p = lex_skip_blanks(*q, le);
    const char *e = lex_scan_double(p, le, v);
    if (!e || (e < le && !lex_is_blank(*e) && *e != ')'))
        return fail(st, MR_ENUMBER, "limits of bone '%s': not a number", bname(b));
    if (isnan(*v))
        return fail(st, MR_ENONFINITE, "limits of bone '%s': NaN", bname(b));
    *q = e;
    return 0;
}

/* Limits: "(min max)" pairs, any spacing, possibly several per line. Reads
 * the pairs on [q, le) into b. */
static int read_limit_pairs(asf_state *st, const char *q, const char *le, mr_bone *b)
{
    for (;;) {
        q = lex_skip_blanks(q, le);
        if (q >= le)
            return 0;
        if (*q != '(')
            return fail(st, MR_ESYNTAX, "expected '(' in limits of bone '%s'", bname(b));
        q++;
        double v[2];
        int r;
        if ((r = limit_value(st, &q, le, b, &v[0])) < 0 || (r = limit_value(st, &q, le, b, &v[1])) < 0)
            return r;
        q = lex_skip_blanks(q, le);
        if (q >= le || *q != ')')
            return fail(st, MR_ESYNTAX, "expected ')' in limits of bone '%s'", bname(b));
        q++;
        if (b->nlimits >= 7)
            return fail(st, MR_ECOUNT, "bone '%s' has more than 7 limit pairs", bname(b));
        b->limits[b->nlimits][0] = v[0];
        b->limits[b->nlimits][1] = v[1];
        b->nlimits++;
    }
}

/* ---- bones -------------------------------------------------------------- */

/* A new bone begun on the current line. */
static int add_bone(asf_state *st)
{
    int n = st->nbones;
    if (skel_bone_push(&st->bones, &st->nbones, &st->cap) < 0 ||
        vec_reserve(&st->bone_line, &st->line_cap, st->nbones, sizeof *st->bone_line) < 0)
        return nomem(st);
    st->bone_line[n] = st->line;
    return 0;
}

static int find_in(const asf_state *st, const char *ts, const char *te)
{
    return strmap_get(&st->names, ts, (size_t)(te - ts));
}

/* Names bone i [ts, te). A second "name" line renames the bone: its old
 * name is forgotten (mapped to -1), as if it had never been read. */
static int set_name(asf_state *st, int i, const char *ts, const char *te)
{
    char *nm = lex_dup(ts, te), *old = st->bones[i].name;
    if (!nm || strmap_put(&st->names, ts, (size_t)(te - ts), i) < 0 ||
        (old && strmap_put(&st->names, old, strlen(old), -1) < 0)) {
        free(nm);
        return nomem(st);
    }
    free(old);
    st->bones[i].name = nm;
    return 0;
}

/* ---- :documentation ----------------------------------------------------- */

/* Appends [ls, le), trimmed, as one more line of the documentation. */
static int append_doc(asf_state *st, const char *ls, const char *le)
{
    ls = lex_skip_blanks(ls, le);
    while (le > ls && lex_is_blank(le[-1]))
        le--;
    if ((size_t)(le - ls) > (size_t)(INT_MAX - 2 - st->doc_len))
        return nomem(st);
    int n = (int)(le - ls);
    if (vec_reserve(&st->doc, &st->doc_cap, st->doc_len + n + 2, 1) < 0)
        return nomem(st);
    if (st->doc_len)
        st->doc[st->doc_len++] = '\n';
    memcpy(st->doc + st->doc_len, ls, (size_t)n);
    st->doc_len += n;
    st->doc[st->doc_len] = 0;
    return 0;
}

/* ---- :units and :root --------------------------------------------------- */

/* "mass m", "length l" and "angle deg|rad" pairs; other keys are ignored. */
static int sec_units(asf_state *st, asf_line *l)
{
    do {
        const char *ks = l->ts, *ke = l->te;
        double v;
        int r;
        if (!next_word(l))
            return fail(st, MR_ESYNTAX, "units '%.*s' has no value", LEX_TOKF(ks, ke));
        if (lex_ieq(ks, ke, "angle")) {
            if (lex_ieq(l->ts, l->te, "deg"))
                st->radians = 0;
            else if (lex_ieq(l->ts, l->te, "rad"))
                st->radians = 1;
            else
                return fail(st, MR_ESYNTAX, "angle unit '%.*s' is neither deg nor rad",
                            LEX_TOKF(l->ts, l->te));
        } else if (lex_ieq(ks, ke, "mass") || lex_ieq(ks, ke, "length")) {
            if ((r = word_num(st, l, &v, "units")) < 0)
                return r;
            if (lex_ieq(ks, ke, "length")) {
                if (!(v > 0))
                    return fail(st, MR_ERANGE, "units length must be positive, got %g", v);
                st->s->length_unit = v;
            } else {
                st->s->mass = v;
            }
        }
    } while (next_word(l));
    return 0;
}

/* "order <dofs>", "axis <XYZ>", "position x y z", "orientation x y z". */
static int sec_root(asf_state *st, asf_line *l)
{
    mr_bone *r = &st->bones[0];
    int ret = 0;
    do {
        if (lex_ieq(l->ts, l->te, "order")) {
            r->ndof = 0;
            ret = read_dofs(st, l, r);
        } else if (lex_ieq(l->ts, l->te, "axis")) {
            if (!next_word(l))
                return fail(st, MR_ESYNTAX, "root axis has no order");
            ret = parse_order(st, l->ts, l->te, r->axis_order);
        } else if (lex_ieq(l->ts, l->te, "position")) {
            ret = read_nums(st, l, st->s->root_position, 3, "root position");
        } else if (lex_ieq(l->ts, l->te, "orientation")) {
            ret = read_nums(st, l, st->s->root_orientation, 3, "root orientation");
        } else {
            return fail(st, MR_ESYNTAX, "unknown :root key '%.*s'", LEX_TOKF(l->ts, l->te));
        }
        if (ret < 0)
            return ret;
    } while (next_word(l));
    return 0;
}

/* ---- :bonedata: one key of a bone block per line ------------------------ */

static int bone_id(asf_state *st, asf_line *l, mr_bone *b)
{
    double v;
    int r = read_nums(st, l, &v, 1, "id");
    if (r < 0)
        return r;
    if (v != floor(v) || v < -2147483647.0 || v > 2147483647.0)
        return fail(st, MR_ERANGE, "bone id %g is not an integer id", v);
    b->id = (int)v;
    return 0;
}

static int bone_name(asf_state *st, asf_line *l, mr_bone *b)
{
    if (!next_word(l))
        return fail(st, MR_ESYNTAX, "name without a value");
    if (find_in(st, l->ts, l->te) >= 0)
        return fail(st, MR_EDUPBONE, "bone '%.*s' defined twice", LEX_TOKF_N(l->ts, l->te, 60));
    return set_name(st, (int)(b - st->bones), l->ts, l->te);
}

/* One key line of a bone block (the key is the current word). Nothing may
 * follow a key's values, except after limits: "limits (min max) ..." takes
 * pairs to the end of the line, and on the lines that follow while they
 * start with '('. */
static int bone_key(asf_state *st, asf_line *l, mr_bone *b)
{
    const char *ts = l->ts, *te = l->te;
    int r = 0;
    if (lex_ieq(ts, te, "end")) {
        if (!b->name)
            return fail(st, MR_ESYNTAX, "bone block without a name");
        st->in_bone = 0;
    } else if (lex_ieq(ts, te, "id")) {
        r = bone_id(st, l, b);
    } else if (lex_ieq(ts, te, "name")) {
        r = bone_name(st, l, b);
        if (r == 0 && lex_ieq(l->ts, l->te, "axis"))
            return 0; /* the rest of a "name axis" line is not checked (kept as it was) */
    } else if (lex_ieq(ts, te, "direction")) {
        r = read_nums(st, l, b->dir, 3, "direction");
    } else if (lex_ieq(ts, te, "length")) {
        r = read_nums(st, l, &b->length, 1, "length");
    } else if (lex_ieq(ts, te, "axis")) { /* "axis x y z [XYZ]" */
        if ((r = read_nums(st, l, b->axis, 3, "axis")) == 0 && next_word(l))
            r = parse_order(st, l->ts, l->te, b->axis_order);
    } else if (lex_ieq(ts, te, "dof")) {
        r = read_dofs(st, l, b);
    } else if (lex_ieq(ts, te, "limits")) {
        st->in_limits = 1;
        b->nlimits = 0;
        return read_limit_pairs(st, l->q, l->le, b);
    } else if (!lex_ieq(ts, te, "bodymass") && !lex_ieq(ts, te, "cofmass")) { /* those: unused */
        return fail(st, MR_ESYNTAX, "unknown bone key '%.*s'", LEX_TOKF(ts, te));
    }
    return r < 0 ? r : no_more(st, l, "bone key");
}

/* "begin" opens a bone block; inside it, one key per line or limit pairs. */
static int sec_bonedata(asf_state *st, asf_line *l)
{
    int r;
    if (!st->in_bone) {
        if (!lex_ieq(l->ts, l->te, "begin"))
            return fail(st, MR_ESYNTAX, "expected 'begin' in :bonedata, found '%.*s'",
                        LEX_TOKF(l->ts, l->te));
        if ((r = add_bone(st)) < 0)
            return r;
        st->in_bone = 1;
        st->in_limits = 0;
        return no_more(st, l, "begin");
    }
    mr_bone *b = &st->bones[st->nbones - 1];
    if (st->in_limits && *l->ts == '(')
        return read_limit_pairs(st, l->ts, l->le, b);
    st->in_limits = 0;
    return bone_key(st, l, b);
}

/* ---- :hierarchy --------------------------------------------------------- */

/* A known bone named by the current word, or the MR_EUNKBONE error. */
static int hier_bone(asf_state *st, const asf_line *l)
{
    int i = find_in(st, l->ts, l->te);
    if (i < 0)
        return fail(st, MR_EUNKBONE, "hierarchy names unknown bone '%.*s'",
                    LEX_TOKF_N(l->ts, l->te, 60));
    return i;
}

/* "begin", "end", or "parent child child ...". */
static int sec_hierarchy(asf_state *st, asf_line *l)
{
    if (!st->in_hier) {
        if (st->hier_done || !lex_ieq(l->ts, l->te, "begin"))
            return fail(st, MR_ESYNTAX, "expected 'begin' in :hierarchy, found '%.*s'",
                        LEX_TOKF(l->ts, l->te));
        st->in_hier = 1;
        return 0;
    }
    if (lex_ieq(l->ts, l->te, "end")) {
        st->in_hier = 0;
        st->hier_done = 1;
        return 0;
    }
    int par = hier_bone(st, l), nchild = 0;
    if (par < 0)
        return par;
    while (next_word(l)) {
        int c = hier_bone(st, l);
        if (c < 0)
            return c;
        if (c == 0 || c == par)
            return fail(st, MR_ESKEL, "bone '%s' cannot be a child of '%s'", st->bones[c].name,
                        st->bones[par].name);
        if (st->bones[c].parent >= 0)
            return fail(st, MR_EDUPBONE, "bone '%s' is given a second parent", st->bones[c].name);
        st->bones[c].parent = par;
        nchild++;
    }
    if (!nchild)
        return fail(st, MR_ESYNTAX, "hierarchy line without children");
    return 0;
}

/* ---- section keywords and the line driver ------------------------------- */

/* A line starting with ':' (the current word): switches section. Returns 1
 * when keys may follow on the same line (:units, :root), 0 when the line is
 * done, or an error. */
static int section_start(asf_state *st, asf_line *l)
{
    static const char *const kw[] = {":version", ":name",      ":units",    ":documentation",
                                     ":root",    ":bonedata", ":hierarchy"};
    static const int sec[] = {SEC_NONE, SEC_NONE, SEC_UNITS, SEC_DOC, SEC_ROOT, SEC_BONEDATA, SEC_HIER};
    if (st->in_bone)
        return fail(st, MR_ETRUNC, "section '%.*s' starts inside a bone block (missing 'end')",
                    LEX_TOKF(l->ts, l->te));
    st->in_limits = 0;
    int k = lex_find(l->ts, l->te, kw, 7);
    st->sec = k < 0 ? SEC_OTHER : sec[k]; /* SEC_OTHER: e.g. :skin, ignored */
    if (k == 0 || k == 1) {
        char **dst = k == 0 ? &st->s->version : &st->s->asf_name;
        if (next_word(l)) {
            free(*dst);
            if (!(*dst = lex_dup(l->ts, l->te)))
                return nomem(st);
        }
    } else if (k == 2 || k == 4) {
        st->saw_root |= k == 4;
        return 1;
    } else if (k == 3) {
        if (next_word(l))
            return append_doc(st, l->ts, l->le);
    }
    st->saw_bonedata |= k == 5;
    return 0;
}

/* One line: '#' comments cut, then a section keyword or the section's line. */
static int asf_line_read(asf_state *st, const char *ls, const char *le)
{
    /* '#' starts a comment everywhere except inside :documentation */
    if (st->sec != SEC_DOC || (ls < le && *ls == '#')) {
        const char *h = memchr(ls, '#', (size_t)(le - ls));
        if (h)
            le = h;
    }
    asf_line l = {.ls = ls, .le = le, .q = ls};
    if (!next_word(&l))
        return 0;
    if (*l.ts == ':') {
        int r = section_start(st, &l);
        if (r <= 0 || !next_word(&l))
            return r < 0 ? r : 0;
    }
    switch (st->sec) {
    case SEC_NONE:
        return fail(st, MR_ESYNTAX, "'%.*s' outside any section", LEX_TOKF(l.ts, l.te));
    case SEC_DOC:
        return append_doc(st, l.ls, l.le);
    case SEC_UNITS:
        return sec_units(st, &l);
    case SEC_ROOT:
        return sec_root(st, &l);
    case SEC_BONEDATA:
        return sec_bonedata(st, &l);
    case SEC_HIER:
        return sec_hierarchy(st, &l);
    default:
        return 0;
    }
}

/* ---- after the last line ------------------------------------------------ */

/* The file is complete: no open block, a root or bonedata, some bones. */
static int check_complete(asf_state *st)
{
    if (st->in_bone)
        return fail(st, MR_ETRUNC, "input ends inside a bone block");
    if (st->in_hier)
        return fail(st, MR_ETRUNC, "input ends inside :hierarchy");
    if (!st->saw_root && !st->saw_bonedata)
        return mr_err_set(st->err, MR_ESYNTAX, st->name, st->line ? 1 : 0,
                          "no :root or :bonedata section: not an ASF file");
    if (st->nbones < 2)
        return fail(st, MR_ETRUNC, "no bones: the :bonedata section is %s (truncated file?)",
                    st->saw_bonedata ? "empty" : "missing");
    for (int i = 1; i < st->nbones; i++)
        if (st->bones[i].parent < 0)
            return mr_err_set(st->err, MR_ESKEL, st->name, st->bone_line[i],
                              "bone '%s' has no parent in :hierarchy", st->bones[i].name);
    return 0;
}

/* Moves the bones into the skeleton, parents first. */
static int move_bones(asf_state *st)
{
    int bad = 0, r = skel_sort_bones(st->bones, st->nbones, &bad);
    if (r == MR_ENOMEM)
        return nomem(st);
    if (r < 0)
        return mr_err_set(st->err, MR_ESKEL, st->name, st->bone_line[bad],
                          "bone '%s' is in a parent cycle", st->bones[bad].name);
    st->s->bones = st->bones;
    st->s->nbones = st->nbones;
    st->bones = NULL;
    st->nbones = 0;
    return 0;
}

/* Root axis from :root orientation, angles to degrees, units, name. */
static int finish_skel(asf_state *st)
{
    mr_skel *s = st->s;
    memcpy(s->bones[0].axis, s->root_orientation, sizeof s->root_orientation);
    s->bones[0].id = 0;
    s->bones[0].length = 0;
    if (st->radians) {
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
    s->documentation = st->doc;
    st->doc = NULL;
    s->name = path_stem(st->name);
    if (!s->name)
        return nomem(st);
    return skel_finalize(s, st->name, st->err);
}

int asf_parse(const char *buf, size_t len, const char *name, mr_skel **out, mr_err *err)
{
    int ret = 0, n;
    asf_state st = {0};
    const char *ls, *le;

    if (out)
        *out = NULL;
    if (!name)
        name = "<asf>";
    st.name = name;
    st.err = err;
    if (!out || (!buf && len))
        return mr_err_set(err, MR_EARG, name, 0, "asf_parse: NULL argument");
    lex_skip_bom(&buf, &len);
    if ((ret = lex_check_text(buf, len, name, "an ASF", err)) < 0)
        return ret;
    static const char root[] = "root";
    if (!(st.s = calloc(1, sizeof *st.s)) || add_bone(&st) < 0 ||
        set_name(&st, 0, root, root + 4) < 0) {
        ret = nomem(&st);
        goto fail;
    }
    st.s->mass = 1;
    st.s->length_unit = 1;
    lex_cursor c = {buf, buf + len, 1};
    while ((n = lex_cursor_line(&c, &ls, &le)) > 0) {
        st.line = n;
        if ((ret = asf_line_read(&st, ls, le)) < 0)
            goto fail;
    }
    if ((ret = check_complete(&st)) < 0 || (ret = move_bones(&st)) < 0 ||
        (ret = finish_skel(&st)) < 0)
        goto fail;
    free(st.bone_line);
    strmap_free(&st.names);
    *out = st.s;
    return 0;
fail:
    for (int i = 0; i < st.nbones; i++)
        free(st.bones[i].name);
    free(st.bones);
    free(st.bone_line);
    free(st.doc);
    strmap_free(&st.names);
    skel_destroy(st.s);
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
