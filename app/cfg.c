/* cfg: INI configuration through inih. See cfg.h and the README's configuration reference.
 *
 * inih calls a handler for every key = value pair without telling which line
 * it is on (Debian builds it without INI_HANDLER_LINENO), so the text is fed
 * through our own line reader (ini_parse_stream), which counts physical
 * lines, catches lines too long for inih's fixed buffer before inih cuts
 * them in two, and registers [section] headers (inih does not report empty
 * sections). The first error wins; inih keeps going, we keep the first.
 */
#include "app/cfg.h"
#include "render/encoder.h"
#include "core/path.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <ini.h>

#define CFG_MAX_PANELS 12

/* ---- parser state ------------------------------------------------------ */

typedef struct seen_key {
    char *section;
    char *key;
    int line;
} seen_key;

typedef struct raw_panel {
    char *tok;
    int line;
} raw_panel;

typedef struct method_lines {
    int dims;   /* line of `dims =`, 0 if absent */
    int var;    /* line of `var_fraction =`, 0 if absent */
} method_lines;

typedef struct pstate {
    cfg *c;
    const char *name;      /* config name for messages */
    const char *base;      /* base dir for paths, may be NULL */
    mr_err *err;
    int code;              /* first error's code, 0 while none */
    int errline;           /* first error's line */

    /* reader */
    const char *text;
    size_t len, pos;
    int line;              /* physical line last handed to inih */
    int indented;          /* that line starts with whitespace (inih: a continuation) */

    seen_key *seen; int nseen, capseen;
    raw_panel *panels; int npanels, cappanels;
    method_lines *mlines;  /* parallel to c->methods */
    int capmethods, capmlines, captrain, captest;
    int motion_line, rows_line;
} pstate;

static int perr(pstate *p, int code, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static int perr(pstate *p, int code, int line, const char *fmt, ...)
{
    if (p->code)
        return p->code;
    va_list ap;
    va_start(ap, fmt);
    mr_err_setv(p->err, code, p->name, line, fmt, ap);
    va_end(ap);
    p->code = code;
    p->errline = line;
    return code;
}

static int oom(pstate *p)
{
    return perr(p, MR_ENOMEM, 0, "out of memory while reading the configuration");
}

/* Grows *arr (elements of size sz) so that it holds at least need. */
static int grow(void **arr, int *cap, int need, size_t sz)
{
    if (need <= *cap)
        return 0;
    int nc = *cap ? *cap * 2 : 8;
    while (nc < need)
        nc *= 2;
    void *q = realloc(*arr, (size_t)nc * sz);
    if (!q)
        return -1;
    *arr = q;
    *cap = nc;
    return 0;
}

/* ---- small helpers ----------------------------------------------------- */

static int ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

static int ends_with_ci(const char *s, const char *suffix)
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

static int parse_int(const char *s, int *out)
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


/* ---- defaults, in one place -------------------------------------------- */

static void method_defaults(cfg_method *m, cfg_method_type t)
{
    memset(m, 0, sizeof *m);
    m->type = t;
    m->var_fraction = 0;
    m->uncentered = 0;
    m->kernel_linear = 0;
    m->sigma = 0;          /* median-based */
    m->sigma_scale = 1;
    m->preimage = t == CFG_KPCA ? CFG_PRE_KWOK_TSANG
                : t == CFG_ISOMAP ? CFG_PRE_BARYCENTRIC : CFG_PRE_DEFAULT;
    m->preimage_k = 10;
    m->max_iter = 100;
    m->tol = 1e-6;
    m->ridge = 0; /* 0: each pre-image applies its own default (analysis/reducer.h) */
    m->neighbors = 10;
}

static void cfg_defaults(cfg *c)
{
    c->fps = 0;
    c->leave_one_out = 0;
    c->allow_mixed_skeletons = 0;
    c->root_xz = 0;
    c->root_y = 1;
    c->encoding = CFG_ENC_EULER;
    c->study.inner_folds = 3;
    c->study.inner_stride = 1;
    c->study.root_joint = 1;
    c->study.baselines = 1;
    c->study.threads = 2;
    /* the study's grids are filled after parsing if absent (study_defaults) */
    c->write_amc = c->write_table = c->write_plot = 1;
    c->video.enabled = 1;
    c->video.motion_test = c->video.motion_train = -1;
    c->video.rows = c->video.cols = 0;
    c->video.width = 1280;
    c->video.height = 720;
    c->video.fps = 30;
    c->video.crf = 23;
    c->video.threads = 2;
    c->video.antialias = 1;
    c->video.overlay = 0;
    c->video.camera_fixed = 0;
    c->video.azimuth = 30;
    c->video.elevation = 12;
    c->video.distance = 0;
    c->video.fov = 35;
    /* strings (file, preset, out_dir) are filled after parsing if absent */
}

/* ---- sections ---------------------------------------------------------- */

static int known_plain_section(const char *s)
{
    return !strcmp(s, "data") || !strcmp(s, "features") || !strcmp(s, "study") ||
           !strcmp(s, "output") || !strcmp(s, "video");
}

/* Method type from a section name ("kpca.fixed" -> CFG_KPCA); -1 if the
 * name is not a method section. */
static int method_type_of(const char *s)
{
    const char *dot = strchr(s, '.');
    size_t n = dot ? (size_t)(dot - s) : strlen(s);
    int t = -1;
    if (n == 3 && !strncmp(s, "pca", 3))
        t = CFG_PCA;
    else if (n == 4 && !strncmp(s, "kpca", 4))
        t = CFG_KPCA;
    else if (n == 6 && !strncmp(s, "isomap", 6))
        t = CFG_ISOMAP;
    if (t < 0 || !dot)
        return t;
    if (!dot[1])
        return -1;
    for (const char *q = dot + 1; *q; q++)
        if (!isalnum((unsigned char)*q) && *q != '_' && *q != '-')
            return -1;
    return t;
}

static int find_method(const cfg *c, const char *id)
{
    for (int i = 0; i < c->nmethods; i++)
        if (!strcmp(c->methods[i].id, id))
            return i;
    return -1;
}

static void section_begin(pstate *p, const char *name)
{
    cfg *c = p->c;
    if (!strcmp(name, "study") && !c->study.enabled) {
        c->study.enabled = 1;
        c->study.line = p->line;
    }
    if (known_plain_section(name))
        return;
    int t = method_type_of(name);
    if (t < 0) {
        perr(p, MR_ECONFIG, p->line,
             "unknown section '[%s]' (expected [data], [features], [study], [output], [video] "
             "or a method: [pca], [kpca], [isomap], optionally with a '.name' suffix)", name);
        return;
    }
    int j = find_method(c, name);
    if (j >= 0) {
        perr(p, MR_ECONFIG, p->line, "method section '[%s]' given twice (first on line %d)",
             name, c->methods[j].line);
        return;
    }
    if (grow((void **)&c->methods, &p->capmethods, c->nmethods + 1, sizeof *c->methods) ||
        grow((void **)&p->mlines, &p->capmlines, c->nmethods + 1, sizeof *p->mlines)) {
        oom(p);
        return;
    }
    cfg_method *m = &c->methods[c->nmethods];
    method_defaults(m, (cfg_method_type)t);
    m->id = strdup(name);
    if (!m->id) {
        oom(p);
        return;
    }
    m->line = p->line;
    p->mlines[c->nmethods] = (method_lines){ 0, 0 };
    c->nmethods++;
}

/* ---- the line reader --------------------------------------------------- */

/* The hint for a too-long line: the key before '=' or ':' if it is one. */
static void long_line_error(pstate *p, const char *s, size_t n, int limit)
{
    const char *a = s, *e = s + n;
    while (a < e && isspace((unsigned char)*a))
        a++;
    char key[64] = "";
    if (a < e && *a != ';' && *a != '#' && *a != '[') {
        const char *b = a;
        while (b < e && *b != '=' && *b != ':')
            b++;
        if (b < e) {
            const char *k = b;
            while (k > a && isspace((unsigned char)k[-1]))
                k--;
            size_t kl = (size_t)(k - a);
            if (kl > 0 && kl < sizeof key) {
                memcpy(key, a, kl);
                key[kl] = 0;
            }
        }
    }
    const char *lists[] = { "train", "test", "panels", NULL };
    int is_list = 0;
    for (int i = 0; lists[i]; i++)
        if (!strcmp(key, lists[i]))
            is_list = 1;
    if (is_list)
        perr(p, MR_ECONFIG, p->line,
             "line too long: %zu characters (inih limit %d characters); "
             "split the list over several '%s =' lines", n, limit, key);
    else
        perr(p, MR_ECONFIG, p->line,
             "line too long: %zu characters (inih limit %d characters); shorten it", n, limit);
}

static char *reader(char *str, int num, void *stream)
{
    pstate *p = stream;
    if (p->pos >= p->len)
        return NULL;
    const char *s = p->text + p->pos;
    size_t rem = p->len - p->pos;
    /* a line ends at LF, CRLF or a lone CR (old Mac files) */
    const char *nl = memchr(s, '\n', rem), *cr = memchr(s, '\r', nl ? (size_t)(nl - s) : rem);
    if (cr && cr + 1 < s + rem && cr[1] != '\n')
        nl = cr;
    else if (cr && cr + 1 == s + rem)
        nl = cr;
    size_t n = nl ? (size_t)(nl - s) : rem;
    p->pos += n + (nl ? 1 : 0);
    p->line++;
    if (p->line == 1 && n >= 3 && !memcmp(s, "\xEF\xBB\xBF", 3)) {
        s += 3; /* UTF-8 byte order mark */
        n -= 3;
    }
    if (n > 0 && s[n - 1] == '\r')
        n--;
    /* inih needs room for the line, its end and the terminator */
    if (num < 3 || memchr(s, '\0', n) || n + 2 > (size_t)num) {
        if (memchr(s, '\0', n))
            perr(p, MR_ECONFIG, p->line, "NUL byte in the configuration (binary file?)");
        else
            long_line_error(p, s, n, num);
        str[0] = '\n';
        str[1] = 0;
        return str;
    }
    memcpy(str, s, n);
    str[n] = '\n';
    str[n + 1] = 0;
    p->indented = n > 0 && (s[0] == ' ' || s[0] == '\t');

    /* a [section] header, as inih finds it: up to ']' unless an inline
     * comment (';' after whitespace) comes first */
    const char *a = str;
    while (*a && isspace((unsigned char)*a))
        a++;
    if (*a == '[') {
        const char *q = a + 1;
        int was_space = 0;
        while (*q && *q != ']' && !(*q == ';' && was_space)) {
            was_space = isspace((unsigned char)*q);
            q++;
        }
        if (*q == ']') {
            char sec[64];
            size_t sl = (size_t)(q - (a + 1));
            if (sl >= sizeof sec) {
                perr(p, MR_ECONFIG, p->line, "section name too long");
            } else {
                memcpy(sec, a + 1, sl);
                sec[sl] = 0;
                section_begin(p, sec);
            }
        }
    }
    return str;
}

/* ---- key handlers ------------------------------------------------------ */

/* Records a scalar key; a second sighting in the same section is an error. */
static int once(pstate *p, const char *section, const char *key)
{
    for (int i = 0; i < p->nseen; i++)
        if (!strcmp(p->seen[i].section, section) && !strcmp(p->seen[i].key, key))
            return perr(p, MR_ECONFIG, p->line,
                        "[%s] %s given twice (first on line %d); %s", section, key,
                        p->seen[i].line, p->indented
                        ? "an indented line continues the key above it: remove the indentation"
                        : "only list keys (train, test, panels) may repeat");
    if (grow((void **)&p->seen, &p->capseen, p->nseen + 1, sizeof *p->seen))
        return oom(p);
    seen_key *k = &p->seen[p->nseen];
    k->section = strdup(section);
    k->key = strdup(key);
    if (!k->section || !k->key) {
        free(k->section);
        free(k->key);
        return oom(p);
    }
    k->line = p->line;
    p->nseen++;
    return 0;
}

static int bad_type(pstate *p, const char *sec, const char *key, const char *val,
                    const char *what)
{
    return perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' is not %s", sec, key, val, what);
}

static int get_bool(pstate *p, const char *sec, const char *key, const char *val, int *out)
{
    if (once(p, sec, key))
        return -1;
    if (parse_bool(val, out))
        return bad_type(p, sec, key, val, "a boolean (true/false, yes/no, on/off, 1/0)");
    return 0;
}

static int get_int(pstate *p, const char *sec, const char *key, const char *val,
                   int lo, int hi, int *out)
{
    if (once(p, sec, key))
        return -1;
    int v;
    if (parse_int(val, &v))
        return bad_type(p, sec, key, val, "a whole number");
    if (v < lo || v > hi)
        return perr(p, MR_ERANGE, p->line, "[%s] %s = %d is out of range (%d .. %d)",
                    sec, key, v, lo, hi);
    *out = v;
    return 0;
}

/* Range [lo, hi]; lo_open makes it (lo, hi]. */
static int get_double(pstate *p, const char *sec, const char *key, const char *val,
                      double lo, int lo_open, double hi, double *out)
{
    if (once(p, sec, key))
        return -1;
    double v;
    if (parse_double(val, &v))
        return bad_type(p, sec, key, val, "a number");
    if ((lo_open ? v <= lo : v < lo) || v > hi)
        return perr(p, MR_ERANGE, p->line, "[%s] %s = %s is out of range %s%g .. %g]",
                    sec, key, val, lo_open ? "(" : "[", lo, hi);
    *out = v;
    return 0;
}

static int get_choice(pstate *p, const char *sec, const char *key, const char *val,
                      const char *const *names, int *out)
{
    if (once(p, sec, key))
        return -1;
    for (int i = 0; names[i]; i++)
        if (!strcmp(val, names[i])) {
            *out = i;
            return 0;
        }
    char list[256] = "";
    size_t o = 0;
    for (int i = 0; names[i] && o < sizeof list; i++)
        o += (size_t)snprintf(list + o, sizeof list - o, "%s%s", i ? ", " : "", names[i]);
    return perr(p, MR_ECONFIG, p->line, "[%s] %s: '%s' is not one of %s", sec, key, val, list);
}

static int get_string(pstate *p, const char *sec, const char *key, const char *val,
                      char **out)
{
    if (once(p, sec, key))
        return -1;
    if (!*val)
        return perr(p, MR_ECONFIG, p->line, "[%s] %s is empty", sec, key);
    char *s = strdup(val);
    if (!s)
        return oom(p);
    free(*out);
    *out = s;
    return 0;
}

static int get_path(pstate *p, const char *sec, const char *key, const char *val,
                    char **out)
{
    if (once(p, sec, key))
        return -1;
    if (!*val)
        return perr(p, MR_ECONFIG, p->line, "[%s] %s is empty", sec, key);
    char *s = path_join_norm(p->base, val);
    if (!s)
        return oom(p);
    free(*out);
    *out = s;
    return 0;
}

/* Appends the motion files of a train/test value. */
static int add_files(pstate *p, const char *key, const char *val, cfg_file **arr,
                     int *n, int *cap)
{
    const char *s = val;
    int added = 0;
    for (;;) {
        char *tok;
        if (next_token(&s, &tok))
            return oom(p);
        if (!tok)
            break;
        int is_bvh = ends_with_ci(tok, ".bvh");
        if (!is_bvh && !ends_with_ci(tok, ".amc")) {
            perr(p, MR_ECONFIG, p->line,
                 "[data] %s: '%s' is neither an .amc nor a .bvh file", key, tok);
            free(tok);
            return -1;
        }
        if (grow((void **)arr, cap, *n + 1, sizeof **arr)) {
            free(tok);
            return oom(p);
        }
        cfg_file *f = &(*arr)[*n];
        memset(f, 0, sizeof *f);
        f->path = path_join_norm(p->base, tok);
        f->stem = f->path ? path_stem(f->path) : NULL;
        free(tok);
        if (!f->path || !f->stem) {
            free(f->path);
            free(f->stem);
            return oom(p);
        }
        f->line = p->line;
        f->is_bvh = is_bvh;
        (*n)++;
        added++;
    }
    if (!added)
        return perr(p, MR_ECONFIG, p->line, "[data] %s is empty", key);
    return 0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* A list of numbers, stored sorted ascending, no repeats: whole numbers in
 * lo .. hi (whole = 1), or numbers in (0, hi] (whole = 0). On success *out
 * (freed first) holds the *nout values. */
static int parse_list(pstate *p, const char *sec, const char *key, const char *val, int whole,
                      int lo, double hi, double **out, int *nout)
{
    const char *s = val;
    double *v = NULL;
    int n = 0, cap = 0;
    for (;;) {
        char *tok;
        if (next_token(&s, &tok)) {
            free(v);
            return oom(p);
        }
        if (!tok)
            break;
        double x;
        int xi = 0, bad = whole ? parse_int(tok, &xi) : parse_double(tok, &x);
        if (whole)
            x = xi;
        if (bad) {
            bad_type(p, sec, key, tok, whole ? "a whole number" : "a number");
        } else if (whole && (xi < lo || xi > hi)) {
            perr(p, MR_ERANGE, p->line, "[%s] %s: %d is out of range (%d .. %d)", sec, key, xi, lo,
                 (int)hi);
            bad = 1;
        } else if (!whole && (!(x > 0) || x > hi)) {
            perr(p, MR_ERANGE, p->line, "[%s] %s: %s is out of range (0 .. %g]", sec, key, tok, hi);
            bad = 1;
        }
        free(tok);
        if (bad) {
            free(v);
            return -1;
        }
        if (grow((void **)&v, &cap, n + 1, sizeof *v)) {
            free(v);
            return oom(p);
        }
        v[n++] = x;
    }
    if (!n) {
        free(v);
        return perr(p, MR_ECONFIG, p->line, "[%s] %s is empty", sec, key);
    }
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    for (int i = 1; i < n; i++)
        if (v[i] == v[i - 1]) {
            if (whole)
                perr(p, MR_ECONFIG, p->line, "[%s] %s: %d is given twice", sec, key, (int)v[i]);
            else
                perr(p, MR_ECONFIG, p->line, "[%s] %s: %g is given twice", sec, key, v[i]);
            free(v);
            return -1;
        }
    free(*out);
    *out = v;
    *nout = n;
    return 0;
}

/* parse_list's whole numbers in lo .. hi, as ints. */
static int parse_int_list(pstate *p, const char *sec, const char *key, const char *val,
                          int lo, int hi, int **out, int *nout)
{
    double *d = NULL;
    int n = 0;
    if (parse_list(p, sec, key, val, 1, lo, hi, &d, &n) < 0)
        return -1;
    int *v = malloc(sizeof *v * (size_t)n);
    if (!v) {
        free(d);
        return oom(p);
    }
    for (int i = 0; i < n; i++)
        v[i] = (int)d[i];
    free(d);
    free(*out);
    *out = v;
    *nout = n;
    return 0;
}

/* parse_list's positive numbers up to hi; the key once per section. */
static int parse_double_list(pstate *p, const char *sec, const char *key, const char *val,
                             double hi, double **out, int *nout)
{
    if (once(p, sec, key))
        return -1;
    return parse_list(p, sec, key, val, 0, 0, hi, out, nout);
}

static int h_study(pstate *p, const char *key, const char *val)
{
    cfg *c = p->c;
    const char *S = "study";
    if (!strcmp(key, "encodings")) {
        if (once(p, S, key))
            return -1;
        const char *s = val;
        int n = 0;
        for (;;) {
            char *tok;
            if (next_token(&s, &tok))
                return oom(p);
            if (!tok)
                break;
            int e = !strcmp(tok, "euler") ? CFG_ENC_EULER : !strcmp(tok, "sincos") ? CFG_ENC_SINCOS : -1;
            if (e < 0) {
                perr(p, MR_ECONFIG, p->line, "[study] encodings: '%s' is not one of euler, sincos",
                     tok);
                free(tok);
                return -1;
            }
            free(tok);
            for (int i = 0; i < n; i++)
                if ((int)c->study.encodings[i] == e)
                    return perr(p, MR_ECONFIG, p->line, "[study] encodings: '%s' is given twice",
                                e ? "sincos" : "euler");
            c->study.encodings[n++] = (cfg_encoding)e;
        }
        if (!n)
            return perr(p, MR_ECONFIG, p->line, "[study] encodings is empty");
        c->study.nencodings = n;
        return 0;
    }
    if (!strcmp(key, "inner_folds"))
        return get_int(p, S, key, val, 2, 1000, &c->study.inner_folds);
    if (!strcmp(key, "inner_stride"))
        return get_int(p, S, key, val, 1, 1000, &c->study.inner_stride);
    if (!strcmp(key, "sigma_grid"))
        return parse_double_list(p, S, key, val, 1e6, &c->study.sigma_grid, &c->study.nsigma);
    if (!strcmp(key, "ridge_grid"))
        return parse_double_list(p, S, key, val, 1e6, &c->study.ridge_grid, &c->study.nridge);
    if (!strcmp(key, "neighbors_grid")) {
        if (once(p, S, key))
            return -1;
        return parse_int_list(p, S, key, val, 1, 100000, &c->study.neighbors_grid,
                              &c->study.nneighbors);
    }
    if (!strcmp(key, "preimage_k_grid")) {
        if (once(p, S, key))
            return -1;
        return parse_int_list(p, S, key, val, 1, 100000, &c->study.k_grid, &c->study.nk);
    }
    if (!strcmp(key, "root_joint"))
        return get_bool(p, S, key, val, &c->study.root_joint);
    if (!strcmp(key, "baselines"))
        return get_bool(p, S, key, val, &c->study.baselines);
    if (!strcmp(key, "threads"))
        return get_int(p, S, key, val, 1, 16, &c->study.threads);
    return perr(p, MR_ECONFIG, p->line, "unknown key '%s' in [study] (expected encodings, "
                "inner_folds, inner_stride, sigma_grid, neighbors_grid, preimage_k_grid, ridge_grid, "
                "root_joint, baselines, threads)", key);
}

static int h_data(pstate *p, const char *key, const char *val)
{
    cfg *c = p->c;
    if (!strcmp(key, "skeleton")) {
        if (get_path(p, "data", key, val, &c->skeleton))
            return -1;
        c->skeleton_line = p->line;
        return 0;
    }
    if (!strcmp(key, "train"))
        return add_files(p, key, val, &c->train, &c->ntrain, &p->captrain);
    if (!strcmp(key, "test"))
        return add_files(p, key, val, &c->test, &c->ntest, &p->captest);
    if (!strcmp(key, "fps"))
        return get_double(p, "data", key, val, 0, 0, 1000, &c->fps);
    if (!strcmp(key, "leave_one_out"))
        return get_bool(p, "data", key, val, &c->leave_one_out);
    if (!strcmp(key, "allow_mixed_skeletons"))
        return get_bool(p, "data", key, val, &c->allow_mixed_skeletons);
    return perr(p, MR_ECONFIG, p->line, "unknown key '%s' in [data] (expected skeleton, "
                "train, test, fps, leave_one_out, allow_mixed_skeletons)", key);
}

static int h_features(pstate *p, const char *key, const char *val)
{
    cfg *c = p->c;
    if (!strcmp(key, "root_xz"))
        return get_bool(p, "features", key, val, &c->root_xz);
    if (!strcmp(key, "root_y"))
        return get_bool(p, "features", key, val, &c->root_y);
    if (!strcmp(key, "encoding")) {
        static const char *const encodings[] = { "euler", "sincos", NULL };
        int e;
        if (get_choice(p, "features", key, val, encodings, &e))
            return -1;
        c->encoding = e ? CFG_ENC_SINCOS : CFG_ENC_EULER;
        return 0;
    }
    return perr(p, MR_ECONFIG, p->line,
                "unknown key '%s' in [features] (expected root_xz, root_y, encoding)", key);
}

static int h_sigma(pstate *p, const char *sec, cfg_method *m, const char *val)
{
    if (once(p, sec, "sigma"))
        return -1;
    const char *s = val;
    char *t1 = NULL, *t2 = NULL, *t3 = NULL;
    int ret = -1;
    if (next_token(&s, &t1) || (t1 && next_token(&s, &t2)) || (t2 && next_token(&s, &t3))) {
        oom(p);
        goto done;
    }
    double x;
    if (t1 && !t2 && !strcmp(t1, "auto")) {
        m->auto_sigma = 1;
        ret = 0;
    } else if (t1 && !t2 && !strcmp(t1, "median")) {
        m->sigma = 0;
        m->sigma_scale = 1;
        ret = 0;
    } else if (t1 && !t2 && !parse_double(t1, &x)) {
        if (x <= 0) {
            perr(p, MR_ERANGE, p->line, "[%s] sigma = %s must be positive", sec, t1);
            goto done;
        }
        m->sigma = x;
        ret = 0;
    } else if (t1 && t2 && !t3 && !strcmp(t2, "median") && !parse_double(t1, &x)) {
        if (x <= 0) {
            perr(p, MR_ERANGE, p->line, "[%s] sigma: the multiple %s of the median must be "
                 "positive", sec, t1);
            goto done;
        }
        m->sigma = 0;
        m->sigma_scale = x;
        ret = 0;
    } else {
        bad_type(p, sec, "sigma", val,
                 "a number, 'median' or '<number> median' (or 'auto' with [study])");
    }
done:
    free(t1);
    free(t2);
    free(t3);
    return ret;
}

static int h_method(pstate *p, int mi, const char *sec, const char *key, const char *val)
{
    cfg_method *m = &p->c->methods[mi];
    cfg_method_type t = m->type;
    if (!strcmp(key, "dims")) {
        if (once(p, sec, key))
            return -1;
        p->mlines[mi].dims = p->line;
        return parse_int_list(p, sec, key, val, 1, 100000, &m->dims, &m->ndims);
    }
    if (t == CFG_PCA && !strcmp(key, "var_fraction")) {
        p->mlines[mi].var = p->line;
        return get_double(p, sec, key, val, 0, 0, 1, &m->var_fraction);
    }
    if (t == CFG_PCA && !strcmp(key, "center")) {
        int b;
        if (get_bool(p, sec, key, val, &b))
            return -1;
        m->uncentered = !b;
        return 0;
    }
    if (t == CFG_KPCA && !strcmp(key, "kernel")) {
        static const char *const k[] = { "gaussian", "linear", NULL };
        int v;
        if (get_choice(p, sec, key, val, k, &v))
            return -1;
        m->kernel_linear = v;
        return 0;
    }
    if (t == CFG_KPCA && !strcmp(key, "sigma"))
        return h_sigma(p, sec, m, val);
    if ((t == CFG_KPCA || t == CFG_ISOMAP) && !strcmp(key, "preimage")) {
        static const char *const kp[] = { "kwok_tsang", "fixed_point", "learned", NULL };
        static const char *const ip[] = { "barycentric", "learned", NULL };
        static const cfg_preimage kv[] = { CFG_PRE_KWOK_TSANG, CFG_PRE_FIXED_POINT,
                                           CFG_PRE_LEARNED };
        static const cfg_preimage iv[] = { CFG_PRE_BARYCENTRIC, CFG_PRE_LEARNED };
        int v;
        if (get_choice(p, sec, key, val, t == CFG_KPCA ? kp : ip, &v))
            return -1;
        m->preimage = t == CFG_KPCA ? kv[v] : iv[v];
        return 0;
    }
    if ((t == CFG_KPCA || t == CFG_ISOMAP) && !strcmp(key, "preimage_k")) {
        if (!strcmp(val, "auto")) {
            m->auto_k = 1;
            return once(p, sec, key);
        }
        return get_int(p, sec, key, val, 1, 100000, &m->preimage_k);
    }
    if ((t == CFG_KPCA || t == CFG_ISOMAP) && !strcmp(key, "ridge")) {
        if (!strcmp(val, "auto")) {
            m->auto_ridge = 1;
            return once(p, sec, key);
        }
        return get_double(p, sec, key, val, 0, 0, 1e6, &m->ridge);
    }
    if (t == CFG_KPCA && !strcmp(key, "max_iter"))
        return get_int(p, sec, key, val, 1, 1000000, &m->max_iter);
    if (t == CFG_KPCA && !strcmp(key, "tol"))
        return get_double(p, sec, key, val, 0, 1, 1, &m->tol);
    if (t == CFG_ISOMAP && !strcmp(key, "neighbors")) {
        if (!strcmp(val, "auto")) {
            m->auto_neighbors = 1;
            return once(p, sec, key);
        }
        return get_int(p, sec, key, val, 1, 100000, &m->neighbors);
    }
    static const char *const expect[] = {
        "dims, var_fraction, center",
        "dims, kernel, sigma, preimage, preimage_k, max_iter, tol, ridge",
        "dims, neighbors, preimage, preimage_k, ridge"
    };
    return perr(p, MR_ECONFIG, p->line, "unknown key '%s' in [%s] (a %s method takes %s)",
                key, sec, cfg_method_type_name(t), expect[t]);
}

static int h_output(pstate *p, const char *key, const char *val)
{
    cfg *c = p->c;
    if (!strcmp(key, "dir")) {
        c->out_dir_line = p->line;
        return get_path(p, "output", key, val, &c->out_dir);
    }
    if (!strcmp(key, "amc"))
        return get_bool(p, "output", key, val, &c->write_amc);
    if (!strcmp(key, "table"))
        return get_bool(p, "output", key, val, &c->write_table);
    if (!strcmp(key, "plot"))
        return get_bool(p, "output", key, val, &c->write_plot);
    return perr(p, MR_ECONFIG, p->line,
                "unknown key '%s' in [output] (expected dir, amc, table, plot)", key);
}

static int h_video(pstate *p, const char *key, const char *val)
{
    cfg *c = p->c;
    const char *S = "video";
    if (!strcmp(key, "enabled"))
        return get_bool(p, S, key, val, &c->video.enabled);
    if (!strcmp(key, "file")) {
        if (get_string(p, S, key, val, &c->video.file))
            return -1;
        if (c->video.file[0] == '/')
            return perr(p, MR_ECONFIG, p->line, "[video] file: '%s' must be relative to "
                        "the output folder", val);
        if (!ends_with_ci(c->video.file, ".mp4") || strlen(c->video.file) < 5)
            return perr(p, MR_ECONFIG, p->line, "[video] file: '%s' must end in .mp4", val);
        return 0;
    }
    if (!strcmp(key, "motion")) {
        p->motion_line = p->line;
        return get_string(p, S, key, val, &c->video.motion);
    }
    if (!strcmp(key, "panels")) {
        const char *s = val;
        int added = 0;
        for (;;) {
            char *tok;
            if (next_token(&s, &tok))
                return oom(p);
            if (!tok)
                break;
            if (p->npanels >= CFG_MAX_PANELS) {
                free(tok);
                return perr(p, MR_ERANGE, p->line, "[video] panels: more than %d panels",
                            CFG_MAX_PANELS);
            }
            if (grow((void **)&p->panels, &p->cappanels, p->npanels + 1, sizeof *p->panels)) {
                free(tok);
                return oom(p);
            }
            p->panels[p->npanels].tok = tok;
            p->panels[p->npanels].line = p->line;
            p->npanels++;
            added++;
        }
        if (!added)
            return perr(p, MR_ECONFIG, p->line, "[video] panels is empty");
        return 0;
    }
    if (!strcmp(key, "rows")) {
        p->rows_line = p->line;
        return get_int(p, S, key, val, 0, CFG_MAX_PANELS, &c->video.rows);
    }
    if (!strcmp(key, "cols")) {
        if (!p->rows_line)
            p->rows_line = p->line;
        return get_int(p, S, key, val, 0, CFG_MAX_PANELS, &c->video.cols);
    }
    if (!strcmp(key, "width") || !strcmp(key, "height")) {
        int w = key[0] == 'w';
        int *dst = w ? &c->video.width : &c->video.height;
        if (get_int(p, S, key, val, 64, w ? 7680 : 4320, dst))
            return -1;
        if (*dst % 2)
            return perr(p, MR_ERANGE, p->line, "[video] %s = %d must be even (YUV 4:2:0)",
                        key, *dst);
        return 0;
    }
    if (!strcmp(key, "fps"))
        return get_double(p, S, key, val, 0, 1, 240, &c->video.fps);
    if (!strcmp(key, "crf"))
        return get_int(p, S, key, val, 1, 51, &c->video.crf);
    if (!strcmp(key, "preset")) {
        int v;
        if (get_choice(p, S, key, val, enc_presets, &v))
            return -1;
        free(c->video.preset);
        c->video.preset = strdup(enc_presets[v]);
        return c->video.preset ? 0 : oom(p);
    }
    if (!strcmp(key, "threads"))
        return get_int(p, S, key, val, 1, 16, &c->video.threads);
    if (!strcmp(key, "antialias"))
        return get_bool(p, S, key, val, &c->video.antialias);
    if (!strcmp(key, "overlay"))
        return get_bool(p, S, key, val, &c->video.overlay);
    if (!strcmp(key, "camera")) {
        static const char *const cam[] = { "follow", "fixed", NULL };
        return get_choice(p, S, key, val, cam, &c->video.camera_fixed);
    }
    if (!strcmp(key, "azimuth"))
        return get_double(p, S, key, val, -360, 0, 360, &c->video.azimuth);
    if (!strcmp(key, "elevation"))
        return get_double(p, S, key, val, -89, 0, 89, &c->video.elevation);
    if (!strcmp(key, "distance"))
        return get_double(p, S, key, val, 0, 0, 1e6, &c->video.distance);
    if (!strcmp(key, "fov"))
        return get_double(p, S, key, val, 5, 0, 120, &c->video.fov);
    if (!strcmp(key, "stills")) {
        if (once(p, S, key))
            return -1;
        return parse_int_list(p, S, key, val, 1, 100000000, &c->video.stills,
                              &c->video.nstills);
    }
    return perr(p, MR_ECONFIG, p->line,
                "unknown key '%s' in [video] (expected enabled, file, motion, panels, rows, "
                "cols, width, height, fps, crf, preset, threads, antialias, overlay, camera, "
                "azimuth, elevation, distance, fov, stills)", key);
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    pstate *p = user;
    if (p->code)
        return 1; /* the first error is kept; the rest is not looked at */
    if (!value)
        value = "";
    if (!*section) {
        perr(p, MR_ECONFIG, p->line, "key '%s' comes before any [section]", name);
        return 1;
    }
    if (!strcmp(section, "data"))
        h_data(p, name, value);
    else if (!strcmp(section, "features"))
        h_features(p, name, value);
    else if (!strcmp(section, "study"))
        h_study(p, name, value);
    else if (!strcmp(section, "output"))
        h_output(p, name, value);
    else if (!strcmp(section, "video"))
        h_video(p, name, value);
    else {
        int mi = find_method(p->c, section);
        if (mi >= 0)
            h_method(p, mi, section, name, value);
        else
            perr(p, MR_ECONFIG, p->line, "unknown section '[%s]'", section);
    }
    return 1;
}

/* ---- cross-key rules --------------------------------------------------- */

static int check_files(pstate *p)
{
    cfg *c = p->c;
    if (c->ntrain < 1)
        return perr(p, MR_ECONFIG, 0, "no training motions: give [data] train = <files>");
    if (c->leave_one_out && c->ntrain < 2)
        return perr(p, MR_ECONFIG, c->train[0].line,
                    "[data] leave_one_out needs at least 2 training motions (%d given)",
                    c->ntrain);
    for (int s = 0; s < 2; s++) {
        cfg_file *f = s ? c->test : c->train;
        int n = s ? c->ntest : c->ntrain;
        for (int i = 0; i < n; i++) {
            if (!f[i].is_bvh && !c->skeleton)
                return perr(p, MR_ECONFIG, f[i].line,
                            "[data] %s: '%s' is an AMC motion; give [data] skeleton = <file.asf>",
                            s ? "test" : "train", f[i].path);
        }
    }
    /* the motion name (stem) names outputs: two different files may not share it,
     * and a file may appear only once within train or within test */
    for (int s = 0; s < 2; s++) {
        cfg_file *f = s ? c->test : c->train;
        int n = s ? c->ntest : c->ntrain;
        for (int i = 0; i < n; i++) {
            for (int t = 0; t <= s; t++) {
                cfg_file *g = t ? c->test : c->train;
                int m = (t == s) ? i : c->ntrain;
                for (int j = 0; j < m; j++) {
                    if (strcmp(f[i].stem, g[j].stem))
                        continue;
                    if (strcmp(f[i].path, g[j].path))
                        return perr(p, MR_ECONFIG, f[i].line,
                                    "[data] motions '%s' and '%s' (line %d) have the same name "
                                    "'%s'", f[i].path, g[j].path, g[j].line, f[i].stem);
                    if (t == s)
                        return perr(p, MR_ECONFIG, f[i].line,
                                    "[data] %s: '%s' is listed twice (first on line %d)",
                                    s ? "test" : "train", f[i].path, g[j].line);
                }
            }
        }
    }
    return 0;
}

static int check_methods(pstate *p)
{
    cfg *c = p->c;
    if (c->nmethods < 1)
        return perr(p, MR_ECONFIG, 0,
                    "no method sections: add [pca], [kpca] or [isomap] with dims = ...");
    for (int i = 0; i < c->nmethods; i++) {
        cfg_method *m = &c->methods[i];
        if (m->type == CFG_PCA && m->var_fraction > 0 && m->ndims > 0)
            return perr(p, MR_ECONFIG, p->mlines[i].var,
                        "[%s] give either dims (line %d) or var_fraction, not both",
                        m->id, p->mlines[i].dims);
        if (m->ndims < 1 && !(m->type == CFG_PCA && m->var_fraction > 0))
            return perr(p, MR_ECONFIG, m->line, "[%s] needs dims = <one or more dimensions>%s",
                        m->id, m->type == CFG_PCA ? " (or var_fraction > 0)" : "");
    }
    return 0;
}

/* Unless a list was given (*n > 0), a copy of the default one: bytes of
 * elements of elem bytes. Returns -1 when out of memory. */
static int default_list(void **out, int *n, const void *vals, size_t bytes, size_t elem)
{
    if (*n)
        return 0;
    if (!(*out = malloc(bytes)))
        return -1;
    memcpy(*out, vals, bytes);
    *n = (int)(bytes / elem);
    return 0;
}

/* [study] needs leave_one_out; `auto` values need [study]. Fills the
 * default grids. */
static int check_study(pstate *p)
{
    cfg *c = p->c;
    for (int i = 0; i < c->nmethods; i++) {
        cfg_method *m = &c->methods[i];
        if (!c->study.enabled && (m->auto_sigma || m->auto_neighbors || m->auto_k || m->auto_ridge))
            return perr(p, MR_ECONFIG, m->line, "[%s]: 'auto' values are chosen by the study's "
                        "inner cross-validation; add a [study] section", m->id);
        if (m->auto_sigma && m->kernel_linear)
            return perr(p, MR_ECONFIG, m->line, "[%s]: sigma = auto needs the Gaussian kernel",
                        m->id);
        if (m->type == CFG_PCA && m->var_fraction > 0 && c->study.enabled)
            return perr(p, MR_ECONFIG, p->mlines[i].var, "[%s] var_fraction: the study needs "
                        "fixed dims", m->id);
    }
    if (!c->study.enabled)
        return 0;
    if (!c->leave_one_out)
        return perr(p, MR_ECONFIG, c->study.line, "[study] runs leave-one-motion-out over the "
                    "training motions: set [data] leave_one_out = true");
    if (c->ntrain < 3)
        return perr(p, MR_ECONFIG, c->study.line, "[study] needs at least 3 training motions "
                    "(%d given): each fold's inner cross-validation holds out motions of the "
                    "remaining ones", c->ntrain);
    if (c->video.enabled)
        return perr(p, MR_ECONFIG, c->study.line, "[study] writes tables and plots, no video: "
                    "set [video] enabled = false (render a fold with a plain leave_one_out "
                    "config)");
    if (c->write_amc)
        return perr(p, MR_ECONFIG, c->study.line, "[study] writes tables and plots, no AMC "
                    "files: set [output] amc = false");
    if (!c->study.nencodings) {
        c->study.encodings[0] = c->encoding;
        c->study.nencodings = 1;
    }
    static const double sg[] = { 0.5, 0.75, 1, 1.5, 2 };
    static const int ng[] = { 6, 8, 10, 12, 16 };
    static const int kg[] = { 5, 10, 20 };
    static const double rg[] = { 1e-4, 1e-3, 1e-2 };
    if (default_list((void **)&c->study.sigma_grid, &c->study.nsigma, sg, sizeof sg, sizeof *sg) ||
        default_list((void **)&c->study.neighbors_grid, &c->study.nneighbors, ng, sizeof ng, sizeof *ng) ||
        default_list((void **)&c->study.k_grid, &c->study.nk, kg, sizeof kg, sizeof *kg) ||
        default_list((void **)&c->study.ridge_grid, &c->study.nridge, rg, sizeof rg, sizeof *rg))
        return oom(p);
    return 0;
}

static int check_video(pstate *p)
{
    cfg *c = p->c;
    /* panels: resolve "<id>:<dim>", "<id>" and "original" */
    if (p->npanels) {
        c->video.panels = calloc((size_t)p->npanels, sizeof *c->video.panels);
        if (!c->video.panels)
            return oom(p);
        for (int i = 0; i < p->npanels; i++) {
            char *tok = p->panels[i].tok;
            int line = p->panels[i].line;
            cfg_panel *pn = &c->video.panels[i];
            pn->line = line;
            c->video.npanels = i + 1;
            if (!strcmp(tok, "original")) {
                pn->method = -1;
                pn->dim = 0;
                continue;
            }
            if (!strncmp(tok, "amc:", 4)) {
                /* a motion read back from an AMC file (e.g. an earlier
                 * run's reconstruction), relative to the config */
                if (!ends_with_ci(tok + 4, ".amc"))
                    return perr(p, MR_ECONFIG, line, "[video] panels: '%s': expected "
                                "'amc:<file>.amc'", tok);
                if (!c->skeleton)
                    return perr(p, MR_ECONFIG, line, "[video] panels: '%s' needs [data] "
                                "skeleton = <file.asf> to be read", tok);
                pn->method = CFG_PANEL_AMC;
                pn->dim = 0;
                if (!(pn->amc_path = path_join_norm(p->base, tok + 4)))
                    return oom(p);
                continue;
            }
            char *colon = strrchr(tok, ':');
            if (colon)
                *colon = 0;
            int mi = find_method(c, tok);
            if (mi < 0) {
                if (colon)
                    *colon = ':';
                return perr(p, MR_ECONFIG, line, "[video] panels: '%s' names no configured "
                            "method (expected 'original' or '<method id>:<dim>')", tok);
            }
            cfg_method *m = &c->methods[mi];
            pn->method = mi;
            if (!colon) {
                pn->dim = m->ndims ? m->dims[m->ndims - 1] : 0;
                continue;
            }
            int dim;
            if (parse_int(colon + 1, &dim))
                return perr(p, MR_ECONFIG, line, "[video] panels: '%s:%s': '%s' is not a "
                            "whole number", tok, colon + 1, colon + 1);
            int found = 0;
            for (int j = 0; j < m->ndims; j++)
                found |= m->dims[j] == dim;
            if (!found)
                return perr(p, MR_ECONFIG, line, "[video] panels: '%s:%d': %d is not one of "
                            "[%s] dims", tok, dim, dim, m->id);
            pn->dim = dim;
        }
    } else {
        /* default: the original, then each method at its largest dimension */
        int n = 1 + c->nmethods;
        if (n > CFG_MAX_PANELS)
            n = CFG_MAX_PANELS;
        c->video.panels = calloc((size_t)n, sizeof *c->video.panels);
        if (!c->video.panels)
            return oom(p);
        c->video.panels[0].method = -1;
        for (int i = 1; i < n; i++) {
            cfg_method *m = &c->methods[i - 1];
            c->video.panels[i].method = i - 1;
            c->video.panels[i].dim = m->ndims ? m->dims[m->ndims - 1] : 0;
        }
        c->video.npanels = n;
    }
    if (c->video.rows > 0 && c->video.cols > 0 &&
        c->video.rows * c->video.cols < c->video.npanels)
        return perr(p, MR_ERANGE, p->rows_line, "[video] rows x cols = %d x %d holds fewer "
                    "than the %d panels", c->video.rows, c->video.cols, c->video.npanels);

    /* which motion is shown: one the pipeline reconstructs. With
     * leave_one_out those are the training motions (each held out in turn);
     * otherwise the test motions, or without any, the training motions
     * (reconstructed in-sample). */
    int from_train = c->leave_one_out || c->ntest == 0;
    if (c->video.motion) {
        if (from_train) {
            for (int i = 0; i < c->ntrain && c->video.motion_train < 0; i++)
                if (!strcmp(c->train[i].stem, c->video.motion))
                    c->video.motion_train = i;
        } else {
            for (int i = 0; i < c->ntest && c->video.motion_test < 0; i++)
                if (!strcmp(c->test[i].stem, c->video.motion))
                    c->video.motion_test = i;
        }
        if (c->video.motion_test < 0 && c->video.motion_train < 0)
            return perr(p, MR_ECONFIG, p->motion_line,
                        "[video] motion: '%s' is not %s (give a file stem such as '%s')",
                        c->video.motion,
                        c->leave_one_out ? "a training motion (with leave_one_out the held-out "
                                           "training motions are the ones reconstructed)"
                        : from_train ? "a training motion"
                                     : "a test motion",
                        from_train ? c->train[0].stem : c->test[0].stem);
    } else {
        const cfg_file *f = from_train ? &c->train[0] : &c->test[0];
        if (from_train)
            c->video.motion_train = 0;
        else
            c->video.motion_test = 0;
        c->video.motion = strdup(f->stem);
        if (!c->video.motion)
            return oom(p);
    }
    return 0;
}

static int fill_string_defaults(pstate *p)
{
    cfg *c = p->c;
    if (!c->video.file && !(c->video.file = strdup("comparison.mp4")))
        return oom(p);
    if (!c->video.preset && !(c->video.preset = strdup("veryfast")))
        return oom(p);
    if (!c->out_dir) {
        char *stem = path_stem(c->path);
        if (!stem)
            return oom(p);
        size_t n = strlen(stem) + 5;
        c->out_dir = malloc(n);
        if (c->out_dir)
            snprintf(c->out_dir, n, "out/%s", *stem ? stem : "config");
        free(stem);
        if (!c->out_dir)
            return oom(p);
    }
    return 0;
}

/* ---- public ------------------------------------------------------------ */

int cfg_parse(const char *text, size_t len, const char *name, const char *base_dir,
              cfg *out, mr_err *err)
{
    pstate p;
    memset(&p, 0, sizeof p);
    memset(out, 0, sizeof *out);
    p.c = out;
    p.name = name && *name ? name : "config";
    p.base = base_dir && *base_dir ? base_dir : NULL;
    p.err = err;
    p.text = text ? text : "";
    p.len = text ? len : 0;

    cfg_defaults(out);
    out->path = strdup(p.name);
    out->base_dir = strdup(p.base ? p.base : ".");
    if (!out->path || !out->base_dir) {
        oom(&p);
        goto done;
    }

    int r = ini_parse_stream(reader, &p, handler, &p);
    if (r == -2)
        oom(&p);
    else if (r > 0 && (!p.code || r < p.errline)) {
        /* inih's own complaint, on a line before ours */
        p.code = 0;
        perr(&p, MR_ECONFIG, r, "syntax error: expected '[section]', 'key = value' or a "
             "'; comment'");
    }
    if (p.code)
        goto done;
    if (check_files(&p) || check_methods(&p) || check_study(&p) || check_video(&p) || fill_string_defaults(&p))
        goto done;

done:
    for (int i = 0; i < p.nseen; i++) {
        free(p.seen[i].section);
        free(p.seen[i].key);
    }
    free(p.seen);
    for (int i = 0; i < p.npanels; i++)
        free(p.panels[i].tok);
    free(p.panels);
    free(p.mlines);
    if (p.code) {
        cfg_free(out);
        return p.code;
    }
    return 0;
}

static int check_readable(cfg *c, const char *key, const char *path, int line, mr_err *err)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return mr_err_set(err, MR_ENOENT, c->path, line, "%s: cannot read '%s': %s",
                          key, path, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return mr_err_set(err, MR_ENOENT, c->path, line, "%s: '%s' is not a file",
                          key, path);
    FILE *f = fopen(path, "rb");
    if (!f)
        return mr_err_set(err, MR_ENOENT, c->path, line, "%s: cannot read '%s': %s",
                          key, path, strerror(errno));
    fclose(f);
    return 0;
}

int cfg_load(const char *path, cfg *out, mr_err *err)
{
    int ret = 0;
    char *buf = NULL, *dir = NULL;
    memset(out, 0, sizeof *out);
    if (!path || !*path)
        return mr_err_set(err, MR_EARG, NULL, 0, "cfg_load: no path");
    FILE *f = fopen(path, "rb");
    if (!f)
        return mr_err_set(err, MR_ENOENT, path, 0, "cannot open the configuration: %s",
                          strerror(errno));
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 4096 > cap) {
            cap = cap ? cap * 2 : 8192;
            char *q = realloc(buf, cap);
            if (!q) {
                ret = mr_err_set(err, MR_ENOMEM, path, 0, "out of memory reading the file");
                fclose(f);
                goto fail;
            }
            buf = q;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        ret = mr_err_set(err, MR_ENOENT, path, 0, "cannot read the configuration: %s", strerror(errno));
        fclose(f);
        goto fail;
    }
    fclose(f);

    const char *slash = strrchr(path, '/');
    if (slash) {
        dir = strndup(path, slash == path ? 1 : (size_t)(slash - path));
        if (!dir) {
            ret = mr_err_set(err, MR_ENOMEM, path, 0, "out of memory");
            goto fail;
        }
    }
    ret = cfg_parse(buf, len, path, dir, out, err);
    if (ret < 0)
        goto fail;
    if (out->skeleton &&
        (ret = check_readable(out, "[data] skeleton", out->skeleton, out->skeleton_line, err)) < 0)
        goto fail;
    for (int i = 0; i < out->ntrain; i++)
        if ((ret = check_readable(out, "[data] train", out->train[i].path, out->train[i].line, err)) < 0)
            goto fail;
    for (int i = 0; out->video.enabled && i < out->video.npanels; i++)
        if (out->video.panels[i].amc_path &&
            (ret = check_readable(out, "[video] panels", out->video.panels[i].amc_path,
                                  out->video.panels[i].line, err)) < 0)
            goto fail;
    for (int i = 0; i < out->ntest; i++)
        if ((ret = check_readable(out, "[data] test", out->test[i].path, out->test[i].line, err)) < 0)
            goto fail;
    free(buf);
    free(dir);
    return 0;
fail:
    cfg_free(out);
    free(buf);
    free(dir);
    return ret;
}

void cfg_free(cfg *c)
{
    if (!c)
        return;
    free(c->path);
    free(c->base_dir);
    free(c->skeleton);
    for (int i = 0; i < c->ntrain; i++) {
        free(c->train[i].path);
        free(c->train[i].stem);
    }
    free(c->train);
    for (int i = 0; i < c->ntest; i++) {
        free(c->test[i].path);
        free(c->test[i].stem);
    }
    free(c->test);
    for (int i = 0; i < c->nmethods; i++) {
        free(c->methods[i].id);
        free(c->methods[i].dims);
    }
    free(c->methods);
    free(c->study.sigma_grid);
    free(c->study.neighbors_grid);
    free(c->study.k_grid);
    free(c->study.ridge_grid);
    free(c->out_dir);
    free(c->video.file);
    free(c->video.motion);
    for (int i = 0; i < c->video.npanels; i++)
        free(c->video.panels[i].amc_path);
    free(c->video.panels);
    free(c->video.preset);
    free(c->video.stills);
    memset(c, 0, sizeof *c);
}

const char *cfg_method_type_name(cfg_method_type t)
{
    switch (t) {
    case CFG_PCA: return "pca";
    case CFG_KPCA: return "kpca";
    case CFG_ISOMAP: return "isomap";
    }
    return "?";
}

const char *cfg_preimage_name(cfg_preimage p)
{
    switch (p) {
    case CFG_PRE_DEFAULT: return "default";
    case CFG_PRE_KWOK_TSANG: return "kwok_tsang";
    case CFG_PRE_FIXED_POINT: return "fixed_point";
    case CFG_PRE_LEARNED: return "learned";
    case CFG_PRE_BARYCENTRIC: return "barycentric";
    }
    return "?";
}
