/* pipeline_part: a shard's part folder and the merge of parts, for the
 * pipeline (app/pipeline_int.h). The shard runs the single run's analysis
 * on its units only (pipeline_wanted) and leaves part.tsv and the video
 * panels it reconstructed; the merge reads the parts (app/merge.h) and
 * writes the outputs through the same code as the single run. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/path.h"
#include "app/video_lib.h"
#include "app/merge.h"
#include "app/pipeline_int.h"
#include "app/study_table.h"
#include "app/units.h"

/* 1 when this run does the unit of (fold, item): always, but in a shard
 * only its own units (app/units.h). */
int pipeline_wanted(const run *R, int fold, int item)
{
    if (!R->o->shard_n)
        return 1;
    int u = units_index(R->c, (unit){ .fold = fold ? fold - 1 : 0, .item = item });
    return units_in_shard(u, R->o->shard_k, R->o->shard_n);
}

/* PART_DIR/panel-<p>.f64 of the shard: video panel p's joint positions,
 * the doubles as they are in memory, for the merge's video. */
static int write_panel(const run *R, int p, mr_err *err)
{
    char name[64];
    snprintf(name, sizeof name, PART_DIR "/panel-%d.f64", p);
    char *dir = path_join(R->out_dir, PART_DIR), *path = path_join(R->out_dir, name);
    size_t len = sizeof(double) * (size_t)R->show.nframes * (size_t)R->show.njoints * 3;
    int ret = dir && path ? fio_mkdirs(dir, err)
                          : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    if (ret == 0)
        ret = fio_write_atomic(path, R->show.panel[p].pos, len, err);
    free(dir);
    free(path);
    return ret;
}

/* The merge's video panels: each part's panel positions read back into the
 * show, a panel showing another's reconstruction sharing it. */
static int read_panels(run *R, const part *all, mr_err *err)
{
    size_t len = sizeof(double) * (size_t)R->show.nframes * (size_t)R->show.njoints * 3;
    int ret = 0;
    for (int i = 0; ret == 0 && i < all->npanels; i++) {
        const part_panel *q = &all->panels[i];
        show_panel *sp = &R->show.panel[q->p];
        if (q->src != q->p)
            continue;
        char name[64], *buf = NULL;
        size_t n = 0;
        snprintf(name, sizeof name, PART_DIR "/panel-%d.f64", q->p);
        char *path = path_join(R->o->parts[q->from], name);
        ret = path ? fio_read_input(path, NULL, len + 1, &buf, &n, err)
                   : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        if (ret == 0 && n != len)
            ret = mr_err_set(err, MR_ECONFIG, R->o->parts[q->from], 0, "%s holds %zu bytes, "
                             "not the %zu of the video's motion: not a part of this config",
                             name, n, len);
        free(path);
        if (ret < 0) {
            free(buf);
            break;
        }
        *sp = (show_panel){ .pos = (double *)buf, .err = q->err, .ang = q->ang, .dim = q->dim };
    }
    for (int i = 0; ret == 0 && i < all->npanels; i++) {
        const part_panel *q = &all->panels[i];
        if (q->src != q->p) {
            R->show.panel[q->p] = R->show.panel[q->src];
            R->show.panel[q->p].shared = 1;
        }
    }
    return ret;
}

/* A shard of the single run, after its analysis: part.tsv (its units, rows
 * and feature count, the video panels it reconstructed, their positions in
 * part/), committed beside the AMC and BVH files it wrote. */
int pipeline_finish_part(run *R, double analysis_s, mr_err *err)
{
    const cfg *c = R->c;
    int total = units_count(c), n = 0, ret = 0;
    int *ids = malloc(sizeof *ids * ((size_t)total + 1));
    part_panel *pp = calloc((size_t)c->video.npanels + 1, sizeof *pp);
    if (!ids || !pp)
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; ret == 0 && i < total; i++)
        if (units_in_shard(i, R->o->shard_k, R->o->shard_n))
            ids[n++] = i;
    int np = 0;
    for (int p = 0; ret == 0 && c->video.enabled && p < R->show.npanels; p++) {
        const show_panel *sp = &R->show.panel[p];
        if (c->video.panels[p].method < 0 || !sp->pos)
            continue;
        int src;
        for (src = 0; src < p && R->show.panel[src].pos != sp->pos; src++)
            ;
        pp[np++] = (part_panel){ .p = p, .src = src, .dim = sp->dim, .err = sp->err,
                                 .ang = sp->ang };
        if (src == p)
            ret = write_panel(R, p, err);
    }
    if (ret == 0)
        ret = part_write(R->out_dir, c, &(part){ .k = R->o->shard_k, .n = R->o->shard_n,
                                                 .units = ids, .nunits = n,
                                                 .seconds = analysis_s, .res = R->res,
                                                 .nfeatures = R->nfeatures, .panels = pp,
                                                 .npanels = np }, err);
    free(ids);
    free(pp);
    if (ret == 0)
        ret = pipeline_commit(R, err);
    if (ret == 0)
        pipeline_log(R, 0, "shard %d/%d: %d units, analysis %.2f s; part in %s/\n", R->o->shard_k,
              R->o->shard_n, n, analysis_s, R->final_dir);
    return ret;
}

/* positions/joints.json's entries of result row r, as the single run
 * records them (its .npy files come from the parts). */
static int note_positions(run *R, const result *r, mr_err *err)
{
    if (r->method < 0)
        return 0;
    const mr_motion *m = NULL;
    for (int i = 0; !m && i < R->ntrain + R->ntest; i++) {
        const mr_motion *x = i < R->ntrain ? &R->train[i].m : &R->test[i - R->ntrain].m;
        if (!strcmp(x->name, r->motion))
            m = x;
    }
    if (!m) /* part_read keeps only the config's motions */
        return mr_err_set(err, MR_ECONFIG, "mocaprender merge", 0, "no motion '%s'", r->motion);
    return positions_note(&R->pos, R->c, m, &R->c->methods[r->method], r->dim, err);
}

/* A merge of the parts: the single run's outputs from their rows, with
 * the files they wrote (AMC, BVH), or the study's tables and plots. */
int pipeline_run_merge(run *R, part *all, mr_err *err)
{
    if (!R->c->study.enabled) {
        R->res = all->res; /* moved */
        all->res = (results){0};
        R->nfeatures = all->nfeatures;
        int ret = merge_copy_files(R->o->parts, R->o->nparts, R->out_dir, err);
        for (int i = 0; ret == 0 && R->c->write_positions && i < R->res.n; i++)
            ret = note_positions(R, &R->res.v[i], err);
        if (ret == 0 && R->c->video.enabled)
            ret = read_panels(R, all, err);
        return ret < 0 ? ret : pipeline_finish_single(R, all->seconds, err);
    }
    study_table_sort(&all->study);
    int ret = study_table_report(&all->study, R->c, all->seconds, R->o->out,
                                 R->o->verbosity < 0 ? NULL : R->o->log, R->out_dir, err);
    if (ret == 0)
        ret = pipeline_commit(R, err);
    return ret;
}

/* `mocaprender merge`: the parts read and checked (app/merge.h), then the
 * outputs written from their rows as a single run writes them. */
int pipeline_merge(run *R, mr_err *err)
{
    part all = {0};
    int ret = 0;
    if (!R->c->study.enabled) { /* the motions, for the video and the plot */
        if (R->c->video.enabled)
            ret = video_lib_start(R->c->video.width, R->c->video.height, err);
        if (ret == 0)
            ret = pipeline_load_all(R, err);
    }
    if (ret == 0)
        ret = merge_read(R->c, R->o->parts, R->o->nparts, &all, err);
    if (ret == 0) {
        if (R->o->log && R->o->verbosity >= 0)
            fprintf(R->o->log, "%s: merging %d parts (%d units) into %s/\n", R->c->path,
                    R->o->nparts, all.nunits, R->final_dir);
        ret = pipeline_run_staged(R, &all, err);
    }
    part_free(&all);
    video_lib_finish();
    pipeline_run_free(R);
    return ret;
}

