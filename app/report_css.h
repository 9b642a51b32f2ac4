/* report_css: the inline style and script of report.html (app/report.c),
 * kept apart from the code that writes the page. Private to report.c.
 *
 *     sbuf_printf(b, "<style>%s</style>", report_css);
 */
#ifndef MR_REPORT_CSS_H
#define MR_REPORT_CSS_H

/* Responsive: one column, the table in its own horizontal scroller, media
 * no wider than the screen; dark text on white, system fonts only. */
extern const char report_css[];

/* Does nothing unless the page is opened as report.html?selftest: then it
 * writes its checks into a hidden <pre id="selftest"> (the browser test). */
extern const char report_selftest_js[];

#endif
