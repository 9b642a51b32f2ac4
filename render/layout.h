/* layout: where the title band, the panels and their label bands go.
 *
 * The frame is a title band across the top and a grid of rows × cols panel
 * cells below it, separated by thin gutters; each panel carries a label band
 * along its top edge (label_lines lines of text, e.g. the method, then its errors), drawn
 * semi-transparent over the scene, and room for an error strip along its
 * bottom edge. Font sizes scale
 * with the frame height so text stays legible from 640×360 to 1920×1080.
 *
 *     layout L;
 *     layout_compute(&(layout_desc){ .width = 1280, .height = 720, .npanels = 6 }, &L, &err);
 *     // L.panel[i] in pixels, origin top-left; L.rows == 2, L.cols == 3
 *
 * A layout is a plain value (no allocation). Rectangles use a top-left origin;
 * OpenGL viewports are bottom-up: y_gl = height - (r.y + r.h).
 */
#ifndef MR_RENDER_LAYOUT_H
#define MR_RENDER_LAYOUT_H

#include "core/err.h"

/* The API's panel limit (video_desc.npanels is 1..12). */
#define LAYOUT_MAX_PANELS 12

typedef struct layout_rect { int x, y, w, h; } layout_rect;

typedef struct layout_desc {
    int width, height;   /* frame size in pixels, ≥ 16 each */
    int npanels;         /* 1..LAYOUT_MAX_PANELS */
    int rows, cols;      /* 0 → layout_auto_grid; otherwise rows*cols ≥ npanels */
    int label_lines;     /* lines of text a label band holds; 0 → 1 */
} layout_desc;

typedef struct layout {
    int width, height, npanels, rows, cols;
    layout_rect title;                        /* title band, full width */
    layout_rect panel[LAYOUT_MAX_PANELS];     /* scene viewport of each panel */
    layout_rect label[LAYOUT_MAX_PANELS];     /* label band inside each panel (top) */
    layout_rect strip[LAYOUT_MAX_PANELS];     /* error strip band inside each panel (bottom),
                                                 drawn only for a panel with per-frame errors */
    double title_font_px, label_font_px;      /* font sizes in pixels */
} layout;

/* The grid for n panels in a frame of the given aspect (width / height):
 * cells as close to square as possible, few empty cells; row-major order. */
void layout_auto_grid(int n, double aspect, int *rows, int *cols);

/* Fills *L. Returns 0, MR_ERANGE for a panel count or grid out of range or a
 * frame too small, MR_EARG for NULL pointers. */
int layout_compute(const layout_desc *d, layout *L, mr_err *err);

#endif
