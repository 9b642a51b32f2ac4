/* gl: the offscreen context, MSAA resolve and bottom-up readback. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#define GL_GLEXT_PROTOTYPES 1
#include "render/gl.h"
#include <GL/gl.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void draw_and_read(int samples)
{
    int W = 64, H = 32;
    mr_err err = {0};
    assert_int_equal(gl_begin(&(gl_target){ .width = W, .height = H, .samples = samples }, &err), 0);
    assert_int_equal(gl_samples(), samples > 1 ? 4 : 1);
    gl_bind(1);   /* the multisample target when there is one */
    glDisable(GL_SCISSOR_TEST);
    glClearColor(1, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, 0, W, H / 2);      /* GL's lower half */
    glClearColor(0, 0, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    gl_resolve(NULL);
    if (samples > 1) {
        /* A partial resolve touches only its rectangle: draw green in the
         * multisample target and resolve the left 8 columns only. */
        glClearColor(0, 1, 0, 1);
        glClear(GL_COLOR_BUFFER_BIT);
        gl_resolve((const int[4]){ 0, 0, 8, H });
    }
    uint8_t *px = malloc((size_t)W * H * 4);
    assert_int_equal(gl_read_bgra(px, &err), 0);
    /* Row 0 of the buffer is the bottom row: blue; B,G,R,A order. Checked
     * in the middle column, outside the partial resolve. */
    const uint8_t *bottom = px + (size_t)(W / 2) * 4, *top = px + ((size_t)(H - 1) * W + W / 2) * 4;
    assert_int_equal(bottom[0], 255);
    assert_int_equal(bottom[2], 0);
    assert_int_equal(top[0], 0);
    assert_int_equal(top[2], 255);
    assert_int_equal(top[3], 255);
    const uint8_t *corner = px + (size_t)(H - 1) * W * 4;   /* top-left, inside the rectangle */
    if (samples > 1) {
        assert_int_equal(corner[1], 255);   /* green: resolved */
        assert_int_equal(corner[2], 0);
    } else {
        assert_int_equal(corner[2], 255);   /* red: nothing to resolve */
    }
    free(px);
}

static void test_plain_and_msaa(void **state)
{
    (void)state;
    draw_and_read(1);
    int g = gl_generation();
    assert_true(g > 0);
    draw_and_read(4);
    draw_and_read(16);   /* clamped to the maximum (4 on llvmpipe) */
    assert_int_equal(gl_generation(), g);   /* same context throughout */
    gl_shutdown();
    assert_int_equal(gl_generation(), 0);
    draw_and_read(1);
    assert_true(gl_generation() > g);
    gl_shutdown();
    gl_shutdown();   /* twice: no-op */
}

/* Threads of this process whose name starts with "llvmpipe" (its
 * rasteriser threads). */
static int llvmpipe_threads(void)
{
    DIR *d = opendir("/proc/self/task");
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        char path[300], name[64] = "";
        snprintf(path, sizeof path, "/proc/self/task/%s/comm", e->d_name);
        FILE *f = fopen(path, "r");
        if (!f) continue;
        if (fgets(name, sizeof name, f) && !strncmp(name, "llvmpipe", 8)) n++;
        fclose(f);
    }
    closedir(d);
    return n;
}

/* By default the context rasterises on the drawing thread: llvmpipe starts
 * no threads of its own (it starts one per core when LP_NUM_THREADS is
 * unset). Runs first, before any context exists in this process. */
static void test_no_rasteriser_threads(void **state)
{
    (void)state;
    unsetenv("LP_NUM_THREADS");
    mr_err err = {0};
    assert_int_equal(gl_begin(&(gl_target){ .width = 8, .height = 8 }, &err), 0);
    assert_non_null(getenv("LP_NUM_THREADS"));
    assert_string_equal(getenv("LP_NUM_THREADS"), "0");
    assert_int_equal(llvmpipe_threads(), 0);
    gl_shutdown();
}

static void test_errors(void **state)
{
    (void)state;
    mr_err err = {0};
    assert_int_equal(gl_begin(NULL, &err), MR_EARG);
    assert_int_equal(gl_begin(&(gl_target){ .width = 0, .height = 10 }, &err), MR_EARG);
    uint8_t b[4];
    assert_int_equal(gl_read_bgra(b, &err), MR_EGL);   /* no context */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_no_rasteriser_threads),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_plain_and_msaa),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
