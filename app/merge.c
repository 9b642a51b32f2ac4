/* merge: a sharded run's parts checked and joined. See merge.h. */
#include "app/merge.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "core/fileio.h"
#include "core/path.h"
#include "core/vec.h"
#include "app/cli.h"
#include "app/manifest.h"
#include "app/units.h"
#include "app/versions.h"

/* What every part must share with this merge: the tool's version and
 * libraries, the config's and the inputs' hashes. */
typedef struct ours {
    char config[65];
    char (*inputs)[65];
    int ninputs;
    version_entry libs[VERSIONS_N];
} ours;

/* A refusal (MR_ECONFIG, exit status 2) naming the part folder shown. */
static int refuse(mr_err *err, const char *shown, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int refuse(mr_err *err, const char *shown, const char *fmt, ...)
{
    char what[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return mr_err_set(err, MR_ECONFIG, shown, 0, "%s", what);
}

static int ours_init(const cfg *c, ours *o, mr_err *err)
{
    manifest_input *in = NULL;
    int n = 0, ret = manifest_inputs(c, &in, &n);
    long long size;
    if (ret < 0 || !(o->inputs = calloc((size_t)n + 1, sizeof *o->inputs))) {
        free(in);
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    }
    o->ninputs = n;
    ret = manifest_sha256_file(c->path, o->config, &size, err);
    for (int i = 0; ret == 0 && i < n; i++)
        ret = manifest_sha256_file(in[i].path, o->inputs[i], &size, err);
    free(in);
    versions_get(o->libs);
    return ret;
}

static const char *str(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

/* The tool, its version and its libraries' versions as ours. */
static int check_versions(const cJSON *m, const ours *o, const char *shown, mr_err *err)
{
    const char *tool = str(m, "tool"), *ver = str(m, "version");
    if (!tool || strcmp(tool, "mocaprender") || !ver || strcmp(ver, MR_VERSION))
        return refuse(err, shown, "made by %s %s, not by this mocaprender " MR_VERSION
                      ": rerun its shard with this version", tool ? tool : "another tool",
                      ver ? ver : "(no version)");
    const cJSON *libs = cJSON_GetObjectItemCaseSensitive(m, "libraries");
    for (int i = 0; i < VERSIONS_N; i++) {
        const cJSON *l = cJSON_GetArrayItem(libs, i);
        const char *name = str(l, "name"), *v = str(l, "version");
        if (name && v && !strcmp(name, o->libs[i].name) &&
            (!strcmp(v, VERSIONS_NOT_LOADED) || !strcmp(o->libs[i].version, VERSIONS_NOT_LOADED)))
            continue; /* a video library one side did not load: nothing of it is in the part */
        if (!name || !v || strcmp(name, o->libs[i].name) || strcmp(v, o->libs[i].version))
            return refuse(err, shown, "made with %s %s, another library than this merge's: "
                          "rerun its shard where the merge runs, or merge where the shards "
                          "ran", o->libs[i].name, v ? v : "(none)");
    }
    return 0;
}

/* The config's and the inputs' hashes as ours. */
static int check_inputs(const cJSON *m, const ours *o, const char *shown, mr_err *err)
{
    const cJSON *conf = cJSON_GetObjectItemCaseSensitive(m, "config");
    const char *h = str(conf, "sha256");
    if (!h || strcmp(h, o->config))
        return refuse(err, shown, "made from another config (its SHA-256 %.12s..., this "
                      "one's %.12s...): merge the parts of one config, or rerun this shard",
                      h ? h : "(none)", o->config);
    const cJSON *in = cJSON_GetObjectItemCaseSensitive(m, "inputs");
    if (cJSON_GetArraySize(in) != o->ninputs)
        return refuse(err, shown, "made from other input files (their list differs): "
                      "rerun this shard");
    for (int i = 0; i < o->ninputs; i++) {
        const cJSON *e = cJSON_GetArrayItem(in, i);
        const char *s = str(e, "sha256"), *p = str(e, "path");
        if (!s || strcmp(s, o->inputs[i]))
            return refuse(err, shown, "made from another %s (its SHA-256 differs from "
                          "this one's %.12s...): rerun this shard", p ? p : "input file",
                          o->inputs[i]);
    }
    return 0;
}

/* Every file the manifest lists, with its size and SHA-256 now. */
static int check_files(const cJSON *m, const char *dir, const char *shown, mr_err *err)
{
    const cJSON *files = cJSON_GetObjectItemCaseSensitive(m, "files"), *f;
    int has_part = 0;
    cJSON_ArrayForEach(f, files) {
        const char *p = str(f, "path"), *h = str(f, "sha256");
        const cJSON *sz = cJSON_GetObjectItemCaseSensitive(f, "size");
        if (!p || !h || !cJSON_IsNumber(sz) || strstr(p, "..") || p[0] == '/')
            return refuse(err, shown, "its manifest.json has a bad \"files\" entry");
        char *path = path_join(dir, p), hex[65];
        long long size = -1;
        mr_err e2 = {0};
        int ret = path ? manifest_sha256_file(path, hex, &size, &e2) : MR_ENOMEM;
        free(path);
        if (ret == MR_ENOMEM)
            return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        if (ret < 0 || size != (long long)sz->valuedouble || strcmp(hex, h))
            return refuse(err, shown, "%s%s is missing, or not the file its manifest.json "
                          "lists (size or SHA-256): the part was changed after its shard "
                          "wrote it; rerun the shard", p, ret < 0 ? " cannot be read: it" : "");
        has_part |= !strcmp(p, PART_NAME);
    }
    return has_part ? 0 : refuse(err, shown, "its manifest.json does not list " PART_NAME
                                 ": not a part folder written by --shard");
}

static int check_manifest(const char *dir, const char *shown, const ours *o, mr_err *err)
{
    char *path = path_join(dir, MANIFEST_NAME), *text = NULL;
    size_t len = 0;
    mr_err e2 = {0};
    int ret = path ? fio_read_input(path, NULL, FIO_MAX_CONFIG, &text, &len, &e2) : MR_ENOMEM;
    free(path);
    if (ret == MR_ENOMEM)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    if (ret < 0)
        return refuse(err, shown, "no readable " MANIFEST_NAME ": not a part folder "
                      "written by --shard, or its shard did not finish (rerun it)");
    cJSON *m = cJSON_ParseWithLength(text, len);
    free(text);
    const char *fmt = m ? str(m, "format") : NULL;
    if (!fmt || strcmp(fmt, MANIFEST_FORMAT))
        ret = refuse(err, shown, MANIFEST_NAME " is not a mocaprender manifest");
    else if ((ret = check_versions(m, o, shown, err)) == 0 &&
             (ret = check_inputs(m, o, shown, err)) == 0)
        ret = check_files(m, dir, shown, err);
    cJSON_Delete(m);
    return ret;
}

/* ---- the units: each once, none missing ------------------------------------ */

/* The error for the units no part holds (owner -1): how many, the shards
 * of N they belong to when every part was cut N ways, the first few, and
 * the command that reruns them. */
static int missing(const cfg *c, const int *owner, int total, int nshards, mr_err *err)
{
    int nmiss = 0, first = -1;
    char shards[256] = "", units[900] = "", d[200];
    size_t so = 0, uo = 0;
    for (int u = 0; u < total; u++) {
        if (owner[u] >= 0)
            continue;
        if (first < 0)
            first = u;
        if (nmiss++ < 4) {
            units_describe(c, u, d, sizeof d);
            uo += (size_t)snprintf(units + uo, uo < sizeof units ? sizeof units - uo : 0,
                                   "%s%d (%s)", nmiss > 1 ? "; " : "", u, d);
        }
        int seen = 0; /* its shard listed already? */
        for (int v = 0; nshards && v < u; v++)
            seen |= owner[v] < 0 && v % nshards == u % nshards;
        if (nshards && !seen && so < sizeof shards)
            so += (size_t)snprintf(shards + so, sizeof shards - so, "%s%d/%d",
                                   so ? ", " : "", u % nshards, nshards);
    }
    if (!nmiss)
        return 0;
    char run[400] = "rerun them with --shard and merge again";
    if (nshards)
        snprintf(run, sizeof run, "they are shard%s %s's: rerun %s (`mocaprender --shard "
                 "%d/%d %s`%s) and merge again", strchr(shards, ',') ? "s" : "", shards,
                 strchr(shards, ',') ? "each" : "it", first % nshards, nshards, c->path,
                 strchr(shards, ',') ? ", ..." : "");
    return mr_err_set(err, MR_ECONFIG, "mocaprender merge", 0,
                      "the parts lack %d of the %d units: %s%s; %s", nmiss, total, units,
                      nmiss > 4 ? "; ..." : "", run);
}

/* The parts' units into owner (the part index of each unit): each once. */
static int own_units(const cfg *c, const part *ps, const char *const *dirs, int n, int *owner,
                     int total, mr_err *err)
{
    for (int u = 0; u < total; u++)
        owner[u] = -1;
    for (int i = 0; i < n; i++) {
        if (ps[i].total != total)
            return refuse(err, dirs[i], "cut into other units than this config's: "
                          "rerun its shard");
        for (int j = 0; j < ps[i].nunits; j++) {
            int u = ps[i].units[j];
            if (owner[u] >= 0) {
                char d[200], what[400];
                units_describe(c, u, d, sizeof d);
                snprintf(what, sizeof what, "unit %d (%s) is also in %s: give each shard's "
                         "part once", u, d, dirs[owner[u]]);
                return mr_err_set(err, MR_ECONFIG, dirs[i], 0, "%s", what);
            }
            owner[u] = i;
        }
    }
    int ns = ps[0].n; /* the shards' N, when they share it */
    for (int i = 1; i < n; i++)
        ns = ps[i].n == ns ? ns : 0;
    return missing(c, owner, total, ns, err);
}

/* The unit a single run's row comes from. */
static int row_unit(const cfg *c, const result *r)
{
    return units_index(c, (unit){ .fold = r->fold ? r->fold - 1 : 0,
                                  .item = r->method < 0 ? UNIT_BASELINES : r->method });
}

/* The parts' rows into all, in unit order. */
static int join(const cfg *c, const part *ps, int n, const int *owner, int total, part *all,
                mr_err *err)
{
    int ret = 0;
    for (int i = 0; ret == 0 && i < n; i++) {
        all->seconds += ps[i].seconds;
        all->nfeatures = ps[i].nfeatures;
        for (int j = 0; ret == 0 && j < ps[i].study.n; j++)
            ret = study_table_add(&all->study, &ps[i].study.rows[j], err);
    }
    for (int i = 0; ret == 0 && i < n; i++)
        for (int j = 0; ret == 0 && j < ps[i].npanels; j++) {
            part_panel q = ps[i].panels[j];
            q.from = i;
            for (int m = 0; m < all->npanels; m++)
                if (all->panels[m].p == q.p)
                    return mr_err_set(err, MR_ECONFIG, "mocaprender merge", 0, "video panel "
                                      "%d is in two parts: give each shard's part once", q.p + 1);
            if (vec_reserve(&all->panels, &all->cap_panels, all->npanels + 1,
                            sizeof *all->panels) < 0)
                return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            all->panels[all->npanels++] = q;
        }
    for (int u = 0; u < total; u++)
        all->units[all->nunits++] = u;
    /* a single run's rows in the order it makes them: fold by fold, the
     * baselines and then each method */
    int hb = units_has_baselines(c);
    for (int f = 0; ret == 0 && f < units_folds(c); f++)
        for (int item = -hb; ret == 0 && item < c->nmethods; item++) {
            int u = units_index(c, (unit){ .fold = f, .item = item });
            const part *p = &ps[owner[u]];
            for (int j = 0; ret == 0 && j < p->res.n; j++)
                if (row_unit(c, &p->res.v[j]) == u)
                    ret = results_add(&all->res, &p->res.v[j], err);
        }
    return ret;
}

int merge_read(const cfg *c, const char *const *dirs, int n, part *all, mr_err *err)
{
    int total = units_count(c), ret = 0;
    ours o = {0};
    part *ps = calloc((size_t)n + 1, sizeof *ps);
    int *owner = calloc((size_t)total + 1, sizeof *owner);
    *all = (part){ .k = 0, .n = 1, .total = total };
    all->units = calloc((size_t)total + 1, sizeof *all->units);
    if (!ps || !owner || !all->units) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto done;
    }
    if ((ret = ours_init(c, &o, err)) < 0)
        goto done;
    for (int i = 0; ret == 0 && i < n; i++)
        if ((ret = check_manifest(dirs[i], dirs[i], &o, err)) == 0)
            ret = part_read(dirs[i], dirs[i], c, &ps[i], err);
    if (ret == 0)
        ret = own_units(c, ps, dirs, n, owner, total, err);
    if (ret == 0)
        ret = join(c, ps, n, owner, total, all, err);
done:
    for (int i = 0; ps && i < n; i++)
        part_free(&ps[i]);
    free(ps);
    free(owner);
    free(o.inputs);
    return ret;
}

/* ---- the parts' other files ------------------------------------------------- */

static int copy_file(const char *from, const char *to, mr_err *err)
{
    char *buf = NULL;
    size_t len = 0;
    int ret = fio_read_input(from, NULL, (size_t)1 << 40, &buf, &len, err);
    if (ret == 0) {
        char *slash = strrchr(to, '/');
        if (slash) {
            *slash = 0;
            ret = fio_mkdirs(to, err);
            *slash = '/';
        }
        if (ret == 0)
            ret = fio_write_atomic(to, buf, len, err);
    }
    free(buf);
    return ret;
}

/* from and to (already copied from another part) hold the same bytes. */
static int same_file(const char *from, const char *to, const char *shown, const char *p,
                     mr_err *err)
{
    char a[65], b[65];
    long long na, nb;
    int ret = manifest_sha256_file(from, a, &na, err);
    if (ret == 0)
        ret = manifest_sha256_file(to, b, &nb, err);
    if (ret == 0 && (na != nb || strcmp(a, b)))
        ret = refuse(err, shown, "%s is in another part too, with other bytes: give each "
                     "shard's part once%s", p, "");
    return ret;
}

int merge_copy_files(const char *const *dirs, int n, const char *dir, mr_err *err)
{
    int ret = 0;
    for (int i = 0; ret == 0 && i < n; i++) {
        char *mp = path_join(dirs[i], MANIFEST_NAME), *text = NULL;
        size_t len = 0;
        if (!mp || (ret = fio_read_input(mp, NULL, FIO_MAX_CONFIG, &text, &len, err)) < 0) {
            free(mp);
            return ret < 0 ? ret : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        }
        free(mp);
        cJSON *m = cJSON_ParseWithLength(text, len), *f;
        free(text);
        cJSON_ArrayForEach(f, cJSON_GetObjectItemCaseSensitive(m, "files")) {
            const char *p = str(f, "path");
            if (!p || !strcmp(p, PART_NAME) ||
                (!strncmp(p, PART_DIR, strlen(PART_DIR)) && p[strlen(PART_DIR)] == '/'))
                continue;
            char *from = path_join(dirs[i], p), *to = path_join(dir, p);
            if (!from || !to)
                ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            else if (access(to, F_OK) == 0) /* the same file from two parts must be one */
                ret = same_file(from, to, dirs[i], p, err);
            else
                ret = copy_file(from, to, err);
            free(from);
            free(to);
            if (ret < 0)
                break;
        }
        cJSON_Delete(m);
    }
    return ret;
}
