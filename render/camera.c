/* camera: see camera.h. */
#include "render/camera.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define CAM_PI 3.14159265358979323846

int cam_track_compute(const cam_track_desc *d, cam_track *out, mr_err *err)
{
    int ret = 0;
    double *px = NULL, *pz = NULL;
    if (!d || !out || !d->joints || d->nframes < 1 || d->njoints < 1 ||
        d->root < 0 || d->root >= d->njoints || !(d->src_fps > 0))
        return mr_err_set(err, MR_EARG, NULL, 0, "cam_track_compute: invalid description");
    memset(out, 0, sizeof *out);
    int n = d->nframes;
    out->n = n;
    out->x = malloc(sizeof(double) * (size_t)n);
    out->z = malloc(sizeof(double) * (size_t)n);
    px = malloc(sizeof(double) * (size_t)(n + 1));
    pz = malloc(sizeof(double) * (size_t)(n + 1));
    if (!out->x || !out->z || !px || !pz) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "cam_track_compute: out of memory");
        goto fail;
    }
    /* Prefix sums make every window O(1). */
    double sy = 0;
    px[0] = pz[0] = 0;
    for (int f = 0; f < n; f++) {
        const double *r = d->joints + ((size_t)f * (size_t)d->njoints + (size_t)d->root) * 3;
        px[f + 1] = px[f] + r[0];
        pz[f + 1] = pz[f] + r[2];
        sy += r[1];
    }
    out->y = d->height > 0 ? d->floor_y + d->height : sy / n;
    if (d->fixed) {
        for (int f = 0; f < n; f++) {
            out->x[f] = px[n] / n;
            out->z[f] = pz[n] / n;
        }
    } else {
        double win = d->window_s > 0 ? d->window_s : 1.0;
        int w = (int)lround(win * d->src_fps);
        for (int f = 0; f < n; f++) {
            /* Symmetric window, narrowed near the ends: a centred average
             * keeps a steady walk exactly, so the target never lags or
             * leads the figure (a one-sided window would, by half a window). */
            int h = w;
            if (h > f) h = f;
            if (h > n - 1 - f) h = n - 1 - f;
            int a = f - h, b = f + h;
            out->x[f] = (px[b + 1] - px[a]) / (b - a + 1);
            out->z[f] = (pz[b + 1] - pz[a]) / (b - a + 1);
        }
    }
    free(px);
    free(pz);
    return 0;
fail:
    free(px);
    free(pz);
    cam_track_free(out);
    return ret;
}

void cam_track_at(const cam_track *t, double s, double target[3])
{
    if (s < 0) s = 0;
    if (s > t->n - 1) s = t->n - 1;
    int i = (int)floor(s);
    if (i > t->n - 2) i = t->n - 2 < 0 ? 0 : t->n - 2;
    double a = s - i;
    int j = i + 1 < t->n ? i + 1 : i;
    target[0] = t->x[i] + a * (t->x[j] - t->x[i]);
    target[1] = t->y;
    target[2] = t->z[i] + a * (t->z[j] - t->z[i]);
}

void cam_track_free(cam_track *t)
{
    if (!t) return;
    free(t->x);
    free(t->z);
    memset(t, 0, sizeof *t);
}

static void normalize(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0) { v[0] /= l; v[1] /= l; v[2] /= l; }
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

void cam_look(const double target[3], double azimuth_deg, double elevation_deg,
              double distance_cm, double fov_deg, double aspect, cam_view *v)
{
    double az = azimuth_deg * CAM_PI / 180, el = elevation_deg * CAM_PI / 180;
    memset(v, 0, sizeof *v);
    for (int i = 0; i < 3; i++) v->target[i] = target[i];
    v->eye[0] = target[0] + distance_cm * cos(el) * sin(az);
    v->eye[1] = target[1] + distance_cm * sin(el);
    v->eye[2] = target[2] + distance_cm * cos(el) * cos(az);
    v->fov_deg = fov_deg;
    v->aspect = aspect;

    /* gluLookAt */
    double f[3] = { target[0] - v->eye[0], target[1] - v->eye[1], target[2] - v->eye[2] };
    normalize(f);
    double up[3] = { 0, 1, 0 };
    if (fabs(f[1]) > 0.999) { up[0] = 0; up[1] = 0; up[2] = -1; }
    double s[3], u[3];
    cross(f, up, s);
    normalize(s);
    cross(s, f, u);
    double *m = v->view;
    m[0] = s[0]; m[4] = s[1]; m[8] = s[2];
    m[1] = u[0]; m[5] = u[1]; m[9] = u[2];
    m[2] = -f[0]; m[6] = -f[1]; m[10] = -f[2];
    m[12] = -(s[0] * v->eye[0] + s[1] * v->eye[1] + s[2] * v->eye[2]);
    m[13] = -(u[0] * v->eye[0] + u[1] * v->eye[1] + u[2] * v->eye[2]);
    m[14] = (f[0] * v->eye[0] + f[1] * v->eye[1] + f[2] * v->eye[2]);
    m[15] = 1;

    /* gluPerspective; near/far scaled with the distance keep depth precision. */
    double zn = distance_cm * 0.05, zf = distance_cm * 30;
    double t = 1.0 / tan(fov_deg * CAM_PI / 360);
    double *p = v->proj;
    p[0] = t / aspect;
    p[5] = t;
    p[10] = (zf + zn) / (zn - zf);
    p[11] = -1;
    p[14] = 2 * zf * zn / (zn - zf);
}

void cam_shift(cam_view *v, double dx, double dy)
{
    /* P' = T * P: rows 0 and 1 gain dx, dy times row 3 (the w row). */
    for (int col = 0; col < 4; col++) {
        v->proj[col * 4 + 0] += dx * v->proj[col * 4 + 3];
        v->proj[col * 4 + 1] += dy * v->proj[col * 4 + 3];
    }
}

int cam_project(const cam_view *v, const double p[3], double vp_w, double vp_h,
                double *x, double *y)
{
    double e[4], c[4];
    const double *m = v->view, *q = v->proj;
    for (int i = 0; i < 4; i++)
        e[i] = m[i] * p[0] + m[4 + i] * p[1] + m[8 + i] * p[2] + m[12 + i];
    for (int i = 0; i < 4; i++)
        c[i] = q[i] * e[0] + q[4 + i] * e[1] + q[8 + i] * e[2] + q[12 + i] * e[3];
    if (!(c[3] > 1e-9)) return -1;
    double nx = c[0] / c[3], ny = c[1] / c[3];
    *x = (nx * 0.5 + 0.5) * vp_w;
    *y = (1 - (ny * 0.5 + 0.5)) * vp_h;
    return 0;
}

double cam_fit_distance(double radius_cm, double fov_deg, double aspect, double margin)
{
    double vf = fov_deg * CAM_PI / 180;
    double hf = 2 * atan(tan(vf / 2) * aspect);
    double f = vf < hf ? vf : hf;
    return radius_cm * margin / sin(f / 2);
}
