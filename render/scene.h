/* scene: draws one panel's contact shadows and shaded figures.
 *
 * A figure is a skeleton given by joint positions (world cm, Y up) and a
 * parent-index array: each bone (joint j with parent[j] ≥ 0) becomes a
 * capsule, each joint a sphere (the head joint larger). Each is ray-cast
 * per pixel by a small GLSL 1.20 shader on a quad facing the camera
 * (exact silhouette and depth, 2 triangles each) and lit per pixel:
 * ambient + diffuse + a little specular, the light fixed relative to the
 * camera. Antialiasing is analytic: the shader writes the pixel's coverage
 * of the outline (a ramp one pixel wide) as alpha, and a figure's parts
 * are drawn far to near so each outline blends over what lies behind it;
 * no_antialias gives hard edges. Under the figure lie soft dark blobs
 * whose darkness grows as joints near the floor (scene_shadow_blobs lists
 * them; the video renderer lays them on its CPU floor, floor.h, and asks
 * GL for the figures only). A ghost figure is drawn translucent (depth pre-pass, so only its front surface blends,
 * once). Blending keeps alpha as coverage, so drawn over a transparent
 * clear the result is premultiplied colour, ready to be laid over the
 * floor, which floor.h draws on the CPU.
 *
 *     scene *s; scene_create(&s, &err);
 *     gl_begin(...);                       // context current, target bound
 *     scene_draw_panel(s, &(scene_panel){ .view = &v, .vp = {x, y, w, h},
 *         .floor_y = fy, .fig = { .joints = j, .njoints = 31, .parent = par,
 *         .head_joint = 16, .rgba = {0.3f, 0.42f, 0.7f, 1}, .scale_cm = 170 } }, &err);
 *     scene_destroy(s);
 *
 * Ownership: scene_draw_panel only reads its arguments. A scene holds the
 * growable vertex arrays reused from panel to panel; it is not thread-safe
 * and must be used on the thread where the GL context is current.
 */
#ifndef MR_RENDER_SCENE_H
#define MR_RENDER_SCENE_H

#include "render/camera.h"
#include "core/err.h"

typedef struct scene scene;

typedef struct scene_figure {
    const double *joints;   /* njoints × 3, world cm; NULL → no figure */
    int njoints;
    const int *parent;      /* njoints entries, -1 for roots */
    int head_joint;         /* drawn with a larger sphere; -1 none */
    float rgba[4];          /* base colour; alpha < 1 → translucent (ghost) */
    const float *joint_rgb; /* optional njoints × 3 (RGB 0..1): joint j and the bone from its
                               parent in that colour (left/right shades, per-joint errors);
                               NULL → rgba for all; alpha is rgba[3] either way */
    double scale_cm;        /* figure height used for bone/joint radii; 0 → 170 */
} scene_figure;

/* Layers of a panel (scene_panel.layers; 0 → all). */
enum { SCENE_FIGURES = 2,   /* the figure and its ghost */
       SCENE_SHADOW = 4 };  /* contact shadow (the floor itself is drawn on the CPU: floor.h) */

typedef struct scene_panel {
    const cam_view *view;
    int vp[4];              /* GL viewport x, y (bottom-up), w, h in pixels */
    int scissor[4];         /* draw (and clear) only inside this GL rectangle; w = 0 → the viewport */
    int layers;             /* SCENE_SHADOW | SCENE_FIGURES; 0 → both */
    double floor_y;         /* floor height (cm) */
    scene_figure fig;       /* the opaque figure */
    scene_figure ghost;     /* optional translucent figure (joints NULL → none) */
    int no_shadow;          /* 1 → no contact shadow */
    int no_antialias;       /* 1 → hard outlines (no coverage ramp) */
} scene_panel;

/* Background colour of the panels (RGB in 0..1): the floor's fog and sky
 * (floor.h). */
extern const float scene_default_bg[3];

int scene_create(scene **out, mr_err *err);
/* NULL is a no-op. */
void scene_destroy(scene *s);

/* Draws the panel's layers into the currently bound framebuffer, inside its
 * scissor rectangle (nothing is cleared: see gl_clear).
 * Returns 0, MR_EARG, or MR_ENOMEM. */
int scene_draw_panel(scene *s, const scene_panel *p, mr_err *err);

/* The GL rectangle (x, y, w, h; bottom-up) that holds the panel's figure and
 * ghost as drawn, and its contact shadow when the panel's layers include
 * it, with a margin of a few pixels, clipped to the viewport.
 * Returns 1, or 0 when no figure is in view (rect then empty). A joint
 * behind or very near the camera gives the whole viewport. */
int scene_figure_rect(const scene_panel *p, int rect[4]);

/* One soft round shadow on the floor: centre (x, z) in cm, radius r cm,
 * darkness alpha at the centre falling linearly to 0 at the rim, colour
 * scene_shadow_rgb. */
typedef struct scene_blob { double x, z, r, alpha; } scene_blob;
/* Darkness at the centre of the broad blob under a figure standing on the
 * floor, and of the blob under a joint touching it (0 → 1 as the joint
 * comes down from 0.22 × the figure's height): dark enough that foot
 * contact can be judged frame by frame. */
#define SCENE_BODY_SHADOW 0.40
#define SCENE_CONTACT_SHADOW 0.55
extern const float scene_shadow_rgb[3];

/* The shadow blobs of figure f over a floor at height fy, in drawing order
 * (each laid "over" the ones before): out needs f->njoints + 1 entries.
 * Returns their number (0 without a figure). The GL shadow layer draws
 * exactly these; floor.h's floor_shadow draws them on the CPU. */
int scene_shadow_blobs(const scene_figure *f, double fy, scene_blob *out);

/* The pixel box {x0, y0, x1, y1} (top-down, viewport pixels, unclipped)
 * around blob b seen in panel p, with a margin. Returns 0, or -1 when part
 * of it is behind the camera. */
int scene_blob_rect(const scene_panel *p, const scene_blob *b, int box[4]);

#endif
