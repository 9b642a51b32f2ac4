/* study_table: the study's rows, one per (encoding, method or baseline, dim,
 * outer fold) with the parameters its search chose, and what is made of
 * them: the summary over the folds (mean and spread per encoding, method
 * and dim) printed at the end of the study, study.csv, study_folds.csv,
 * study.json and one plot per encoding, study_<encoding>.png.
 *
 *     study_table t = {0};
 *     study_table_add(&t, &(study_row){ .method = STUDY_MEAN_POSE, ... }, &err);
 *     study_table_sort(&t);
 *     study_table_report(&t, &cfg, seconds, stdout, stderr, dir, &err);
 *     study_table_free(&t);
 *
 * Rows point at the config and at the motions' names: keep both alive as
 * long as the table. Errors: 0 or MR_ENOMEM / MR_EIO with *err filled.
 */
#ifndef MR_STUDY_TABLE_H
#define MR_STUDY_TABLE_H

#include <stdio.h>

#include "core/err.h"
#include "app/cfg.h"
#include "app/fold.h"

/* Baseline rows use these negative method indices. */
enum {
    STUDY_MEAN_POSE = -1,    /* the mean training pose (in feature space) */
    STUDY_NN_FEATURE = -2,   /* the nearest training pose in feature space */
    STUDY_NN_POSITION = -3,  /* the nearest training pose in joint positions */
    STUDY_NBASE = 3
};

/* What needs a fit of its own. */
typedef struct study_fit {
    double sigma;        /* kpca: > 0 a fixed width */
    double sigma_scale;  /* kpca: multiple of the median (when sigma == 0) */
    int neighbors;       /* isomap: k of the graph */
    int inducing;        /* gplvm: inducing inputs (0: the exact model) */
    int iterations;      /* gplvm: L-BFGS iteration cap */
} study_fit;

typedef struct study_row {
    int enc;             /* index into c->study.encodings */
    int method;          /* index into c->methods, or STUDY_* */
    int dim;             /* 0 for baselines */
    int fold;            /* 1-based */
    const char *motion;  /* the held-out motion */
    int frames;
    fold_meas m;
    study_fit fk;        /* chosen */
    fold_pre pk;         /* chosen */
    double sigma_used;   /* kpca: the width actually used (feature units) */
    double time_s;       /* search + final fit + reconstruction of this method in this fold */
} study_row;

typedef struct study_table {
    study_row *rows;
    int n, cap;
} study_table;

/* Appends a copy of *r. MR_ENOMEM leaves the table as it was. */
int study_table_add(study_table *t, const study_row *r, mr_err *err);

/* Orders the rows: encoding, then baselines and methods in file order, dims
 * ascending, folds. */
void study_table_sort(study_table *t);

/* Summarises the (sorted) rows over the folds, prints the summary table on
 * out and its title and the study's total_s seconds on log (either NULL:
 * nowhere), and writes the tables (when c->write_table) and the plots
 * (c->write_plot) into dir. */
int study_table_report(const study_table *t, const cfg *c, double total_s, FILE *out,
                       FILE *log, const char *dir, mr_err *err);

/* The name of [study] encoding number enc: "euler" or "sincos". */
const char *study_table_encoding(const cfg *c, int enc);

/* Frees the rows and zeroes *t. */
void study_table_free(study_table *t);

#endif
