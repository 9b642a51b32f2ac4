/* report.html, results.xml and regression gating, through the real binary
 * (app/report.c, app/regress.c, app/csvread.c, app/cli.c, app/main.c):
 *
 *   - a single run writes report.html and results.xml, and manifest.json
 *     lists both; the page's tags are balanced (python3's html.parser), its
 *     table has exactly the rows of errors.csv in their order, every src and
 *     href names a file of the folder (relative, nothing on the network),
 *     and a config named with <&> whose text holds a <script> is shown
 *     escaped; results.xml parses (python3's xml.etree) with one testcase per
 *     row and no failure;
 *   - a baseline whose numbers were made better by hand (and which has a
 *     row this run lacks): exit status 3, every worsened metric and the
 *     missing row named on stderr, the change table on stdout, the outputs
 *     in place, the failures in results.xml and in the report; a tolerance
 *     that covers the changes leaves only the missing row;
 *   - the same through tools/ci_report.sh, the script docs/ci.md's job runs;
 *   - the run's own output folder as its baseline: exit status 0;
 *   - bad --baseline and --tolerance values: exit status 2, nothing written;
 *   - headless Chromium (skipped when /usr/bin/chromium is missing) opens
 *     report.html?selftest from disk: no console message, every image loads,
 *     the table has the rows of errors.csv, the video reaches readyState 4,
 *     plays, and has the MP4's duration (libavformat's) and size.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/report. Runs
 * from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cJSON.h>
#include <libavformat/avformat.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];

#define PATHCAP (sizeof tmp + 300)
#define CHROMIUM "/usr/bin/chromium"

/* The config tmp/<name>: train 07_02, test 07_01, PCA r = 2 and 5, into
 * tmp/<out>, a small video with stills 1 and 3; its text holds a comment
 * with markup the report must escape. */
static void write_cfg(const char *name, const char *out, char *path)
{
    char text[4096];
    snprintf(path, PATHCAP, "%s/%s", tmp, name);
    snprintf(text, sizeof text,
             "; a <script>alert('x')</script> & \"quotes\" comment\n"
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n"
             "[pca]\ndims = 2 5\n[output]\ndir = %s/%s\nmotions = false\n"
             "[video]\npanels = original pca:2 pca:5\nwidth = 192\nheight = 96\nfps = 10\n"
             "stills = 1 3\n", root, root, root, tmp, out);
    write_file(path, text);
}

/* Runs the binary with args (split at spaces), stdout into tmp/out.txt and
 * stderr into tmp/err.txt: its exit status. */
static int run(const char *args)
{
    char out[PATHCAP], errp[PATHCAP];
    snprintf(out, sizeof out, "%s/out.txt", tmp);
    snprintf(errp, sizeof errp, "%s/err.txt", tmp);
    return spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .out = out, .err = errp },
                      180);
}

/* tmp/<name>'s text (caller frees); fails the test when it cannot be read. */
static char *tmp_text(const char *name)
{
    char p[PATHCAP];
    snprintf(p, sizeof p, "%s/%s", tmp, name);
    char *t = slurp(p, NULL);
    if (!t)
        fail_msg("cannot read %s", p);
    return t;
}

/* Occurrences of needle in s. */
static int count(const char *s, const char *needle)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, needle)); p += strlen(needle))
        n++;
    return n;
}

/* Data lines of a CSV text (every line after the header). */
static int csv_rows(const char *csv)
{
    return count(csv, "\n") - 1;
}

/* python3 -c script arg: its exit status (127 without python3). */
static int python(const char *script, const char *arg)
{
    const char *args[] = { "-c", script, arg, NULL };
    char log[PATHCAP];
    snprintf(log, sizeof log, "%s/python.txt", tmp);
    return spawn_wait(&(spawn_desc){ .prog = "/usr/bin/python3", .args = args, .out = log,
                                     .err = log }, 60);
}

/* Every tag closed in its order (void elements aside), checked by
 * python3's html.parser. */
static const char html_check[] =
    "import sys\nfrom html.parser import HTMLParser\n"
    "V={'meta','img','br','hr','link','input','source','line','polyline','path','rect'}\n"
    "class P(HTMLParser):\n"
    "  def __init__(s):\n    super().__init__(); s.st=[]; s.bad=0\n"
    "  def handle_starttag(s,t,a):\n    if t not in V: s.st.append(t)\n"
    "  def handle_endtag(s,t):\n    if t in V: return\n"
    "    if s.st and s.st[-1]==t: s.st.pop()\n    else: s.bad+=1; print('bad', t, s.st)\n"
    "p=P(); p.feed(open(sys.argv[1],encoding='utf-8').read()); p.close()\n"
    "sys.exit(1 if p.bad or p.st else 0)\n";

/* results.xml: "<testcases> <failures>" printed, exit 0 when it parses. */
static const char xml_check[] =
    "import sys, xml.etree.ElementTree as E\nt=E.parse(sys.argv[1])\n"
    "print(len(t.findall('.//testcase')), len(t.findall('.//failure')))\n";

/* results.xml of folder outd parses with ncases testcases and nfail failures. */
static void expect_junit(const char *outd, int ncases, int nfail)
{
    char p[PATHCAP + 32];
    snprintf(p, sizeof p, "%s/%s/results.xml", tmp, outd);
    int rc = python(xml_check, p);
    if (rc == 127) { /* no python3: count the elements */
        char *x = slurp(p, NULL);
        assert_non_null(x);
        assert_int_equal(count(x, "<testcase "), ncases);
        assert_int_equal(count(x, "<failure "), nfail);
        free(x);
        return;
    }
    assert_int_equal(rc, 0);
    char *o = tmp_text("python.txt");
    int a = -1, b = -1;
    assert_int_equal(sscanf(o, "%d %d", &a, &b), 2);
    if (a != ncases || b != nfail)
        fail_msg("%s: %d testcases, %d failures; expected %d, %d", p, a, b, ncases, nfail);
    free(o);
}

/* s's %XX escapes decoded into d (cap bytes). */
static void url_decode(const char *s, size_t n, char *d, size_t cap)
{
    size_t o = 0;
    for (size_t i = 0; i < n && o + 1 < cap; i++) {
        unsigned v;
        if (s[i] == '%' && i + 2 < n && sscanf(s + i + 1, "%2x", &v) == 1) {
            d[o++] = (char)v;
            i += 2;
        } else
            d[o++] = s[i];
    }
    d[o] = 0;
}

/* Every src="..." and href="..." of html names an existing file of dir,
 * relative; returns how many there were. */
static int expect_refs(const char *html, const char *dir)
{
    int n = 0;
    for (const char *attr[] = { " src=\"", " href=\"", " poster=\"" }, **a = attr;
         a < attr + 3; a++)
        for (const char *p = html; (p = strstr(p, *a)); n++) {
            p += strlen(*a);
            size_t len = strcspn(p, "\"");
            char rel[1024], path[PATHCAP + 1100];
            url_decode(p, len, rel, sizeof rel);
            if (strstr(rel, "://") || rel[0] == '/' || strstr(rel, ".."))
                fail_msg("not a relative file of the folder: %s", rel);
            snprintf(path, sizeof path, "%s/%s", dir, rel);
            if (!file_exists(path))
                fail_msg("the report names %s, which is not there", path);
        }
    return n;
}

/* The report's table rows (in <tbody> of section results) start with the
 * CSV rows' first cells, in order, and there are as many. */
static void expect_rows(const char *html, const char *csv)
{
    const char *sec = strstr(html, "<section id=\"results\">");
    assert_non_null(sec);
    const char *body = strstr(sec, "<tbody>"), *end = body ? strstr(body, "</tbody>") : NULL;
    assert_non_null(end);
    const char *line = strchr(csv, '\n') + 1;
    int rows = 0;
    for (const char *p = body; (p = strstr(p, "<tr")) && p < end; p++, rows++) {
        const char *td = strstr(p, "<td");
        td = strchr(td, '>') + 1;
        size_t n = strcspn(line, ",");
        if (strncmp(td, line, n) || td[n] != '<')
            fail_msg("row %d: report %.20s, errors.csv %.*s", rows + 1, td, (int)n, line);
        line = strchr(line, '\n') + 1;
    }
    assert_int_equal(rows, csv_rows(csv));
}

static void test_report(void **state)
{
    (void)state;
    char cfgp[PATHCAP], args[PATHCAP * 2], dir[PATHCAP + 16], p[PATHCAP + 64];
    write_cfg("rep<&>.ini", "one", cfgp);
    snprintf(args, sizeof args, "-q %s", cfgp);
    assert_int_equal(run(args), 0);
    snprintf(dir, sizeof dir, "%s/one", tmp);
    snprintf(p, sizeof p, "%s/report.html", dir);
    char *html = slurp(p, NULL), *csv = tmp_text("one/errors.csv");
    assert_non_null(html);
    int rc = python(html_check, p);
    if (rc != 127 && rc != 0) {
        char *o = tmp_text("python.txt");
        fail_msg("report.html is not well-formed: %s", o);
    }
    expect_rows(html, csv);
    /* errors.csv, errors.png, the video (2), manifest.json, 2 stills, the poster */
    assert_true(expect_refs(html, dir) >= 8);
    assert_non_null(strstr(html, "rep&lt;&amp;&gt;.ini"));
    assert_non_null(strstr(html, "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; "
                                 "&quot;quotes&quot;"));
    assert_null(strstr(html, "<script>alert"));
    char hex[65], cmd[PATHCAP + 64];
    snprintf(cmd, sizeof cmd, "sha256sum -b '%s'", cfgp);
    FILE *sh = popen(cmd, "r");
    assert_non_null(sh);
    assert_int_equal(fscanf(sh, "%64s", hex), 1);
    pclose(sh);
    char want[128];
    snprintf(want, sizeof want, "id=\"config-sha256\">%s<", hex);
    assert_non_null(strstr(html, want)); /* the config's hash, beside its text */
    assert_int_equal(count(html, "<script>"), 1); /* the selftest script only */
    assert_int_equal(count(html, "<polyline"), 2); /* pca:2 and pca:5 */
    char *man = tmp_text("one/manifest.json");
    assert_non_null(strstr(man, "\"report.html\""));
    assert_non_null(strstr(man, "\"results.xml\""));
    expect_junit("one", csv_rows(csv), 0);
    free(man);
    free(csv);
    free(html);
}

/* tmp/<outd>/errors.csv with pos_rms_cm and angle_rms_deg of the pca r = 2
 * row halved (better than this run's) and a row this run will not have. */
static void improve_baseline(const char *outd)
{
    char p[PATHCAP + 32], *csv, line[1024];
    snprintf(p, sizeof p, "%s/%s/errors.csv", tmp, outd);
    csv = slurp(p, NULL);
    assert_non_null(csv);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    for (char *s = csv, *nl; (nl = strchr(s, '\n')); s = nl + 1) {
        snprintf(line, sizeof line, "%.*s", (int)(nl - s), s);
        double ang, pos;
        char rest[512];
        if (!strncmp(line, "pca,pca,linear,2,0,07_01,", 25) &&
            sscanf(line + 25, "%lf,%lf,%511s", &ang, &pos, rest) == 3)
            fprintf(f, "pca,pca,linear,2,0,07_01,%.6f,%.6f,%s\n", ang / 2, pos / 2, rest);
        else
            fprintf(f, "%s\n", line);
    }
    fprintf(f, "pca,pca,linear,7,0,07_01,1.0,1.0,1.0,0.1,0.9\n");
    fclose(f);
    free(csv);
}

static void test_regression(void **state)
{
    (void)state;
    char cfgp[PATHCAP], args[PATHCAP * 3];
    write_cfg("gate.ini", "base", cfgp);
    snprintf(args, sizeof args, "-q %s", cfgp);
    assert_int_equal(run(args), 0);
    improve_baseline("base");
    snprintf(args, sizeof args, "-q -o %s/new --baseline %s/base %s", tmp, tmp, cfgp);
    assert_int_equal(run(args), 3);
    char *err = tmp_text("err.txt"), *out = tmp_text("out.txt");
    assert_non_null(strstr(err, "regression: pca r=2 07_01: angle_rms_deg"));
    assert_non_null(strstr(err, "; pos_rms_cm"));
    assert_null(strstr(err, "mpjpe_cm ")); /* not made better: not worse */
    assert_non_null(strstr(err, "pca r=7 07_01: in the baseline, missing in this run"));
    assert_non_null(strstr(err, "2 metrics beyond the tolerance"));
    assert_non_null(strstr(out, "change against"));
    char *html = tmp_text("new/report.html"), *csv = tmp_text("new/errors.csv");
    assert_int_equal(count(html, "class=\"num worse\""), 2);
    assert_non_null(strstr(html, "data-worse=\"2\" data-missing=\"1\""));
    expect_junit("new", csv_rows(csv) + 1, 2); /* + the missing row */
    free(err);
    free(out);
    free(html);
    free(csv);
    /* the same through the CI script (docs/ci.md) */
    char outp[PATHCAP], errp[PATHCAP], outd[PATHCAP], based[PATHCAP], env[PATHCAP + 8];
    snprintf(outp, sizeof outp, "%s/out.txt", tmp);
    snprintf(errp, sizeof errp, "%s/err.txt", tmp);
    snprintf(outd, sizeof outd, "%s/ci", tmp);
    snprintf(based, sizeof based, "%s/base", tmp);
    snprintf(env, sizeof env, "MR_BIN=%s", bin);
    const char *sargs[] = { "tools/ci_report.sh", cfgp, outd, based, NULL };
    assert_int_equal(spawn_wait(&(spawn_desc){ .prog = "/bin/sh", .args = sargs,
                                               .env = (const char *const[]){ env, NULL },
                                               .out = outp, .err = errp }, 180), 3);
    err = tmp_text("err.txt");
    assert_non_null(strstr(err, "regression: pca r=2 07_01: angle_rms_deg"));
    free(err);
    assert_true(file_exists(outd));
    /* a tolerance over the changes: only the missing row fails */
    snprintf(args, sizeof args, "-q -o %s/new --baseline=%s/base --tolerance 1000,0 %s", tmp,
             tmp, cfgp);
    assert_int_equal(run(args), 3);
    err = tmp_text("err.txt");
    assert_null(strstr(err, "angle_rms_deg"));
    assert_non_null(strstr(err, "0 metrics beyond the tolerance (1000 + 0 x"));
    free(err);
    /* the run's own output folder as its baseline: read before it is replaced */
    snprintf(args, sizeof args, "-q --baseline %s/new -o %s/new %s", tmp, tmp, cfgp);
    assert_int_equal(run(args), 0);
    out = tmp_text("out.txt");
    assert_non_null(strstr(out, "change against"));
    free(out);
}

static void test_bad_usage(void **state)
{
    (void)state;
    char cfgp[PATHCAP], args[PATHCAP * 3], dir[PATHCAP + 16];
    write_cfg("bad.ini", "bad", cfgp);
    snprintf(dir, sizeof dir, "%s/bad", tmp);
    snprintf(args, sizeof args, "-q --baseline %s/nowhere %s", tmp, cfgp);
    assert_int_equal(run(args), 2);
    char *err = tmp_text("err.txt");
    assert_non_null(strstr(err, "mocaprender: error: --baseline "));
    assert_non_null(strstr(err, "cannot read its errors.csv"));
    free(err);
    assert_false(file_exists(dir));
    for (const char *const *t = (const char *const[]){ "x", "1", "1,", "-1,0", "0,y", NULL };
         *t; t++) {
        snprintf(args, sizeof args, "-q --tolerance %s %s", *t, cfgp);
        assert_int_equal(run(args), 2);
        err = tmp_text("err.txt");
        assert_non_null(strstr(err, "option '--tolerance' needs ABS,REL"));
        free(err);
    }
    snprintf(args, sizeof args, "-q %s --baseline", cfgp);
    assert_int_equal(run(args), 2);
    assert_false(file_exists(dir));
}

/* The MP4's duration in seconds and its frame size, as libavformat reads them. */
static double mp4_duration(const char *path, int *w, int *h)
{
    AVFormatContext *fc = NULL;
    assert_int_equal(avformat_open_input(&fc, path, NULL, NULL), 0);
    assert_true(avformat_find_stream_info(fc, NULL) >= 0);
    int s = av_find_best_stream(fc, AVMEDIA_TYPE_VIDEO, -1, -1, NULL, 0);
    assert_true(s >= 0);
    AVStream *st = fc->streams[s];
    double d = st->duration * av_q2d(st->time_base);
    *w = st->codecpar->width;
    *h = st->codecpar->height;
    avformat_close_input(&fc);
    return d;
}

/* The JSON the page's selftest wrote into <pre id="selftest" hidden="">. */
static cJSON *selftest_json(const char *dom)
{
    const char *p = strstr(dom, "<pre id=\"selftest\"");
    if (!p)
        fail_msg("no selftest result in the DOM Chromium dumped");
    p = strchr(p, '>') + 1;
    const char *e = strstr(p, "</pre>");
    assert_non_null(e);
    char *text = strndup(p, (size_t)(e - p));
    cJSON *j = cJSON_Parse(text);
    if (!j)
        fail_msg("selftest result is not JSON: %s", text);
    free(text);
    return j;
}

static double num(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (!cJSON_IsNumber(v))
        fail_msg("selftest: no number '%s'", k);
    return v->valuedouble;
}

static void test_browser(void **state)
{
    (void)state;
    if (access(CHROMIUM, X_OK) != 0) {
        print_message("skipped: no " CHROMIUM " (tools/deps.sh installs it)\n");
        skip();
    }
    char cfgp[PATHCAP], args[PATHCAP * 2], url[PATHCAP + 64], prof[PATHCAP], dom[PATHCAP],
        log[PATHCAP], mp4[PATHCAP + 32];
    write_cfg("web.ini", "web", cfgp);
    snprintf(args, sizeof args, "-q %s", cfgp);
    assert_int_equal(run(args), 0);
    snprintf(url, sizeof url, "file://%s/web/report.html?selftest", tmp);
    snprintf(prof, sizeof prof, "--user-data-dir=%s/chromium-profile", tmp);
    snprintf(dom, sizeof dom, "%s/dom.html", tmp);
    snprintf(log, sizeof log, "%s/chromium.txt", tmp);
    const char *cargs[] = { "--headless", "--disable-gpu", "--no-sandbox", prof,
                            "--no-first-run", "--enable-logging=stderr", "--v=0",
                            "--virtual-time-budget=15000", "--dump-dom", url, NULL };
    assert_int_equal(spawn_wait(&(spawn_desc){ .prog = CHROMIUM, .args = cargs, .out = dom,
                                               .err = log }, 170), 0);
    char *d = slurp(dom, NULL), *l = slurp(log, NULL), *csv = tmp_text("web/errors.csv");
    assert_non_null(d);
    assert_non_null(l);
    if (strstr(l, ":CONSOLE"))
        fail_msg("console messages: %s", strstr(l, ":CONSOLE"));
    cJSON *j = selftest_json(d);
    const cJSON *errs = cJSON_GetObjectItemCaseSensitive(j, "errors");
    assert_true(cJSON_IsArray(errs));
    if (cJSON_GetArraySize(errs))
        fail_msg("errors on the page: %s", cJSON_PrintUnformatted(errs));
    assert_int_equal((int)num(j, "images"), 4); /* errors.png, errors_angle.png, two stills */
    assert_int_equal((int)num(j, "loaded"), 4);
    assert_int_equal((int)num(j, "rows"), csv_rows(csv));
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, "video");
    assert_true(cJSON_IsObject(v));
    int w, h;
    snprintf(mp4, sizeof mp4, "%s/web/comparison.mp4", tmp);
    double dur = mp4_duration(mp4, &w, &h);
    assert_int_equal((int)num(v, "readyState"), 4);
    assert_int_equal((int)num(v, "error"), 0);
    if (fabs(num(v, "duration") - dur) > 0.05)
        fail_msg("the browser's duration %.3f s, the MP4's %.3f s", num(v, "duration"), dur);
    assert_int_equal((int)num(v, "width"), w);
    assert_int_equal((int)num(v, "height"), h);
    assert_int_equal(w, 192);
    assert_true(num(v, "played") > 0); /* it played */
    cJSON_Delete(j);
    free(d);
    free(l);
    free(csv);
}

int main(void)
{
    if (!getcwd(root, sizeof root) || !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin,
                                                sizeof bin) ||
        !scratch_dir("report", tmp, sizeof tmp)) {
        fprintf(stderr, "test_report: paths too long\n");
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_report),
        cmocka_unit_test(test_regression),
        cmocka_unit_test(test_bad_usage),
        cmocka_unit_test(test_browser),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
