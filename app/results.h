/* results: the single run's measurements, one row per (method, dim, fold,
 * motion) and, in a held-out run, per (baseline, fold, motion) (see
 * app/baseline.h), and what is made of them: the summary printed at the end of a
 * run, errors.csv, errors.json and the error plot errors.png.
 *
 *     results t = {0};
 *     results_add(&t, &(result){ .method = 0, .dim = 5, ... }, &err);
 *     results_print(&t, &cfg, stderr);
 *     results_write_table(&t, &cfg, fps, nfeatures, dir, &err);
 *     results_free(&t);
 *
 * The rows point at the config and at the motions' names: keep both alive as
 * long as the table. Errors: 0 or MR_ENOMEM / MR_EIO with *err filled.
 */
#ifndef MR_RESULTS_H
#define MR_RESULTS_H

#include <stdio.h>

#include "core/err.h"
#include "app/cfg.h"

/* One row of the results table. */
typedef struct result {
    int method;        /* index into cfg.methods, or -1 - b for baseline b (BASELINE_*) */
    int dim;           /* 0 for a baseline */
    int fold;          /* leave-one-out fold, or 0 */
    const char *motion;
    double angle_rms;  /* degrees, over every rotational DOF */
    double pos_rms;    /* cm, RMS over frames and joints of |p - p^| */
    double mpjpe;      /* cm, mean over frames and joints of |p - p^| */
    double fit_s;      /* seconds for the fit (at the method's largest dim); a baseline's
                          is not reported */
    double evr;        /* cumulative explained-variance share at dim (PCA; else unused) */
} result;

typedef struct results {
    result *v;
    int n, cap;
} results;

/* Appends a copy of *r. MR_ENOMEM leaves the table as it was. */
int results_add(results *t, const result *r, mr_err *err);

/* The table as aligned columns on log (NULL: nothing). */
void results_print(const results *t, const cfg *c, FILE *log);

/* errors.csv and errors.json in dir: every row, with the run's config path,
 * analysis frame rate and feature count in the JSON. */
int results_write_table(const results *t, const cfg *c, double fps, int nfeatures,
                        const char *dir, mr_err *err);

/* errors.png in dir: mean position RMS over motions and folds against dim,
 * one line per method (the baselines have no dim: they are in the tables
 * only). only_test: the name of the one test motion (the
 * title names it), or NULL. */
int results_write_plot(const results *t, const cfg *c, const char *only_test, const char *dir,
                       mr_err *err);

/* Frees the rows and zeroes *t. */
void results_free(results *t);

#endif
