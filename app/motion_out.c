/* motion_out: reconstructions as AMC or BVH files. See motion_out.h. */
#include "app/motion_out.h"

#include <stdlib.h>

#include "core/fileio.h"
#include "core/path.h"
#include "model/amc.h"
#include "model/bvh.h"

const cfg_file *motion_out_reconstructed(const cfg *c, int *n)
{
    int from_train = c->leave_one_out || c->ntest == 0;
    *n = from_train ? c->ntrain : c->ntest;
    return from_train ? c->train : c->test;
}

void motion_out_kinds(const cfg *c, int *amc, int *bvh)
{
    int n = 0;
    const cfg_file *f = motion_out_reconstructed(c, &n);
    *amc = *bvh = 0;
    for (int i = 0; c->write_amc && !c->study.enabled && i < n; i++) {
        *bvh |= f[i].is_bvh;
        *amc |= !f[i].is_bvh;
    }
}

void motion_out_plan(const cfg *c, FILE *L)
{
    int amc, bvh;
    motion_out_kinds(c, &amc, &bvh);
    if (amc)
        fprintf(L, "  amc/<motion>_<method>_r<dim>.amc (reconstructed motions)\n");
    if (bvh)
        fprintf(L, "  bvh/<motion>_<method>_r<dim>.bvh (reconstructed motions)\n");
    if (c->write_positions && !c->study.enabled)
        fprintf(L, "  positions/<motion>.npy, positions/<motion>_<method>_r<dim>.npy, "
                   "positions/joints.json (joint positions, cm)\n");
}

static int make_dir(const char *dir, const char *sub, mr_err *err)
{
    char *d = path_join(dir, sub);
    int ret = d ? fio_mkdirs(d, err) : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    free(d);
    return ret;
}

int motion_out_dirs(const cfg *c, const char *dir, mr_err *err)
{
    int amc, bvh, ret = 0;
    motion_out_kinds(c, &amc, &bvh);
    if (amc)
        ret = make_dir(dir, "amc", err);
    if (ret == 0 && bvh)
        ret = make_dir(dir, "bvh", err);
    if (ret == 0 && c->write_positions && !c->study.enabled)
        ret = make_dir(dir, "positions", err);
    return ret;
}

int motion_out_write(const cfg *c, const char *dir, const mr_motion *rec, const char *motion,
                     const cfg_method *cm, int dim, mr_err *err)
{
    if (!c->write_amc)
        return 0;
    const char *ext = rec->skel->bvh ? "bvh" : "amc";
    char name[512];
    snprintf(name, sizeof name, "%s/%s_%s_r%d.%s", ext, motion, cm->id, dim, ext);
    char *path = path_join(dir, name);
    if (!path)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    int ret = rec->skel->bvh ? bvh_save(path, rec, err) : amc_save(path, rec, err);
    free(path);
    return ret;
}
