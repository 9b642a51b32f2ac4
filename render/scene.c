/* scene: see scene.h. */
#define GL_GLEXT_PROTOTYPES 1
#include "render/scene.h"
#include "render/gl.h"
#include "core/vec.h"

#include <GL/gl.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define SC_PI 3.14159265358979323846

const float scene_default_bg[3] = { 0.86f, 0.88f, 0.91f };
const float scene_shadow_rgb[3] = { 10 / 255.0f, 12 / 255.0f, 20 / 255.0f };

typedef struct vtx { float p[3]; uint8_t c[4]; } vtx;
/* A corner of an impostor quad (eye space): its position, the capsule's
 * end A and radius, its end B, and the base colour. */
typedef struct ivtx { float p[3]; float a[4]; float b[3]; uint8_t c[4]; } ivtx;
/* One capsule's quad while a figure's are sorted far to near. */
typedef struct capsule { double key; ivtx v[4]; } capsule;

struct scene {
    vtx *v;                 /* vertices being built (the GL shadow layer's blobs) */
    size_t n;
    int vcap;               /* capacities: elements, as vec_reserve keeps them */
    GLuint *ix;             /* triangle indices into v */
    size_t ni;
    int icap;
    ivtx *q;                /* impostor quads being built, 4 vertices each */
    size_t nq;              /* quads */
    int qcap;               /* vertices */
    GLuint *qix;            /* 6 indices per quad, filled for the first nqix quads */
    int qixcap;
    size_t nqix;
    capsule *caps;          /* one figure's quads before sorting */
    int capcap;
    size_t ncaps;
};

/* ---- geometry buffer ---------------------------------------------------- */

/* Room for more vertices and more_ix indices. */
static int reserve(scene *s, size_t more, size_t more_ix)
{
    if (s->n + more > INT_MAX || s->ni + more_ix > INT_MAX) return -1;
    if (vec_reserve(&s->v, &s->vcap, (int)(s->n + more), sizeof *s->v) < 0) return -1;
    return vec_reserve(&s->ix, &s->icap, (int)(s->ni + more_ix), sizeof *s->ix);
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

/* ---- capsule impostors --------------------------------------------------- */

/* Bones are capsules (a segment swept by a sphere), joints and heads
 * spheres, a sphere being a capsule whose two ends meet. Each is ray-cast
 * per pixel by one GLSL 1.20 shader on a quad facing the camera that holds
 * its silhouette: exact outline and depth at any size, lit per pixel, 2
 * triangles each (on llvmpipe, triangles were most of the figures' cost
 * when the tubes were meshes and the joints icospheres).
 *
 * Antialiasing is analytic: the shader knows how far the pixel's ray passes
 * from the surface, in pixels, and writes that coverage as alpha (a ramp one
 * pixel wide across the silhouette), which the blend lays over what was
 * drawn before. The parts of a figure are therefore drawn far to near
 * (sorted by depth), so each outline blends over what lies behind it. This
 * replaced 2x2 supersampling of the figures, which rasterised, read back
 * and averaged four times the pixels.
 *
 * Everything is in eye space (camera at the origin looking down -z): the
 * quads' corners, the ends A and B and the radius r; the modelview matrix
 * is not used. The light, fixed relative to the camera, is from the upper
 * left, in front. */
static const char *const IMP_VS =
    "#version 120\n"
    "attribute vec4 capA;\n"   /* end A, radius */
    "attribute vec3 capB;\n"   /* end B */
    "varying vec3 p, A, B; varying float r;\n"
    "void main() {\n"
    "  p = gl_Vertex.xyz; A = capA.xyz; r = capA.w; B = capB;\n"
    "  gl_FrontColor = gl_Color;\n"
    "  gl_Position = gl_ProjectionMatrix * gl_Vertex;\n"
    "}\n";
static const char *const IMP_FS =
    "#version 120\n"
    "varying vec3 p, A, B; varying float r;\n"
    "uniform vec2 zab;\n"    /* window depth = zab.x + zab.y / z_eye (perspective; plus a bias) */
    "uniform float pxk;\n"   /* a pixel's size at depth 1 (eye units); 0: hard edges, no coverage */
    "const vec3 L = vec3(-0.45, 0.65, 0.62) / 1.0039;\n"    /* |(-0.45, 0.65, 0.62)| */
    "const vec3 Hv = vec3(-0.45, 0.65, 1.6239) / 1.8065;\n" /* L + (0, 0, 1), normalised */
    "void main() {\n"
    "  vec3 d = normalize(p), u = B - A;\n"
    "  float uu = dot(u, u), du = dot(d, u), dA = dot(d, A);\n"
    /* where the ray t d comes nearest the axis A + s u, s in [0, 1] */
    "  float den = uu - du * du, s = 0.0;\n"
    "  if (uu > 1e-6) s = den > 1e-6 * uu ? clamp((dA * du - dot(u, A)) / den, 0.0, 1.0)\n"
    "                                   : (B.z > A.z ? 1.0 : 0.0);\n"
    "  float t = dA + s * du;\n"
    "  vec3 c = A + s * u, q = t * d - c;\n"
    "  float dist = length(q);\n"
    "  float cov = pxk > 0.0 ? clamp((r - dist) / (pxk * t) + 0.5, 0.0, 1.0) : (dist < r ? 1.0 : 0.0);\n"
    "  if (cov <= 0.0) discard;\n"
    /* Back along the ray to the surface, from the nearest approach q:
     * across the tube's side (s inside) the ray's part e across the axis
     * meets the round section, at a rounded end (s clamped, or a sphere)
     * the ray itself. Where the ray passes just outside (the outer half
     * of the ramp) g is 0: the outline. A tube's hit beyond its end lies
     * inside the larger joint sphere there, which hides it. */
    "  vec3 e = s > 0.0 && s < 1.0 ? d - (du / uu) * u : d;\n"
    "  float m = length(e), g = sqrt(max(r * r - dist * dist, 0.0));\n"
    "  e /= m;\n"
    "  vec3 n = normalize(q - g * e), h = (t - g / m) * d;\n"
    "  float df = max(dot(n, L), 0.0), sp = max(dot(n, Hv), 0.0), s4 = sp * sp;\n"
    "  s4 *= s4;\n"
    "  float s16 = s4 * s4;\n"
    "  s16 *= s16;\n"
    "  gl_FragColor = vec4(clamp(gl_Color.rgb * (0.38 + 0.68 * df) + s16 * s4 * 0.22, 0.0, 1.0),\n"
    "                      gl_Color.a * cov);\n"
    "  gl_FragDepth = clamp(zab.x + zab.y / h.z, 0.0, 1.0);\n"
    "}\n";

enum { ATTR_A = 1, ATTR_B = 2 };   /* not 0: gl_Vertex may alias it */

/* The program, made once per GL context (gl_generation) and shared by all
 * scenes, so llvmpipe compiles its variants once (video_prepare does it
 * ahead of the first video). It dies with its context. */
static struct { GLuint prog; GLint zab, pxk; int gen; } imp;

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
        if (!(ok = (sh[i] = glCreateShader(type[i])) != 0)) break;
        glShaderSource(sh[i], 1, &src[i], NULL);
        glCompileShader(sh[i]);
        glGetShaderiv(sh[i], GL_COMPILE_STATUS, &ok);
        if (!ok) glGetShaderInfoLog(sh[i], sizeof log, NULL, log);
        else glAttachShader(prog, sh[i]);
    }
    if (ok) {
        glBindAttribLocation(prog, ATTR_A, "capA");
        glBindAttribLocation(prog, ATTR_B, "capB");
        glLinkProgram(prog);
        glGetProgramiv(prog, GL_LINK_STATUS, &ok);
        if (!ok) glGetProgramInfoLog(prog, sizeof log, NULL, log);
    }
    for (int i = 0; i < 2; i++)
        if (sh[i]) glDeleteShader(sh[i]);   /* freed with the program */
    /* GL_OUT_OF_MEMORY (or a failed glCreate*) is not a shader that does not build */
    int ret = gl_check(err, "while building the figure shader");
    if (ret == 0 && !ok)
        ret = mr_err_set(err, MR_EGL, NULL, 0, "the figure shader does not build: %s",
                         *log ? log : "no program or shader object");
    if (ret < 0) {
        if (prog) glDeleteProgram(prog);
        return ret;
    }
    imp.prog = prog;
    imp.zab = glGetUniformLocation(prog, "zab");
    imp.pxk = glGetUniformLocation(prog, "pxk");
    imp.gen = gl_generation();
    return 0;
}

/* Room for more quads (and their indices, two triangles each). */
static int reserve_quads(scene *s, size_t more)
{
    if (s->nq + more > INT_MAX / 6) return -1;
    int need = (int)(s->nq + more);
    if (vec_reserve(&s->q, &s->qcap, 4 * need, sizeof *s->q) < 0 ||
        vec_reserve(&s->qix, &s->qixcap, 6 * need, sizeof *s->qix) < 0 ||
        vec_reserve(&s->caps, &s->capcap, need, sizeof *s->caps) < 0)
        return -1;
    for (; s->nqix < (size_t)need; s->nqix++) {
        static const GLuint t[6] = { 0, 1, 2, 0, 2, 3 };
        for (int k = 0; k < 6; k++) s->qix[6 * s->nqix + k] = (GLuint)(4 * s->nqix + t[k]);
    }
    return 0;
}

/* Draws the blobs and quads built so far with view v; keep → leave them for
 * a second pass. bias: added to the quads' window depth (polygon offset
 * does not reach a depth the shader writes). pxk: as the shader's. */
static int flush_keep(scene *s, const cam_view *v, int keep, double bias, double pxk, mr_err *err)
{
    int ret = 0;
    const double *proj = v->proj;
    if (s->ni) {
        glVertexPointer(3, GL_FLOAT, sizeof(vtx), s->v[0].p);
        glColorPointer(4, GL_UNSIGNED_BYTE, sizeof(vtx), s->v[0].c);
        glDrawElements(GL_TRIANGLES, (GLsizei)s->ni, GL_UNSIGNED_INT, s->ix);
    }
    if (s->nq && (ret = imp_program(err)) == 0) {
        glUseProgram(imp.prog);
        /* window depth = 0.5 - 0.5 P[10] - 0.5 P[14] / z_eye */
        glUniform2f(imp.zab, (GLfloat)(0.5 - 0.5 * proj[10] + bias), (GLfloat)(-0.5 * proj[14]));
        glUniform1f(imp.pxk, (GLfloat)pxk);
        glEnableVertexAttribArray(ATTR_A);
        glEnableVertexAttribArray(ATTR_B);
        glVertexPointer(3, GL_FLOAT, sizeof(ivtx), s->q[0].p);
        glColorPointer(4, GL_UNSIGNED_BYTE, sizeof(ivtx), s->q[0].c);
        glVertexAttribPointer(ATTR_A, 4, GL_FLOAT, GL_FALSE, sizeof(ivtx), s->q[0].a);
        glVertexAttribPointer(ATTR_B, 3, GL_FLOAT, GL_FALSE, sizeof(ivtx), s->q[0].b);
        glDrawElements(GL_TRIANGLES, (GLsizei)(6 * s->nq), GL_UNSIGNED_INT, s->qix);
        glDisableVertexAttribArray(ATTR_A);
        glDisableVertexAttribArray(ATTR_B);
        glUseProgram(0);
    }
    if (!keep) s->n = s->ni = s->nq = 0;
    return ret;
}

static int flush(scene *s, const cam_view *v, double pxk, mr_err *err) { return flush_keep(s, v, 0, 0, pxk, err); }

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
    free(s->caps);
    free(s);
}

/* ---- figures ------------------------------------------------------------ */

/* The view, for the impostor quads: eye-space transform (column-major),
 * the near plane, and a pixel's size at depth 1 in the image plane
 * (x / depth, y / depth). */
typedef struct eyecam { const double *m; double znear, px; } eyecam;

static void to_eye(const eyecam *E, const double p[3], double e[3])
{
    const double *m = E->m;
    for (int i = 0; i < 3; i++) e[i] = m[i] * p[0] + m[4 + i] * p[1] + m[8 + i] * p[2] + m[12 + i];
}

/* The image-plane disc (centre, radius) that holds a sphere's perspective
 * silhouette; -1 when the sphere is too near the camera or too far aside. */
static int sphere_disc(const double c[3], double r, double uv[2], double *R)
{
    double D = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), dz = -c[2];
    if (!(D > 1.01 * r) || !(dz > 1.01 * r)) return -1;
    double th = acos(fmin(1, dz / D)), al = asin(r / D);
    if (th + al > 1.5) return -1;
    uv[0] = c[0] / dz;
    uv[1] = c[1] / dz;
    /* the far edge of the silhouette, radially from the centre's image */
    *R = (tan(th + al) - tan(th)) * 1.01 + 1e-4;
    return 0;
}

/* Adds the capsule a-b (eye space) of radius r to the figure's list; a
 * sphere when b is a itself (the same array). Its quad is the image-plane
 * rectangle around the two end discs (with a pixel and a half of room for
 * the antialiasing ramp), placed at the capsule's nearest depth; a bone's
 * stops at the joints' centres, its rounded ends being inside the larger
 * joint spheres. Left out when too near. */
static void add_capsule(scene *s, const eyecam *E, const double a[3], const double b[3], double r,
                        const uint8_t col[4])
{
    int sphere = a == b;
    double ua[2], ub[2], Ra, Rb;
    if (sphere_disc(a, r, ua, &Ra) < 0) return;
    if (sphere) {
        memcpy(ub, ua, sizeof ub);
        Rb = Ra;
    } else if (sphere_disc(b, r, ub, &Rb) < 0) {
        return;
    }
    double D = fmin(-a[2], -b[2]) - r;   /* the quad's depth: in front of the capsule */
    if (!(D > 1.01 * E->znear)) return;
    double R = fmax(Ra, Rb) + 1.5 * E->px, Rt = sphere ? R : 0;
    double t[2] = { ub[0] - ua[0], ub[1] - ua[1] }, tl = hypot(t[0], t[1]);
    if (tl > 1e-9) { t[0] /= tl; t[1] /= tl; } else { t[0] = 1; t[1] = 0; }
    double n[2] = { -t[1], t[0] };
    double cu[4][2];
    for (int k = 0; k < 2; k++) {
        cu[0][k] = ua[k] - Rt * t[k] - R * n[k];
        cu[1][k] = ub[k] + Rt * t[k] - R * n[k];
        cu[2][k] = ub[k] + Rt * t[k] + R * n[k];
        cu[3][k] = ua[k] - Rt * t[k] + R * n[k];
    }
    capsule *c = &s->caps[s->ncaps++];
    c->key = -(a[2] + b[2]);   /* twice the middle's depth: the larger, the earlier drawn */
    for (int i = 0; i < 4; i++) {
        ivtx *q = &c->v[i];
        q->p[0] = (float)(cu[i][0] * D);
        q->p[1] = (float)(cu[i][1] * D);
        q->p[2] = (float)-D;
        for (int k = 0; k < 3; k++) {
            q->a[k] = (float)a[k];
            q->b[k] = (float)b[k];
        }
        q->a[3] = (float)r;
        memcpy(q->c, col, 4);
    }
}

static int far_first(const void *x, const void *y)
{
    double a = ((const capsule *)x)->key, b = ((const capsule *)y)->key;
    return a > b ? -1 : a < b;
}

/* Adds figure f's bones and joints, far to near, as impostor quads. */
static int add_figure(scene *s, const eyecam *E, const scene_figure *f)
{
    double H = f->scale_cm > 0 ? f->scale_cm : 170;
    double rb = 0.021 * H, rj = 0.026 * H, rh = 0.062 * H;
    if (reserve_quads(s, 2 * (size_t)f->njoints) < 0) return -1;
    uint8_t col[4];
    s->ncaps = 0;
    for (int j = 0; j < f->njoints; j++) {
        /* joint j and the bone to it in the joint's colour, else the figure's */
        for (int k = 0; k < 4; k++) {
            double v = (k < 3 && f->joint_rgb ? f->joint_rgb[3 * j + k] : f->rgba[k]) * 255 + 0.5;
            col[k] = (uint8_t)(v >= 255 ? 255 : v <= 0 ? 0 : v);
        }
        double pj[3];
        to_eye(E, f->joints + 3 * (size_t)j, pj);
        int p = f->parent ? f->parent[j] : -1;
        if (p >= 0 && p < f->njoints) {
            double pp[3];
            to_eye(E, f->joints + 3 * (size_t)p, pp);
            add_capsule(s, E, pp, pj, rb, col);
        }
        add_capsule(s, E, pj, pj, j == f->head_joint ? rh : rj, col);
    }
    qsort(s->caps, s->ncaps, sizeof *s->caps, far_first);
    for (size_t i = 0; i < s->ncaps; i++) memcpy(&s->q[4 * s->nq++], s->caps[i].v, sizeof s->caps[i].v);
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
    out[n++] = (scene_blob){ cx, cz, 0.28 * H, SCENE_BODY_SHADOW * (1 - fmin(1, fmax(0, lift) / (0.5 * H))) };
    /* Contact darkening under joints near the floor. */
    double reach = 0.22 * H;
    for (int j = 0; j < f->njoints; j++) {
        double h = f->joints[3 * j + 1] - fy;
        if (h > reach) continue;
        double k = 1 - fmax(0, h) / reach;
        out[n++] = (scene_blob){ f->joints[3 * j], f->joints[3 * j + 2], 0.07 * H * (1.6 - 0.6 * k),
                                   SCENE_CONTACT_SHADOW * k };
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
    glDisable(GL_CULL_FACE);
    glShadeModel(GL_SMOOTH);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_TRUE);
    /* alpha accumulates as coverage, so a frame cleared to transparent
     * holds premultiplied colour (floor_composite_over lays it on the floor) */
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

    /* near plane from the projection: P[14] / (P[10] - 1) */
    eyecam E = { .m = v->view, .znear = v->proj[14] / (v->proj[10] - 1), .px = 2 / (v->proj[5] * p->vp[3]) };
    double pxk = p->no_antialias ? 0 : E.px;
    int ret = 0;

    if ((layers & SCENE_SHADOW) && !p->no_shadow && p->fig.joints) {
        glDepthMask(GL_FALSE);
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(-1, -2);
        if (add_shadow(s, &p->fig, p->floor_y) < 0) goto nomem;
        ret = flush(s, v, pxk, err);
        glDisable(GL_POLYGON_OFFSET_FILL);
        glDepthMask(GL_TRUE);
    }
    if ((layers & SCENE_FIGURES) && p->fig.joints) {
        if (add_figure(s, &E, &p->fig) < 0) goto nomem;
        if (ret == 0) ret = flush(s, v, pxk, err);
    }
    if (ret == 0 && (layers & SCENE_FIGURES) && p->ghost.joints) {
        /* Depth pre-pass, then blend only the front-most surface, once.
         * Both passes are pushed slightly back, so where the ghost
         * coincides with the opaque figure (a perfect reconstruction) the
         * figure stays on top instead of being tinted all over: by ~0.15
         * cm (window depth grows by about near / distance^2 per cm, near
         * = 0.05 distance; camera.c). */
        double dist = 0;
        for (int k = 0; k < 3; k++) dist += (v->eye[k] - v->target[k]) * (v->eye[k] - v->target[k]);
        double bias = 0.15 * 0.05 / sqrt(dist);
        if (add_figure(s, &E, &p->ghost) < 0) goto nomem;
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glDepthFunc(GL_LESS);
        ret = flush_keep(s, v, 1, bias, pxk, err);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glDepthFunc(GL_EQUAL);
        glDepthMask(GL_FALSE);
        if (ret == 0) ret = flush_keep(s, v, 0, bias, pxk, err);
        glDepthFunc(GL_LEQUAL);
        glDepthMask(GL_TRUE);
    }
    s->n = s->ni = s->nq = 0;   /* left over only after an error */
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    return ret;
nomem:
    s->n = s->ni = s->nq = 0;
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    return mr_err_set(err, MR_ENOMEM, NULL, 0, "scene: out of memory for geometry");
}
