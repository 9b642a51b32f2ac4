/* encoder: orientation and colour survive the trip through swscale and
 * x264 (decoded back), atomic output, errors. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "render/encoder.h"
#include "tests/render/helpers.h"
#include "core/fileio.h"

#include <unistd.h>

/* A complete descriptor, as the config fills it: the encoder has no defaults. */
static enc_desc full(const char *path, int w, int h)
{
    return (enc_desc){ .path = path, .width = w, .height = h, .fps = 30, .crf = 23,
                       .preset = "veryfast", .threads = 2 };
}

/* Bottom-up BGRA: rows at the END of the buffer are the TOP of the picture. */
static void fill(uint8_t *b, int w, int h, int k)
{
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t *p = b + ((size_t)y * w + x) * 4;
            int top = y >= h / 2;   /* memory rows h/2.. = picture's top half */
            if (top) { p[0] = 30; p[1] = 40; p[2] = 200; }    /* red */
            else     { p[0] = 190; p[1] = 60; p[2] = 20; }    /* blue */
            if (x < 8 && y < 8) p[1] = (uint8_t)(10 * k);     /* a changing corner */
            p[3] = 255;
        }
}

/* W: 96 is a multiple of swscale's 8-pixel blocks, 100 is not: its last
 * columns are checked too. */
static void roundtrip(int W)
{
    char path[512];
    snprintf(path, sizeof path, "%s/enc_rt%d.mp4", tmpdir(), W);
    remove(path);
    int H = 64;
    uint8_t *b = malloc((size_t)W * H * 4);
    enc *e = NULL;
    mr_err err = {0};
    enc_desc d = full(path, W, H);
    d.fps = 25;
    assert_int_equal(enc_open(&d, &e, &err), 0);
    char tmp[600];
    assert_int_equal(fio_temp_name(path, tmp, sizeof tmp), 0);
    assert_true(file_exists(tmp));
    assert_false(file_exists(path));
    for (int k = 0; k < 10; k++) {
        fill(b, W, H, k);
        assert_int_equal(enc_write_bgra(e, b, &err), 0);
    }
    assert_int_equal(enc_frames(e), 10);
    assert_int_equal(enc_finish(e, &err), 0);
    enc_close(&e);
    assert_null(e);
    assert_true(file_exists(path));
    assert_false(file_exists(tmp));

    dec_info info;
    uint8_t *rgb = NULL;
    assert_int_equal(dec_video(path, &info, 4, &rgb), 0);
    assert_string_equal(info.codec, "h264");
    assert_int_equal(info.nframes, 10);
    assert_int_equal(info.width, W);
    assert_int_equal(info.height, H);
    assert_true(fabs(info.fps - 25) < 1e-9);
    assert_true(fabs(info.duration - 0.4) < 0.02);
    const uint8_t *top = rgb + ((size_t)(H / 4) * W + W / 2) * 3;
    const uint8_t *bot = rgb + ((size_t)(3 * H / 4) * W + W / 2) * 3;
    /* Limited-range BT.601 both ways: colours within a few levels. */
    assert_true(abs(top[0] - 200) < 12 && abs(top[1] - 40) < 12 && abs(top[2] - 30) < 12);
    assert_true(abs(bot[0] - 20) < 12 && abs(bot[1] - 60) < 12 && abs(bot[2] - 190) < 12);
    const uint8_t *tr = rgb + ((size_t)(H / 4) * W + W - 2) * 3, *br = rgb + ((size_t)(3 * H / 4) * W + W - 2) * 3;
    assert_true(abs(tr[0] - 200) < 12 && abs(tr[1] - 40) < 12 && abs(tr[2] - 30) < 12);
    assert_true(abs(br[0] - 20) < 12 && abs(br[1] - 60) < 12 && abs(br[2] - 190) < 12);
    free(rgb);
    free(b);
}

static void test_roundtrip(void **state)
{
    (void)state;
    roundtrip(96);
    roundtrip(100);
}

/* The pipeline's path (enc_convert into frames of its own, enc_write_frame
 * later, two frames in flight) writes the same bytes as enc_write_bgra. */
static void test_convert_then_write(void **state)
{
    (void)state;
    int W = 100, H = 64, N = 9;
    char pa[512], pb[512];
    snprintf(pa, sizeof pa, "%s/enc_direct.mp4", tmpdir());
    snprintf(pb, sizeof pb, "%s/enc_split.mp4", tmpdir());
    uint8_t *b = malloc((size_t)W * H * 4);
    mr_err err = {0};
    enc *e = NULL;
    enc_desc da = full(pa, W, H), db = full(pb, W, H);
    assert_int_equal(enc_open(&da, &e, &err), 0);
    for (int k = 0; k < N; k++) {
        fill(b, W, H, k);
        assert_int_equal(enc_write_bgra(e, b, &err), 0);
    }
    assert_int_equal(enc_finish(e, &err), 0);
    enc_close(&e);

    assert_int_equal(enc_open(&db, &e, &err), 0);
    enc_frame *f[2] = { NULL, NULL };
    assert_int_equal(enc_frame_alloc(e, &f[0], &err), 0);
    assert_int_equal(enc_frame_alloc(e, &f[1], &err), 0);
    fill(b, W, H, 0);
    assert_int_equal(enc_convert(e, b, f[0], &err), 0);
    for (int k = 0; k < N; k++) {
        if (k + 1 < N) {   /* the next frame is converted before this one is written */
            fill(b, W, H, k + 1);
            assert_int_equal(enc_convert(e, b, f[(k + 1) % 2], &err), 0);
        }
        assert_int_equal(enc_write_frame(e, f[k % 2], &err), 0);
    }
    assert_int_equal(enc_frames(e), N);
    assert_int_equal(enc_finish(e, &err), 0);
    enc_close(&e);
    enc_frame_free(&f[0]);
    enc_frame_free(&f[1]);
    assert_null(f[0]);
    enc_frame_free(&f[0]);   /* NULL: no-op */

    assert_true(same_bytes(pa, pb) > 1000);
    free(b);
}

static void test_close_without_finish_removes_temp(void **state)
{
    (void)state;
    char path[512], tmp[600];
    snprintf(path, sizeof path, "%s/enc_abort.mp4", tmpdir());
    remove(path);
    enc *e = NULL;
    mr_err err = {0};
    uint8_t b[32 * 32 * 4] = {0};
    enc_desc d = full(path, 32, 32);
    assert_int_equal(enc_open(&d, &e, &err), 0);
    assert_int_equal(enc_write_bgra(e, b, &err), 0);
    fio_temp_name(path, tmp, sizeof tmp);
    assert_true(file_exists(tmp));
    enc_close(&e);
    assert_false(file_exists(tmp));
    assert_false(file_exists(path));
    enc_close(&e);   /* NULL: no-op */
    enc_close(NULL);
}

static void test_errors(void **state)
{
    (void)state;
    enc *e = NULL;
    mr_err err = {0};
    char path[512];
    snprintf(path, sizeof path, "%s/enc_err.mp4", tmpdir());
    enc_desc d = full(path, 33, 32);
    assert_int_equal(enc_open(&d, &e, &err), MR_ERANGE);
    assert_non_null(strstr(err.msg, "33x32"));
    assert_null(e);
    d = full(NULL, 32, 32);
    assert_int_equal(enc_open(&d, &e, &err), MR_EARG);
    d = full(path, 32, 32);
    d.preset = "warp9";
    assert_int_equal(enc_open(&d, &e, &err), MR_ECONFIG);
    assert_non_null(strstr(err.msg, "warp9"));
    snprintf(path, sizeof path, "%s/missing-dir/enc.mp4", tmpdir());
    d = full(path, 32, 32);
    assert_int_equal(enc_open(&d, &e, &err), MR_EIO);
    assert_non_null(strstr(err.msg, "missing-dir/enc.mp4"));
    assert_false(file_exists(path));
}

/* No defaults: a field left 0 or NULL is MR_EARG naming it, and nothing
 * is written. */
static void test_unset_fields(void **state)
{
    (void)state;
    char path[512], tmp[600];
    snprintf(path, sizeof path, "%s/enc_unset.mp4", tmpdir());
    fio_temp_name(path, tmp, sizeof tmp);
    static const char *const fields[] = { "width", "height", "fps", "crf", "preset", "threads" };
    for (int i = 0; i < 6; i++) {
        enc_desc d = full(path, 32, 32);
        switch (i) {
        case 0: d.width = 0; break;
        case 1: d.height = 0; break;
        case 2: d.fps = 0; break;
        case 3: d.crf = 0; break;
        case 4: d.preset = NULL; break;
        default: d.threads = 0; break;
        }
        enc *e = NULL;
        mr_err err = {0};
        assert_int_equal(enc_open(&d, &e, &err), MR_EARG);
        assert_null(e);
        char want[64];
        snprintf(want, sizeof want, "%s is not set", fields[i]);
        if (!strstr(err.msg, want)) fail_msg("unset %s: message '%s'", fields[i], err.msg);
        assert_false(file_exists(tmp));
    }
    enc_desc d = full(path, 32, 32);
    d.threads = -1;
    enc *e = NULL;
    mr_err err = {0};
    assert_int_equal(enc_open(&d, &e, &err), MR_ERANGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_convert_then_write),
        cmocka_unit_test(test_close_without_finish_removes_temp),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_unset_fields),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
