/* positions: joint positions as .npy files and their index. See
 * positions.h. */
#include "app/positions.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "app/sbuf.h"
#include "core/npy.h"
#include "core/path.h"
#include "core/vec.h"

static int nomem(mr_err *err)
{
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
}

/* dir/positions/<name>: pos (m's frames x its bones x 3) and its entry;
 * pos NULL: the entry alone (the file is there already: a merge). */
static int add_file(positions *p, const char *dir, const char *name, const mr_motion *m,
                    const char *motion, const char *method, int dim, const double *pos,
                    mr_err *err)
{
    if (vec_reserve(&p->v, &p->cap, p->n + 1, sizeof *p->v) < 0)
        return nomem(err);
    if (pos) {
        char rel[600];
        snprintf(rel, sizeof rel, "positions/%s", name);
        char *path = path_join(dir, rel);
        if (!path)
            return nomem(err);
        size_t shape[3] = {(size_t)m->nframes, (size_t)m->skel->nbones, 3};
        int ret = npy_save(path, pos, shape, 3, err);
        free(path);
        if (ret < 0)
            return ret;
    }
    positions_file *f = &p->v[p->n];
    *f = (positions_file){ .name = strdup(name), .motion = strdup(motion), .method = method,
                           .dim = dim, .fps = m->fps, .nframes = m->nframes, .skel = m->skel };
    p->n++;
    return f->name && f->motion ? 0 : nomem(err);
}

static int seen(const positions *p, const char *motion)
{
    for (int i = 0; i < p->n; i++)
        if (!p->v[i].method && !strcmp(p->v[i].motion, motion))
            return 1;
    return 0;
}

int positions_add(positions *p, const cfg *c, const char *dir, const mr_motion *orig,
                  const cfg_method *cm, const fold_recon *r, mr_err *err)
{
    if (!c->write_positions)
        return 0;
    char name[600];
    int ret = 0;
    if (!seen(p, orig->name)) {
        double *pos = motion_fk(orig, NULL);
        snprintf(name, sizeof name, "%s.npy", orig->name);
        ret = pos ? add_file(p, dir, name, orig, orig->name, NULL, 0, pos, err) : nomem(err);
        free(pos);
        if (ret < 0)
            return ret;
    }
    snprintf(name, sizeof name, "%s_%s_r%d.npy", orig->name, cm->id, r->dim);
    return add_file(p, dir, name, &r->rec, orig->name, cm->id, r->dim, r->pos, err);
}

int positions_note(positions *p, const cfg *c, const mr_motion *orig, const cfg_method *cm,
                   int dim, mr_err *err)
{
    if (!c->write_positions)
        return 0;
    char name[600];
    if (!seen(p, orig->name)) {
        snprintf(name, sizeof name, "%s.npy", orig->name);
        int ret = add_file(p, NULL, name, orig, orig->name, NULL, 0, NULL, err);
        if (ret < 0)
            return ret;
    }
    snprintf(name, sizeof name, "%s_%s_r%d.npy", orig->name, cm->id, dim);
    return add_file(p, NULL, name, orig, orig->name, cm->id, dim, NULL, err);
}

static cJSON *file_json(const positions_file *f)
{
    cJSON *o = cJSON_CreateObject(), *names = cJSON_CreateArray(), *par = cJSON_CreateArray();
    cJSON_AddItemToObject(o, "file", cJSON_CreateString(f->name));
    cJSON_AddItemToObject(o, "motion", cJSON_CreateString(f->motion));
    cJSON_AddItemToObject(o, "method",
                          f->method ? cJSON_CreateString(f->method) : cJSON_CreateNull());
    cJSON_AddItemToObject(o, "dim", f->dim ? cJSON_CreateNumber(f->dim) : cJSON_CreateNull());
    cJSON_AddItemToObject(o, "fps", cJSON_CreateNumber(f->fps));
    cJSON_AddItemToObject(o, "frames", cJSON_CreateNumber(f->nframes));
    cJSON_AddItemToObject(o, "skeleton",
                          cJSON_CreateString(f->skel->name ? f->skel->name : ""));
    for (int j = 0; j < f->skel->nbones; j++) {
        cJSON_AddItemToArray(names, cJSON_CreateString(f->skel->bones[j].name));
        cJSON_AddItemToArray(par, cJSON_CreateNumber(f->skel->bones[j].parent));
    }
    cJSON_AddItemToObject(o, "joints", names);
    cJSON_AddItemToObject(o, "parents", par);
    return o;
}

int positions_finish(const positions *p, const char *dir, mr_err *err)
{
    if (!p->n)
        return 0;
    cJSON *root = cJSON_CreateObject();
    cJSON_AddItemToObject(root, "units", cJSON_CreateString("cm"));
    cJSON_AddItemToObject(root, "up", cJSON_CreateString("y"));
    cJSON_AddItemToObject(root, "shape", cJSON_CreateString("frames x joints x 3"));
    cJSON *files = cJSON_CreateArray();
    cJSON_AddItemToObject(root, "files", files);
    for (int i = 0; i < p->n; i++)
        cJSON_AddItemToArray(files, file_json(&p->v[i]));
    sbuf b = {0};
    sbuf_json(&b, root);
    cJSON_Delete(root);
    int ret = sbuf_write(&b, dir, "positions/joints.json", err);
    sbuf_free(&b);
    return ret;
}

void positions_free(positions *p)
{
    if (!p)
        return;
    for (int i = 0; i < p->n; i++) {
        free(p->v[i].name);
        free(p->v[i].motion);
    }
    free(p->v);
    memset(p, 0, sizeof *p);
}
