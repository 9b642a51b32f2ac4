/* load: the run's motions and their skeletons. See load.h. */
#include "app/load.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/bvh_input.h"
#include "app/fold.h"
#include "core/par.h"
#include "model/amc.h"
#include "model/asf.h"
#include "model/bvh.h"
#include "model/mmat.h"

/* The ASF at path, loaded on first use: every motion on one ASF file
 * points at the same skeleton. */
static int asf_get(load_set *R, const char *path, const mr_skel **out, mr_err *err)
{
    for (int i = 0; i < R->nasf; i++)
        if (!strcmp(R->asf_path[i], path)) {
            *out = R->asf[i];
            return 0;
        }
    mr_skel **a = realloc(R->asf, sizeof *a * (size_t)(R->nasf + 1));
    char **p = a ? realloc(R->asf_path, sizeof *p * (size_t)(R->nasf + 1)) : NULL;
    if (a)
        R->asf = a;
    if (p)
        R->asf_path = p;
    if (!a || !p || !(R->asf_path[R->nasf] = strdup(path)))
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    int ret = asf_load(path, &R->asf[R->nasf], err);
    if (ret < 0) {
        free(R->asf_path[R->nasf]);
        return ret;
    }
    *out = R->asf[R->nasf++];
    return 0;
}

static int load_one(load_set *R, const cfg *c, const cfg_file *f, loaded *L, mr_err *err)
{
    int ret;
    mr_motion raw = {0};
    const mr_skel *asf = NULL;
    L->file = f;
    if (f->is_bvh)
        ret = bvh_input_load(c, f, &L->own_skel, &raw, err);
    else if ((ret = asf_get(R, f->skeleton, &asf, err)) == 0)
        ret = amc_load(f->path, asf, 120, &raw, err);
    if (ret < 0)
        return ret;
    /* joint names go into positions/joints.json, which must be UTF-8 */
    const mr_skel *sk = raw.skel;
    for (int b = 0; c->write_positions && b < sk->nbones; b++) {
        char shown[256];
        if (sk->bones[b].name && cfg_utf8_check(sk->bones[b].name, shown, sizeof shown)) {
            motion_free(&raw);
            return mr_err_set(err, MR_ESYNTAX, f->is_bvh ? f->path : f->skeleton, 0,
                              "joint '%s' has a name that is not UTF-8 text, which "
                              "positions/joints.json cannot hold: rename it, or set [output] "
                              "positions = false (%s:%d names the motion)", shown, c->path,
                              f->line);
        }
    }
    if (c->fps > 0 && fabs(raw.fps - c->fps) > 1e-9 * c->fps) {
        ret = motion_resample(&raw, c->fps, &L->m, err);
        motion_free(&raw);
        if (ret < 0) /* the library cannot know the file: name it here */
            return fold_err_at(err, ret, f->path, 0, "cannot resample to the frame rate: ");
    } else {
        L->m = raw;
    }
    return 0;
}

/* The files of a load, shared by the loading threads. */
typedef struct job {
    load_set *R;
    const cfg *c;
    const cfg_file **files;  /* train then test */
    loaded **slot;           /* where each goes */
    int n;
    int *ret;                /* each file's result */
    mr_err *errs;            /* and error */
    atomic_int next, done, failed;
    FILE *progress;
    pthread_mutex_t mu;
} job;

static void load_worker(void *arg, int t, int nt)
{
    (void)t;
    (void)nt;
    job *J = arg;
    for (;;) {
        /* drawn in file order, so every file before a failing one is
         * drawn (and finished) too: the first failure is the serial one */
        int i = atomic_fetch_add(&J->next, 1);
        if (i >= J->n || atomic_load(&J->failed))
            break;
        J->ret[i] = load_one(J->R, J->c, J->files[i], J->slot[i], &J->errs[i]);
        if (J->ret[i] < 0)
            atomic_store(&J->failed, 1);
        int d = atomic_fetch_add(&J->done, 1) + 1;
        if (J->progress) {
            pthread_mutex_lock(&J->mu);
            fprintf(J->progress, "\rloading: %d/%d motions   ", d, J->n);
            fflush(J->progress);
            pthread_mutex_unlock(&J->mu);
        }
    }
}

/* Every distinct ASF first (on this thread), then the motion files, one
 * per core. */
static int load_files(load_set *R, const cfg *c, FILE *progress, mr_err *err)
{
    int n = c->ntrain + c->ntest, ret = 0;
    R->train = calloc((size_t)c->ntrain + 1, sizeof *R->train);
    R->test = calloc((size_t)c->ntest + 1, sizeof *R->test);
    job J = { .R = R, .c = c, .n = n, .progress = progress };
    J.files = calloc((size_t)n, sizeof *J.files);
    J.slot = calloc((size_t)n, sizeof *J.slot);
    J.ret = calloc((size_t)n, sizeof *J.ret);
    J.errs = calloc((size_t)n, sizeof *J.errs);
    if (!R->train || !R->test || !J.files || !J.slot || !J.ret || !J.errs)
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; ret == 0 && i < n; i++) {
        J.files[i] = i < c->ntrain ? &c->train[i] : &c->test[i - c->ntrain];
        J.slot[i] = i < c->ntrain ? &R->train[i] : &R->test[i - c->ntrain];
        const mr_skel *asf;
        if (!J.files[i]->is_bvh && (ret = asf_get(R, J.files[i]->skeleton, &asf, err)) < 0)
            break;
    }
    if (ret == 0) {
        atomic_init(&J.next, 0);
        atomic_init(&J.done, 0);
        atomic_init(&J.failed, 0);
        pthread_mutex_init(&J.mu, NULL);
        long cores = sysconf(_SC_NPROCESSORS_ONLN);
        par_run(cores < 1 ? 1 : cores < n ? (int)cores : n, load_worker, &J);
        pthread_mutex_destroy(&J.mu);
        if (progress)
            fprintf(progress, "\r%-40s\r", "");
        for (int i = 0; i < n && ret == 0; i++)
            if (J.ret[i] < 0) {
                *err = J.errs[i];
                ret = J.ret[i];
            }
    }
    free(J.files);
    free(J.slot);
    free(J.ret);
    free(J.errs);
    return ret;
}

/* Motion m (of file f, in set `key`) may share the first training motion
 * m0's matrix: ASF skeletons of the same DOF layout always may (each
 * subject has their own ASF); BVH skeletons, each file's own, only with
 * [data] allow_mixed_skeletons. Checked here, so that the error names the
 * config line of the motion that differs. */
static int check_skeleton(const load_set *R, const cfg *c, const mr_motion *m,
                          const cfg_file *f, const char *key, mr_err *err)
{
    const mr_motion *m0 = &R->train[0].m;
    const char *n0 = m0->skel->name ? m0->skel->name : "?";
    const char *n1 = m->skel->name ? m->skel->name : "?";
    if (m->skel == m0->skel)
        return 0;
    if ((m->skel->bvh || m0->skel->bvh) && !c->allow_mixed_skeletons)
        return mr_err_set(err, MR_ESKEL, c->path, f->line,
                          "[data] %s: motion '%s' uses skeleton '%s', but '%s' uses '%s' "
                          "(a motion for another skeleton; set [data] "
                          "allow_mixed_skeletons = true to mix skeletons with the same "
                          "DOF layout)", key, f->stem, n1, R->train[0].file->stem, n0);
    int diff = mmat_layout_diff(m0->skel, m->skel);
    if (diff)
        return mr_err_set(err, MR_ESKEL, c->path, f->line,
                          "[data] %s: motion '%s' (skeleton '%s') and '%s' (skeleton '%s') "
                          "have different DOF layouts (from bone '%s' on): they cannot share "
                          "one motion matrix", key, f->stem, n1, R->train[0].file->stem, n0,
                          diff <= m->skel->nbones ? m->skel->bones[diff - 1].name
                          : diff <= m0->skel->nbones ? m0->skel->bones[diff - 1].name
                                                     : "(end)");
    return 0;
}

/* Every motion must share the first training motion's matrix (its
 * skeleton's DOF layout) and frame rate. */
static int check_motions(const load_set *R, const cfg *c, mr_err *err)
{
    const mr_motion *m0 = &R->train[0].m;
    for (int s = 0; s < 2; s++) {
        const loaded *set = s ? R->test : R->train;
        int n = s ? R->ntest : R->ntrain;
        for (int i = 0; i < n; i++) {
            const mr_motion *m = &set[i].m;
            const cfg_file *f = set[i].file;
            const char *key = s ? "test" : "train";
            int ret = check_skeleton(R, c, m, f, key, err);
            if (ret < 0)
                return ret;
            if (fabs(m->fps - m0->fps) > 1e-9 * m0->fps)
                return mr_err_set(err, MR_ECONFIG, c->path, f->line,
                                  "[data] %s: motion '%s' is at %g fps, but '%s' is at %g fps; set "
                                  "[data] fps to resample them to one rate", key, f->stem, m->fps,
                                  R->train[0].file->stem, m0->fps);
        }
    }
    return 0;
}

static void free_set(loaded *s, int n)
{
    for (int i = 0; s && i < n; i++) {
        motion_free(&s[i].m);
        skel_destroy(s[i].own_skel);
    }
    free(s);
}

int load_motions(const cfg *c, FILE *progress, load_set *out, mr_err *err)
{
    *out = (load_set){ .ntrain = c->ntrain, .ntest = c->ntest };
    int ret = load_files(out, c, progress, err);
    return ret < 0 ? ret : check_motions(out, c, err);
}

void load_free(load_set *s)
{
    free_set(s->train, s->ntrain);
    free_set(s->test, s->ntest);
    for (int i = 0; i < s->nasf; i++) {
        skel_destroy(s->asf[i]);
        free(s->asf_path[i]);
    }
    free(s->asf);
    free(s->asf_path);
    *s = (load_set){0};
}
