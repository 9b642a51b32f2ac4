/* pngw: write a BGRA frame as a PNG file, atomically (libpng, fast
 * settings): the video's stills. The prefix keeps out of libpng's png_.
 *
 *     pngw_write_bgra("out/x/still_0010.png", pixels, 1280, 720, 1, &err);
 *
 * The file is written under a temporary name in the same folder (see
 * fio_temp_name) and renamed when complete; on failure it is removed.
 * Ownership: only reads pixels.
 */
#ifndef MR_RENDER_PNGW_H
#define MR_RENDER_PNGW_H

#include <stdint.h>
#include "core/err.h"

/* pixels: width*height*4 bytes B,G,R,A (alpha ignored: the PNG is opaque
 * RGB), rows bottom-up when bottom_up is 1, top-down when 0.
 * Returns 0, MR_EARG, MR_ENOMEM or MR_EIO. */
int pngw_write_bgra(const char *path, const uint8_t *pixels, int width, int height,
                    int bottom_up, mr_err *err);

#endif
