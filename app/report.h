/* report: report.html, the single run's page (and the study's: see
 * report_study) for a browser, written into
 * the output (staging) folder beside the files it shows, before the
 * manifest (which lists it). Self-contained: one HTML file with its CSS
 * and a small script inline, no network, no external fonts; the plot, the
 * video, its poster and stills are the run's own files, referenced
 * relatively, and each panel's error over time is inline SVG.
 *
 *     regress g = {0};
 *     report_baseline(&g, &cfg, baseline_dir_or_NULL, &err);  // before the run
 *     report_job j = { .c = &cfg, .dir = staging, .res = &res, .show = &show,
 *                      .reg = &g };
 *     if (report_finish(&g, &j, &err) < 0) ...                  // before the commit
 *
 * Sections: the results table (every row of the folder's errors.csv, in
 * its order, with the change against --baseline when there is one), the
 * plot, the video with its poster (the first still), each panel's
 * per-frame position error (RMS over joints, cm), the stills, and the
 * provenance (tool and library versions, date, machine, the config's text
 * and SHA-256, the inputs with their sizes and SHA-256). Every text from
 * the config or the inputs is HTML-escaped. The page carries one script:
 * it does nothing unless the page is opened as report.html?selftest, when
 * it writes what a browser test checks (images loaded, the table's rows,
 * the video's state, errors seen) into a hidden <pre id="selftest">.
 *
 * Errors: MR_ENOMEM, MR_EIO (a file that cannot be read or written).
 * Nothing here prints.
 */
#ifndef MR_REPORT_H
#define MR_REPORT_H

#include "core/err.h"
#include "app/cfg.h"
#include "app/regress.h"
#include "app/results.h"
#include "app/show.h"

#define REPORT_HTML "report.html"
#define REPORT_XML REGRESS_XML

typedef struct report_job {
    const cfg *c;
    const char *dir;       /* the folder written into, holding the run's other files */
    const results *res;    /* the run's rows, in errors.csv's order */
    const show *show;      /* the video's panels, or NULL without a video */
    const regress *reg;    /* the comparison with --baseline, or NULL */
    int tol_set;           /* report_finish: 1 when tol_abs, tol_rel (--tolerance) override
                              [output] tolerance_abs and tolerance_rel */
    double tol_abs, tol_rel;
} report_job;

/* 1 when the run of c writes report.html and results.xml: [output] report
 * in a single run with a method (not the study, not a render-only run). */
int report_wanted(const cfg *c);

/* "<video stem>_poster.png": the poster frame of report.html's video, which
 * the video stage writes beside the MP4 (the middle frame) when the report
 * is wanted and the config asks for no stills (else the first still is
 * the poster). A new string; NULL when there is none (or no memory: then
 * *nomem is set). */
char *report_poster_name(const cfg *c, int *nomem);

/* The study's dir/report.html (app/report_study.c), once its tables and
 * plots are in dir: the summary table (study.csv), the plots, every fold's
 * rows (study_folds.csv, folded away) and the provenance. 0, MR_ENOMEM or
 * MR_EIO. */
int report_study(const cfg *c, const char *dir, mr_err *err);

/* Writes dir/report.html. 0, MR_ENOMEM or MR_EIO. */
int report_write(const report_job *j, mr_err *err);

/* Before anything runs (a dry run too): the --baseline folder's table
 * into *g (regress_load), when dir is not NULL; a study or a run without
 * a method has none to compare (MR_EUSAGE). 0 when dir is NULL. */
int report_baseline(regress *g, const cfg *c, const char *dir, mr_err *err);

/* Before the commit, into j->dir: the comparison with the baseline loaded
 * into *g (when there is one; the tolerance j's or the config's), then,
 * when report_wanted, results.xml and report.html. */
int report_finish(regress *g, const report_job *j, mr_err *err);

#endif
