/* study: the [study] mode's fan-out over (encoding, fold) pairs. See
 * study.h. */
#include "app/study.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

#include "analysis/la.h"
#include "core/clock.h"
#include "core/par.h"
#include "app/fold.h"
#include "app/study_fold.h"
#include "app/part.h"
#include "app/study_table.h"
#include "app/units.h"

/* One task: one unit (app/units.h): an (encoding, fold) pair's baselines or
 * one of its methods; its rows are kept apart so the merged table does not
 * depend on which thread ran what. */
typedef struct task {
    int unit;            /* its number */
    int enc, h;          /* encoding index; the held-out motion */
    int item;            /* UNIT_BASELINES or the method */
    study_table rows;    /* rows of this task */
    int ret;
    mr_err err;
} task;

typedef struct pool {
    const cfg *c;
    const pipeline_opts *o;
    const mr_motion *const *motions;
    double *const *pos;  /* the motions' joint positions */
    int n;
    int fit_threads;     /* analysis threads per fit */
    task *tasks;
    int ntasks;
    atomic_int next;     /* the next task to draw */
    atomic_int failed;   /* a task failed: draw no more */
    pthread_mutex_t log_mu;
} pool;

/* "study: euler, fold 3/12 (holding out 07_03)" (verbose), or the same
 * redrawn on one line (progress). */
static void log_task(pool *P, const task *T)
{
    const pipeline_opts *o = P->o;
    if (!o->log || !(o->verbosity > 0 || (o->progress && o->verbosity == 0)))
        return;
    const char *enc = study_table_encoding(P->c, T->enc);
    pthread_mutex_lock(&P->log_mu);
    if (o->verbosity > 0)
        fprintf(o->log, "study: %s, fold %d/%d (holding out %s), %s\n", enc, T->h + 1, P->n,
                P->motions[T->h]->name,
                T->item == UNIT_BASELINES ? "baselines" : P->c->methods[T->item].id);
    else
        fprintf(o->log, "\rstudy: %s, fold %d/%d   ", enc, T->h + 1, P->n);
    fflush(o->log);
    pthread_mutex_unlock(&P->log_mu);
}

static int run_task(pool *P, task *T)
{
    const cfg *c = P->c;
    const pipeline_opts *o = P->o;
    int n = P->n, ntr = 0, ret = 0;
    const mr_motion **tr = calloc((size_t)n, sizeof *tr);
    if (!tr)
        return mr_err_set(&T->err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < n; i++)
        if (i != T->h)
            tr[ntr++] = P->motions[i];
    log_task(P, T);
    study_fold f = {
        .x = { .c = c, .encoding = (int)c->study.encodings[T->enc],
               .skip_root = !c->study.root_joint, .threads = P->fit_threads },
        .enc = T->enc, .fold = T->h + 1, .train = tr, .ntrain = ntr,
        .test = P->motions[T->h], .test_pos = P->pos[T->h], .rows = &T->rows,
    };
    double t0 = mr_now_s();
    if ((o->cancel && *o->cancel) || atomic_load(&P->failed))
        ret = mr_err_set(&T->err, MR_EINTR, NULL, 0, "interrupted");
    else if (T->item == UNIT_BASELINES)
        ret = study_fold_baselines(&f, &T->err);
    else
        ret = study_fold_method(&f, T->item, &T->err);
    if (ret == 0 && o->log && o->verbosity > 0) { /* where the study's time goes */
        pthread_mutex_lock(&P->log_mu);
        fprintf(o->log, "  unit %d (%s, fold %d, %s): %.3f s\n", T->unit,
                study_table_encoding(c, T->enc), T->h + 1,
                T->item == UNIT_BASELINES ? "baselines" : c->methods[T->item].id,
                mr_now_s() - t0);
        pthread_mutex_unlock(&P->log_mu);
    }
    free(tr);
    return ret;
}

/* Every thread draws tasks from the shared counter until none are left or
 * one has failed. */
static void worker(void *arg, int t, int nt)
{
    (void)t;
    (void)nt;
    pool *P = arg;
    for (;;) {
        int i = atomic_fetch_add(&P->next, 1);
        if (i >= P->ntasks || atomic_load(&P->failed))
            break;
        task *T = &P->tasks[i];
        T->ret = run_task(P, T);
        if (T->ret < 0)
            atomic_store(&P->failed, 1);
    }
}

/* Runs every task on nth threads; the study's seconds into *total_s. */
static void run_tasks(pool *P, int nth, double *total_s)
{
    atomic_init(&P->next, 0);
    atomic_init(&P->failed, 0);
    pthread_mutex_init(&P->log_mu, NULL);
    /* The folds run on nth threads of ours; BLAS uses one thread each: its
     * matrices here are small, and its own threads spin while they wait. */
    int blas_prev = la_set_blas_threads(1);
    double t0 = mr_now_s();
    if (P->ntasks) /* an empty shard has none */
        par_run(nth < P->ntasks ? nth : P->ntasks, worker, P);
    *total_s = mr_now_s() - t0;
    if (blas_prev > 0)
        la_set_blas_threads(blas_prev);
    pthread_mutex_destroy(&P->log_mu);
}

/* The first failure in task order (an interruption of another task is only
 * its consequence), or 0. */
static int first_failure(const pool *P, mr_err *err)
{
    for (int pass = 0; pass < 2; pass++)
        for (int t = 0; t < P->ntasks; t++)
            if (P->tasks[t].ret < 0 && (pass || P->tasks[t].ret != MR_EINTR)) {
                *err = P->tasks[t].err;
                return P->tasks[t].ret;
            }
    return 0;
}

int study_check(const cfg *c, const mr_motion *const *motions, int n, int *nfeatures,
                mr_err *err)
{
    int ret = 0;
    for (int e = 0; ret == 0 && e < c->study.nencodings; e++) {
        fold_ctx x = { .c = c, .encoding = (int)c->study.encodings[e] };
        mmat mtr = {0}, mte = {0};
        if ((ret = fold_matrices(&x, motions, n, NULL, 0, &mtr, &mte, err)) < 0)
            return ret;
        if (e == 0)
            *nfeatures = mtr.d;
        for (int mi = 0; ret == 0 && mi < c->nmethods; mi++) {
            const cfg_method *cm = &c->methods[mi];
            if (cm->ndims)
                ret = fold_check_features(&x, cm, cm->dims[cm->ndims - 1], mtr.d, err);
        }
        mmat_free(&mtr);
        mmat_free(&mte);
    }
    return ret;
}

int study_run(const cfg *c, const pipeline_opts *o, const char *dir,
              const mr_motion *const *motions, int n, mr_err *err)
{
    pipeline_opts dflt = {0};
    int ret = 0, nth = c->study.threads > 0 ? c->study.threads : 1;
    study_table all = {0};
    double total = 0;
    pool P = { .c = c, .o = o ? o : &dflt, .motions = motions, .n = n,
               .fit_threads = nth > 1 ? 1 : 0 };
    int nunits = units_count(c), k = P.o->shard_k, ns = P.o->shard_n;
    double **pos = fold_fk_all(motions, n);
    P.pos = pos;
    P.tasks = calloc((size_t)nunits + 1, sizeof *P.tasks);
    if (!pos || !P.tasks) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    for (int i = 0; i < nunits; i++)
        if (!ns || units_in_shard(i, k, ns)) {
            unit u = units_get(c, i);
            P.tasks[P.ntasks++] = (task){ .unit = i, .enc = u.enc, .h = u.fold, .item = u.item };
        }
    run_tasks(&P, nth, &total);
    if (P.o->log && P.o->progress && P.o->verbosity == 0)
        fprintf(P.o->log, "\r%-60s\r", "");
    if ((ret = first_failure(&P, err)) < 0)
        goto fail;
    if (P.o->cancel && *P.o->cancel) {
        ret = mr_err_set(err, MR_EINTR, NULL, 0, "interrupted");
        goto fail;
    }
    for (int t = 0; t < P.ntasks && ret == 0; t++)
        for (int i = 0; i < P.tasks[t].rows.n && ret == 0; i++)
            ret = study_table_add(&all, &P.tasks[t].rows.rows[i], err);
    if (ret < 0)
        goto fail;
    study_table_sort(&all);
    if (ns) { /* a shard: its rows into its part folder, for the merge */
        int *ids = malloc(sizeof *ids * ((size_t)P.ntasks + 1));
        for (int t = 0; ids && t < P.ntasks; t++)
            ids[t] = P.tasks[t].unit;
        ret = ids ? part_write(dir, c, &(part){ .k = k, .n = ns, .units = ids,
                                                .nunits = P.ntasks, .seconds = total,
                                                .study = all }, err)
                  : mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
        free(ids);
    } else {
        ret = study_table_report(&all, c, total, P.o->out,
                                 P.o->verbosity < 0 ? NULL : P.o->log, dir, err);
    }
fail:
    for (int t = 0; P.tasks && t < P.ntasks; t++)
        study_table_free(&P.tasks[t].rows);
    free(P.tasks);
    fold_fk_free(pos, n);
    study_table_free(&all);
    return ret;
}
