/* cfg_value: reading one value by its table row (cfg_table.h): booleans,
 * whole numbers, numbers, words, strings, paths and number lists, checked
 * against the row's range, and the typed parsers the table names for the
 * keys of their own form. See cfg_int.h. */
#include "app/cfg_int.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/path.h"

/* ---- lexical ----------------------------------------------------------- */

static int ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

int cfg_ends_with_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && ieq(s + n - m, suffix);
}

/* Strict number parsing: the whole token, finite. */
static int parse_double(const char *s, double *out)
{
    if (!*s || isspace((unsigned char)*s))
        return -1;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || !isfinite(v) || errno == ERANGE)
        return -1;
    *out = v;
    return 0;
}

int cfg_parse_int(const char *s, int *out)
{
    if (!*s || isspace((unsigned char)*s))
        return -1;
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end || errno == ERANGE || v < -2147483647L || v > 2147483647L)
        return -1;
    *out = (int)v;
    return 0;
}

static int parse_bool(const char *s, int *out)
{
    static const char *const t[] = { "true", "yes", "1", "on" };
    static const char *const f[] = { "false", "no", "0", "off" };
    for (int i = 0; i < 4; i++) {
        if (ieq(s, t[i])) { *out = 1; return 0; }
        if (ieq(s, f[i])) { *out = 0; return 0; }
    }
    return -1;
}

/* Next whitespace-separated token of *s into a malloc'ed string; NULL at
 * the end (tok set to NULL) or on OOM (returns -1). */
static int next_token(const char **s, char **tok)
{
    const char *a = *s;
    while (*a && isspace((unsigned char)*a))
        a++;
    if (!*a) {
        *tok = NULL;
        *s = a;
        return 0;
    }
    const char *b = a;
    while (*b && !isspace((unsigned char)*b))
        b++;
    *tok = strndup(a, (size_t)(b - a));
    *s = b;
    return *tok ? 0 : -1;
}

/* A token handler of each_token: takes tok (frees or keeps it); returns 0
 * or the reported error's code. */
typedef int (*token_fn)(cfg_pstate *p, const cfg_key *k, const char *sec, void *ctx,
                        char *tok);

/* Hands every whitespace-separated token of val to item, in order; a value
 * without any is "[sec] key is empty". */
static int each_token(cfg_pstate *p, const cfg_key *k, const char *sec, const char *val,
                      token_fn item, void *ctx)
{
    int n = 0;
    for (const char *s = val;; n++) {
        char *tok;
        if (next_token(&s, &tok))
            return cfg_oom(p);
        if (!tok)
            break;
        if (item(p, k, sec, ctx, tok))
            return p->code;
    }
    if (!n)
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s is empty", sec, k->name);
    return 0;
}

/* ---- plain types ------------------------------------------------------- */

static int bad_type(cfg_pstate *p, const char *sec, const char *key, const char *val,
                    const char *what)
{
    return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' is not %s", sec, key, val, what);
}

static int set_bool(cfg_pstate *p, const cfg_key *k, int *out, const char *sec,
                    const char *val)
{
    int b;
    if (parse_bool(val, &b))
        return bad_type(p, sec, k->name, val, "a boolean (true/false, yes/no, on/off, 1/0)");
    *out = (k->flags & CFG_F_NEGATE) ? !b : b;
    return 0;
}

static int set_int(cfg_pstate *p, const cfg_key *k, int *out, const char *sec, const char *val)
{
    int v, lo = (int)k->lo, hi = (int)k->hi;
    if (cfg_parse_int(val, &v))
        return bad_type(p, sec, k->name, val, "a whole number");
    if (v < lo || v > hi)
        return cfg_perr(p, MR_ERANGE, p->line, "[%s] %s = %d is out of range (%d .. %d)",
                        sec, k->name, v, lo, hi);
    if ((k->flags & CFG_F_EVEN) && v % 2)
        return cfg_perr(p, MR_ERANGE, p->line, "[%s] %s = %d must be even (YUV 4:2:0)", sec,
                        k->name, v);
    *out = v;
    return 0;
}

static int set_num(cfg_pstate *p, const cfg_key *k, double *out, const char *sec,
                   const char *val)
{
    double v;
    int lo_open = (k->flags & CFG_F_LO_OPEN) != 0;
    if (parse_double(val, &v))
        return bad_type(p, sec, k->name, val, "a number");
    if ((lo_open ? v <= k->lo : v < k->lo) || v > k->hi)
        return cfg_perr(p, MR_ERANGE, p->line, "[%s] %s = %s is out of range %s%g .. %g]", sec,
                        k->name, val, lo_open ? "(" : "[", k->lo, k->hi);
    *out = v;
    return 0;
}

/* The index of val in k's words, or -1 after reporting it. */
static int find_word(cfg_pstate *p, const cfg_key *k, const char *sec, const char *val)
{
    for (int i = 0; k->words[i]; i++)
        if (!strcmp(val, k->words[i]))
            return i;
    char list[256] = "";
    size_t o = 0;
    for (int i = 0; k->words[i] && o < sizeof list; i++)
        o += (size_t)snprintf(list + o, sizeof list - o, "%s%s", i ? ", " : "", k->words[i]);
    cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' is not one of %s", sec, k->name, val, list);
    return -1;
}

/* A string, a path (resolved against the config's folder) or a word kept
 * as a string, replacing *out. */
static int set_text(cfg_pstate *p, const cfg_key *k, char **out, const char *sec,
                    const char *val)
{
    char *s;
    if (k->type == CFG_V_WORD_STR) {
        int i = find_word(p, k, sec, val);
        if (i < 0)
            return p->code;
        s = strdup(k->words[i]);
    } else {
        if (!*val)
            return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s is empty", sec, k->name);
        s = k->type == CFG_V_PATH ? path_join_norm(p->base, val) : strdup(val);
    }
    if (!s)
        return cfg_oom(p);
    free(*out);
    *out = s;
    return 0;
}

/* ---- number lists ------------------------------------------------------ */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct list_acc {
    double *v;
    int n;
} list_acc;

/* One list element: whole numbers in lo .. hi, or numbers in (0, hi]. */
static int list_item(cfg_pstate *p, const cfg_key *k, const char *sec, void *ctx, char *tok)
{
    list_acc *a = ctx;
    int whole = k->type == CFG_V_INT_LIST, xi = 0, ret = 0;
    double x = 0;
    if (whole ? cfg_parse_int(tok, &xi) : parse_double(tok, &x))
        ret = bad_type(p, sec, k->name, tok, whole ? "a whole number" : "a number");
    else if (whole && (xi < (int)k->lo || xi > (int)k->hi))
        ret = cfg_perr(p, MR_ERANGE, p->line, "[%s] %s: %d is out of range (%d .. %d)", sec,
                       k->name, xi, (int)k->lo, (int)k->hi);
    else if (!whole && (!(x > 0) || x > k->hi))
        ret = cfg_perr(p, MR_ERANGE, p->line, "[%s] %s: %s is out of range (0 .. %g]", sec,
                       k->name, tok, k->hi);
    else if (cfg_append_room(&a->v, a->n, sizeof *a->v))
        ret = cfg_oom(p);
    else
        a->v[a->n++] = whole ? xi : x;
    free(tok);
    return ret;
}

/* The list in val, sorted ascending, no repeats. */
static int read_list(cfg_pstate *p, const cfg_key *k, const char *sec, const char *val,
                     list_acc *a)
{
    if (each_token(p, k, sec, val, list_item, a))
        return p->code;
    qsort(a->v, (size_t)a->n, sizeof *a->v, cmp_double);
    for (int i = 1; i < a->n; i++) {
        if (a->v[i] != a->v[i - 1])
            continue;
        if (k->type == CFG_V_INT_LIST)
            return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: %d is given twice", sec, k->name,
                            (int)a->v[i]);
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: %g is given twice", sec, k->name,
                        a->v[i]);
    }
    return 0;
}

/* A whole-number or number list, replacing the one at k->off / k->off_n. */
static int set_list(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                    const char *val)
{
    list_acc a = { NULL, 0 };
    int ret = read_list(p, k, sec, val, &a), n = a.n;
    double *v = a.v;
    void *out = v, *old;
    if (!ret && k->type == CFG_V_INT_LIST) {
        int *w = malloc(sizeof *w * (size_t)n);
        for (int i = 0; w && i < n; i++)
            w[i] = (int)v[i];
        out = w;
        ret = w ? 0 : cfg_oom(p);
    }
    if (out != v)
        free(v);
    if (ret) {
        free(out);
        return ret;
    }
    /* the field is an int * or a double *: copied as bytes, as core/vec does */
    char *dst = (char *)base + k->off;
    memcpy(&old, dst, sizeof old);
    free(old);
    memcpy(dst, &out, sizeof out);
    *(int *)((char *)base + k->off_n) = n;
    return 0;
}

int cfg_value_set(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                  const char *val)
{
    void *field = (char *)base + k->off;
    if ((k->flags & CFG_F_AUTO) && !strcmp(val, "auto")) {
        *(int *)((char *)base + k->off_auto) = 1;
        return 0;
    }
    switch (k->type) {
    case CFG_V_BOOL:
        return set_bool(p, k, field, sec, val);
    case CFG_V_INT:
        return set_int(p, k, field, sec, val);
    case CFG_V_NUM:
        return set_num(p, k, field, sec, val);
    case CFG_V_WORD: {
        int i = find_word(p, k, sec, val);
        if (i < 0)
            return p->code;
        *(int *)field = k->wvals ? k->wvals[i] : i;
        return 0;
    }
    case CFG_V_WORD_STR:
    case CFG_V_STRING:
    case CFG_V_PATH:
        return set_text(p, k, field, sec, val);
    case CFG_V_INT_LIST:
    case CFG_V_NUM_LIST:
        return set_list(p, k, base, sec, val);
    case CFG_V_CUSTOM:
        return k->parse(p, k, base, sec, val);
    }
    return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: no parser for this key", sec, k->name);
}

/* ---- keys of their own form -------------------------------------------- */

typedef struct files_acc {
    cfg_file **arr;
    int *n;
} files_acc;

char *cfg_split_asf(char *tok)
{
    char *at = strrchr(tok, '@');
    if (!at)
        return NULL;
    *at = 0;
    return at + 1;
}

/* The `@<file.asf>` of a motion token: none, or an .asf after an .amc. */
static int file_asf(cfg_pstate *p, const cfg_key *k, const char *sec, const char *tok,
                    const char *asf, int is_bvh)
{
    if (!asf)
        return 0;
    if (is_bvh)
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s@%s': a BVH file carries its own "
                        "skeleton; name an ASF only after an .amc file", sec, k->name, tok, asf);
    if (!cfg_ends_with_ci(asf, ".asf"))
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s@%s': expected "
                        "'<file.amc>@<file.asf>'", sec, k->name, tok, asf);
    return 0;
}

/* One motion file: an .amc or .bvh path, with an .amc's own skeleton after
 * an '@' ("35/35_01.amc@35/35.asf"), appended. */
static int file_item(cfg_pstate *p, const cfg_key *k, const char *sec, void *ctx, char *tok)
{
    files_acc *a = ctx;
    char *asf = cfg_split_asf(tok);
    int is_bvh = cfg_ends_with_ci(tok, ".bvh");
    if (!is_bvh && !cfg_ends_with_ci(tok, ".amc")) {
        cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' is neither an .amc nor a .bvh file",
                 sec, k->name, tok);
        free(tok);
        return p->code;
    }
    if (file_asf(p, k, sec, tok, asf, is_bvh) || cfg_append_room(a->arr, *a->n, sizeof **a->arr)) {
        free(tok);
        return p->code ? p->code : cfg_oom(p);
    }
    cfg_file *f = &(*a->arr)[*a->n];
    memset(f, 0, sizeof *f);
    f->path = path_join_norm(p->base, tok);
    f->stem = f->path ? path_stem(f->path) : NULL;
    f->skeleton = asf ? path_join_norm(p->base, asf) : NULL;
    free(tok);
    if (!f->path || !f->stem || (asf && !f->skeleton)) {
        free(f->path);
        free(f->stem);
        free(f->skeleton);
        return cfg_oom(p);
    }
    f->line = p->line;
    f->is_bvh = is_bvh;
    if (asf) {
        f->skeleton_line = p->line;
        f->skeleton_from = CFG_SKEL_NAMED;
    }
    (*a->n)++;
    return 0;
}

int cfg_value_files(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                    const char *val)
{
    files_acc a = { (cfg_file **)((char *)base + k->off), (int *)((char *)base + k->off_n) };
    return each_token(p, k, sec, val, file_item, &a);
}

/* [data] skeleton: `auto` or an ASF path. */
int cfg_value_skeleton(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                       const char *val)
{
    cfg *c = base;
    if (!strcmp(val, "auto")) {
        free(c->skeleton);
        c->skeleton = NULL;
        c->skeleton_auto = 1;
        return 0;
    }
    if (!*val)
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s is empty", sec, k->name);
    char *s = path_join_norm(p->base, val);
    if (!s)
        return cfg_oom(p);
    free(c->skeleton);
    c->skeleton = s;
    c->skeleton_auto = 0;
    return 0;
}

/* One panel entry, kept as written. */
static int panel_item(cfg_pstate *p, const cfg_key *k, const char *sec, void *ctx, char *tok)
{
    (void)ctx;
    if (p->npanels >= CFG_MAX_PANELS) {
        free(tok);
        return cfg_perr(p, MR_ERANGE, p->line, "[%s] %s: more than %d panels", sec, k->name,
                        CFG_MAX_PANELS);
    }
    if (cfg_append_room(&p->panels, p->npanels, sizeof *p->panels)) {
        free(tok);
        return cfg_oom(p);
    }
    p->panels[p->npanels].tok = tok;
    p->panels[p->npanels].line = p->line;
    p->npanels++;
    return 0;
}

int cfg_value_panels(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                     const char *val)
{
    (void)base;
    return each_token(p, k, sec, val, panel_item, NULL);
}

/* sigma = <x> | median | <x> median | auto, the tokens t1 t2 (t2 NULL if one). */
static int sigma_forms(cfg_pstate *p, cfg_method *m, const char *sec, const char *val,
                       const char *t1, const char *t2)
{
    double x;
    if (!t2 && !strcmp(t1, "auto")) {
        m->auto_sigma = 1;
        return 0;
    }
    if (!t2 && !strcmp(t1, "median")) {
        m->sigma = 0;
        m->sigma_scale = 1;
        return 0;
    }
    if (!t2 && !parse_double(t1, &x)) {
        if (x <= 0)
            return cfg_perr(p, MR_ERANGE, p->line, "[%s] sigma = %s must be positive", sec, t1);
        m->sigma = x;
        return 0;
    }
    if (t2 && !strcmp(t2, "median") && !parse_double(t1, &x)) {
        if (x <= 0)
            return cfg_perr(p, MR_ERANGE, p->line, "[%s] sigma: the multiple %s of the median "
                            "must be positive", sec, t1);
        m->sigma = 0;
        m->sigma_scale = x;
        return 0;
    }
    return bad_type(p, sec, "sigma", val,
                    "a number, 'median' or '<number> median' (or 'auto' with [study])");
}

int cfg_value_sigma(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                    const char *val)
{
    (void)k;
    const char *s = val;
    char *t1 = NULL, *t2 = NULL, *t3 = NULL;
    int ret;
    if (next_token(&s, &t1) || (t1 && next_token(&s, &t2)) || (t2 && next_token(&s, &t3)))
        ret = cfg_oom(p);
    else if (!t1 || t3)
        ret = bad_type(p, sec, "sigma", val,
                       "a number, 'median' or '<number> median' (or 'auto' with [study])");
    else
        ret = sigma_forms(p, base, sec, val, t1, t2);
    free(t1);
    free(t2);
    free(t3);
    return ret;
}

typedef struct enc_acc {
    cfg_encoding e[2];
    int n;
} enc_acc;

/* One encoding, not given before. */
static int encoding_item(cfg_pstate *p, const cfg_key *k, const char *sec, void *ctx,
                         char *tok)
{
    enc_acc *a = ctx;
    int e = find_word(p, k, sec, tok);
    free(tok);
    if (e < 0)
        return p->code;
    for (int i = 0; i < a->n; i++)
        if ((int)a->e[i] == e)
            return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' is given twice", sec,
                            k->name, k->words[e]);
    a->e[a->n++] = (cfg_encoding)e; /* two words, no repeats: never more than two */
    return 0;
}

int cfg_value_encodings(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                        const char *val)
{
    cfg *c = base;
    enc_acc a = { { CFG_ENC_EULER, CFG_ENC_EULER }, 0 };
    if (each_token(p, k, sec, val, encoding_item, &a))
        return p->code;
    memcpy(c->study.encodings, a.e, sizeof a.e);
    c->study.nencodings = a.n;
    return 0;
}

int cfg_value_video_file(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                         const char *val)
{
    char **file = (char **)((char *)base + k->off);
    if (!*val)
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s is empty", sec, k->name);
    if (val[0] == '/')
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' must be relative to the output "
                        "folder", sec, k->name, val);
    /* a ".." segment would lead out of the output folder (and of the staging
     * folder inside it, so a failed run would leave the file behind) */
    for (const char *g = val; *g; g = strchr(g, '/') ? strchr(g, '/') + 1 : g + strlen(g))
        if (g[0] == '.' && g[1] == '.' && (g[2] == '/' || !g[2]))
            return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' has a '..' segment: the "
                            "file must stay inside the output folder", sec, k->name, val);
    if (!cfg_ends_with_ci(val, ".mp4"))
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' must end in .mp4", sec, k->name,
                        val);
    if (strlen(val) < 5)
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' has no name before .mp4", sec,
                        k->name, val);
    char *s = strdup(val);
    if (!s)
        return cfg_oom(p);
    free(*file);
    *file = s;
    return 0;
}
