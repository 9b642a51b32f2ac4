/* skel: skeleton bookkeeping and forward kinematics (see skel.h for the
 * Acclaim and BVH conventions). Matrices are row-major 3x3 here: they are
 * tiny, local to this module, and never handed to LAPACK. */
#include "model/skel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/lex.h"
#include "core/vec.h"

#define DEG2RAD (3.14159265358979323846 / 180.0)

static void mat_identity(double m[9])
{
    memset(m, 0, 9 * sizeof(double));
    m[0] = m[4] = m[8] = 1.0;
}

/* c = a * b (c may not alias a or b) */
static void mat_mul(const double a[9], const double b[9], double c[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

static void mat_vec(const double m[9], const double v[3], double out[3])
{
    out[0] = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
    out[1] = m[3] * v[0] + m[4] * v[1] + m[5] * v[2];
    out[2] = m[6] * v[0] + m[7] * v[1] + m[8] * v[2];
}

/* Rotation about axis a (0=x,1=y,2=z) by deg degrees. */
static void mat_axis(int a, double deg, double m[9])
{
    double r = deg * DEG2RAD, c = cos(r), s = sin(r);
    mat_identity(m);
    switch (a) {
    case 0:
        m[4] = c; m[5] = -s; m[7] = s; m[8] = c;
        break;
    case 1:
        m[0] = c; m[2] = s; m[6] = -s; m[8] = c;
        break;
    default:
        m[0] = c; m[1] = -s; m[3] = s; m[4] = c;
        break;
    }
}

/* m = R * m (pre-multiply: the new rotation is applied after m) */
static void mat_premul_axis(int a, double deg, double m[9])
{
    double r[9], t[9];
    mat_axis(a, deg, r);
    mat_mul(r, m, t);
    memcpy(m, t, sizeof t);
}

/* m = m * R (post-multiply: the new rotation is applied before m) */
static void mat_postmul_axis(int a, double deg, double m[9])
{
    double r[9], t[9];
    mat_axis(a, deg, r);
    mat_mul(m, r, t);
    memcpy(m, t, sizeof t);
}

void skel_euler(const double deg[3], const int order[3], double R[9])
{
    mat_identity(R);
    for (int k = 0; k < 3; k++)
        mat_premul_axis(order[k], deg[k], R);
}

int skel_dof_is_rotation(mr_dof d)
{
    return d == MR_RX || d == MR_RY || d == MR_RZ;
}

static const char *const dof_names[] = {"rx", "ry", "rz", "tx", "ty", "tz", "l"};

const char *skel_dof_name(mr_dof d)
{
    if ((int)d < 0 || (int)d > 6)
        return "?";
    return dof_names[d];
}

int skel_dof_parse(const char *ws, const char *we)
{
    return lex_find(ws, we, dof_names, 7);
}

int skel_order_parse(const char *ws, const char *we, int order[3])
{
    int seen = 0;
    if (we - ws != 3)
        return -1;
    for (int i = 0; i < 3; i++) {
        char c = ws[i];
        if (c >= 'a' && c <= 'z')
            c = (char)(c - 32);
        if (c < 'X' || c > 'Z')
            return -1;
        order[i] = c - 'X';
        if (seen & (1 << order[i]))
            return -1;
        seen |= 1 << order[i];
    }
    return 0;
}

int skel_find_bone(const mr_skel *s, const char *name)
{
    if (!s || !name)
        return -1;
    for (int i = 0; i < s->nbones; i++)
        if (s->bones[i].name && strcmp(s->bones[i].name, name) == 0)
            return i;
    return -1;
}

int skel_dof_index(const mr_skel *s, int b, mr_dof d)
{
    if (!s || b < 0 || b >= s->nbones)
        return -1;
    const mr_bone *bn = &s->bones[b];
    for (int k = 0; k < bn->ndof; k++)
        if (bn->dof[k] == d)
            return bn->dof_offset + k;
    return -1;
}

int skel_bone_push(mr_bone **bones, int *n, int *cap)
{
    if (vec_reserve(bones, cap, *n + 1, sizeof **bones) < 0)
        return MR_ENOMEM;
    mr_bone *b = &(*bones)[*n];
    memset(b, 0, sizeof *b);
    b->parent = -1;
    b->axis_order[0] = 0;
    b->axis_order[1] = 1;
    b->axis_order[2] = 2;
    return (*n)++;
}

int skel_bone_lookup(const mr_bone *bones, int n, const char *name, size_t len)
{
    for (int i = 0; i < n; i++)
        if (bones[i].name && strlen(bones[i].name) == len && memcmp(bones[i].name, name, len) == 0)
            return i;
    return -1;
}

/* The pass of the old algorithm in which bone i would be placed (see
 * skel_sort_bones in skel.h), into pass[i], for every bone at once in
 * O(n): the root is placed first (pass 1); a bone goes in its parent's
 * pass when the parent comes before it in the array, else in the pass
 * after. Bones whose parent chain never reaches the root get -2. Each
 * chain is walked once, with the unresolved bones on stack. */
static void bone_passes(const mr_bone *bones, int n, int *pass, int *stack)
{
    pass[0] = 1;
    for (int i = 1; i < n; i++) {
        int top = 0, j = i;
        while (pass[j] == 0) {
            pass[j] = -1; /* on this walk: meeting it again is a cycle */
            stack[top++] = j;
            j = bones[j].parent;
        }
        int p = pass[j] > 0 ? pass[j] : -2;
        while (top > 0) {
            int b = stack[--top];
            if (p > 0)
                p += bones[b].parent > b;
            pass[b] = p;
        }
    }
}

int skel_sort_bones(mr_bone *bones, int n, int *bad)
{
    int ret = 0;
    int *pass = calloc((size_t)n + 2, sizeof(int));
    int *stack = malloc(sizeof(int) * (size_t)n);
    int *start = calloc((size_t)n + 2, sizeof(int));
    int *order = malloc(sizeof(int) * (size_t)n);
    int *newidx = malloc(sizeof(int) * (size_t)n);
    mr_bone *tmp = malloc(sizeof(mr_bone) * (size_t)n);
    if (!pass || !stack || !start || !order || !newidx || !tmp) {
        ret = MR_ENOMEM;
        goto done;
    }
    bone_passes(bones, n, pass, stack);
    for (int i = 1; i < n; i++)
        if (pass[i] < 0) {
            *bad = i;
            ret = MR_ESKEL;
            goto done;
        }
    /* by pass, then by input index (a counting sort: passes are 1..n) */
    for (int i = 0; i < n; i++)
        start[pass[i] + 1]++;
    for (int p = 1; p <= n + 1; p++)
        start[p] += start[p - 1];
    for (int i = 0; i < n; i++)
        order[start[pass[i]]++] = i;
    for (int j = 0; j < n; j++)
        newidx[order[j]] = j;
    for (int j = 0; j < n; j++) {
        tmp[j] = bones[order[j]];
        if (j > 0)
            tmp[j].parent = newidx[tmp[j].parent];
    }
    memcpy(bones, tmp, sizeof(mr_bone) * (size_t)n);
done:
    free(pass);
    free(stack);
    free(start);
    free(order);
    free(newidx);
    free(tmp);
    return ret;
}

int skel_finalize(mr_skel *s, const char *name, mr_err *err)
{
    int off = 0;
    if (!s || s->nbones < 1 || !s->bones)
        return mr_err_set(err, MR_ESKEL, name, 0, "skeleton has no root");
    for (int i = 0; i < s->nbones; i++) {
        mr_bone *b = &s->bones[i];
        if (i == 0 && b->parent != -1)
            return mr_err_set(err, MR_ESKEL, name, 0, "first bone '%s' is not the root", b->name);
        if (i > 0 && (b->parent < 0 || b->parent >= i))
            return mr_err_set(err, MR_ESKEL, name, 0,
                              "bone '%s' does not come after its parent", b->name);
        if (b->ndof < 0 || b->ndof > 7)
            return mr_err_set(err, MR_ESKEL, name, 0, "bone '%s' has %d DOFs", b->name, b->ndof);
        b->dof_offset = off;
        off += b->ndof;
        if (s->bvh) {
            mat_identity(b->C);
        } else {
            skel_euler(b->axis, b->axis_order, b->C);
        }
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                b->Cinv[3 * r + c] = b->C[3 * c + r];
    }
    s->ndof = off;
    return 0;
}

/* A bone's motion from its DOF values v: the rotation M (Acclaim: first
 * listed applied first; BVH: last listed applied first), the translation t
 * (has_t: which components have a channel) and the extra length of an `l`
 * DOF. */
typedef struct bone_motion {
    double M[9], t[3], extra_len;
    int has_t[3];
} bone_motion;

static void motion_of(const mr_bone *b, const double *v, int bvh, bone_motion *bm)
{
    mat_identity(bm->M);
    bm->extra_len = 0;
    for (int a = 0; a < 3; a++) {
        bm->t[a] = 0;
        bm->has_t[a] = 0;
    }
    for (int k = 0; k < b->ndof; k++) {
        mr_dof d = b->dof[k];
        if (d <= MR_RZ) {
            if (bvh)
                mat_postmul_axis((int)d, v[k], bm->M);
            else
                mat_premul_axis((int)d, v[k], bm->M);
        } else if (d == MR_L) {
            bm->extra_len += v[k];
        } else {
            bm->t[d - MR_TX] = v[k];
            bm->has_t[d - MR_TX] = 1;
        }
    }
}

/* BVH joint i: W_i = W_parent * M, pos_i = pos_parent + W_parent * (offset + t). */
static void fk_bvh_bone(const mr_skel *s, int i, const bone_motion *bm, double *W, double *pos)
{
    const mr_bone *b = &s->bones[i];
    double *Wi = W + 9 * i, *pi = pos + 3 * i, off[3], o[3];
    for (int a = 0; a < 3; a++)
        off[a] = b->dir[a] * b->length + bm->t[a];
    if (b->parent < 0) {
        memcpy(Wi, bm->M, sizeof bm->M);
        memcpy(o, off, sizeof o);
        for (int a = 0; a < 3; a++)
            pi[a] = o[a];
        return;
    }
    const double *Wp = W + 9 * b->parent, *pp = pos + 3 * b->parent;
    mat_mul(Wp, bm->M, Wi);
    mat_vec(Wp, off, o);
    for (int a = 0; a < 3; a++)
        pi[a] = pp[a] + o[a];
}

/* Acclaim bone i: W_i = W_parent * C M C^-1; its end point is its start
 * plus W_i * dir * (length + l), the start being the parent's end moved by
 * W_parent * C * t (the root: its position channels, else :root position). */
static void fk_acclaim_bone(const mr_skel *s, int i, const bone_motion *bm, double *W, double *pos)
{
    const mr_bone *b = &s->bones[i];
    double *Wi = W + 9 * i, *pi = pos + 3 * i;
    double CM[9], L[9], bv[3], o[3], start[3];
    double len = b->length + bm->extra_len;
    mat_mul(b->C, bm->M, CM);
    mat_mul(CM, b->Cinv, L);
    if (b->parent < 0) {
        memcpy(Wi, L, sizeof L);
        for (int a = 0; a < 3; a++)
            pi[a] = bm->has_t[a] ? bm->t[a] : s->root_position[a];
        if (len != 0) {
            for (int a = 0; a < 3; a++)
                bv[a] = b->dir[a] * len;
            mat_vec(Wi, bv, o);
            for (int a = 0; a < 3; a++)
                pi[a] += o[a];
        }
        return;
    }
    const double *Wp = W + 9 * b->parent, *pp = pos + 3 * b->parent;
    mat_mul(Wp, L, Wi);
    memcpy(start, pp, sizeof start);
    if (bm->has_t[0] || bm->has_t[1] || bm->has_t[2]) {
        double ct[3], wt[3];
        mat_vec(b->C, bm->t, ct);
        mat_vec(Wp, ct, wt);
        for (int a = 0; a < 3; a++)
            start[a] += wt[a];
    }
    for (int a = 0; a < 3; a++)
        bv[a] = b->dir[a] * len;
    mat_vec(Wi, bv, o);
    for (int a = 0; a < 3; a++)
        pi[a] = start[a] + o[a];
}

int skel_fk_rot(const mr_skel *s, const double *frame, double *pos, double *rot)
{
    if (!s || !frame || !pos)
        return MR_EARG;
    /* World rotations are kept in rot when given, else in a small stack
     * buffer per bone chain: we need W_parent for every bone, so store all. */
    double local_buf[9 * 64];
    double *W = rot;
    double *heap = NULL;
    if (!W) {
        if (s->nbones <= 64) {
            W = local_buf;
        } else {
            heap = malloc(sizeof(double) * 9 * (size_t)s->nbones);
            if (!heap)
                return MR_ENOMEM;
            W = heap;
        }
    }
    for (int i = 0; i < s->nbones; i++) {
        bone_motion bm;
        motion_of(&s->bones[i], frame + s->bones[i].dof_offset, s->bvh, &bm);
        if (s->bvh)
            fk_bvh_bone(s, i, &bm, W, pos);
        else
            fk_acclaim_bone(s, i, &bm, W, pos);
    }
    /* Scale to centimetres at the end: parents' positions are used in
     * length units above. */
    for (int i = 0; i < 3 * s->nbones; i++)
        pos[i] *= s->cm_per_unit;
    free(heap);
    return 0;
}

int skel_fk(const mr_skel *s, const double *frame, double *pos)
{
    return skel_fk_rot(s, frame, pos, NULL);
}

void skel_destroy(mr_skel *s)
{
    if (!s)
        return;
    for (int i = 0; i < s->nbones; i++)
        free(s->bones[i].name);
    free(s->bones);
    free(s->name);
    free(s->version);
    free(s->asf_name);
    free(s->documentation);
    free(s);
}
