/* cfg_check: the rules between keys, checked once the whole file is read,
 * and the defaults that follow from other keys (the video's panels and
 * motion, the study's encodings, the output folder). See cfg_int.h. */
#include "app/cfg_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/path.h"

/* ---- [data] ------------------------------------------------------------ */

/* `auto`: "<folder of f>/<f's stem up to its first '_'>.asf". A new string
 * or NULL (out of memory). */
static char *auto_skeleton(const cfg_file *f)
{
    const char *slash = strrchr(f->path, '/');
    size_t dn = slash ? (size_t)(slash - f->path) + 1 : 0;
    size_t sn = strcspn(f->stem, "_");
    char *s = malloc(dn + sn + sizeof ".asf");
    if (s) {
        memcpy(s, f->path, dn);
        memcpy(s + dn, f->stem, sn);
        strcpy(s + dn + sn, ".asf");
    }
    return s;
}

/* Every AMC motion's skeleton: its own (`file.amc@file.asf`), else [data]
 * skeleton's file, else by the `auto` rule; none of them is an error. */
static int resolve_skeletons(cfg_pstate *p)
{
    cfg *c = p->c;
    for (int s = 0; s < 2; s++) {
        cfg_file *f = s ? c->test : c->train;
        int n = s ? c->ntest : c->ntrain;
        for (int i = 0; i < n; i++) {
            if (f[i].is_bvh || f[i].skeleton)
                continue;
            if (!c->skeleton && !c->skeleton_auto)
                return cfg_perr(p, MR_ECONFIG, f[i].line, "[data] %s: '%s' is an AMC motion; "
                                "give [data] skeleton = <file.asf> (for every AMC motion), "
                                "[data] skeleton = auto (NN.asf beside each NN_MM.amc), or "
                                "name its own as '<file.amc>@<file.asf>'",
                                s ? "test" : "train", f[i].path);
            f[i].skeleton = c->skeleton ? strdup(c->skeleton) : auto_skeleton(&f[i]);
            if (!f[i].skeleton)
                return cfg_oom(p);
            f[i].skeleton_from = c->skeleton ? CFG_SKEL_DATA : CFG_SKEL_AUTO;
            f[i].skeleton_line = c->skeleton ? c->skeleton_line : f[i].line;
        }
    }
    return 0;
}

/* The motion name (stem) names outputs: two different files may not share
 * it, and a file may appear only once within train or within test. */
static int check_stems(cfg_pstate *p)
{
    cfg *c = p->c;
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
                        return cfg_perr(p, MR_ECONFIG, f[i].line,
                                        "[data] motions '%s' and '%s' (line %d) have the same "
                                        "name '%s'", f[i].path, g[j].path, g[j].line, f[i].stem);
                    if (t == s)
                        return cfg_perr(p, MR_ECONFIG, f[i].line,
                                        "[data] %s: '%s' is listed twice (first on line %d)",
                                        s ? "test" : "train", f[i].path, g[j].line);
                }
            }
        }
    }
    return 0;
}

static int check_files(cfg_pstate *p)
{
    cfg *c = p->c;
    if (c->ntrain < 1)
        return cfg_perr(p, MR_ECONFIG, 0, "no training motions: give [data] train = <files>");
    if (c->leave_one_out && c->ntrain < 2)
        return cfg_perr(p, MR_ECONFIG, c->train[0].line,
                        "[data] leave_one_out needs at least 2 training motions (%d given)",
                        c->ntrain);
    return resolve_skeletons(p) || check_stems(p) ? p->code : 0;
}

/* ---- methods ----------------------------------------------------------- */

/* No method, a [video] section: the motions are rendered as they are. There
 * is nothing to hold out, study, write as AMC or tabulate. */
static int render_only(cfg_pstate *p)
{
    cfg *c = p->c;
    if (c->study.enabled)
        return cfg_perr(p, MR_ECONFIG, c->study.line, "[study] compares methods: add [pca], "
                        "[kpca] or [isomap] with dims = ...");
    if (c->leave_one_out)
        return cfg_perr(p, MR_ECONFIG, cfg_seen_line(p, "data", "leave_one_out"),
                        "[data] leave_one_out holds motions out of a method's training set; "
                        "without a method section the motions are only rendered: remove it "
                        "or add a method");
    c->render_only = 1;
    c->write_amc = c->write_table = c->write_plot = 0;
    return 0;
}

static int check_methods(cfg_pstate *p)
{
    cfg *c = p->c;
    if (c->nmethods < 1 && (!p->video_line || !c->video.enabled))
        return cfg_perr(p, MR_ECONFIG, 0,
                        "no method sections: add [pca], [kpca] or [isomap] with dims = ... "
                        "(or a [video] section to render the motions as they are)");
    if (c->nmethods < 1)
        return render_only(p);
    for (int i = 0; i < c->nmethods; i++) {
        cfg_method *m = &c->methods[i];
        if (m->type == CFG_PCA && m->var_fraction > 0 && m->ndims > 0)
            return cfg_perr(p, MR_ECONFIG, cfg_seen_line(p, m->id, "var_fraction"),
                            "[%s] give either dims (line %d) or var_fraction, not both",
                            m->id, cfg_seen_line(p, m->id, "dims"));
        if (m->ndims < 1 && !(m->type == CFG_PCA && m->var_fraction > 0))
            return cfg_perr(p, MR_ECONFIG, m->line, "[%s] needs dims = <one or more "
                            "dimensions>%s", m->id,
                            m->type == CFG_PCA ? " (or var_fraction > 0)" : "");
    }
    return 0;
}

/* ---- [study] ----------------------------------------------------------- */

/* `auto` values need [study]; the study needs fixed dims. */
static int check_auto(cfg_pstate *p)
{
    cfg *c = p->c;
    for (int i = 0; i < c->nmethods; i++) {
        cfg_method *m = &c->methods[i];
        if (!c->study.enabled && (m->auto_sigma || m->auto_neighbors || m->auto_k || m->auto_ridge ||
                                  m->auto_inducing || m->auto_iterations))
            return cfg_perr(p, MR_ECONFIG, m->line, "[%s]: 'auto' values are chosen by the "
                            "study's inner cross-validation; add a [study] section", m->id);
        if (m->auto_sigma && m->kernel_linear)
            return cfg_perr(p, MR_ECONFIG, m->line, "[%s]: sigma = auto needs the Gaussian "
                            "kernel", m->id);
        if (m->type == CFG_PCA && m->var_fraction > 0 && c->study.enabled)
            return cfg_perr(p, MR_ECONFIG, cfg_seen_line(p, m->id, "var_fraction"),
                            "[%s] var_fraction: the study needs fixed dims", m->id);
    }
    return 0;
}

/* [study] needs leave_one_out, three motions, no video, no AMC. */
static int check_study(cfg_pstate *p)
{
    cfg *c = p->c;
    if (check_auto(p))
        return p->code;
    if (!c->study.enabled)
        return 0;
    if (!c->leave_one_out)
        return cfg_perr(p, MR_ECONFIG, c->study.line, "[study] runs leave-one-motion-out over "
                        "the training motions: set [data] leave_one_out = true");
    if (c->ntrain < 3)
        return cfg_perr(p, MR_ECONFIG, c->study.line, "[study] needs at least 3 training "
                        "motions (%d given): each fold's inner cross-validation holds out "
                        "motions of the remaining ones", c->ntrain);
    if (c->video.enabled)
        return cfg_perr(p, MR_ECONFIG, c->study.line, "[study] writes tables and plots, no "
                        "video: set [video] enabled = false (render a fold with a plain "
                        "leave_one_out config)");
    if (c->write_amc)
        return cfg_perr(p, MR_ECONFIG, c->study.line, "[study] writes tables and plots, no AMC "
                        "files: set [output] amc = false");
    if (c->write_positions)
        return cfg_perr(p, MR_ECONFIG, cfg_seen_line(p, "output", "positions"), "[study] writes "
                        "tables and plots, no joint positions: set [output] positions = false");
    if (!c->study.nencodings) { /* derived default: the [features] encoding */
        c->study.encodings[0] = c->encoding;
        c->study.nencodings = 1;
    }
    return 0;
}

/* ---- [video] ----------------------------------------------------------- */

/* A method's panel without a dim: its largest (0 for a var_fraction PCA). */
static int largest_dim(const cfg_method *m)
{
    return m->ndims ? m->dims[m->ndims - 1] : 0;
}

/* "<id>:<dim>" or "<id>" (tok is cut at its last ':' and mended). */
static int method_panel(cfg_pstate *p, char *tok, int line, cfg_panel *pn)
{
    cfg *c = p->c;
    char *colon = strrchr(tok, ':');
    if (colon)
        *colon = 0;
    int mi = cfg_find_method(c, tok);
    if (mi < 0) {
        if (colon)
            *colon = ':';
        return cfg_perr(p, MR_ECONFIG, line, "[video] panels: '%s' names no configured method "
                        "(expected 'original' or '<method id>:<dim>')", tok);
    }
    cfg_method *m = &c->methods[mi];
    pn->method = mi;
    if (!colon) {
        pn->dim = largest_dim(m);
        return 0;
    }
    int dim, found = 0;
    if (cfg_parse_int(colon + 1, &dim))
        return cfg_perr(p, MR_ECONFIG, line, "[video] panels: '%s:%s': '%s' is not a whole "
                        "number", tok, colon + 1, colon + 1);
    for (int j = 0; j < m->ndims; j++)
        found |= m->dims[j] == dim;
    if (!found)
        return cfg_perr(p, MR_ECONFIG, line, "[video] panels: '%s:%d': %d is not one of [%s] "
                        "dims", tok, dim, dim, m->id);
    pn->dim = dim;
    return 0;
}

/* The index of the motion named stem in train then test, or -1. */
static int find_motion(const cfg *c, const char *stem)
{
    for (int i = 0; i < c->ntrain + c->ntest; i++)
        if (!strcmp(i < c->ntrain ? c->train[i].stem : c->test[i - c->ntrain].stem, stem))
            return i;
    return -1;
}

/* Without a method: one original panel per motion, train then test (a test
 * motion that is also a training motion once), the first CFG_MAX_PANELS. */
static int motion_panels(cfg_pstate *p)
{
    cfg *c = p->c;
    int n = 0;
    for (int i = 0; i < c->ntrain + c->ntest && n < CFG_MAX_PANELS; i++) {
        if (i >= c->ntrain && find_motion(c, c->test[i - c->ntrain].stem) < c->ntrain)
            continue;
        c->video.panels[n++] = (cfg_panel){ .method = -1, .motion = i, .line = p->video_line };
    }
    c->video.npanels = n;
    return 0;
}

/* One `panels` entry: "original", "amc:<file>.amc" or a method's; without a
 * method section, a motion's name too. */
static int resolve_panel(cfg_pstate *p, char *tok, int line, cfg_panel *pn)
{
    pn->line = line;
    pn->motion = -1;
    if (!strcmp(tok, "original")) {
        pn->method = -1;
        pn->dim = 0;
        return 0;
    }
    if (p->c->render_only && strncmp(tok, "amc:", 4)) { /* a motion by its name */
        pn->method = -1;
        if ((pn->motion = find_motion(p->c, tok)) >= 0)
            return 0;
        return cfg_perr(p, MR_ECONFIG, line, "[video] panels: '%s' names no motion (without a "
                        "method section a panel is 'original', a motion's name such as '%s', "
                        "or 'amc:<file>.amc')", tok, p->c->train[0].stem);
    }
    if (strncmp(tok, "amc:", 4))
        return method_panel(p, tok, line, pn);
    /* a motion read back from an AMC file (e.g. an earlier run's
     * reconstruction), relative to the config, on the shown motion's
     * skeleton or the one after an '@' */
    char *asf = cfg_split_asf(tok + 4);
    if (!cfg_ends_with_ci(tok + 4, ".amc") || (asf && !cfg_ends_with_ci(asf, ".asf"))) {
        if (asf)
            asf[-1] = '@';
        return cfg_perr(p, MR_ECONFIG, line, "[video] panels: '%s': expected "
                        "'amc:<file>.amc' or 'amc:<file>.amc@<file>.asf'", tok);
    }
    pn->method = CFG_PANEL_AMC;
    pn->dim = 0;
    if (!(pn->amc_path = path_join_norm(p->base, tok + 4)) ||
        (asf && !(pn->asf_path = path_join_norm(p->base, asf))))
        return cfg_oom(p);
    return 0;
}

/* The panels given, or by default the original, then each method at its
 * largest dimension (at most CFG_MAX_PANELS). */
static int make_panels(cfg_pstate *p)
{
    cfg *c = p->c;
    int n = p->npanels ? p->npanels : c->render_only ? c->ntrain + c->ntest : 1 + c->nmethods;
    if (n > CFG_MAX_PANELS)
        n = CFG_MAX_PANELS;
    c->video.panels = calloc((size_t)n, sizeof *c->video.panels);
    if (!c->video.panels)
        return cfg_oom(p);
    if (!p->npanels && c->render_only)
        return motion_panels(p);
    if (!p->npanels) {
        c->video.panels[0].method = -1;
        c->video.panels[0].motion = -1;
        for (int i = 1; i < n; i++) {
            c->video.panels[i].motion = -1;
            c->video.panels[i].method = i - 1;
            c->video.panels[i].dim = largest_dim(&c->methods[i - 1]);
        }
        c->video.npanels = n;
        return 0;
    }
    for (int i = 0; i < n; i++) {
        c->video.npanels = i + 1;
        if (resolve_panel(p, p->panels[i].tok, p->panels[i].line, &c->video.panels[i]))
            return p->code;
    }
    return 0;
}

/* Without a method the shown motion (`original`, the video's title, the
 * path every panel follows) is any motion: by default the first panel's. */
static int pick_any_motion(cfg_pstate *p)
{
    cfg *c = p->c;
    int i = c->video.motion ? find_motion(c, c->video.motion)
          : c->video.panels[0].motion >= 0 ? c->video.panels[0].motion : 0;
    if (i < 0)
        return cfg_perr(p, MR_ECONFIG, cfg_seen_line(p, "video", "motion"),
                        "[video] motion: '%s' is not a training or test motion (give a file "
                        "stem such as '%s')", c->video.motion, c->train[0].stem);
    if (i < c->ntrain)
        c->video.motion_train = i;
    else
        c->video.motion_test = i - c->ntrain;
    if (c->video.motion)
        return 0;
    c->video.motion = strdup(i < c->ntrain ? c->train[i].stem : c->test[i - c->ntrain].stem);
    return c->video.motion ? 0 : cfg_oom(p);
}

/* Which motion is shown: one the pipeline reconstructs. With leave_one_out
 * those are the training motions (each held out in turn); otherwise the
 * test motions, or without any, the training motions (in-sample). */
static int pick_motion(cfg_pstate *p)
{
    cfg *c = p->c;
    if (c->render_only)
        return pick_any_motion(p);
    int from_train = c->leave_one_out || c->ntest == 0;
    const cfg_file *f = from_train ? c->train : c->test;
    int n = from_train ? c->ntrain : c->ntest, *idx;
    idx = from_train ? &c->video.motion_train : &c->video.motion_test;
    if (!c->video.motion) { /* derived default: the first of them */
        *idx = 0;
        return (c->video.motion = strdup(f[0].stem)) ? 0 : cfg_oom(p);
    }
    for (int i = 0; i < n && *idx < 0; i++)
        if (!strcmp(f[i].stem, c->video.motion))
            *idx = i;
    if (*idx >= 0)
        return 0;
    return cfg_perr(p, MR_ECONFIG, cfg_seen_line(p, "video", "motion"),
                    "[video] motion: '%s' is not %s (give a file stem such as '%s')",
                    c->video.motion,
                    c->leave_one_out ? "a training motion (with leave_one_out the held-out "
                                       "training motions are the ones reconstructed)"
                    : from_train ? "a training motion"
                                 : "a test motion",
                    f[0].stem);
}

/* An `amc:` panel is measured against the shown motion, joint angle by joint
 * angle: that motion must be an AMC motion too (a BVH skeleton has another
 * DOF layout). */
static int check_amc_panels(cfg_pstate *p)
{
    cfg *c = p->c;
    const cfg_file *f = c->video.motion_test >= 0 ? &c->test[c->video.motion_test]
                                                  : &c->train[c->video.motion_train];
    for (int i = 0; i < c->video.npanels; i++)
        if (c->video.panels[i].method == CFG_PANEL_AMC && f->is_bvh)
            return cfg_perr(p, MR_ECONFIG, c->video.panels[i].line, "[video] panels: panel %d "
                            "'%s' is an AMC motion, but the shown motion '%s' is a BVH motion "
                            "(an AMC panel is measured against the shown motion on an ASF "
                            "skeleton)", i + 1, c->video.panels[i].amc_path, f->stem);
    return 0;
}

static int check_video(cfg_pstate *p)
{
    cfg *c = p->c;
    if (make_panels(p))
        return p->code;
    if (c->video.rows > 0 && c->video.cols > 0 && c->video.rows * c->video.cols < c->video.npanels) {
        int line = cfg_seen_line(p, "video", "rows");
        return cfg_perr(p, MR_ERANGE, line ? line : cfg_seen_line(p, "video", "cols"),
                        "[video] rows x cols = %d x %d holds fewer than the %d panels",
                        c->video.rows, c->video.cols, c->video.npanels);
    }
    if (pick_motion(p))
        return p->code;
    return check_amc_panels(p);
}

/* ---- names written into the outputs ------------------------------------ */

/* The length of the UTF-8 sequence at u (1 to 4 bytes), or 0 when it is not
 * one (RFC 3629: no overlong forms, no surrogates, nothing past U+10FFFF). */
static int utf8_len(const unsigned char *u)
{
    unsigned c = u[0], v, min;
    int n;
    if (c < 0x80)
        return 1;
    if ((c & 0xE0) == 0xC0)
        n = 2, min = 0x80, v = c & 0x1F;
    else if ((c & 0xF0) == 0xE0)
        n = 3, min = 0x800, v = c & 0x0F;
    else if ((c & 0xF8) == 0xF0)
        n = 4, min = 0x10000, v = c & 0x07;
    else
        return 0;
    for (int i = 1; i < n; i++) {
        if ((u[i] & 0xC0) != 0x80) /* a NUL ends it here too */
            return 0;
        v = v << 6 | (u[i] & 0x3F);
    }
    return v < min || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF) ? 0 : n;
}

/* 0 when s is UTF-8 text; else -1, and s into buf (cap bytes) with every
 * byte that is not part of a UTF-8 character written as \xHH, so that the
 * message itself is text. */
int cfg_utf8_check(const char *s, char *buf, size_t cap)
{
    int bad = 0;
    size_t o = 0;
    for (const unsigned char *u = (const unsigned char *)s; *u;) {
        int n = utf8_len(u);
        bad |= !n;
        if (o + 5 < cap && n) { /* room for 4 bytes or an escape, and the NUL */
            memcpy(buf + o, u, (size_t)n);
            o += (size_t)n;
        } else if (o + 5 < cap) {
            o += (size_t)snprintf(buf + o, cap - o, "\\x%02X", *u);
        }
        u += n ? n : 1;
    }
    buf[o] = 0;
    return bad ? -1 : 0;
}

/* Motion names (file stems) go into errors.json, the plot's and the video's
 * text (cairo takes UTF-8 only) and the AMC file names; the config's path
 * into errors.json and study.json. A name that is not UTF-8 has no faithful
 * place in them: refused, with its key's line. */
static int check_text_names(cfg_pstate *p)
{
    cfg *c = p->c;
    char shown[512];
    if (cfg_utf8_check(c->path, shown, sizeof shown))
        return cfg_perr(p, MR_ECONFIG, 0, "the config's path '%s' is not UTF-8 text (the "
                        "tables record it): rename the file or its folder", shown);
    for (int s = 0; s < 2; s++) {
        cfg_file *f = s ? c->test : c->train;
        int n = s ? c->ntest : c->ntrain;
        for (int i = 0; i < n; i++)
            if (cfg_utf8_check(f[i].stem, shown, sizeof shown))
                return cfg_perr(p, MR_ECONFIG, f[i].line, "[data] %s: the motion name '%s' is "
                                "not UTF-8 text (it is written into the tables, the plot and "
                                "the video): rename the file", s ? "test" : "train", shown);
    }
    for (int i = 0; c->video.enabled && i < c->video.npanels; i++) {
        const cfg_panel *pn = &c->video.panels[i];
        char *stem = pn->amc_path ? path_stem(pn->amc_path) : NULL;
        int bad = stem && cfg_utf8_check(stem, shown, sizeof shown);
        free(stem);
        if (bad)
            return cfg_perr(p, MR_ECONFIG, pn->line, "[video] panels: the motion name '%s' is "
                            "not UTF-8 text (it labels the panel): rename the file", shown);
    }
    return 0;
}

/* ---- [output] ---------------------------------------------------------- */

/* Derived default: out/<config stem> ("out/config" for a name without one). */
static int default_out_dir(cfg_pstate *p)
{
    cfg *c = p->c;
    if (c->out_dir)
        return 0;
    char *stem = path_stem(c->path);
    if (!stem)
        return cfg_oom(p);
    size_t n = strlen(stem) + 5;
    c->out_dir = malloc(n);
    if (c->out_dir)
        snprintf(c->out_dir, n, "out/%s", *stem ? stem : "config");
    free(stem);
    return c->out_dir ? 0 : cfg_oom(p);
}

int cfg_check(cfg_pstate *p)
{
    cfg *c = p->c;
    c->skeleton_line = cfg_seen_line(p, "data", "skeleton");
    c->out_dir_line = cfg_seen_line(p, "output", "dir");
    c->video.file_line = cfg_seen_line(p, "video", "file");
    c->video.stills_line = cfg_seen_line(p, "video", "stills");
    static const char *const grid_keys[] = { "rows", "cols", "width", "height", "panels" };
    for (int i = 0; i < 5 && !c->video.grid_line; i++)
        c->video.grid_line = cfg_seen_line(p, "video", grid_keys[i]);
    if (check_files(p) || check_methods(p) || check_study(p) || check_video(p) ||
        check_text_names(p) || default_out_dir(p))
        return p->code;
    return 0;
}
