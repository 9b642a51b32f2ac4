/* regress: regression gating. This run's results table compared with an
 * earlier run's output folder (its errors.csv), row by row matched by
 * (method, dim, fold, motion): the change of every metric (angle_rms_deg,
 * pos_rms_cm, mpjpe_cm), the metrics that worsened beyond the tolerance,
 * the rows either side lacks; and results.xml, the rows as JUnit test
 * cases for CI systems (written with or without a baseline).
 *
 *     regress g = {0};
 *     if (regress_load(&g, "out/last", &err) < 0) ...        // before the commit
 *     regress_compare(&g, &res, &cfg, 0.01, 0.02, &err);
 *     regress_junit(&g, &res, &cfg, staging_dir, &err);      // NULL g: no baseline
 *     ... commit, print the table ...
 *     regress_print(&g, &res, &cfg, stdout);
 *     ret = regress_status(&g, &res, &cfg, stderr, &err);   // MR_EREGRESS: exit status 3
 *     regress_free(&g);
 *
 * A metric m of a row is worse when m_new - m_base > tol_abs + tol_rel x
 * |m_base| (tol_abs in the metric's unit, cm or degrees). A row of the
 * baseline this run lacks is a failure too; a row new in this run is
 * reported, not a failure. Errors: MR_EUSAGE (the baseline folder has no
 * readable errors.csv with the columns, named by its path), MR_ENOMEM,
 * MR_EIO (writing results.xml); MR_EREGRESS from regress_status only. Nothing here exits; only
 * regress_status and regress_print write, to the stream they are given.
 */
#ifndef MR_REGRESS_H
#define MR_REGRESS_H

#include <stdio.h>

#include "core/err.h"
#include "app/cfg.h"
#include "app/csvread.h"
#include "app/results.h"

#define REGRESS_NMETRICS 3
#define REGRESS_XML "results.xml"

/* One row of the baseline's errors.csv. */
typedef struct regress_row {
    const char *method, *motion; /* point into the csvread */
    int dim, fold;               /* dim 0 for a baseline method (empty cell) */
    double m[REGRESS_NMETRICS];  /* angle_rms_deg, pos_rms_cm, mpjpe_cm */
} regress_row;

typedef struct regress {
    const char *dir;        /* the baseline folder as given; NULL: no baseline */
    csvread csv;            /* its errors.csv */
    regress_row *base; int nbase;
    int *base_used;         /* per baseline row: 1 when this run has it */
    int n;                  /* this run's rows (regress_compare's table) */
    int *match;             /* per row of this run: its baseline row, or -1 (new) */
    double (*delta)[REGRESS_NMETRICS]; /* this run minus the baseline (matched rows) */
    unsigned *worse;        /* per row: bit k set when metric k worsened beyond tolerance */
    int nworse, nmissing, nnew; /* worse metrics; baseline rows missing here; new rows */
    double tol_abs, tol_rel;
} regress;

/* "angle_rms_deg", "pos_rms_cm", "mpjpe_cm" for k = 0, 1, 2. */
const char *regress_metric(int k);

/* The row's method name as errors.csv writes it: the config id, or the
 * baseline's name (mean_pose, ...). */
const char *regress_method_name(const cfg *c, const result *r);

/* Reads dir/errors.csv into *g (zeroed first; g->dir = dir). 0,
 * MR_EUSAGE ("mocaprender: error: --baseline DIR: ...") or MR_ENOMEM. */
int regress_load(regress *g, const char *dir, mr_err *err);

/* Matches every row of t with the loaded baseline and measures the
 * changes. 0 or MR_ENOMEM. */
int regress_compare(regress *g, const results *t, const cfg *c, double tol_abs,
                    double tol_rel, mr_err *err);

/* dir/results.xml: one <testcase> per row of t (classname the method, name
 * "r=<dim> <motion>", with " fold <n>" in a held-out run), a <failure> for
 * each worse row, and one for each baseline row missing here. g NULL or
 * without a baseline: every case passes. 0, MR_ENOMEM or MR_EIO. */
int regress_junit(const regress *g, const results *t, const cfg *c, const char *dir,
                  mr_err *err);

/* The change table on out (nothing without a baseline or with out NULL):
 * one line per row of this run, then the baseline's missing rows. */
void regress_print(const regress *g, const results *t, const cfg *c, FILE *out);

/* 0, or MR_EREGRESS with a summary message ("mocaprender: error: results
 * worse than the baseline DIR: ..."), after one line on log (NULL:
 * none) for every worsened metric (row, values, change, tolerance) and
 * every missing row: "mocaprender: regression: pca r=2 07_01: pos_rms_cm
 * 7.320000 -> 7.500000 (+0.180000, tolerance 0.156400)". */
int regress_status(const regress *g, const results *t, const cfg *c, FILE *log, mr_err *err);

/* Appends s to b escaped for XML and HTML text and attributes (& < > " '
 * as entities; control characters XML does not allow as '?'). */
struct sbuf;
void regress_xml_escape(struct sbuf *b, const char *s);

/* Frees *g and zeroes it; a zeroed regress is fine. */
void regress_free(regress *g);

#endif
