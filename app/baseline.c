/* baseline: the mean and nearest training poses of one fold. See
 * baseline.h. */
#include "app/baseline.h"

#include <stdlib.h>
#include <string.h>

#include "analysis/knn.h"
#include "core/clock.h"

const char *baseline_name(int b)
{
    static const char *const names[BASELINE_N] = { "mean_pose", "nn_feature", "nn_position" };
    return b >= 0 && b < BASELINE_N ? names[b] : "?";
}

/* FK of every frame of m with the carried root DOFs (TX, TZ, and TY when
 * carried) set to 0: positions that differ from the placed ones by one
 * translation per frame, the same for any pose given that frame's path. */
static double *fk_unplaced(const mr_motion *m, const mmat *ref)
{
    int nv = m->skel->ndof;
    mr_motion z = {0};
    if (motion_alloc(&z, m->skel, m->name, m->nframes, m->fps, NULL) < 0)
        return NULL;
    memcpy(z.data, m->data, sizeof(double) * (size_t)nv * (size_t)m->nframes);
    for (int f = 0; f < m->nframes; f++)
        for (int cc = 0; cc < ref->ncarry; cc++)
            z.data[(size_t)f * nv + ref->carry_dof[cc]] = 0;
    double *pos = motion_fk(&z, NULL);
    motion_free(&z);
    return pos;
}

/* The joint positions (root path removed, the root left out with
 * skip_root, pd values per pose) of the n motions m, one row per frame in
 * order, into P (leading dimension ld). */
static int positions(const fold_ctx *x, const mmat *ref, const mr_motion *const *m, int n,
                     int pd, double *P, int ld, mr_err *err)
{
    int j0 = x->skip_root ? 1 : 0, row = 0;
    for (int k = 0; k < n; k++) {
        int nj = m[k]->skel->nbones;
        double *Q = fk_unplaced(m[k], ref);
        if (!Q)
            return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        for (int fr = 0; fr < m[k]->nframes; fr++)
            for (int c = 0; c < pd; c++)
                P[row + fr + (size_t)c * ld] = Q[(size_t)fr * 3 * nj + 3 * j0 + c];
        row += m[k]->nframes;
        free(Q);
    }
    return 0;
}

/* Baseline b's reconstruction of the test poses into Xh (mte->n x d). */
static int reconstruct(const fold_ctx *x, const baseline_job *j, int b, double *Xh, int *idx,
                       double *Ptr, double *Pte, int pd, mr_err *err)
{
    const mmat *mtr = j->train, *mte = j->test;
    int n = mtr->n, d = mtr->d, m = mte->n, ret;
    if (b == BASELINE_MEAN_POSE) {
        for (int c = 0; c < d; c++) {
            double s = 0;
            for (int i = 0; i < n; i++)
                s += mtr->X[i + (size_t)c * n];
            for (int q = 0; q < m; q++)
                Xh[q + (size_t)c * m] = s / n;
        }
        return 0;
    }
    if (b == BASELINE_NN_FEATURE) {
        ret = knn_query(mtr->X, n, n, d, mte->X, m, m, 1, idx, NULL, err);
    } else {
        ret = positions(x, mtr, j->train_motions, j->ntrain, pd, Ptr, n, err);
        if (ret == 0)
            ret = positions(x, mtr, j->motions, mte->nmotions, pd, Pte, m, err);
        if (ret == 0)
            ret = knn_query(Ptr, n, n, pd, Pte, m, m, 1, idx, NULL, err);
    }
    if (ret < 0)
        return ret;
    for (int c = 0; c < d; c++)
        for (int q = 0; q < m; q++)
            Xh[q + (size_t)c * m] = mtr->X[idx[q] + (size_t)c * n];
    return 0;
}

/* Every test motion of baseline b's reconstruction Xh measured and handed
 * to on_meas. */
static int measure(const fold_ctx *x, const baseline_job *j, int b, const double *Xh, double t0,
                   mr_err *err)
{
    int ret = 0;
    for (int t = 0; t < j->test->nmotions && ret == 0; t++) {
        fold_recon rec = {0};
        ret = fold_measure(x, j->test, t, Xh, j->test->n, NULL, j->motions[t], j->pos[t], &rec,
                           err);
        if (ret == 0)
            ret = j->on_meas(j->ud, b, t, &rec.m, mr_now_s() - t0, err);
        fold_recon_free(&rec);
    }
    return ret;
}

int baseline_eval(const fold_ctx *x, const baseline_job *j, mr_err *err)
{
    const mmat *mtr = j->train, *mte = j->test;
    int n = mtr->n, d = mtr->d, m = mte->n, ret = 0;
    int pd = 3 * (j->motions[0]->skel->nbones - (x->skip_root ? 1 : 0));
    double *Xh = malloc(sizeof *Xh * (size_t)m * d);
    int *idx = malloc(sizeof *idx * (size_t)m);
    double *Ptr = malloc(sizeof *Ptr * (size_t)n * pd);
    double *Pte = malloc(sizeof *Pte * (size_t)m * pd);
    if (!Xh || !idx || !Ptr || !Pte) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    for (int b = 0; b < BASELINE_N && ret == 0; b++) {
        double t0 = mr_now_s();
        if ((ret = reconstruct(x, j, b, Xh, idx, Ptr, Pte, pd, err)) == 0)
            ret = measure(x, j, b, Xh, t0, err);
    }
fail:
    free(Xh);
    free(idx);
    free(Ptr);
    free(Pte);
    return ret;
}

int baseline_index(const char *name)
{
    for (int b = 0; b < BASELINE_N; b++)
        if (!strcmp(baseline_name(b), name))
            return b;
    return -1;
}
