/* report_int: the pieces report.html's pages share (app/report.c writes
 * the single run's page, app/report_study.c the study's): inside the report
 * module only.
 *
 *     report_head(&b, &cfg);                        // <html> ... the title and meta line
 *     report_csv_table(&b, dir, "study.csv", NULL, &err);
 *     report_provenance(&b, &cfg, &err);
 */
#ifndef MR_REPORT_INT_H
#define MR_REPORT_INT_H

#include "core/err.h"
#include "app/cfg.h"
#include "app/regress.h"
#include "app/sbuf.h"

/* Text for HTML: see regress_xml_escape. */
void report_esc(sbuf *b, const char *s);

/* The page's head and its title line (config, date and machine unless
 * [output] reproducible, version). */
void report_head(sbuf *b, const cfg *c);

/* dir/name, a CSV file the run wrote, as an HTML table: every row, numbers
 * right-aligned, baseline rows marked (a "type" column of "baseline", or a
 * "method" that is a baseline's name); with g, the change columns against
 * the baseline. 0, MR_ENOMEM or the read's error. */
int report_csv_table(sbuf *b, const char *dir, const char *name, const regress *g,
                     mr_err *err);

/* Versions, the config (text and hash) and the inputs. */
int report_provenance(sbuf *b, const cfg *c, mr_err *err);

#endif
