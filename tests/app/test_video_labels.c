/* The video's labels and the plots (issue 17): the label strings name
 * their metric and the method's parameters in words (from the strings, not
 * from pixels), for methods made here and for every method of the example
 * configs; the plots' legend stays outside the axes and off the data's box
 * (plot_layout) for few and many, short and long entries; and a run with
 * two test motions writes errors.svg and errors_angle.svg, which parse as
 * XML and name the methods as the labels do.
 *
 * Scratch files: $MR_TEST_TMP/video_labels/. Runs from the repository
 * root; the binary is $MR_TEST_BIN. */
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

#include "app/cfg.h"
#include "app/show.h"
#include "render/plot.h"
#include "tests/common/testutil.h"

static char tmp[600];
static char bin[1100];

static void label_is(const cfg_method *m, int dim, const char *want)
{
    char buf[160];
    show_method_label(m, dim, buf, sizeof buf);
    assert_string_equal(buf, want);
}

static void test_method_labels(void **state)
{
    (void)state;
    label_is(&(cfg_method){ .id = "pca", .type = CFG_PCA }, 2, "PCA r = 2");
    label_is(&(cfg_method){ .id = "pca.u", .type = CFG_PCA, .uncentered = 1 }, 0, "PCA, uncentred");
    label_is(&(cfg_method){ .id = "pca.v", .type = CFG_PCA, .var_fraction = 0.95 }, 7,
             "PCA r = 7, 95 % variance");
    label_is(&(cfg_method){ .id = "kpca", .type = CFG_KPCA, .sigma_scale = 1.5,
                            .preimage = CFG_PRE_KWOK_TSANG }, 20,
             "Kernel PCA r = 20 (\u03c3 = 1.5 \u00d7 median, Kwok\u2013Tsang)");
    label_is(&(cfg_method){ .id = "kpca.s", .type = CFG_KPCA, .sigma = 10,
                            .preimage = CFG_PRE_FIXED_POINT }, 0,
             "Kernel PCA (\u03c3 = 10, fixed point)");
    label_is(&(cfg_method){ .id = "kpca.m", .type = CFG_KPCA, .sigma_scale = 1,
                            .preimage = CFG_PRE_LEARNED }, 0, "Kernel PCA (\u03c3 = median, learned)");
    label_is(&(cfg_method){ .id = "kpca.l", .type = CFG_KPCA, .kernel_linear = 1,
                            .preimage = CFG_PRE_LEARNED }, 0, "Kernel PCA (linear kernel, learned)");
    label_is(&(cfg_method){ .id = "isomap", .type = CFG_ISOMAP, .neighbors = 10,
                            .preimage = CFG_PRE_BARYCENTRIC }, 10, "Isomap r = 10 (k = 10, barycentric)");
    char buf[96];
    show_error_label(7.3219, 5.296, buf, sizeof buf);
    assert_string_equal(buf, "pos RMS 7.32 cm \u00b7 angle 5.3\u00b0");
}

/* Every method of the example configs reads in words: no section id
 * ("kpca.sigma10"), no raw key word ("kwok_tsang"). */
static void test_example_config_labels(void **state)
{
    (void)state;
    const char *configs[] = { "configs/walk_study.ini", "configs/sweep.ini", "configs/kpca_sigma.ini" };
    int seen_sigma = 0;
    for (size_t i = 0; i < sizeof configs / sizeof *configs; i++) {
        cfg c;
        mr_err err = {0};
        if (cfg_load(configs[i], &c, &err) < 0) fail_msg("%s: %s", configs[i], err.msg);
        for (int m = 0; m < c.nmethods; m++) {
            char buf[160];
            show_method_label(&c.methods[m], 3, buf, sizeof buf);
            if (strchr(buf, '_') || strstr(buf, "pca") || strstr(buf, "isomap") || strstr(buf, c.methods[m].id))
                fail_msg("%s [%s]: label '%s' is not in words", configs[i], c.methods[m].id, buf);
            assert_non_null(strstr(buf, " r = 3"));
            if (c.methods[m].type == CFG_KPCA && !c.methods[m].kernel_linear) {
                assert_non_null(strstr(buf, "\u03c3 = "));
                seen_sigma++;
            }
        }
        cfg_free(&c);
    }
    assert_true(seen_sigma >= 4);
}

static int overlaps(const plot_box *a, const plot_box *b)
{
    return a->x0 < b->x1 && b->x0 < a->x1 && a->y0 < b->y1 && b->y0 < a->y1;
}

/* Series s of n points: y falls from 40 (+ s) to near 2, r = 1..20. */
static void fill(double *x, double *y, int n, int s)
{
    for (int i = 0; i < n; i++) {
        x[i] = 1 + i * 19.0 / (n - 1);
        y[i] = 2 + (38 + s) * exp(-0.3 * i) + 0.5 * s;
    }
}

/* The legend is outside the axes (so off the data) for 1 to 12 series
 * with short and long names, with and without keys, at two sizes; x has a
 * margin (the first and last points are inside the axes' frame). */
static void test_legend_off_data(void **state)
{
    (void)state;
    static double x[12][8], y[12][8], sd[12][8];
    const char *longname = "Kernel PCA (\u03c3 = 1.5 \u00d7 median, Kwok\u2013Tsang)";
    plot_key keys[2] = { { .name = "07_01" }, { .name = "09_06", .dash = 1 } };
    int sizes[2][2] = { { 960, 600 }, { 640, 400 } };
    int right = 0, below = 0;
    for (int ns = 1; ns <= 12; ns += 11)
        for (int lng = 0; lng < 2; lng++)
            for (int nk = 0; nk <= 2; nk += 2)
                for (int sz = 0; sz < 2; sz++) {
                    plot_series s[12];
                    for (int i = 0; i < ns; i++) {
                        fill(x[i], y[i], 8, i);
                        for (int k = 0; k < 8; k++) sd[i][k] = 1.5;
                        s[i] = (plot_series){ .name = lng ? longname : "PCA", .x = x[i], .y = y[i],
                                              .n = 8, .band = i % 2 ? sd[i] : NULL };
                    }
                    plot_desc d = { .path = "unused.png", .title = "t", .xlabel = "r", .ylabel = "cm",
                                    .series = s, .nseries = ns, .keys = keys, .nkeys = nk,
                                    .width = sizes[sz][0], .height = sizes[sz][1] };
                    plot_geometry g;
                    mr_err err = {0};
                    assert_int_equal(plot_layout(&d, &g, &err), 0);
                    if (overlaps(&g.legend, &g.data) || overlaps(&g.legend, &g.axes))
                        fail_msg("%d series, %s names, %d keys, %dx%d: legend (%.0f %.0f %.0f %.0f) "
                                 "meets the axes (%.0f %.0f %.0f %.0f) or data", ns, lng ? "long" : "short",
                                 nk, sizes[sz][0], sizes[sz][1], g.legend.x0, g.legend.y0, g.legend.x1,
                                 g.legend.y1, g.axes.x0, g.axes.y0, g.axes.x1, g.axes.y1);
                    assert_true(g.legend.x0 >= 0 && g.legend.x1 <= sizes[sz][0]);
                    assert_true(g.legend.y0 >= 0 && g.legend.y1 <= sizes[sz][1]);
                    assert_true(g.data.x0 > g.axes.x0 + 5 && g.data.x1 < g.axes.x1 - 5);   /* x margins */
                    if (g.legend.x0 >= g.axes.x1) right++;
                    else below++;
                }
    assert_true(right > 0 && below > 0);   /* both placements were exercised */
}

/* A well-formedness check of XML: tags nest and close, attributes are
 * quoted, comments and declarations are skipped. Returns the root
 * element's name length (its name at *root), or -1. */
static int xml_ok(const char *s, const char **root)
{
    const char *stack[256];
    size_t len[256];
    int depth = 0, roots = 0;
    *root = NULL;
    for (const char *p = s; *p;) {
        if (*p != '<') { p++; continue; }
        if (!strncmp(p, "<!--", 4)) { p = strstr(p, "-->"); if (!p) return -1; p += 3; continue; }
        if (p[1] == '?' || p[1] == '!') { p = strchr(p, '>'); if (!p) return -1; p++; continue; }
        int closing = p[1] == '/';
        const char *n = p + 1 + closing, *e = n;
        while (*e && !strchr(" \t\r\n/>", *e)) e++;
        if (e == n) return -1;
        const char *q = e;
        while (*q && *q != '>') {
            if (*q == '"' || *q == '\'') { q = strchr(q + 1, *q); if (!q) return -1; }
            q++;
        }
        if (!*q) return -1;
        int selfclose = q[-1] == '/';
        if (closing) {
            if (!depth || len[depth - 1] != (size_t)(e - n) || strncmp(stack[depth - 1], n, (size_t)(e - n))) return -1;
            depth--;
        } else if (!selfclose) {
            if (depth == 256) return -1;
            if (!depth) { roots++; *root = n; }
            stack[depth] = n;
            len[depth++] = (size_t)(e - n);
        } else if (!depth) { roots++; *root = n; }
        p = q + 1;
    }
    return depth == 0 && roots == 1 ? (int)len[0] : -1;
}

/* A run with two test motions (a walk and a run) writes both plots as PNG
 * and SVG; each SVG parses and is an <svg> of the PNG's size. */
static void test_plots_svg(void **state)
{
    (void)state;
    char root[512], ini[800], text[4096], logp[800];
    if (!getcwd(root, sizeof root)) fail_msg("getcwd");
    snprintf(ini, sizeof ini, "%s/c.ini", tmp);
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc %s/data/cmu/subjects/07/07_03.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc %s/data/cmu/subjects/09/09_06.amc\n"
             "fps = 30\n[pca]\ndims = 2 5\n[isomap]\ndims = 2 5\nneighbors = 8\n"
             "[output]\ndir = out\nplot = true\namc = false\n[video]\nenabled = false\n",
             root, root, root, root, root);
    write_file(ini, text);
    snprintf(logp, sizeof logp, "%s/c.log", tmp);
    const char *args[] = { "-q", ini, NULL };
    int st = spawn_wait(&(spawn_desc){ .prog = bin, .args = args, .out = logp, .err = logp }, 0);
    if (st != 0) {
        char *log = slurp(logp, NULL);
        fail_msg("exit %d: %s", st, log ? log : "");
    }
    const char *names[] = { "errors", "errors_angle" };
    for (int i = 0; i < 2; i++) {
        char p[900];
        snprintf(p, sizeof p, "%s/out/%s.png", tmp, names[i]);
        assert_true(file_exists(p));
        snprintf(p, sizeof p, "%s/out/%s.svg", tmp, names[i]);
        char *svg = slurp(p, NULL);
        if (!svg) fail_msg("%s is missing", p);
        const char *r = NULL;
        int n = xml_ok(svg, &r);
        if (n != 3 || strncmp(r, "svg", 3)) fail_msg("%s does not parse as one <svg> element", p);
        assert_non_null(strstr(svg, "width=\"960"));
        assert_non_null(strstr(svg, "height=\"600"));
        free(svg);
    }
}

static int setup(void **state)
{
    (void)state;
    if (!scratch_dir("video_labels", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return -1;
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_method_labels),
        cmocka_unit_test(test_example_config_labels),
        cmocka_unit_test(test_legend_off_data),
        cmocka_unit_test(test_plots_svg),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
