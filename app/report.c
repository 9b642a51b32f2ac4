/* report: report.html. See report.h. */
#include "app/report.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include "core/fileio.h"
#include "core/path.h"
#include "app/cli.h"
#include "app/baseline.h"
#include "app/csvread.h"
#include "app/manifest.h"
#include "app/report_css.h"
#include "app/report_int.h"
#include "app/sbuf.h"
#include "app/versions.h"

int report_wanted(const cfg *c)
{
    return c->write_report && !c->study.enabled && !c->render_only;
}

char *report_poster_name(const cfg *c, int *nomem)
{
    *nomem = 0;
    if (!report_wanted(c) || !c->video.enabled || c->video.nstills)
        return NULL;
    char *stem = path_stem(c->video.file);
    size_t cap = stem ? strlen(stem) + sizeof "_poster.png" : 0;
    char *s = stem ? malloc(cap) : NULL;
    if (s)
        snprintf(s, cap, "%s_poster.png", stem);
    free(stem);
    *nomem = !s;
    return s;
}

void report_esc(sbuf *b, const char *s)
{
    regress_xml_escape(b, s ? s : "");
}


/* A relative file path as a URL path: every byte outside the unreserved
 * set and '/' percent-encoded, so '%', '#', '?', '&' and spaces in a name
 * still name the file. */
static void url(sbuf *b, const char *s)
{
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if ((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
            strchr("-._~/", ch))
            sbuf_printf(b, "%c", ch);
        else
            sbuf_printf(b, "%%%02X", ch);
    }
}

/* "stills/<video stem>_<n>.png", the still of 1-based frame n (app/show.c's
 * name), a new string or NULL. */
static char *still_path(const cfg *c, int n)
{
    char *stem = path_stem(c->video.file);
    if (!stem)
        return NULL;
    size_t cap = strlen(stem) + 48;
    char *s = malloc(cap);
    if (s)
        snprintf(s, cap, "stills/%s_%d.png", stem, n);
    free(stem);
    return s;
}

void report_head(sbuf *b, const cfg *c)
{
    sbuf_printf(b, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                   "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
                   "<title>mocaprender report: ");
    report_esc(b, c->path);
    sbuf_printf(b, "</title>\n<style>\n%s</style>\n</head>\n<body>\n<header>\n"
                   "<h1>mocaprender report</h1>\n<p class=\"meta\">config <code>", report_css);
    report_esc(b, c->path);
    if (c->reproducible) { /* no date, no machine: the same bytes on every run */
        sbuf_printf(b, "</code> &middot; mocaprender %s</p>\n</header>\n", MR_VERSION);
        return;
    }
    char date[64] = "?";
    time_t now = time(NULL);
    struct tm tm;
    if (gmtime_r(&now, &tm))
        strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", &tm);
    struct utsname u;
    int have_u = uname(&u) == 0;
    sbuf_printf(b, "</code> &middot; %s &middot; ", date);
    report_esc(b, have_u ? u.nodename : "?");
    sbuf_printf(b, " (");
    report_esc(b, have_u ? u.sysname : "?");
    sbuf_printf(b, " ");
    report_esc(b, have_u ? u.release : "");
    sbuf_printf(b, " ");
    report_esc(b, have_u ? u.machine : "");
    sbuf_printf(b, ") &middot; mocaprender %s</p>\n</header>\n", MR_VERSION);
}

/* The regression summary, with a baseline. */
static void status_box(sbuf *b, const regress *g)
{
    if (!g || !g->dir)
        return;
    int bad = g->nworse || g->nmissing;
    sbuf_printf(b, "<p class=\"status %s\" id=\"regression\" data-worse=\"%d\" "
                   "data-missing=\"%d\">Against the baseline <code>", bad ? "bad" : "ok",
                g->nworse, g->nmissing);
    report_esc(b, g->dir);
    sbuf_printf(b, "</code>: %d metric%s worse beyond the tolerance (%g + %g &times; the "
                   "baseline's value), %d row%s of the baseline missing, %d new row%s.%s</p>\n",
                g->nworse, g->nworse == 1 ? "" : "s", g->tol_abs, g->tol_rel, g->nmissing,
                g->nmissing == 1 ? "" : "s", g->nnew, g->nnew == 1 ? "" : "s",
                bad ? " The run's exit status is 3." : "");
}

/* 1 for a cell that reads as a number (right-aligned). */
static int numeric(const char *s)
{
    char *end;
    if (!*s)
        return 0;
    strtod(s, &end);
    return !*end;
}

/* The change cells of row i (this run minus the baseline). */
static void delta_cells(sbuf *b, const regress *g, int i)
{
    for (int k = 0; k < REGRESS_NMETRICS; k++) {
        if (i >= g->n || g->match[i] < 0) {
            sbuf_printf(b, "<td>%s</td>", k ? "" : "new");
            continue;
        }
        double d = g->delta[i][k];
        const char *cls = g->worse[i] >> k & 1 ? "num worse" : d < 0 ? "num better" : "num";
        sbuf_printf(b, "<td class=\"%s\">%+.6f</td>", cls, d);
    }
}

int report_csv_table(sbuf *b, const char *dir, const char *name, const regress *g,
                     mr_err *err)
{
    char *path = path_join(dir, name), *text = NULL;
    size_t len = 0;
    csvread t = {0};
    int ret = path ? fio_read_file(path, &text, &len, err) : MR_ENOMEM;
    if (ret == 0)
        ret = csvread_parse(text, len, &t);
    free(path);
    free(text);
    if (ret < 0)
        return ret == MR_ENOMEM ? mr_err_set(err, ret, NULL, 0, "out of memory") : ret;
    sbuf_printf(b, "<div class=\"scroll\">\n<table>\n<thead><tr>");
    for (int k = 0; k < t.head.n; k++) {
        sbuf_printf(b, "<th>");
        report_esc(b, t.head.f[k]);
        sbuf_printf(b, "</th>");
    }
    for (int k = 0; g && k < REGRESS_NMETRICS; k++)
        sbuf_printf(b, "<th>&Delta; %s</th>", regress_metric(k));
    sbuf_printf(b, "</tr></thead>\n<tbody>\n");
    int type = csvread_col(&t, "type"), method = csvread_col(&t, "method");
    for (int r = 0; r < t.nrows; r++) {
        int base = (type >= 0 && !strcmp(csvread_cell(&t, r, type), "baseline")) ||
                   (type < 0 && method >= 0 && baseline_index(csvread_cell(&t, r, method)) >= 0);
        sbuf_printf(b, "<tr%s>", base ? " class=\"base\"" : "");
        for (int k = 0; k < t.head.n; k++) {
            const char *v = csvread_cell(&t, r, k);
            sbuf_printf(b, "<td%s>", numeric(v) ? " class=\"num\"" : "");
            report_esc(b, v);
            sbuf_printf(b, "</td>");
        }
        if (g)
            delta_cells(b, g, r);
        sbuf_printf(b, "</tr>\n");
    }
    sbuf_printf(b, "</tbody>\n</table>\n</div>\n");
    csvread_free(&t);
    return 0;
}

/* The results: every row of dir/errors.csv as the run wrote it. */
static int table_section(sbuf *b, const report_job *j, mr_err *err)
{
    const regress *g = j->reg && j->reg->dir ? j->reg : NULL;
    sbuf_printf(b, "<section id=\"results\">\n<h2>Results</h2>\n");
    status_box(b, g);
    if (!j->c->write_table) {
        sbuf_printf(b, "<p>No table: <code>[output] table = false</code>.</p>\n</section>\n");
        return 0;
    }
    sbuf_printf(b, "<p class=\"meta\">Every row of <a href=\"errors.csv\">errors.csv</a> "
                   "(degrees, cm, seconds)%s.</p>\n",
                g ? ", with the change against the baseline (this run minus the baseline)" : "");
    int ret = report_csv_table(b, j->dir, "errors.csv", g, err);
    if (ret == 0)
        sbuf_printf(b, "</section>\n");
    return ret;
}

static void plot_section(sbuf *b, const report_job *j)
{
    if (!j->c->write_plot || !j->res->n)
        return;
    sbuf_printf(b, "<section id=\"plots\">\n<h2>Plots</h2>\n<figure><img src=\"errors.png\" "
                   "alt=\"position error against dimension\"><figcaption>Joint position "
                   "RMS error against dimension (<a href=\"errors.svg\">SVG</a>)."
                   "</figcaption></figure>\n<figure><img src=\"errors_angle.png\" "
                   "alt=\"angle error against dimension\"><figcaption>Joint angle RMS error "
                   "against dimension (<a href=\"errors_angle.svg\">SVG</a>).</figcaption>"
                   "</figure>\n</section>\n");
}

/* The video, its poster the first still or the poster frame. */
static int video_section(sbuf *b, const report_job *j)
{
    const cfg *c = j->c;
    if (!c->video.enabled)
        return 0;
    int nomem = 0;
    char *poster = c->video.nstills ? still_path(c, c->video.stills[0])
                                    : report_poster_name(c, &nomem);
    if ((c->video.nstills && !poster) || nomem)
        return MR_ENOMEM;
    sbuf_printf(b, "<section id=\"video\">\n<h2>Video</h2>\n<video controls preload=\"auto\" "
                   "playsinline width=\"%d\" height=\"%d\" src=\"", c->video.width,
                c->video.height);
    url(b, c->video.file);
    sbuf_printf(b, "\"");
    if (poster) {
        sbuf_printf(b, " poster=\"");
        url(b, poster);
        sbuf_printf(b, "\"");
    }
    sbuf_printf(b, "></video>\n<p class=\"meta\">Motion <code>");
    report_esc(b, c->video.motion);
    sbuf_printf(b, "</code>, %d panels, %d&times;%d, %g fps: <a href=\"", c->video.npanels,
                c->video.width, c->video.height, c->video.fps);
    url(b, c->video.file);
    sbuf_printf(b, "\">");
    report_esc(b, c->video.file);
    sbuf_printf(b, "</a></p>\n</section>\n");
    free(poster);
    return 0;
}

static int stills_section(sbuf *b, const cfg *c)
{
    if (!c->video.enabled || !c->video.nstills)
        return 0;
    sbuf_printf(b, "<section id=\"stills\">\n<h2>Stills</h2>\n<div class=\"grid\">\n");
    for (int i = 0; i < c->video.nstills; i++) {
        char *p = still_path(c, c->video.stills[i]);
        if (!p)
            return MR_ENOMEM;
        sbuf_printf(b, "<figure><img src=\"");
        url(b, p);
        sbuf_printf(b, "\" alt=\"frame %d\"><figcaption>frame %d</figcaption>"
                       "</figure>\n", c->video.stills[i], c->video.stills[i]);
        free(p);
    }
    sbuf_printf(b, "</div>\n</section>\n");
    return 0;
}

/* Panel p's name for the timeline: the video label's method name and r with the
 * section id ("PCA r = 2 [pca]"), an `amc:` panel's file stem. */
static void panel_name(const cfg *c, const show *S, int p, char *s, size_t cap)
{
    const cfg_panel *cp = &c->video.panels[p];
    if (cp->method >= 0) { /* as the video's label names it: "Kernel PCA (σ = ...) r = 20" */
        char label[200];
        show_method_label(&c->methods[cp->method], S->panel[p].dim, label, sizeof label);
        snprintf(s, cap, "%s [%s]", label, c->methods[cp->method].id);
        return;
    }
    char *stem = cp->amc_path ? path_stem(cp->amc_path) : NULL;
    snprintf(s, cap, "%s", stem ? stem : "amc");
    free(stem);
}

/* One panel's error over time as an SVG line chart (600 x 150 user units:
 * the time in seconds across, the error in cm up). */
static void timeline_svg(sbuf *b, const show *S, const double *e, const char *name)
{
    int n = S->nframes;
    double emax = 0, mean = 0, dur = n > 1 ? (n - 1) / S->fps : 0;
    int fmax = 0;
    for (int f = 0; f < n; f++) {
        mean += e[f] / n;
        if (e[f] > emax) {
            emax = e[f];
            fmax = f;
        }
    }
    double top = emax > 0 ? emax * 1.05 : 1;
    sbuf_printf(b, "<figure class=\"timeline\"><svg viewBox=\"0 0 600 150\" width=\"600\" "
                   "height=\"150\" role=\"img\" aria-label=\"");
    report_esc(b, name);
    sbuf_printf(b, " position error over time\">"
                   "<line class=\"axis\" x1=\"48\" y1=\"120\" x2=\"592\" y2=\"120\"/>"
                   "<line class=\"axis\" x1=\"48\" y1=\"8\" x2=\"48\" y2=\"120\"/>"
                   "<text x=\"44\" y=\"124\" text-anchor=\"end\">0</text>"
                   "<text x=\"44\" y=\"16\" text-anchor=\"end\">%.1f</text>"
                   "<text x=\"48\" y=\"136\">0 s</text>"
                   "<text x=\"592\" y=\"136\" text-anchor=\"end\">%.2f s</text>"
                   "<text x=\"320\" y=\"148\" text-anchor=\"middle\">time; error in cm (RMS over "
                   "joints)</text><polyline class=\"line\" points=\"", top, dur);
    for (int f = 0; f < n; f++)
        sbuf_printf(b, "%s%.1f,%.1f", f ? " " : "", 48 + 544.0 * (n > 1 ? f / (n - 1.0) : 0),
                    120 - 112 * e[f] / top);
    sbuf_printf(b, "\"/></svg><figcaption><b>");
    report_esc(b, name);
    sbuf_printf(b, "</b>: position error per frame, mean %.2f cm, largest %.2f cm at %.2f s "
                   "(frame %d)</figcaption></figure>\n", mean, emax, fmax / S->fps, fmax + 1);
}

/* Every reconstruction panel's error over time. */
static int timeline_section(sbuf *b, const report_job *j)
{
    const show *S = j->show;
    const cfg *c = j->c;
    if (!S || !S->orig || !c->video.enabled || S->nframes < 1 || S->fps <= 0)
        return 0;
    double *e = malloc(sizeof *e * (size_t)S->nframes);
    if (!e)
        return MR_ENOMEM;
    sbuf_printf(b, "<section id=\"timeline\">\n<h2>Error over time</h2>\n<p class=\"meta\">Each "
                   "panel of the video against the original <code>");
    report_esc(b, S->motion && S->motion->name ? S->motion->name : c->video.motion);
    sbuf_printf(b, "</code>, at the analysis rate (%g fps).</p>\n", S->fps);
    for (int p = 0; p < S->npanels && p < c->video.npanels; p++) {
        const double *pos = S->panel[p].pos;
        if (c->video.panels[p].method == -1 || !pos)
            continue;
        char name[256];
        panel_name(c, S, p, name, sizeof name);
        show_frame_errors(S, pos, e, NULL);
        timeline_svg(b, S, e, name);
    }
    sbuf_printf(b, "</section>\n");
    free(e);
    return 0;
}

/* One input's table row: role, path, size, SHA-256. */
static int input_row(sbuf *b, const char *role, const char *path, mr_err *err)
{
    char hex[65] = "(not a file: read from memory)";
    long long size = 0;
    int gone = access(path, F_OK) != 0 && errno == ENOENT; /* a config parsed from memory */
    int ret = gone ? 0 : manifest_sha256_file(path, hex, &size, err);
    if (ret < 0)
        return ret;
    sbuf_printf(b, "<tr><td>");
    report_esc(b, role);
    sbuf_printf(b, "</td><td><code>");
    report_esc(b, path);
    sbuf_printf(b, "</code></td><td class=\"num\">%lld</td><td class=\"hash\">%s</td></tr>\n",
                size, hex);
    return 0;
}

int report_provenance(sbuf *b, const cfg *c, mr_err *err)
{
    version_entry v[VERSIONS_N];
    versions_get(v);
    sbuf_printf(b, "<section id=\"provenance\">\n<h2>Provenance</h2>\n<p>mocaprender %s; the "
                   "files' hashes are in <a href=\"" MANIFEST_NAME "\">" MANIFEST_NAME
                   "</a>.</p>\n<div class=\"scroll\"><table>\n<thead><tr><th>library</th>"
                   "<th>version</th><th>from</th></tr></thead>\n<tbody>\n", MR_VERSION);
    for (int i = 0; i < VERSIONS_N; i++) {
        sbuf_printf(b, "<tr><td>");
        report_esc(b, v[i].name);
        sbuf_printf(b, "</td><td>");
        report_esc(b, v[i].version);
        sbuf_printf(b, "</td><td>%s", v[i].runtime ? "run time: " : "build time: ");
        report_esc(b, v[i].how);
        sbuf_printf(b, "</td></tr>\n");
    }
    sbuf_printf(b, "</tbody></table></div>\n<h3>Inputs</h3>\n<div class=\"scroll\"><table>\n"
                   "<thead><tr><th>role</th><th>path</th><th>bytes</th><th>SHA-256</th></tr>"
                   "</thead>\n<tbody>\n");
    manifest_input *in = NULL;
    int nin = 0, ret = manifest_inputs(c, &in, &nin);
    if (ret < 0)
        return mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    for (int i = 0; ret == 0 && i < nin; i++)
        ret = input_row(b, in[i].role, in[i].path, err);
    free(in);
    if (ret < 0)
        return ret;
    char hex[65];
    long long size = 0;
    char *text = NULL;
    size_t len = 0;
    if (access(c->path, F_OK) != 0 && errno == ENOENT) { /* parsed from memory (the tests) */
        sbuf_printf(b, "</tbody></table></div>\n<h3>Config <code>");
        report_esc(b, c->path);
        sbuf_printf(b, "</code></h3>\n<p class=\"meta\">not a file (read from memory)</p>\n"
                       "</section>\n");
        return 0;
    }
    if ((ret = manifest_sha256_file(c->path, hex, &size, err)) < 0 ||
        (ret = fio_read_file(c->path, &text, &len, err)) < 0)
        return ret;
    sbuf_printf(b, "</tbody></table></div>\n<h3>Config <code>");
    report_esc(b, c->path);
    sbuf_printf(b, "</code></h3>\n<p class=\"meta\">SHA-256 <span class=\"hash\" "
                   "id=\"config-sha256\">%s</span>, %lld bytes</p>\n<pre id=\"config\">", hex,
                size);
    report_esc(b, text);
    free(text);
    sbuf_printf(b, "</pre>\n</section>\n");
    return 0;
}

int report_write(const report_job *j, mr_err *err)
{
    sbuf b = {0};
    report_head(&b, j->c);
    int ret = table_section(&b, j, err);
    if (ret == 0) {
        plot_section(&b, j);
        ret = video_section(&b, j);
    }
    if (ret == 0)
        ret = timeline_section(&b, j);
    if (ret == 0)
        ret = stills_section(&b, j->c);
    if (ret == 0)
        ret = report_provenance(&b, j->c, err);
    sbuf_printf(&b, "<script>\n%s</script>\n</body>\n</html>\n", report_selftest_js);
    if (ret == 0)
        ret = sbuf_write(&b, j->dir, REPORT_HTML, err);
    else if (ret == MR_ENOMEM) /* the sections' own allocations say nothing */
        mr_err_set(err, MR_ENOMEM, NULL, 0, "out of memory");
    sbuf_free(&b);
    return ret;
}

int report_baseline(regress *g, const cfg *c, const char *dir, mr_err *err)
{
    if (!dir)
        return 0;
    if (c->study.enabled || c->render_only)
        return mr_err_set(err, MR_EUSAGE, "mocaprender", 0,
                          "--baseline compares a single run's errors.csv; %s is %s", c->path,
                          c->study.enabled ? "a study" : "a video without a method");
    return regress_load(g, dir, err);
}

int report_finish(regress *g, const report_job *j, mr_err *err)
{
    int ret = 0;
    if (g->dir)
        ret = regress_compare(g, j->res, j->c, j->tol_set ? j->tol_abs : j->c->tol_abs,
                              j->tol_set ? j->tol_rel : j->c->tol_rel, err);
    if (ret == 0 && report_wanted(j->c))
        ret = regress_junit(g, j->res, j->c, j->dir, err);
    if (ret == 0 && report_wanted(j->c))
        ret = report_write(j, err);
    return ret;
}
