/* manifest: see manifest.h. */
#include "app/manifest.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cJSON.h>
#include <nettle/sha2.h>

#include "app/cli.h"
#include "app/versions.h"
#include "core/fileio.h"

/* ---- the inputs ----------------------------------------------------------- */

typedef struct inlist {
    manifest_input *v;
    int n, cap;
    strmap seen; /* the paths already listed */
} inlist;

/* Appends (role, path) unless path is NULL or already listed. */
static int add_input(inlist *l, const char *role, const char *path)
{
    if (!path || strmap_get(&l->seen, path, strlen(path)) >= 0)
        return 0;
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 16;
        manifest_input *v = realloc(l->v, sizeof *v * (size_t)cap);
        if (!v)
            return MR_ENOMEM;
        l->v = v;
        l->cap = cap;
    }
    if (strmap_put(&l->seen, path, strlen(path), l->n) < 0)
        return MR_ENOMEM;
    l->v[l->n++] = (manifest_input){.role = role, .path = path};
    return 0;
}

int manifest_inputs(const cfg *c, manifest_input **out, int *n)
{
    inlist l = {0};
    int ret = add_input(&l, "config", c->path);
    if (ret == 0)
        ret = add_input(&l, "skeleton", c->skeleton);
    for (int i = 0; ret == 0 && i < c->ntrain; i++)
        if ((ret = add_input(&l, "train", c->train[i].path)) == 0)
            ret = add_input(&l, "skeleton", c->train[i].skeleton);
    for (int i = 0; ret == 0 && i < c->ntest; i++)
        if ((ret = add_input(&l, "test", c->test[i].path)) == 0)
            ret = add_input(&l, "skeleton", c->test[i].skeleton);
    for (int i = 0; ret == 0 && c->video.enabled && i < c->video.npanels; i++)
        if ((ret = add_input(&l, "panel", c->video.panels[i].amc_path)) == 0)
            ret = add_input(&l, "skeleton", c->video.panels[i].asf_path);
    strmap_free(&l.seen);
    if (ret < 0) {
        free(l.v);
        l.v = NULL;
        l.n = 0;
    }
    *out = l.v;
    *n = l.n;
    return ret;
}

/* ---- hashing -------------------------------------------------------------- */

int manifest_sha256_file(const char *path, char hex[65], long long *size, mr_err *err)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return mr_err_set(err, MR_EIO, path, 0, "cannot read it for the manifest: %s",
                          strerror(errno));
    struct sha256_ctx ctx;
    sha256_init(&ctx);
    unsigned char buf[65536];
    long long total = 0;
    for (;;) {
        ssize_t got = read(fd, buf, sizeof buf);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            int e = errno;
            close(fd);
            return mr_err_set(err, MR_EIO, path, 0, "cannot read it for the manifest: %s",
                              strerror(e));
        }
        if (got == 0)
            break;
        sha256_update(&ctx, (size_t)got, buf);
        total += got;
    }
    close(fd);
    uint8_t d[SHA256_DIGEST_SIZE];
    sha256_digest(&ctx, sizeof d, d);
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
        snprintf(hex + 2 * i, 3, "%02x", d[i]);
    *size = total;
    return 0;
}

/* ---- the run's files ------------------------------------------------------ */

typedef struct flist {
    char **v;
    int n, cap;
} flist;

static void flist_free(flist *f)
{
    for (int i = 0; i < f->n; i++)
        free(f->v[i]);
    free(f->v);
    memset(f, 0, sizeof *f);
}

/* Appends every regular file under root/rel (rel "" for root itself) as
 * its path relative to root, manifest.json at the top excepted. */
static int collect(const char *root, const char *rel, flist *f, mr_err *err)
{
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s%s%s", root, *rel ? "/" : "", rel);
    DIR *d = opendir(dir);
    if (!d)
        return mr_err_set(err, MR_EIO, dir, 0, "cannot list the run's files: %s",
                          strerror(errno));
    int ret = 0;
    for (struct dirent *e; ret == 0 && (e = readdir(d));) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        if (!*rel && !strcmp(e->d_name, MANIFEST_NAME))
            continue;
        char r[PATH_MAX], p[PATH_MAX];
        struct stat sb;
        if (snprintf(r, sizeof r, "%s%s%s", rel, *rel ? "/" : "", e->d_name) >= (int)sizeof r ||
            snprintf(p, sizeof p, "%s/%s", root, r) >= (int)sizeof p) {
            ret = mr_err_set(err, MR_EIO, dir, 0, "path too long");
            break;
        }
        if (lstat(p, &sb) != 0) {
            ret = mr_err_set(err, MR_EIO, p, 0, "cannot stat: %s", strerror(errno));
        } else if (S_ISDIR(sb.st_mode)) {
            ret = collect(root, r, f, err);
        } else if (S_ISREG(sb.st_mode)) {
            if (f->n == f->cap) {
                int cap = f->cap ? 2 * f->cap : 32;
                char **v = realloc(f->v, sizeof *v * (size_t)cap);
                if (!v) {
                    ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
                    break;
                }
                f->v = v;
                f->cap = cap;
            }
            if (!(f->v[f->n] = strdup(r)))
                ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
            else
                f->n++;
        }
    }
    closedir(d);
    return ret;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* ---- writing -------------------------------------------------------------- */

/* {"path": ..., ["role": ...,] "size": ..., "sha256": ...} of the file at
 * path (named name in the manifest) added to arr. An input (role given)
 * that is no longer there, or never was a file (a config parsed from
 * memory), gets null size and hash rather than failing a run that has
 * succeeded; the run's own files must hash. */
static int add_hashed(cJSON *arr, const char *role, const char *name, const char *path,
                      mr_err *err)
{
    char hex[65];
    long long size;
    int ret = manifest_sha256_file(path, hex, &size, err), gone = 0;
    if (ret < 0 && role && access(path, F_OK) != 0 && errno == ENOENT)
        gone = 1;
    else if (ret < 0)
        return ret;
    cJSON *o = cJSON_CreateObject();
    if (!o || !cJSON_AddItemToArray(arr, o) || (role && !cJSON_AddStringToObject(o, "role", role)) ||
        !cJSON_AddStringToObject(o, "path", name) ||
        !(gone ? cJSON_AddNullToObject(o, "size") : cJSON_AddNumberToObject(o, "size", (double)size)) ||
        !(gone ? cJSON_AddNullToObject(o, "sha256") : cJSON_AddStringToObject(o, "sha256", hex)))
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    return 0;
}

/* "tool", "version" and "libraries" into root. */
static int add_versions(cJSON *root)
{
    version_entry v[VERSIONS_N];
    versions_get(v);
    cJSON *libs;
    if (!cJSON_AddStringToObject(root, "tool", "mocaprender") ||
        !cJSON_AddStringToObject(root, "version", MR_VERSION) ||
        !(libs = cJSON_AddArrayToObject(root, "libraries")))
        return -1;
    for (int i = 0; i < VERSIONS_N; i++) {
        cJSON *o = cJSON_CreateObject();
        if (!o || !cJSON_AddItemToArray(libs, o) || !cJSON_AddStringToObject(o, "name", v[i].name) ||
            !cJSON_AddStringToObject(o, "version", v[i].version) ||
            !cJSON_AddStringToObject(o, "from", v[i].runtime ? "run time" : "build time") ||
            !cJSON_AddStringToObject(o, "how", v[i].how))
            return -1;
    }
    return 0;
}

/* The manifest's JSON for the run of c whose files are under dir. */
static int build(const char *dir, const cfg *c, const flist *files, cJSON *root, mr_err *err)
{
    manifest_input *in = NULL;
    int nin = 0, ret;
    cJSON *config, *inputs, *out;
    if (!cJSON_AddStringToObject(root, "format", MANIFEST_FORMAT) || add_versions(root) < 0 ||
        !(config = cJSON_AddObjectToObject(root, "config")) ||
        !(inputs = cJSON_AddArrayToObject(root, "inputs")) ||
        !(out = cJSON_AddArrayToObject(root, "files")) || manifest_inputs(c, &in, &nin) < 0)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    /* the config: its path as given, the hash of its text */
    char hex[65];
    long long size;
    int gone = 0;
    if ((ret = manifest_sha256_file(c->path, hex, &size, err)) < 0) {
        if (access(c->path, F_OK) == 0 || errno != ENOENT)
            goto done;
        gone = 1; /* see add_hashed */
        ret = 0;
    }
    if (!cJSON_AddStringToObject(config, "path", c->path) ||
        !(gone ? cJSON_AddNullToObject(config, "sha256")
               : cJSON_AddStringToObject(config, "sha256", hex))) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto done;
    }
    for (int i = 0; ret == 0 && i < nin; i++)
        ret = add_hashed(inputs, in[i].role, in[i].path, in[i].path, err);
    for (int i = 0; ret == 0 && i < files->n; i++) {
        char p[PATH_MAX];
        snprintf(p, sizeof p, "%s/%s", dir, files->v[i]);
        ret = add_hashed(out, NULL, files->v[i], p, err);
    }
done:
    free(in);
    return ret;
}

int manifest_write(const char *dir, const cfg *c, mr_err *err)
{
    flist files = {0};
    char *text = NULL, path[PATH_MAX];
    cJSON *root = cJSON_CreateObject();
    int ret = root ? collect(dir, "", &files, err) : mr_err_set(err, MR_ENOMEM, NULL, 0,
                                                                  "out of memory");
    if (ret < 0)
        goto done;
    if (files.n > 1)
        qsort(files.v, (size_t)files.n, sizeof *files.v, cmp_str);
    if ((ret = build(dir, c, &files, root, err)) < 0)
        goto done;
    if (!(text = cJSON_Print(root))) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto done;
    }
    size_t len = strlen(text);
    text[len++] = '\n'; /* over the NUL: the length says where it ends */
    snprintf(path, sizeof path, "%s/" MANIFEST_NAME, dir);
    ret = fio_write_atomic(path, text, len, err);
done:
    free(text);
    cJSON_Delete(root);
    flist_free(&files);
    return ret;
}

/* ---- reading -------------------------------------------------------------- */

/* 1 when p is a path that stays inside the folder: relative, no empty,
 * "." or ".." segment. */
static int inside(const char *p)
{
    if (!*p || *p == '/')
        return 0;
    for (const char *s = p; *s;) {
        size_t n = strcspn(s, "/");
        if (n == 0 || (n == 1 && s[0] == '.') || (n == 2 && s[0] == '.' && s[1] == '.'))
            return 0;
        s += n;
        if (*s == '/')
            s++;
        if (!*s && s[-1] == '/')
            return 0;
    }
    return 1;
}

/* The paths of the manifest text (parsed) into owned: NULL, or what is
 * wrong with it. */
static const char *read_files(const cJSON *root, strmap *owned, int *nomem)
{
    if (!cJSON_IsObject(root))
        return "it is not JSON, or not a JSON object";
    const cJSON *fmt = cJSON_GetObjectItemCaseSensitive(root, "format");
    if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, MANIFEST_FORMAT) != 0)
        return "its \"format\" is not \"" MANIFEST_FORMAT "\"";
    const cJSON *files = cJSON_GetObjectItemCaseSensitive(root, "files");
    if (!cJSON_IsArray(files))
        return "it has no \"files\" list";
    const cJSON *f;
    cJSON_ArrayForEach(f, files) {
        const cJSON *p = cJSON_GetObjectItemCaseSensitive(f, "path");
        if (!cJSON_IsString(p) || !inside(p->valuestring))
            return "a \"files\" entry has no \"path\" inside the folder";
        if (strmap_put(owned, p->valuestring, strlen(p->valuestring), 1) < 0) {
            *nomem = 1;
            return "out of memory";
        }
    }
    if (strmap_put(owned, MANIFEST_NAME, strlen(MANIFEST_NAME), 1) < 0) {
        *nomem = 1;
        return "out of memory";
    }
    return NULL;
}

int manifest_owned(const char *dir, const char *shown, strmap *owned, int *found, mr_err *err)
{
    char path[PATH_MAX], name[PATH_MAX];
    struct stat sb;
    *found = 0;
    snprintf(path, sizeof path, "%s/" MANIFEST_NAME, dir);
    snprintf(name, sizeof name, "%s/" MANIFEST_NAME, shown);
    int st = lstat(path, &sb);
    if (st != 0 && errno == ENOENT)
        return 0;
    const char *why = NULL;
    mr_err rerr = {0};
    char *text = NULL, buf[sizeof rerr.msg];
    size_t len;
    int nomem = 0;
    cJSON *root = NULL;
    if (st != 0) {
        snprintf(buf, sizeof buf, "cannot stat it: %s", strerror(errno));
        why = buf;
    } else if (!S_ISREG(sb.st_mode)) {
        why = "it is not a regular file";
    } else if (fio_read_input(path, NULL, FIO_MAX_CONFIG, &text, &len, &rerr) < 0) {
        /* its message names the staging-side path: keep only what follows */
        const char *m = strstr(rerr.msg, "error: ");
        nomem = rerr.code == MR_ENOMEM;
        snprintf(buf, sizeof buf, "%s", m ? m + 7 : rerr.msg);
        why = buf;
    } else if (!(root = cJSON_ParseWithLength(text, len))) {
        why = "it is not JSON, or not a JSON object";
    } else {
        why = read_files(root, owned, &nomem);
    }
    cJSON_Delete(root);
    free(text);
    if (!why) {
        *found = 1;
        return 0;
    }
    strmap_free(owned);
    if (nomem)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    return mr_err_set(err, MR_ECONFIG, name, 0, "the output folder's manifest cannot be used "
                      "(%s); it tells the files an earlier run wrote, which a new run replaces, "
                      "from the ones it must keep: restore it, or move the folder's files away, "
                      "or write into another folder", why);
}
