/* png: see png.h. */
#include "render/png.h"
#include "render/encoder.h"

#include <cairo.h>
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>

int png_write_bgra(const char *path, const uint8_t *pixels, int width, int height,
                   int bottom_up, mr_err *err)
{
    int ret = 0;
    char *tmp = NULL;
    uint8_t *buf = NULL;
    cairo_surface_t *s = NULL;
    if (!path || !path[0] || !pixels || width < 1 || height < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "png_write_bgra: invalid arguments");
    size_t tn = strlen(path) + 64;
    int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, width);
    tmp = malloc(tn);
    buf = malloc((size_t)stride * (size_t)height);
    if (!tmp || !buf) { ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "png: out of memory"); goto fail; }
    if (enc_temp_name(path, tmp, tn) < 0) { ret = mr_err_set(err, MR_EARG, path, 0, "cannot form a temporary name"); goto fail; }
    for (int y = 0; y < height; y++) {
        int sy = bottom_up ? height - 1 - y : y;
        memcpy(buf + (size_t)y * (size_t)stride, pixels + (size_t)sy * (size_t)width * 4, (size_t)width * 4);
    }
    s = cairo_image_surface_create_for_data(buf, CAIRO_FORMAT_RGB24, width, height, stride);
    cairo_surface_mark_dirty(s);
    cairo_status_t st = cairo_surface_write_to_png(s, tmp);
    if (st != CAIRO_STATUS_SUCCESS) {
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot write the PNG: %s", cairo_status_to_string(st));
        goto fail;
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        ret = mr_err_set(err, MR_EIO, path, 0, "cannot rename the PNG into place: %s", strerror(e));
        goto fail;
    }
fail:
    if (s) cairo_surface_destroy(s);
    free(buf);
    free(tmp);
    return ret;
}
