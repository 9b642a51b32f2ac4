/* floor: the checkered ground plane, drawn on the CPU, and the compositing
 * of rendered figures over it.
 *
 * llvmpipe spends more time filling a textured, fogged floor than drawing
 * the figures on it (measured: ~10 ms of 17 per 1280x720 six-panel frame).
 * The floor is a plane seen by a pinhole camera, so it is cheap to compute
 * directly: every pixel's ray meets the plane y = floor_y at a point whose
 * tile parity gives the colour, box-filtered over the pixel's footprint (no
 * shimmer in the distance), faded into the background colour with the same
 * linear fog the GL path used. GL then renders only shadows and figures
 * over a transparent background (premultiplied alpha), and floor_composite
 * lays that over the floor.
 *
 *     floor_draw(&view, w, h, floor_y, bg, img, w * 4);   // one panel
 *     floor_composite(frame, background, npixels);         // figures over it
 *
 * Pixels are B,G,R,A bytes, rows bottom-up (OpenGL order). floor_draw
 * needs a little scratch memory (two rows of doubles) and returns -1 only
 * when it cannot get it.
 */
#ifndef MR_RENDER_FLOOR_H
#define MR_RENDER_FLOOR_H

#include <stddef.h>
#include <stdint.h>

#include "render/camera.h"

/* Tile edge in cm. */
#define FLOOR_TILE_CM 50.0

/* Draws the floor as seen through v into a w x h image (rows bottom-up,
 * `stride` bytes apart, alpha 255): tiles of FLOOR_TILE_CM, fog from 1.3 to
 * 3.4 times the camera distance, bg (0..1 RGB) above the horizon and in the
 * fog. Returns 0, or -1 when out of memory. */
int floor_draw(const cam_view *v, int w, int h, double floor_y, const float bg[3],
               uint8_t *bgra, size_t stride);

/* dst = dst + (1 - alpha(dst)) * bg for n pixels: dst holds premultiplied
 * figures over a transparent background, bg is opaque; the result is
 * opaque. */
void floor_composite(uint8_t *dst, const uint8_t *bg, size_t n);

#endif
