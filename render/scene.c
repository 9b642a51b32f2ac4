/* scene: see scene.h. */
#define GL_GLEXT_PROTOTYPES 1
#include "render/scene.h"
#include "render/gl.h"

#include <GL/gl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define SC_PI 3.14159265358979323846
#define CYL_SIDES 10

const float scene_default_bg[3] = { 0.86f, 0.88f, 0.91f };
const float scene_shadow_rgb[3] = { 10 / 255.0f, 12 / 255.0f, 20 / 255.0f };

typedef struct vtx { float p[3]; uint8_t c[4]; } vtx;
/* A corner of a sphere's impostor quad: its position, the sphere (centre,
 * radius; world cm) and the base colour. */
typedef struct ivtx { float p[3]; float sph[4]; uint8_t c[4]; } ivtx;

struct scene {
    vtx *v;                 /* vertices being built (tubes) */
    size_t n, cap;
    GLuint *ix;             /* triangle indices into v */
    size_t ni, icap;
    ivtx *q;                /* sphere impostor quads being built, 4 vertices each */
    size_t nq, qcap;        /* quads */
    GLuint *qix;            /* 6 indices per quad, for the largest qcap so far */
};

/* ---- geometry buffer ---------------------------------------------------- */

/* Room for more vertices and more_ix indices. */
static int reserve(scene *s, size_t more, size_t more_ix)
{
    if (s->n + more > s->cap) {
        size_t cap = s->cap ? s->cap : 4096;
        while (cap < s->n + more) cap *= 2;
        vtx *nv = realloc(s->v, cap * sizeof *nv);
        if (!nv) return -1;
        s->v = nv;
        s->cap = cap;
    }
    if (s->ni + more_ix > s->icap) {
        size_t cap = s->icap ? s->icap : 8192;
        while (cap < s->ni + more_ix) cap *= 2;
        GLuint *ni = realloc(s->ix, cap * sizeof *ni);
        if (!ni) return -1;
        s->ix = ni;
        s->icap = cap;
    }
    return 0;
}

static inline void tri(scene *s, size_t a, size_t b, size_t c)
{
    s->ix[s->ni++] = (GLuint)a;
    s->ix[s->ni++] = (GLuint)b;
    s->ix[s->ni++] = (GLuint)c;
}

static inline void put(scene *s, double x, double y, double z, const uint8_t c[4])
{
    vtx *v = &s->v[s->n++];
    v->p[0] = (float)x; v->p[1] = (float)y; v->p[2] = (float)z;
    memcpy(v->c, c, 4);
}

/* ---- sphere impostors ---------------------------------------------------- */

/* Joints and heads are spheres ray-cast per pixel on a camera-facing quad:
 * the exact silhouette and depth at any size, lit per pixel like the tubes
 * are per vertex, for 2 triangles where an icosphere took 80-320 (on
 * llvmpipe, triangles were most of the figures' cost: 6 figures of 31
 * joints were ~20,000 triangles a frame). Eye space: the camera at the
 * origin looking down -z; the light, fixed relative to the camera, is the
 * one shade() uses. */
static const char *const IMP_VS =
    "#version 120\n"
    "varying vec3 p, c; varying float r;\n"
    "void main() {\n"
    "  vec4 e = gl_ModelViewMatrix * gl_Vertex;\n"
    "  p = e.xyz;\n"
    "  c = (gl_ModelViewMatrix * vec4(gl_MultiTexCoord0.xyz, 1.0)).xyz;\n"
    "  r = gl_MultiTexCoord0.w;\n"
    "  gl_FrontColor = gl_Color;\n"
    "  gl_Position = gl_ProjectionMatrix * e;\n"
    "}\n";
static const char *const IMP_FS =
    "#version 120\n"
    "varying vec3 p, c; varying float r;\n"
    "uniform vec2 zab;\n"   /* window depth = zab.x + zab.y / z_eye (perspective; plus a bias) */
    "const vec3 L = vec3(-0.45, 0.65, 0.62) / 1.0039;\n"   /* |(-0.45, 0.65, 0.62)| */
    "const vec3 Hv = vec3(-0.45, 0.65, 1.6239) / 1.8065;\n" /* L + (0, 0, 1), normalised */
    "void main() {\n"
    "  vec3 d = normalize(p);\n"
    "  float b = dot(d, c), q = b * b - dot(c, c) + r * r;\n"
    "  if (q < 0.0) discard;\n"
    "  vec3 h = (b - sqrt(q)) * d, n = (h - c) / r;\n"
    "  float df = max(dot(n, L), 0.0), s = max(dot(n, Hv), 0.0), s4 = s * s;\n"
    "  s4 *= s4;\n"
    "  float s16 = s4 * s4;\n"
    "  s16 *= s16;\n"
    "  gl_FragColor = vec4(clamp(gl_Color.rgb * (0.38 + 0.68 * df) + s16 * s4 * 0.22, 0.0, 1.0), gl_Color.a);\n"
    "  gl_FragDepth = clamp(zab.x + zab.y / h.z, 0.0, 1.0);\n"
    "}\n";

/* The program, made once per GL context (gl_generation) and shared by all
 * scenes, so llvmpipe compiles its variants once (video_prepare does it
 * ahead of the first video). It dies with its context. */
static struct { GLuint prog; GLint zab; int gen; } imp;

static int imp_program(mr_err *err)
{
    if (imp.prog && imp.gen == gl_generation()) return 0;
    imp.prog = 0;
    const char *src[2] = { IMP_VS, IMP_FS };
    GLenum type[2] = { GL_VERTEX_SHADER, GL_FRAGMENT_SHADER };
    GLuint sh[2] = { 0, 0 }, prog = glCreateProgram();
    char log[512] = "";
    GLint ok = prog != 0;
    for (int i = 0; i < 2 && ok; i++) {
        sh[i] = glCreateShader(type[i]);
        glShaderSource(sh[i], 1, &src[i], NULL);
        glCompileShader(sh[i]);
        glGetShaderiv(sh[i], GL_COMPILE_STATUS, &ok);
        if (!ok) glGetShaderInfoLog(sh[i], sizeof log, NULL, log);
        else glAttachShader(prog, sh[i]);
    }
    if (ok) {
        glLinkProgram(prog);
        glGetProgramiv(prog, GL_LINK_STATUS, &ok);
        if (!ok) glGetProgramInfoLog(prog, sizeof log, NULL, log);
    }
    for (int i = 0; i < 2; i++)
        if (sh[i]) glDeleteShader(sh[i]);   /* freed with the program */
    if (!ok) {
        if (prog) glDeleteProgram(prog);
        return mr_err_set(err, MR_EGL, NULL, 0, "the sphere shader does not build: %s", log);
    }
    imp.prog = prog;
    imp.zab = glGetUniformLocation(prog, "zab");
    imp.gen = gl_generation();
    return 0;
}

/* Room for more quads (and their indices). */
static int reserve_quads(scene *s, size_t more)
{
    if (s->nq + more <= s->qcap) return 0;
    size_t cap = s->qcap ? s->qcap : 256;
    while (cap < s->nq + more) cap *= 2;
    ivtx *nq = realloc(s->q, cap * 4 * sizeof *nq);
    if (!nq) return -1;
    s->q = nq;
    GLuint *ni = realloc(s->qix, cap * 6 * sizeof *ni);
    if (!ni) return -1;
    s->qix = ni;
    for (size_t i = s->qcap; i < cap; i++) {
        static const GLuint t[6] = { 0, 1, 2, 0, 2, 3 };
        for (int k = 0; k < 6; k++) ni[6 * i + k] = (GLuint)(4 * i + t[k]);
    }
    s->qcap = cap;
    return 0;
}

/* Draws the triangles and spheres built so far with projection proj (a
 * perspective one: window depth = 0.5 - 0.5 P[10] - 0.5 P[14] / z_eye);
 * keep → leave them for a second pass. bias: added to the spheres' window
 * depth (polygon offset does not reach a depth the shader writes). */
static int flush_keep(scene *s, const double *proj, int keep, double bias, mr_err *err)
{
    int ret = 0;
    if (s->ni) {
        glVertexPointer(3, GL_FLOAT, sizeof(vtx), s->v[0].p);
        glColorPointer(4, GL_UNSIGNED_BYTE, sizeof(vtx), s->v[0].c);
        glDrawElements(GL_TRIANGLES, (GLsizei)s->ni, GL_UNSIGNED_INT, s->ix);
    }
    if (s->nq && (ret = imp_program(err)) == 0) {
        glUseProgram(imp.prog);
        glUniform2f(imp.zab, (GLfloat)(0.5 - 0.5 * proj[10] + bias), (GLfloat)(-0.5 * proj[14]));
        glEnableClientState(GL_TEXTURE_COORD_ARRAY);
        glVertexPointer(3, GL_FLOAT, sizeof(ivtx), s->q[0].p);
        glColorPointer(4, GL_UNSIGNED_BYTE, sizeof(ivtx), s->q[0].c);
        glTexCoordPointer(4, GL_FLOAT, sizeof(ivtx), s->q[0].sph);
        glDrawElements(GL_TRIANGLES, (GLsizei)(6 * s->nq), GL_UNSIGNED_INT, s->qix);
        glDisableClientState(GL_TEXTURE_COORD_ARRAY);
        glUseProgram(0);
    }
    if (!keep) s->n = s->ni = s->nq = 0;
    return ret;
}

static int flush(scene *s, const double *proj, mr_err *err) { return flush_keep(s, proj, 0, 0, err); }

int scene_create(scene **out, mr_err *err)
{
    scene *s = calloc(1, sizeof *s);
    if (!s) return mr_err_set(err, MR_ENOMEM, NULL, 0, "scene_create: out of memory");
    *out = s;
    return 0;
}

void scene_destroy(scene *s)
{
    if (!s) return;
    free(s->v);
    free(s->ix);
    free(s->q);
    free(s->qix);
    free(s);
}

/* ---- shading ------------------------------------------------------------ */

typedef struct light { double l[3], h[3]; } light;

static void shade(const light *L, const float base[4], double nx, double ny, double nz, uint8_t c[4])
{
    double d = nx * L->l[0] + ny * L->l[1] + nz * L->l[2];
    if (d < 0) d = 0;
    double sp = nx * L->h[0] + ny * L->h[1] + nz * L->h[2];
    sp = sp > 0 ? pow(sp, 20) * 0.22 : 0;
    for (int k = 0; k < 3; k++) {
        double v = base[k] * (0.38 + 0.68 * d) + sp;
        c[k] = (uint8_t)(v >= 1 ? 255 : v <= 0 ? 0 : v * 255 + 0.5);
    }
    c[3] = (uint8_t)(base[3] * 255 + 0.5);
}

/* The camera, for the impostor quads: its position and axes (world). */
typedef struct eyecam { double eye[3], right[3], up[3], back[3]; } eyecam;

/* A sphere's impostor: a quad facing the camera, through the centre, just
 * large enough to hold the sphere's perspective silhouette. A sphere the
 * camera is inside, or nearly beside, is left out. */
static void add_sphere(scene *s, const eyecam *E, const double ctr[3], double r, const float base[4])
{
    double c[3] = { ctr[0] - E->eye[0], ctr[1] - E->eye[1], ctr[2] - E->eye[2] };
    double D = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    double dz = -(c[0] * E->back[0] + c[1] * E->back[1] + c[2] * E->back[2]);
    if (!(D > 1.01 * r) || !(dz > 1.01 * r)) return;
    double th = acos(fmin(1, dz / D)), al = asin(r / D);
    if (th + al > 1.5) return;
    /* the far edge of the silhouette on the centre's plane, from the centre */
    double h = dz * (tan(th + al) - tan(th)) * 1.01 + 0.01;
    static const double sx[4] = { -1, 1, 1, -1 }, sy[4] = { -1, -1, 1, 1 };
    uint8_t col[4];
    for (int k = 0; k < 4; k++) {
        double v = base[k] * 255 + 0.5;
        col[k] = (uint8_t)(v >= 255 ? 255 : v <= 0 ? 0 : v);
    }
    ivtx *q = &s->q[4 * s->nq++];
    for (int i = 0; i < 4; i++) {
        for (int k = 0; k < 3; k++)
            q[i].p[k] = (float)(ctr[k] + h * (sx[i] * E->right[k] + sy[i] * E->up[k]));
        q[i].sph[0] = (float)ctr[0];
        q[i].sph[1] = (float)ctr[1];
        q[i].sph[2] = (float)ctr[2];
        q[i].sph[3] = (float)r;
        memcpy(q[i].c, col, 4);
    }
}

static void add_cylinder(scene *s, const light *L, const double a[3], const double b[3],
                         double r, const float base[4], int sides)
{
    double ax[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    double len = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    if (len < 1e-6) return;
    for (int k = 0; k < 3; k++) ax[k] /= len;
    /* Two unit vectors perpendicular to the axis. */
    double t[3] = { 1, 0, 0 };
    if (fabs(ax[0]) > 0.9) { t[0] = 0; t[1] = 1; }
    double u[3] = { ax[1] * t[2] - ax[2] * t[1], ax[2] * t[0] - ax[0] * t[2], ax[0] * t[1] - ax[1] * t[0] };
    double ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; k++) u[k] /= ul;
    double w[3] = { ax[1] * u[2] - ax[2] * u[1], ax[2] * u[0] - ax[0] * u[2], ax[0] * u[1] - ax[1] * u[0] };
    size_t base0 = s->n;
    for (int i = 0; i < sides; i++) {
        double th = 2 * SC_PI * i / sides, cs = cos(th), sn = sin(th);
        double nr[3];
        uint8_t col[4];
        for (int k = 0; k < 3; k++) nr[k] = cs * u[k] + sn * w[k];
        shade(L, base, nr[0], nr[1], nr[2], col);
        put(s, a[0] + r * nr[0], a[1] + r * nr[1], a[2] + r * nr[2], col);
        put(s, b[0] + r * nr[0], b[1] + r * nr[1], b[2] + r * nr[2], col);
    }
    for (int i = 0; i < sides; i++) {
        size_t p0 = base0 + 2 * (size_t)i, p1 = base0 + 2 * (size_t)((i + 1) % sides);
        tri(s, p0, p1, p1 + 1);
        tri(s, p0, p1 + 1, p0 + 1);
    }
}

/* px_per_cm: the image scale at the camera's target, which picks the tubes'
 * sides (fewer when they are only a few pixels wide). */
static int add_figure(scene *s, const light *L, const eyecam *E, const scene_figure *f, double px_per_cm)
{
    double H = f->scale_cm > 0 ? f->scale_cm : 170;
    double rb = 0.021 * H, rj = 0.026 * H, rh = 0.062 * H;
    int sides = rb * px_per_cm >= 5 ? CYL_SIDES : 8;
    if (reserve(s, (size_t)f->njoints * CYL_SIDES * 2, (size_t)f->njoints * CYL_SIDES * 6) < 0 ||
        reserve_quads(s, (size_t)f->njoints) < 0)
        return -1;
    for (int j = 0; j < f->njoints; j++) {
        const double *pj = f->joints + 3 * (size_t)j;
        int p = f->parent ? f->parent[j] : -1;
        if (p >= 0 && p < f->njoints)
            add_cylinder(s, L, f->joints + 3 * (size_t)p, pj, rb, f->rgba, sides);
        add_sphere(s, E, pj, j == f->head_joint ? rh : rj, f->rgba);
    }
    return 0;
}

/* ---- shadows ------------------------------------------------------------- */

static void add_blob(scene *s, double x, double y, double z, double r, double alpha)
{
    enum { SEG = 20 };
    uint8_t cc[4] = { 10, 12, 20, (uint8_t)(alpha * 255 + 0.5) }, ce[4] = { 10, 12, 20, 0 };   /* scene_shadow_rgb */
    size_t c = s->n;
    put(s, x, y, z, cc);
    for (int i = 0; i < SEG; i++) {
        double a0 = 2 * SC_PI * i / SEG;
        put(s, x + r * cos(a0), y, z + r * sin(a0), ce);
    }
    for (int i = 0; i < SEG; i++) tri(s, c, c + 1 + (size_t)((i + 1) % SEG), c + 1 + (size_t)i);
}

int scene_shadow_blobs(const scene_figure *f, double fy, scene_blob *out)
{
    if (!f || !f->joints || f->njoints < 1) return 0;
    double H = f->scale_cm > 0 ? f->scale_cm : 170;
    double cx = 0, cz = 0, miny = 1e30;
    for (int j = 0; j < f->njoints; j++) {
        cx += f->joints[3 * j];
        cz += f->joints[3 * j + 2];
        if (f->joints[3 * j + 1] < miny) miny = f->joints[3 * j + 1];
    }
    cx /= f->njoints;
    cz /= f->njoints;
    int n = 0;
    /* A broad soft blob under the body, fainter when the whole figure is in the air. */
    double lift = miny - fy;
    out[n++] = (scene_blob){ cx, cz, 0.28 * H, 0.30 * (1 - fmin(1, fmax(0, lift) / (0.5 * H))) };
    /* Contact darkening under joints near the floor. */
    double reach = 0.22 * H;
    for (int j = 0; j < f->njoints; j++) {
        double h = f->joints[3 * j + 1] - fy;
        if (h > reach) continue;
        double k = 1 - fmax(0, h) / reach;
        out[n++] = (scene_blob){ f->joints[3 * j], f->joints[3 * j + 2], 0.07 * H * (1.6 - 0.6 * k), 0.22 * k };
    }
    return n;
}

static int add_shadow(scene *s, const scene_figure *f, double fy)
{
    double H = f->scale_cm > 0 ? f->scale_cm : 170;
    if (reserve(s, (size_t)(f->njoints + 1) * 21, (size_t)(f->njoints + 1) * 60) < 0) return -1;
    scene_blob *b = malloc(sizeof *b * (size_t)(f->njoints + 1));
    if (!b) return -1;
    int n = scene_shadow_blobs(f, fy, b);
    double y = fy + 0.002 * H;
    for (int i = 0; i < n; i++) add_blob(s, b[i].x, y, b[i].z, b[i].r, b[i].alpha);
    free(b);
    return 0;
}

/* ---- panel -------------------------------------------------------------- */

/* Extends the pixel box b (x0, y0, x1, y1; top-down, viewport pixels) by the
 * projected spheres of figure f; returns -1 if a joint is behind the camera. */
static int grow_rect(const scene_panel *p, const scene_figure *f, double b[4])
{
    const cam_view *v = p->view;
    double H = f->scale_cm > 0 ? f->scale_cm : 170;
    double rmax = 0.062 * H;   /* the head sphere, the largest part */
    double t = tan(v->fov_deg * SC_PI / 360);
    double focal = p->vp[3] / (2 * t);
    const double *m = v->view;
    for (int j = 0; j < f->njoints; j++) {
        const double *q = f->joints + 3 * (size_t)j;
        double depth = -(m[2] * q[0] + m[6] * q[1] + m[10] * q[2] + m[14]);
        if (depth < 2 * rmax) return -1;
        double x, y;
        if (cam_project(v, q, p->vp[2], p->vp[3], &x, &y) < 0) return -1;
        double r = rmax * focal / (depth - rmax) + 3;
        if (x - r < b[0]) b[0] = x - r;
        if (y - r < b[1]) b[1] = y - r;
        if (x + r > b[2]) b[2] = x + r;
        if (y + r > b[3]) b[3] = y + r;
    }
    return 0;
}

/* Extends b by the projected shadow blobs of figure f (the circles
 * add_shadow draws, as 16-gons slightly larger than the drawn 20-gons). */
static int grow_shadow(const scene_panel *p, const scene_figure *f, double b[4])
{
    scene_blob *bl = malloc(sizeof *bl * (size_t)(f->njoints + 1));
    if (!bl) return -1;   /* the whole viewport then */
    int n = scene_shadow_blobs(f, p->floor_y, bl), ret = 0;
    for (int i = 0; i < n && ret == 0; i++) {
        int r[4];
        if (scene_blob_rect(p, &bl[i], r) < 0) { ret = -1; break; }
        if (r[0] < b[0]) b[0] = r[0];
        if (r[1] < b[1]) b[1] = r[1];
        if (r[2] > b[2]) b[2] = r[2];
        if (r[3] > b[3]) b[3] = r[3];
    }
    free(bl);
    return ret;
}

int scene_blob_rect(const scene_panel *p, const scene_blob *bl, int box[4])
{
    double b[4] = { 1e30, 1e30, -1e30, -1e30 };
    double r = bl->r * 1.03;   /* 1 / cos(pi / 16): the 16-gon holds the circle */
    for (int i = 0; i < 16; i++) {
        double q[3] = { bl->x + r * cos(SC_PI * i / 8), p->floor_y, bl->z + r * sin(SC_PI * i / 8) }, px, py;
        if (cam_project(p->view, q, p->vp[2], p->vp[3], &px, &py) < 0) return -1;
        if (px - 2 < b[0]) b[0] = px - 2;
        if (py - 2 < b[1]) b[1] = py - 2;
        if (px + 2 > b[2]) b[2] = px + 2;
        if (py + 2 > b[3]) b[3] = py + 2;
    }
    for (int k = 0; k < 4; k++) box[k] = (int)(k < 2 ? floor(b[k]) : ceil(b[k]));
    return 0;
}

int scene_figure_rect(const scene_panel *p, int rect[4])
{
    double b[4] = { 1e30, 1e30, -1e30, -1e30 };
    rect[0] = rect[1] = rect[2] = rect[3] = 0;
    if (!p || !p->view || p->vp[2] < 1 || p->vp[3] < 1) return 0;
    int all = 0;
    if (p->fig.joints && grow_rect(p, &p->fig, b) < 0) all = 1;
    if (p->ghost.joints && grow_rect(p, &p->ghost, b) < 0) all = 1;
    int layers = p->layers ? p->layers : SCENE_SHADOW | SCENE_FIGURES;
    if ((layers & SCENE_SHADOW) && !p->no_shadow && p->fig.joints && p->fig.njoints > 0 &&
        grow_shadow(p, &p->fig, b) < 0)
        all = 1;
    if (all) {
        memcpy(rect, p->vp, sizeof(int[4]));
        return 1;
    }
    int x0 = (int)floor(b[0]), x1 = (int)ceil(b[2]), y0 = (int)floor(b[1]), y1 = (int)ceil(b[3]);
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > p->vp[2]) x1 = p->vp[2];
    if (y1 > p->vp[3]) y1 = p->vp[3];
    if (x1 <= x0 || y1 <= y0) return 0;
    rect[0] = p->vp[0] + x0;
    rect[1] = p->vp[1] + (p->vp[3] - y1);   /* top-down → GL bottom-up */
    rect[2] = x1 - x0;
    rect[3] = y1 - y0;
    return 1;
}

int scene_draw_panel(scene *s, const scene_panel *p, mr_err *err)
{
    if (!s || !p || !p->view || p->vp[2] < 1 || p->vp[3] < 1)
        return mr_err_set(err, MR_EARG, NULL, 0, "scene_draw_panel: invalid arguments");
    const cam_view *v = p->view;
    int layers = p->layers ? p->layers : SCENE_SHADOW | SCENE_FIGURES;

    glEnable(GL_SCISSOR_TEST);
    if (p->scissor[2] > 0 && p->scissor[3] > 0)
        glScissor(p->scissor[0], p->scissor[1], p->scissor[2], p->scissor[3]);
    else
        glScissor(p->vp[0], p->vp[1], p->vp[2], p->vp[3]);
    glViewport(p->vp[0], p->vp[1], p->vp[2], p->vp[3]);

    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(v->proj);
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(v->view);
    glDisable(GL_LIGHTING);
    glDisable(GL_TEXTURE_2D);
    glShadeModel(GL_SMOOTH);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);

    double dist = 0;
    for (int k = 0; k < 3; k++) dist += (v->eye[k] - v->target[k]) * (v->eye[k] - v->target[k]);
    dist = sqrt(dist);
    double ppc = p->vp[3] / (2 * tan(v->fov_deg * SC_PI / 360)) / dist;   /* pixels per cm at the target */

    /* Light fixed relative to the camera: from upper left, in front. */
    const double *m = v->view;
    double right[3] = { m[0], m[4], m[8] }, up[3] = { m[1], m[5], m[9] }, back[3] = { m[2], m[6], m[10] };
    light L;
    double ln = 0, hn = 0;
    for (int k = 0; k < 3; k++) {
        L.l[k] = -0.45 * right[k] + 0.65 * up[k] + 0.62 * back[k];
        ln += L.l[k] * L.l[k];
    }
    for (int k = 0; k < 3; k++) L.l[k] /= sqrt(ln);
    for (int k = 0; k < 3; k++) { L.h[k] = L.l[k] + back[k]; hn += L.h[k] * L.h[k]; }
    for (int k = 0; k < 3; k++) L.h[k] /= sqrt(hn);
    eyecam E;
    for (int k = 0; k < 3; k++) {
        E.eye[k] = v->eye[k];
        E.right[k] = right[k];
        E.up[k] = up[k];
        E.back[k] = back[k];
    }
    int ret = 0;

    if ((layers & SCENE_SHADOW) && !p->no_shadow && p->fig.joints) {
        glEnable(GL_BLEND);
        /* alpha accumulates as coverage, so a frame cleared to transparent
         * holds premultiplied colour (floor_composite_over lays it on the floor) */
        glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(-1, -2);
        if (add_shadow(s, &p->fig, p->floor_y) < 0) goto nomem;
        ret = flush(s, v->proj, err);
        glDisable(GL_POLYGON_OFFSET_FILL);
        glDepthMask(GL_TRUE);
        glDisable(GL_BLEND);
    }
    if ((layers & SCENE_FIGURES) && p->fig.joints) {
        /* Back faces culled: the open ends of the tubes lie inside the
         * joint spheres (radius 0.026 H against 0.021 H), so a tube's
         * inside is never in view; half the fragments. Triangles wind
         * counter-clockwise seen from outside; the spheres' quads face
         * the camera. */
        glEnable(GL_CULL_FACE);
        glCullFace(GL_BACK);
        if (add_figure(s, &L, &E, &p->fig, ppc) < 0) goto nomem;
        if (ret == 0) ret = flush(s, v->proj, err);
    }
    if (ret == 0 && (layers & SCENE_FIGURES) && p->ghost.joints) {
        /* Depth pre-pass, then blend only the front-most surface. Both
         * passes are pushed slightly back (polygon offset), so where the
         * ghost coincides with the opaque figure (a perfect reconstruction)
         * the figure stays on top instead of being tinted all over; the
         * spheres, whose depth the shader writes, by ~0.15 cm (window
         * depth grows by about near / distance^2 per cm, near = 0.05
         * distance; camera.c). */
        if (add_figure(s, &L, &E, &p->ghost, ppc) < 0) goto nomem;
        double bias = 0.15 * 0.05 / dist;
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(2, 8);
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glDepthFunc(GL_LESS);
        ret = flush_keep(s, v->proj, 1, bias, err);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glEnable(GL_BLEND);
        /* alpha accumulates as coverage, so a frame cleared to transparent
         * holds premultiplied colour (floor_composite_over lays it on the floor) */
        glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        glDepthFunc(GL_EQUAL);
        glDepthMask(GL_FALSE);
        if (ret == 0) ret = flush_keep(s, v->proj, 0, bias, err);
        s->n = s->ni = s->nq = 0;
        glDisable(GL_POLYGON_OFFSET_FILL);
        glDepthFunc(GL_LEQUAL);
        glDepthMask(GL_TRUE);
        glDisable(GL_BLEND);
    }
    s->n = s->ni = s->nq = 0;   /* left over only after an error */
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_CULL_FACE);
    return ret;
nomem:
    s->n = s->ni = s->nq = 0;
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_CULL_FACE);
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "scene: out of memory for geometry");
}
