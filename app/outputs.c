/* outputs: the run's output names and their checks. See outputs.h. */
#include "app/outputs.h"

#include <dirent.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app/manifest.h"
#include "app/report.h"
#include "app/motion_out.h"
#include "app/study_table.h"
#include "core/path.h"

/* One output, relative to the output folder. */
typedef struct oname {
    char *rel;        /* "amc/07_01_pca_r2.amc", "errors.csv", "sub/x.mp4" */
    int any_dim;      /* 1: rel is "amc/<motion>_<id>_r" and any "<digits>.amc" may follow
                         (".bvh", ".npy" in bvh/, positions/)
                         (a var_fraction PCA: its dim is chosen by the fit) */
    int video;        /* 1: the video's own path ([video] file) */
} oname;

/* One input of the run. */
typedef struct oinput {
    const char *path; /* as the config resolved it */
    const char *key;  /* "[data] train", ...; NULL for the config itself */
    int line;
    dev_t dev;
    ino_t ino;
} oinput;

typedef struct ocheck {
    const cfg *c;
    const char *dir;   /* the output folder as given */
    char *real;        /* its resolved path (realpath) */
    int from_cli;
    oname *names; int nnames, cap;
    oinput *in; int nin;
    strmap owned;      /* the files the folder's manifest.json lists (app/manifest.h) */
    int has_manifest;  /* 1: the folder has one */
    int owner_pass;    /* 1: the second pass, which checks only that no
                          existing output is a file of the user's */
    mr_err *err;
} ocheck;

static int nomem(ocheck *k)
{
    return mr_err_set(k->err, MR_ENOMEM, NULL, 0, "out of memory");
}

/* ---- the names ------------------------------------------------------------ */

static int add_name(ocheck *k, int any_dim, int video, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static int add_name(ocheck *k, int any_dim, int video, const char *fmt, ...)
{
    if (k->nnames == k->cap) {
        int cap = k->cap ? 2 * k->cap : 16;
        oname *v = realloc(k->names, sizeof *v * (size_t)cap);
        if (!v)
            return nomem(k);
        k->names = v;
        k->cap = cap;
    }
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    char *s = n < 0 ? NULL : malloc((size_t)n + 1);
    if (!s)
        return nomem(k);
    va_start(ap, fmt);
    vsnprintf(s, (size_t)n + 1, fmt, ap);
    va_end(ap);
    k->names[k->nnames++] = (oname){ .rel = s, .any_dim = any_dim, .video = video };
    return 0;
}

/* Per reconstructed motion and method dim, "<folder>/<motion>_<method>_r<dim>.<ext>",
 * as app/motion_out.c and app/positions.c write them: folder NULL gives
 * amc/...amc for AMC motions and bvh/...bvh for BVH ones; "positions"
 * gives .npy files for both, with the originals' <motion>.npy. */
static int recon_names(ocheck *k, const char *folder)
{
    const cfg *c = k->c;
    int n = 0;
    const cfg_file *f = motion_out_reconstructed(c, &n);
    for (int i = 0; i < n; i++) {
        const char *dir = folder ? folder : f[i].is_bvh ? "bvh" : "amc";
        const char *ext = folder ? "npy" : dir;
        if (folder && add_name(k, 0, 0, "%s/%s.%s", dir, f[i].stem, ext))
            return MR_ENOMEM;
        for (int mi = 0; mi < c->nmethods; mi++) {
            const cfg_method *m = &c->methods[mi];
            if (!m->ndims && add_name(k, 1, 0, "%s/%s_%s_r", dir, f[i].stem, m->id))
                return MR_ENOMEM;
            for (int d = 0; d < m->ndims; d++)
                if (add_name(k, 0, 0, "%s/%s_%s_r%d.%s", dir, f[i].stem, m->id, m->dims[d], ext))
                    return MR_ENOMEM;
        }
    }
    return 0;
}

static int list_names(ocheck *k)
{
    const cfg *c = k->c;
    if (c->study.enabled) { /* app/study_table.c; the study writes no AMC, no video */
        if (c->write_table && (add_name(k, 0, 0, "study.csv") ||
                               add_name(k, 0, 0, "study_folds.csv") ||
                               add_name(k, 0, 0, "study.json")))
            return MR_ENOMEM;
        for (int e = 0; c->write_plot && e < c->study.nencodings; e++)
            if (add_name(k, 0, 0, "study_%s.png", study_table_encoding(c, e)))
                return MR_ENOMEM;
        return 0;
    }
    if (c->write_amc && recon_names(k, NULL))
        return MR_ENOMEM;
    if (c->write_positions &&
        (recon_names(k, "positions") || add_name(k, 0, 0, "positions/joints.json")))
        return MR_ENOMEM;
    if (c->write_table && (add_name(k, 0, 0, "errors.csv") || add_name(k, 0, 0, "errors.json")))
        return MR_ENOMEM;
    if (c->write_plot && (add_name(k, 0, 0, "errors.png") || add_name(k, 0, 0, "errors.svg") ||
                          add_name(k, 0, 0, "errors_angle.png") ||
                          add_name(k, 0, 0, "errors_angle.svg")))
        return MR_ENOMEM;
    if (report_wanted(c) && (add_name(k, 0, 0, REPORT_HTML) || add_name(k, 0, 0, REPORT_XML)))
        return MR_ENOMEM;
    if (!c->video.enabled)
        return 0;
    if (add_name(k, 0, 1, "%s", c->video.file))
        return MR_ENOMEM;
    int no_memory = 0;
    char *poster = report_poster_name(c, &no_memory);
    int ret = no_memory ? nomem(k) : poster ? add_name(k, 0, 0, "%s", poster) : 0;
    free(poster);
    if (ret)
        return ret;
    char *stem = c->video.nstills ? path_stem(c->video.file) : NULL;
    if (c->video.nstills && !stem)
        return nomem(k);
    for (int i = 0; ret == 0 && i < c->video.nstills; i++)
        ret = add_name(k, 0, 0, "stills/%s_%d.png", stem, c->video.stills[i]);
    free(stem);
    return ret;
}

/* 1 when name (a file name, no folder) is "<base><digits><ext>". */
static int dim_match(const char *base, const char *name, const char *ext)
{
    size_t n = strlen(base);
    if (strncmp(name, base, n))
        return 0;
    const char *p = name + n, *q = p;
    while (*q >= '0' && *q <= '9')
        q++;
    return q > p && !strcmp(q, ext);
}

/* ---- the inputs ----------------------------------------------------------- */

static void add_input(ocheck *k, const char *path, const char *key, int line)
{
    struct stat sb;
    if (stat(path, &sb) != 0) /* cfg_load opened it; gone since: the loader reports it */
        return;
    k->in[k->nin++] = (oinput){ .path = path, .key = key, .line = line, .dev = sb.st_dev,
                                .ino = sb.st_ino };
}

static int list_inputs(ocheck *k)
{
    const cfg *c = k->c;
    k->in = calloc((size_t)(2 + 2 * (c->ntrain + c->ntest + c->video.npanels)), sizeof *k->in);
    if (!k->in)
        return nomem(k);
    add_input(k, c->path, NULL, 0);
    if (c->skeleton)
        add_input(k, c->skeleton, "[data] skeleton", c->skeleton_line);
    for (int s = 0; s < 2; s++) {
        const cfg_file *f = s ? c->test : c->train;
        const char *key = s ? "[data] test" : "[data] train";
        for (int i = 0; i < (s ? c->ntest : c->ntrain); i++) {
            add_input(k, f[i].path, key, f[i].line);
            if (f[i].skeleton_from == CFG_SKEL_NAMED || f[i].skeleton_from == CFG_SKEL_AUTO)
                add_input(k, f[i].skeleton, key, f[i].skeleton_line); /* the motion's own ASF */
        }
    }
    for (int i = 0; c->video.enabled && i < c->video.npanels; i++) {
        if (c->video.panels[i].amc_path)
            add_input(k, c->video.panels[i].amc_path, "[video] panels", c->video.panels[i].line);
        if (c->video.panels[i].asf_path)
            add_input(k, c->video.panels[i].asf_path, "[video] panels", c->video.panels[i].line);
    }
    return 0;
}

/* ---- the checks ----------------------------------------------------------- */

/* An error about output n, at the key that asks for it: [video] file for
 * the video's path when given, else the output folder's. */
static int name_err(const ocheck *k, const oname *n, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int name_err(const ocheck *k, const oname *n, const char *fmt, ...)
{
    const cfg *c = k->c;
    const char *file = c->path, *key = "[output] dir";
    int line = c->out_dir_line;
    if (n->video && c->video.file_line) {
        key = "[video] file";
        line = c->video.file_line;
    } else if (k->from_cli) {
        file = "mocaprender";
        key = "-o";
        line = 0;
    }
    char msg[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return mr_err_set(k->err, MR_ECONFIG, file, line, "%s: %s", key, msg);
}

/* What is at path (k->dir/<part of n's name>) may stay: not a symbolic link,
 * a folder when leaf is 0, not a folder when it is 1.
 * *gone: nothing is there (nor, then, below). */
static int check_entry(const ocheck *k, const oname *n, const char *path, int leaf, int *gone)
{
    struct stat sb;
    *gone = lstat(path, &sb) != 0;
    if (*gone)
        return 0;
    if (S_ISLNK(sb.st_mode)) {
        /* The output folder is replaced as a whole (stage.h): the run writes
         * its files into a new folder, never through a link in the old one. */
        char to[PATH_MAX];
        ssize_t len = readlink(path, to, sizeof to - 1);
        to[len < 0 ? 0 : len] = 0;
        return name_err(k, n, "'%s' is a symbolic link (to '%s') where the run writes '%s/%s': "
                        "the output folder is replaced as a whole, so the run does not write "
                        "through links in it; remove the link or write into another folder",
                        path, to, k->dir, n->rel);
    }
    if (stat(path, &sb) != 0)
        return 0;
    if (!leaf && !S_ISDIR(sb.st_mode))
        return name_err(k, n, "'%s' is not a folder, but the run writes '%s/%s' inside it",
                        path, k->dir, n->rel);
    if (leaf && S_ISDIR(sb.st_mode))
        return name_err(k, n, "'%s' is a folder, where the run writes a file", path);
    return 0;
}

static int check_owner(const ocheck *k, const oname *n, const char *path);

/* The file at path (output n) may be written: checked as an entry, and not
 * one of the run's inputs (in the owner pass: not a file of the user's). */

static int check_leaf(const ocheck *k, const oname *n, const char *path)
{
    struct stat sb;
    if (k->owner_pass)
        return lstat(path, &sb) == 0 ? check_owner(k, n, path) : 0;
    int gone, ret = check_entry(k, n, path, 1, &gone);
    if (ret < 0 || gone || stat(path, &sb) != 0)
        return ret;
    for (int i = 0; i < k->nin; i++) {
        const oinput *in = &k->in[i];
        if (in->dev != sb.st_dev || in->ino != sb.st_ino)
            continue;
        if (!in->key)
            return mr_err_set(k->err, MR_ECONFIG, k->c->path, 0, "the config '%s' would be "
                              "replaced by this run's output '%s': an output may not overwrite "
                              "an input of the same run (write into another output folder)",
                              in->path, path);
        return mr_err_set(k->err, MR_ECONFIG, k->c->path, in->line, "%s: '%s' would be "
                          "replaced by this run's output '%s': an output may not overwrite an "
                          "input of the same run (write into another output folder, or move "
                          "the input)", in->key, in->path, path);
    }
    return 0;
}

/* The existing file at path (output n) is the earlier run's: a run owns
 * the files its predecessor's manifest lists; any other is the user's and
 * is never overwritten. */
static int check_owner(const ocheck *k, const oname *n, const char *path)
{
    const char *rel = path + strlen(k->dir);
    while (*rel == '/')
        rel++;
    if (strmap_get(&k->owned, rel, strlen(rel)) < 0)
        return name_err(k, n, "'%s' is in the way: %s, so it is not an earlier run's output, "
                        "and a run never overwrites a file it did not write; move it away (or "
                        "delete it), or write into another folder", path,
                        k->has_manifest ? "the folder's " MANIFEST_NAME " does not list it"
                                        : "the folder has no " MANIFEST_NAME);
    return 0;
}

/* The extension after an any_dim name's digits, by its folder. */
static const char *any_dim_ext(const char *rel)
{
    return !strncmp(rel, "bvh/", 4) ? ".bvh" : !strncmp(rel, "positions/", 10) ? ".npy" : ".amc";
}

/* Output n: every folder on its way, then the file (for any_dim, every
 * file in its folder the fit may write). */
static int check_name(const ocheck *k, const oname *n)
{
    char path[PATH_MAX];
    int len = snprintf(path, sizeof path, "%s/%s", k->dir, n->rel), gone = 0, ret = 0;
    if (len < 0 || len >= (int)sizeof path)
        return name_err(k, n, "'%s/%s' is too long a path", k->dir, n->rel);
    size_t base = strlen(k->dir) + 1;
    for (char *s = strchr(path + base, '/'); s && !gone && ret == 0; s = strchr(s + 1, '/')) {
        *s = 0;
        ret = check_entry(k, n, path, 0, &gone);
        *s = '/';
    }
    if (ret < 0 || gone)
        return ret;
    if (!n->any_dim)
        return check_leaf(k, n, path);
    char *slash = strrchr(path, '/'), file[PATH_MAX];
    *slash = 0;
    DIR *d = opendir(path);
    for (struct dirent *e; d && ret == 0 && (e = readdir(d));)
        if (dim_match(slash + 1, e->d_name, any_dim_ext(n->rel)) &&
            snprintf(file, sizeof file, "%s/%s", path, e->d_name) < (int)sizeof file)
            ret = check_leaf(k, n, file);
    if (d)
        closedir(d);
    return ret;
}

/* The video's folders are not other outputs' files ("errors.csv/x.mp4"). */
static int check_video_folder(const ocheck *k, const oname *v)
{
    for (const char *s = strchr(v->rel, '/'); s; s = strchr(s + 1, '/')) {
        size_t len = (size_t)(s - v->rel);
        for (int i = 0; i < k->nnames; i++)
            if (strlen(k->names[i].rel) == len && !strncmp(k->names[i].rel, v->rel, len))
                return name_err(k, v, "'%s' puts the video into a folder '%.*s', but that is "
                                "also one of this run's files", v->rel, (int)len, v->rel);
    }
    return 0;
}

int outputs_check(const cfg *c, const char *out_dir, int from_cli, mr_err *err)
{
    ocheck k = { .c = c, .dir = out_dir, .from_cli = from_cli, .err = err };
    struct stat sb;
    int ret = list_names(&k);
    for (int i = 0; ret == 0 && i < k.nnames; i++)
        if (k.names[i].video)
            ret = check_video_folder(&k, &k.names[i]);
    if (ret < 0)
        goto done;
    /* A folder the run makes holds nothing yet; one that cannot be made or
     * is no folder, stage_open reports. */
    if (stat(out_dir, &sb) != 0 || !S_ISDIR(sb.st_mode) ||
        !(k.real = realpath(out_dir, NULL)) || (ret = list_inputs(&k)) < 0 ||
        (ret = manifest_owned(out_dir, out_dir, &k.owned, &k.has_manifest, err)) < 0)
        goto done;
    for (int i = 0; ret == 0 && i < k.nnames; i++)
        ret = check_name(&k, &k.names[i]);
    k.owner_pass = 1; /* after every other check, whose messages say more */
    for (int i = 0; ret == 0 && i < k.nnames; i++)
        ret = check_name(&k, &k.names[i]);
done:
    for (int i = 0; i < k.nnames; i++)
        free(k.names[i].rel);
    free(k.names);
    free(k.in);
    free(k.real);
    strmap_free(&k.owned);
    return ret;
}
