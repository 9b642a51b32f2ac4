/* pngw: see pngw.h. */
#include "render/pngw.h"
#include "core/fileio.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>

/* libpng reports errors by longjmp; the writer below keeps everything it
 * must free in one struct so the jump target can release it. */
typedef struct writer {
    FILE *f;
    png_structp png;
    png_infop info;
    png_bytep *rows;
    char msg[128];  /* libpng's message, kept for ours instead of printed */
    int errno_;     /* errno when libpng gave up (a failed fwrite's reason) */
} writer;

/* libpng's error callback: prints nothing (by default libpng writes
 * "libpng error: ..." to stderr before our message), keeps the message and
 * errno for the caller's, and jumps back to write_file. */
static void on_png_error(png_structp png, png_const_charp msg)
{
    writer *w = png_get_error_ptr(png);
    w->errno_ = errno;
    snprintf(w->msg, sizeof w->msg, "%s", msg ? msg : "");
    png_longjmp(png, 1);
}

/* Warnings are not errors of the run: nothing is printed. */
static void on_png_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

static int write_file(writer *w, const uint8_t *pixels, int width, int height,
                      int bottom_up)
{
    if (setjmp(png_jmpbuf(w->png)))
        return -1;
    png_init_io(w->png, w->f);
    png_set_IHDR(w->png, w->info, (png_uint_32)width, (png_uint_32)height, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    /* Speed over size: a still is written on the render thread, between
     * frames. One filter and zlib level 3 write a 1280x720 frame in a
     * third of the time cairo's writer took (libpng's defaults: all five
     * filters tried per row, level 6): measured 14.9 against 46.6 ms CPU,
     * for a file about 20 % larger. */
    png_set_filter(w->png, 0, PNG_FILTER_SUB);
    png_set_compression_level(w->png, 3);
    png_write_info(w->png, w->info);
    png_set_bgr(w->png);                              /* B,G,R in memory */
    png_set_filler(w->png, 0, PNG_FILLER_AFTER);      /* and a 4th byte to drop */
    for (int y = 0; y < height; y++) {
        int sy = bottom_up ? height - 1 - y : y;
        w->rows[y] = (png_bytep)(uintptr_t)(pixels + (size_t)sy * (size_t)width * 4);
    }
    png_write_image(w->png, w->rows);
    png_write_end(w->png, NULL);
    return 0;
}

int pngw_write_bgra(const char *path, const uint8_t *pixels, int width, int height,
                    int bottom_up, mr_err *err)
{
    int ret = 0;
    char *tmp = NULL;
    writer w = {0};
    if (!path || !path[0] || !pixels || width < 1 || height < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "pngw_write_bgra: invalid arguments");
    size_t tn = strlen(path) + 64;
    tmp = malloc(tn);
    w.rows = malloc(sizeof *w.rows * (size_t)height);
    if (!tmp || !w.rows) { ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "png: out of memory"); goto fail; }
    if (fio_temp_name(path, tmp, tn) < 0) { ret = mr_err_set(err, MR_EARG, path, 0, "cannot form a temporary name"); goto fail; }
    w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &w, on_png_error, on_png_warning);
    w.info = w.png ? png_create_info_struct(w.png) : NULL;
    if (!w.png || !w.info) { ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "png: out of memory"); goto fail; }
    if (!(w.f = fopen(tmp, "wb"))) {
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot write the PNG");
        goto fail;
    }
    errno = 0;
    int r = write_file(&w, pixels, width, height, bottom_up);
    int c = fclose(w.f);
    int ce = errno;
    w.f = NULL;
    if (r < 0 || c != 0) {
        int e = r < 0 ? w.errno_ : ce;
        remove(tmp);
        if (e)
            ret = mr_err_set(err, MR_EIO, path, 0, "cannot write the PNG: %s", strerror(e));
        else
            ret = mr_err_set(err, MR_EIO, path, 0, "cannot write the PNG: %s",
                             w.msg[0] ? w.msg : "libpng failed");
        goto fail;
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot rename the PNG into place: %s", strerror(e));
        goto fail;
    }
fail:
    if (w.png) png_destroy_write_struct(&w.png, w.info ? &w.info : NULL);
    if (w.f) { fclose(w.f); remove(tmp); }
    free(w.rows);
    free(tmp);
    return ret;
}
