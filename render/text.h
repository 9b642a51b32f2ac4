/* text: title line and panel labels, rasterised by cairo (FreeType, font
 * "DejaVu Sans"), composited onto rendered frames.
 *
 * The panel labels never change during a video, so they are drawn once into
 * a frame-sized premultiplied ARGB image (a semi-transparent dark band with
 * white text per panel) and blended onto each frame over the rows it covers.
 * The title band (opaque, dark) holds the title on the left and the running
 * time on the right; it is redrawn per frame into a small band-sized image,
 * which is cheap (a few dozen cached glyphs).
 *
 *     text_overlay *o;
 *     text_overlay_create(&L, "07_01 (held out)", labels, &o, &err);
 *     for each frame: text_overlay_apply(o, "t = 1.23 s  frame 148/316", bgra, &err);
 *     text_overlay_destroy(o);
 *
 * Frames are B,G,R,A bytes, rows bottom-up (as gl_read_bgra gives them),
 * width*4 bytes per row. Ownership: the overlay copies the strings it needs;
 * labels may be NULL or hold NULL entries (no band then).
 */
#ifndef MR_RENDER_TEXT_H
#define MR_RENDER_TEXT_H

#include <stdint.h>
#include "render/layout.h"
#include "core/err.h"

typedef struct text_overlay text_overlay;

/* Colours (RGB 0..1) of the bands, exposed for tests. */
extern const float text_band_rgb[3];       /* label band colour (drawn at text_band_alpha) */
extern const float text_band_alpha;
extern const float text_title_rgb[3];      /* opaque title band */

/* Builds the overlay for layout L. Returns 0, MR_ENOMEM, or MR_EFONT when
 * cairo fails. */
int text_overlay_create(const layout *L, const char *title, const char *const *labels,
                        text_overlay **out, mr_err *err);

/* Draws the title band with right_text (NULL → none) and blends the labels
 * onto frame (bottom-up BGRA, L.width*L.height*4 bytes). Returns 0 or MR_EFONT. */
int text_overlay_apply(text_overlay *o, const char *right_text, uint8_t *frame, mr_err *err);

/* NULL is a no-op. */
void text_overlay_destroy(text_overlay *o);

/* The cairo version the program runs with (cairo_version_string()). */
const char *text_cairo_version(void);

#endif
