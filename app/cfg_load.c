/* cfg_load: reading a config, INI through inih (cfg_parse, cfg_load). See
 * cfg.h, and cfg_table.c for the schema every key is read by.
 *
 * inih calls a handler for every key = value pair without telling which line
 * it is on (Debian builds it without INI_HANDLER_LINENO), so the text is fed
 * through our own line reader (ini_parse_stream), which counts physical
 * lines, catches lines too long for inih's fixed buffer before inih cuts
 * them in two, and registers [section] headers (inih does not report empty
 * sections). The handler looks the key up in the table and hands the value
 * to cfg_value_set (cfg_value.c); the cross-key rules run after the last
 * line (cfg_check.c). The first error wins; inih keeps going, we keep the
 * first.
 */
#include "app/cfg.h"
#include "app/cfg_int.h"

#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <ini.h>

#include "core/fileio.h"
#include "core/vec.h"

/* ---- defaults: the table's, in one place ------------------------------- */

/* Every plain-section default (cfg_table.h says how defaults apply). */
static int cfg_defaults(cfg_pstate *p)
{
    for (int i = 0; i < cfg_nkeys; i++) {
        const cfg_key *k = &cfg_keys[i];
        if (k->def && !(k->scope & CFG_S_METHODS) &&
            cfg_value_set(p, k, p->c, cfg_section_of_key(k)->name, k->def))
            return p->code;
    }
    return 0;
}

/* A new method section's defaults: other types' rows first, then its own. */
static int method_defaults(cfg_pstate *p, cfg_method *m)
{
    unsigned own = cfg_section_of_method((int)m->type)->scope;
    for (int pass = 0; pass < 2; pass++) {
        for (int i = 0; i < cfg_nkeys; i++) {
            const cfg_key *k = &cfg_keys[i];
            int mine = (k->scope & own) != 0;
            if (!k->def || !(k->scope & CFG_S_METHODS) ||
                (pass == 0 && (mine || (k->flags & CFG_F_OWN_TYPE))) || (pass == 1 && !mine))
                continue;
            if (cfg_value_set(p, k, m, m->id, k->def))
                return p->code;
        }
    }
    return 0;
}

/* ---- sections ---------------------------------------------------------- */

/* "a, b, c": the names of the rows in scope (flags: rows that have them),
 * or of the sections (sections = 1: plain ones, 2: method types) into buf. */
static void name_list(char *buf, size_t size, unsigned scope, unsigned flags, int sections)
{
    size_t o = 0;
    buf[0] = 0;
    int n = sections ? cfg_nsections : cfg_nkeys;
    for (int i = 0; i < n && o < size; i++) {
        const char *name;
        if (sections) {
            if ((cfg_sections[i].method >= 0) != (sections == 2))
                continue;
            name = cfg_sections[i].name;
        } else {
            if (!(cfg_keys[i].scope & scope) || (cfg_keys[i].flags & flags) != flags)
                continue;
            name = cfg_keys[i].name;
        }
        o += (size_t)snprintf(buf + o, size - o, sections ? "%s[%s]" : "%s%s",
                              o ? ", " : "", name);
    }
}

/* Method type from a section name ("kpca.fixed" -> CFG_KPCA); -1 if the
 * name is not a method section. */
static int method_type_of(const char *s)
{
    const char *dot = strchr(s, '.');
    size_t n = dot ? (size_t)(dot - s) : strlen(s);
    int t = -1;
    for (int i = 0; i < cfg_nsections && t < 0; i++)
        if (cfg_sections[i].method >= 0 && strlen(cfg_sections[i].name) == n &&
            !strncmp(s, cfg_sections[i].name, n))
            t = cfg_sections[i].method;
    if (t < 0 || !dot)
        return t;
    if (!dot[1])
        return -1;
    for (const char *q = dot + 1; *q; q++)
        if (!isalnum((unsigned char)*q) && *q != '_' && *q != '-')
            return -1;
    return t;
}

static void method_begin(cfg_pstate *p, const char *name, int t)
{
    cfg *c = p->c;
    int j = cfg_find_method(c, name);
    if (j >= 0) {
        cfg_perr(p, MR_ECONFIG, p->line, "method section '[%s]' given twice (first on line %d)",
                 name, c->methods[j].line);
        return;
    }
    if (cfg_append_room(&c->methods, c->nmethods, sizeof *c->methods)) {
        cfg_oom(p);
        return;
    }
    cfg_method *m = &c->methods[c->nmethods];
    memset(m, 0, sizeof *m);
    m->type = (cfg_method_type)t;
    m->line = p->line;
    if (!(m->id = strdup(name))) {
        cfg_oom(p);
        return;
    }
    c->nmethods++;
    method_defaults(p, m);
}

static void section_begin(cfg_pstate *p, const char *name)
{
    cfg *c = p->c;
    if (!strcmp(name, "study") && !c->study.enabled) {
        c->study.enabled = 1;
        c->study.line = p->line;
    }
    if (!strcmp(name, "video") && !p->video_line)
        p->video_line = p->line;
    if (cfg_section_find(name))
        return;
    int t = method_type_of(name);
    if (t < 0) {
        char plain[128], methods[64];
        name_list(plain, sizeof plain, 0, 0, 1);
        name_list(methods, sizeof methods, 0, 0, 2);
        cfg_perr(p, MR_ECONFIG, p->line, "unknown section '[%s]' (expected %s or a method: %s, "
                 "optionally with a '.name' suffix)", name, plain, methods);
        return;
    }
    method_begin(p, name, t);
}

/* ---- the line reader --------------------------------------------------- */

/* The hint for a too-long line: the key before '=' or ':' if it is one. */
static void long_line_error(cfg_pstate *p, const char *s, size_t n, int limit)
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
    int is_list = 0;
    for (int i = 0; i < cfg_nkeys; i++)
        if ((cfg_keys[i].flags & CFG_F_REPEAT) && !strcmp(key, cfg_keys[i].name))
            is_list = 1;
    /* inih's buffer of limit bytes holds the line, its end and a NUL */
    if (is_list)
        cfg_perr(p, MR_ECONFIG, p->line,
                 "line too long: %zu characters; inih's limit is %d plus the line end; "
                 "split the list over several '%s =' lines", n, limit - 2, key);
    else
        cfg_perr(p, MR_ECONFIG, p->line,
                 "line too long: %zu characters; inih's limit is %d plus the line end; shorten it",
                 n, limit - 2);
}

/* A [section] header in str, as inih finds it: up to ']' unless an inline
 * comment (';' after whitespace) comes first. */
static void find_section(cfg_pstate *p, const char *str)
{
    const char *a = str;
    while (*a && isspace((unsigned char)*a))
        a++;
    if (*a != '[')
        return;
    const char *q = a + 1;
    int was_space = 0;
    while (*q && *q != ']' && !(*q == ';' && was_space)) {
        was_space = isspace((unsigned char)*q);
        q++;
    }
    if (*q != ']')
        return;
    /* inih keeps 49 characters of a section name (its MAX_SECTION, 50, is
     * not in its header) and would report the next key in the cut one */
    char sec[64];
    size_t sl = (size_t)(q - (a + 1));
    if (sl > 49) {
        cfg_perr(p, MR_ECONFIG, p->line,
                 "section name too long: %zu characters; inih keeps at most 49", sl);
        return;
    }
    memcpy(sec, a + 1, sl);
    sec[sl] = 0;
    section_begin(p, sec);
}

static char *reader(char *str, int num, void *stream)
{
    cfg_pstate *p = stream;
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
            cfg_perr(p, MR_ECONFIG, p->line, "NUL byte in the configuration (binary file?)");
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
    find_section(p, str);
    return str;
}

/* ---- the key handler --------------------------------------------------- */

/* Records a scalar key; a second sighting in the same section is an error. */
static int once(cfg_pstate *p, const char *section, const char *key)
{
    int first = cfg_seen_line(p, section, key);
    if (first) {
        char lists[64];
        name_list(lists, sizeof lists, ~0u, CFG_F_REPEAT, 0);
        return cfg_perr(p, MR_ECONFIG, p->line, "[%s] %s given twice (first on line %d); %s%s%s",
                        section, key, first, p->indented
                        ? "an indented line continues the key above it: remove the indentation"
                        : "only list keys (", p->indented ? "" : lists,
                        p->indented ? "" : ") may repeat");
    }
    if (cfg_append_room(&p->seen, p->nseen, sizeof *p->seen))
        return cfg_oom(p);
    cfg_seen *k = &p->seen[p->nseen];
    k->section = strdup(section);
    k->key = strdup(key);
    if (!k->section || !k->key) {
        free(k->section);
        free(k->key);
        return cfg_oom(p);
    }
    k->line = p->line;
    p->nseen++;
    return 0;
}

static int unknown_key(cfg_pstate *p, const cfg_section *s, const char *section,
                       const char *key)
{
    char keys[512];
    name_list(keys, sizeof keys, s->scope, 0, 0);
    if (s->method >= 0)
        return cfg_perr(p, MR_ECONFIG, p->line, "unknown key '%s' in [%s] (a %s method takes %s)",
                        key, section, s->name, keys);
    return cfg_perr(p, MR_ECONFIG, p->line, "unknown key '%s' in [%s] (expected %s)", key,
                    section, keys);
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    cfg_pstate *p = user;
    if (p->code)
        return 1; /* the first error is kept; the rest is not looked at */
    if (!value)
        value = "";
    if (!*section) {
        cfg_perr(p, MR_ECONFIG, p->line, "key '%s' comes before any [section]", name);
        return 1;
    }
    const cfg_section *s = cfg_section_find(section);
    void *base = p->c;
    if (!s) {
        int mi = cfg_find_method(p->c, section);
        if (mi < 0) {
            cfg_perr(p, MR_ECONFIG, p->line, "unknown section '[%s]'", section);
            return 1;
        }
        base = &p->c->methods[mi];
        s = cfg_section_of_method((int)p->c->methods[mi].type);
    }
    const cfg_key *k = cfg_key_find(s->scope, name);
    if (!k)
        unknown_key(p, s, section, name);
    else if ((k->flags & CFG_F_REPEAT) || !once(p, section, name))
        cfg_value_set(p, k, base, section, value);
    return 1;
}

/* ---- public ------------------------------------------------------------ */

int cfg_parse(const char *text, size_t len, const char *name, const char *base_dir,
              cfg *out, mr_err *err)
{
    cfg_pstate p;
    memset(&p, 0, sizeof p);
    memset(out, 0, sizeof *out);
    p.c = out;
    p.name = name && *name ? name : "config";
    p.base = base_dir && *base_dir ? base_dir : NULL;
    p.err = err;
    p.text = text ? text : "";
    p.len = text ? len : 0;

    out->video.motion_test = out->video.motion_train = -1;
    out->path = strdup(p.name);
    out->base_dir = strdup(p.base ? p.base : ".");
    if (!out->path || !out->base_dir) {
        cfg_oom(&p);
        goto done;
    }
    if (cfg_defaults(&p))
        goto done;

    int r = ini_parse_stream(reader, &p, handler, &p);
    if (r == -2)
        cfg_oom(&p);
    else if (r > 0 && (!p.code || r < p.errline)) {
        /* inih's own complaint, on a line before ours */
        p.code = 0;
        cfg_perr(&p, MR_ECONFIG, r, "syntax error: expected '[section]', 'key = value' or a "
                 "'; comment'");
    }
    if (!p.code)
        cfg_check(&p);

done:
    for (int i = 0; i < p.nseen; i++) {
        free(p.seen[i].section);
        free(p.seen[i].key);
    }
    free(p.seen);
    for (int i = 0; i < p.npanels; i++)
        free(p.panels[i].tok);
    free(p.panels);
    if (p.code) {
        cfg_free(out);
        return p.code;
    }
    return 0;
}

/* path can be opened for reading; else MR_ENOENT at line, the message
 * "<key>: cannot read '<path>': <why><hint>". */
static int check_readable(cfg *c, const char *key, const char *path, int line,
                          const char *hint, mr_err *err)
{
    struct stat st;
    FILE *f = NULL;
    if (stat(path, &st) != 0 || (S_ISREG(st.st_mode) && !(f = fopen(path, "rb"))))
        return mr_err_set(err, MR_ENOENT, c->path, line, "%s: cannot read '%s': %s%s",
                          key, path, strerror(errno), hint);
    if (!S_ISREG(st.st_mode))
        return mr_err_set(err, MR_ENOENT, c->path, line, "%s: '%s' is not a file%s",
                          key, path, hint);
    fclose(f);
    return 0;
}

/* The skeleton of an AMC motion whose own line named it (`@`, auto), with
 * the rule that gave its path and what to set. */
static int check_motion_skeleton(cfg *c, const char *key, const cfg_file *f, mr_err *err)
{
    if (f->skeleton_from != CFG_SKEL_NAMED && f->skeleton_from != CFG_SKEL_AUTO)
        return 0; /* none (BVH), or [data] skeleton's, checked at its line */
    char what[600], hint[400];
    snprintf(what, sizeof what, "%s: the skeleton of '%s'", key, f->stem);
    if (f->skeleton_from == CFG_SKEL_AUTO)
        snprintf(hint, sizeof hint, " (from [data] skeleton = auto, which takes NN.asf beside "
                 "NN_MM.amc: put the subject's ASF there, name it as '<file.amc>@<file.asf>', "
                 "or set [data] skeleton = <file.asf>)");
    else
        snprintf(hint, sizeof hint, " (named after the '@' of '%s@...': give an ASF file that "
                 "exists, relative to the config)", f->stem);
    return check_readable(c, what, f->skeleton, f->skeleton_line, hint, err);
}

/* Every file the config names can be opened for reading. */
static int check_files_readable(cfg *c, mr_err *err)
{
    int ret = 0;
    if (c->skeleton &&
        (ret = check_readable(c, "[data] skeleton", c->skeleton, c->skeleton_line, "", err)) < 0)
        return ret;
    for (int i = 0; i < c->ntrain; i++)
        if ((ret = check_readable(c, "[data] train", c->train[i].path, c->train[i].line, "",
                                  err)) < 0 ||
            (ret = check_motion_skeleton(c, "[data] train", &c->train[i], err)) < 0)
            return ret;
    for (int i = 0; c->video.enabled && i < c->video.npanels; i++)
        if ((c->video.panels[i].amc_path &&
             (ret = check_readable(c, "[video] panels", c->video.panels[i].amc_path,
                                   c->video.panels[i].line, "", err)) < 0) ||
            (c->video.panels[i].asf_path &&
             (ret = check_readable(c, "[video] panels", c->video.panels[i].asf_path,
                                   c->video.panels[i].line, "", err)) < 0))
            return ret;
    for (int i = 0; i < c->ntest; i++)
        if ((ret = check_readable(c, "[data] test", c->test[i].path, c->test[i].line, "",
                                  err)) < 0 ||
            (ret = check_motion_skeleton(c, "[data] test", &c->test[i], err)) < 0)
            return ret;
    return 0;
}

int cfg_load(const char *path, cfg *out, mr_err *err)
{
    int ret = 0;
    char *buf = NULL, *dir = NULL;
    size_t len = 0;
    memset(out, 0, sizeof *out);
    if (!path || !*path)
        return mr_err_set(err, MR_EARG, NULL, 0, "cfg_load: no path");
    if ((ret = fio_read_input(path, "the configuration", FIO_MAX_CONFIG, &buf, &len, err)) < 0)
        goto fail;
    const char *slash = strrchr(path, '/');
    if (slash) {
        dir = strndup(path, slash == path ? 1 : (size_t)(slash - path));
        if (!dir) {
            ret = mr_err_set(err, MR_ENOMEM, path, 0, "out of memory");
            goto fail;
        }
    }
    if ((ret = cfg_parse(buf, len, path, dir, out, err)) < 0 ||
        (ret = check_files_readable(out, err)) < 0)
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
