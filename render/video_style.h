/* video_style: the comparison video's colours and its error strips.
 *
 * Each panel's figure has a role colour (the original slate blue, a
 * reconstruction orange) in two shades, a light one for the left limbs and
 * a dark one for the right (video_desc.side), so crossing legs can be told
 * apart; with per-joint errors (video_panel.joint_err) a joint's colour runs
 * from its shade to red. The ghost of the original (overlay mode) is a
 * saturated blue that stands out on the pale floor and beside the orange.
 *
 * The error strip is a small dark band along the bottom of a panel with
 * the panel's per-frame error as a filled curve (every panel on one scale)
 * and a white cursor at the current frame; drawn on the CPU into the
 * bottom-up BGRA frame. The renderer uses these; tests use them to know
 * where to look.
 */
#ifndef MR_RENDER_VIDEO_STYLE_H
#define MR_RENDER_VIDEO_STYLE_H

#include <stdint.h>

#include "render/layout.h"

/* Role colours (RGB 0..1): [0] original, [1] reconstruction. */
extern const float video_role_rgb[2][3];
/* The ghost's colour, drawn at VIDEO_GHOST_ALPHA. */
extern const float video_ghost_rgb[3];
#define VIDEO_GHOST_ALPHA 0.55f

/* The shade of base for a joint on side (-1 left: halfway to white, 1
 * right: darker, 0: base). */
void video_shade(const float base[3], int side, float out[3]);

/* nj joint colours (RGB, 3 per joint) into out: each its side's shade of
 * base (side NULL: base), mixed towards red by jerr[j] /
 * VIDEO_JOINT_ERR_FULL_CM when jerr is non-NULL. */
void video_joint_colours(const float base[3], const signed char *side, const double *jerr, int nj,
                         float *out);

/* The column (frame pixels from the left) of the strip's cursor at
 * fractional source frame s of n, in band (top-down frame pixels). */
int video_strip_cursor_x(const layout_rect *band, int n, double s);

/* Draws the strip of the n values err (vmax at the top of the band, a
 * non-finite value as 0) in band, the cursor at source frame s, into
 * frame (W × H BGRA, rows bottom-up); the curve in colour rgb. */
void video_strip_draw(uint8_t *frame, int W, int H, const layout_rect *band, const double *err, int n,
                      double vmax, double s, const float rgb[3]);

#endif
