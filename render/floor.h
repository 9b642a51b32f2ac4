/* floor: the checkered ground plane, drawn on the CPU, and the compositing
 * of rendered figures over it.
 *
 * llvmpipe spends more time filling a textured, fogged floor than drawing
 * the figures on it (measured: ~10 ms of 17 per 1280x720 six-panel frame).
 * The floor is a plane seen by a pinhole camera, so it is cheap to compute
 * directly: every pixel's ray meets the plane y = floor_y at a point whose
 * tile parity gives the colour, box-filtered over the pixel's footprint (no
 * shimmer in the distance), faded into the background colour with a
 * linear fog. The contact shadows are laid on it here too
 * (floor_table_blob); GL renders only the figures over a transparent
 * background (premultiplied alpha), and floor_composite_over lays them
 * over the floor, in place.
 * A video's camera only slides, so it uses floor_table_* below: the
 * per-pixel geometry once, one cheap pass per frame.
 *
 *     floor_draw(&view, w, h, floor_y, bg, img, w * 4);   // one panel
 *     floor_composite_over(floor_img, figures, npixels);   // figures over it
 *
 * Pixels are B,G,R,A bytes, rows bottom-up (OpenGL order). floor_draw
 * needs scratch memory (a table, see below) and returns -1 only when it
 * cannot get it.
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

/* The floor of a camera that only slides over the ground. With the follow
 * camera only the target's (x, z) changes from frame to frame (orientation,
 * height and lens stay), so every pixel's ray hit relative to the target,
 * its filter footprint and its fog are fixed: floor_table_create computes
 * them once (as floor_draw would) and floor_table_draw makes each frame's
 * floor from them in one pass of a few float operations per pixel.
 *
 *     floor_table *t; floor_table_create(&view0, w, h, floor_y, bg, &t);
 *     floor_table_draw(t, target_x, target_z, img, w * 4);   // per frame
 *     floor_table_destroy(t);
 *
 * create returns 0, or -1 when out of memory (or w, h < 1). */
typedef struct floor_table floor_table;
int floor_table_create(const cam_view *v, int w, int h, double floor_y, const float bg[3],
                       floor_table **out);
/* Draws the floor for a camera like the table's with its target moved to
 * (tx, tz) cm on the ground (rows bottom-up, `stride` bytes apart). */
void floor_table_draw(const floor_table *t, double tx, double tz, uint8_t *bgra, size_t stride);
/* NULL is a no-op. */
void floor_table_destroy(floor_table *t);

/* A soft round shadow lying on the floor: centre (x, z) and radius r in
 * cm, darkness alpha at the centre falling linearly to 0 at the rim (as a
 * Gouraud-shaded triangle fan would), colour bgr (bytes). */
typedef struct floor_blob { double x, z, r, alpha; uint8_t bgr[3]; } floor_blob;

/* Lays blob bl "over" the floor pixels of img inside box {x0, y0, x1, y1}
 * (img pixels, rows bottom-up, x1/y1 exclusive): img pixel (x, y) shows
 * table pixel (x + ox, y + oy) of a floor drawn with the target at
 * (tx, tz), so each pixel's ground point comes from the table. Pixels that
 * do not see the floor are left alone. */
void floor_table_blob(const floor_table *t, double tx, double tz, const floor_blob *bl,
                      const int box[4], int ox, int oy, uint8_t *img, size_t stride);

/* Premultiplied "over" in place on the floor: dst = fig + (1 - alpha(fig))
 * * dst for n pixels, fig premultiplied, dst opaque (and left alone where
 * fig is transparent). */
void floor_composite_over(uint8_t *dst, const uint8_t *fig, size_t n);

#endif
