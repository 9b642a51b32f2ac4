/* report_study: the study's report.html. See report.h. */
#include "app/report.h"

#include "app/report_css.h"
#include "app/report_int.h"
#include "app/sbuf.h"
#include "app/study_table.h"

/* The summary (study.csv); every fold's rows (study_folds.csv, one per
 * encoding, method, dim and fold: folded away) come after the plots. */
static int tables(sbuf *b, const cfg *c, const char *dir, mr_err *err)
{
    sbuf_printf(b, "<section id=\"results\">\n<h2>Results</h2>\n");
    if (!c->write_table) {
        sbuf_printf(b, "<p>No table: <code>[output] table = false</code>.</p>\n</section>\n");
        return 0;
    }
    sbuf_printf(b, "<p class=\"meta\">Leave one motion out over %d folds (each training "
                   "motion held out in turn; parameters marked auto chosen by a %d-fold inner "
                   "cross-validation on the fold's training motions): the mean and standard "
                   "deviation over the folds, every row of <a href=\"study.csv\">study.csv</a> "
                   "(cm, degrees, seconds). Baseline rows are shaded.</p>\n", c->ntrain,
                c->study.inner_folds);
    int ret = report_csv_table(b, dir, "study.csv", NULL, err);
    if (ret == 0)
        sbuf_printf(b, "</section>\n");
    return ret;
}

static int folds(sbuf *b, const cfg *c, const char *dir, mr_err *err)
{
    if (!c->write_table)
        return 0;
    sbuf_printf(b, "<section id=\"folds\">\n<h2>Every fold</h2>\n<details>"
                   "<summary>Each method, dimension and held-out motion: "
                   "<a href=\"study_folds.csv\">study_folds.csv</a></summary>\n");
    int ret = report_csv_table(b, dir, "study_folds.csv", NULL, err);
    if (ret == 0)
        sbuf_printf(b, "</details>\n</section>\n");
    return ret;
}

static void plots(sbuf *b, const cfg *c)
{
    if (!c->write_plot)
        return;
    sbuf_printf(b, "<section id=\"plots\">\n<h2>Plots</h2>\n");
    for (int e = 0; e < c->study.nencodings; e++) {
        const char *enc = study_table_encoding(c, e);
        sbuf_printf(b, "<figure><img src=\"study_%s.png\" alt=\"position error against "
                       "dimension, %s features\"><figcaption>Joint position RMS error against "
                       "dimension, %s features: mean &plusmn; std over the folds; the "
                       "baselines as flat lines.</figcaption></figure>\n", enc, enc, enc);
    }
    sbuf_printf(b, "</section>\n");
}

int report_study(const cfg *c, const char *dir, mr_err *err)
{
    sbuf b = {0};
    report_head(&b, c);
    int ret = tables(&b, c, dir, err);
    if (ret == 0) {
        plots(&b, c);
        ret = folds(&b, c, dir, err);
    }
    if (ret == 0)
        ret = report_provenance(&b, c, err);
    sbuf_printf(&b, "<script>\n%s</script>\n</body>\n</html>\n", report_selftest_js);
    if (ret == 0)
        ret = sbuf_write(&b, dir, REPORT_HTML, err);
    else if (ret == MR_ENOMEM)
        mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    sbuf_free(&b);
    return ret;
}
