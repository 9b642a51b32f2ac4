/* bvh_write: a motion on a BVH skeleton back to BVH text (see bvh.h,
 * "Writing"): the hierarchy walked depth-first without recursion, then the
 * frames with the values in the hierarchy's joint order. */
#include "model/bvh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/lex.h"

/* mr_dof -> BVH channel name (MR_RX..MR_TZ; MR_L has none). */
static const char *const chan_names[] = {"Xrotation", "Yrotation", "Zrotation",
                                         "Xposition", "Yposition", "Zposition"};

/* The tree as first-child / next-sibling links, children in index order. */
typedef struct tree {
    int *child, *sib;
} tree;

static int tree_make(const mr_skel *s, tree *t)
{
    t->child = malloc(sizeof *t->child * (size_t)s->nbones);
    t->sib = malloc(sizeof *t->sib * (size_t)s->nbones);
    if (!t->child || !t->sib)
        return MR_ENOMEM;
    for (int i = 0; i < s->nbones; i++)
        t->child[i] = t->sib[i] = -1;
    for (int i = s->nbones - 1; i > 0; i--) {
        int p = s->bones[i].parent;
        if (p < 0 || p >= i)
            return MR_ESKEL;
        t->sib[i] = t->child[p];
        t->child[p] = i;
    }
    return 0;
}

/* 1 when bone b is written as its parent's End Site. */
static int is_end_site(const mr_skel *s, const tree *t, int b)
{
    const mr_bone *bn = &s->bones[b];
    if (b == 0 || bn->ndof || t->child[b] >= 0)
        return 0;
    const char *pn = s->bones[bn->parent].name;
    size_t pl = strlen(pn);
    return !strncmp(bn->name, pn, pl) && !strcmp(bn->name + pl, "_End");
}

static void indent(FILE *f, int depth)
{
    for (int i = 0; i < depth && i < BVH_MAX_INDENT; i++)
        fputc('\t', f);
}

/* One number with a space before it. */
static void put_num(FILE *f, double v, int first)
{
    char num[40];
    lex_format_double(num, sizeof num, v, BVH_DIGITS);
    fprintf(f, first ? "%s" : " %s", num);
}

/* "ROOT/JOINT name {" (or "End Site {"), OFFSET and CHANNELS of bone b. */
static int open_bone(FILE *f, const mr_skel *s, const tree *t, int b, int depth, mr_err *err,
                     const char *name)
{
    const mr_bone *bn = &s->bones[b];
    int end = is_end_site(s, t, b);
    indent(f, depth);
    if (end)
        fprintf(f, "End Site\n");
    else
        fprintf(f, "%s %s\n", b == 0 ? "ROOT" : "JOINT", bn->name);
    indent(f, depth);
    fprintf(f, "{\n");
    indent(f, depth + 1);
    fprintf(f, "OFFSET");
    for (int a = 0; a < 3; a++) {
        double o = bn->dir[a] * bn->length;
        if (!isfinite(o))
            return mr_err_set(err, MR_ENONFINITE, name, 0, "joint '%s': OFFSET is not finite",
                              bn->name);
        put_num(f, o, 0);
    }
    fprintf(f, "\n");
    if (end)
        return 0;
    indent(f, depth + 1);
    fprintf(f, "CHANNELS %d", bn->ndof);
    for (int k = 0; k < bn->ndof; k++) {
        if (bn->dof[k] > MR_TZ)
            return mr_err_set(err, MR_ESKEL, name, 0, "joint '%s' has a DOF BVH cannot write",
                              bn->name);
        fprintf(f, " %s", chan_names[bn->dof[k]]);
    }
    fprintf(f, "\n");
    return 0;
}

/* The HIERARCHY block; the bones with channels, in written order, into ord
 * (*nord of them). */
static int write_hierarchy(FILE *f, const mr_skel *s, const tree *t, int *ord, int *nord,
                           mr_err *err, const char *name)
{
    int b = 0, depth = 0, seen = 0, ret;
    *nord = 0;
    fprintf(f, "HIERARCHY\n");
    for (;;) {
        if ((ret = open_bone(f, s, t, b, depth, err, name)) < 0)
            return ret;
        seen++;
        if (s->bones[b].ndof)
            ord[(*nord)++] = b;
        if (t->child[b] >= 0) {
            b = t->child[b];
            depth++;
            continue;
        }
        for (;;) { /* close b and every ancestor whose children are done */
            indent(f, depth);
            fprintf(f, "}\n");
            if (b == 0)
                return seen == s->nbones ? 0
                                         : mr_err_set(err, MR_ESKEL, name, 0,
                                                      "%d bones are not below the root",
                                                      s->nbones - seen);
            if (t->sib[b] >= 0) {
                b = t->sib[b];
                break;
            }
            b = s->bones[b].parent;
            depth--;
        }
    }
}

/* MOTION, Frames:, Frame Time: and the frames. */
static int write_frames(FILE *f, const mr_motion *m, const int *ord, int nord, mr_err *err,
                        const char *name)
{
    const mr_skel *s = m->skel;
    fprintf(f, "MOTION\nFrames: %d\nFrame Time:", m->nframes);
    put_num(f, 1.0 / m->fps, 0);
    fprintf(f, "\n");
    for (int fr = 0; fr < m->nframes; fr++) {
        const double *v = m->data + (size_t)fr * s->ndof;
        int first = 1;
        for (int o = 0; o < nord; o++) {
            const mr_bone *bn = &s->bones[ord[o]];
            for (int k = 0; k < bn->ndof; k++) {
                double x = v[bn->dof_offset + k];
                if (!isfinite(x))
                    return mr_err_set(err, MR_ENONFINITE, name, 0,
                                      "frame %d joint '%s' value %d is not finite", fr + 1,
                                      bn->name, k + 1);
                put_num(f, x, first);
                first = 0;
            }
        }
        fprintf(f, "\n");
    }
    return 0;
}

int bvh_format(const mr_motion *m, char **buf, size_t *len, mr_err *err)
{
    if (buf)
        *buf = NULL;
    if (len)
        *len = 0;
    if (!m || !m->skel || !buf || !len || (m->nframes > 0 && !m->data) || !(m->fps > 0))
        return mr_err_set(err, MR_EARG, NULL, 0, "bvh_format: NULL argument");
    const mr_skel *s = m->skel;
    const char *name = m->name ? m->name : "<bvh>";
    if (!s->bvh || s->nbones < 1)
        return mr_err_set(err, MR_ESKEL, name, 0, "motion '%s' is not on a BVH skeleton; BVH "
                          "output needs one (write AMC for an ASF skeleton)", name);
    if (m->nframes < 1)
        return mr_err_set(err, MR_EEMPTY, name, 0, "motion '%s' has no frames", name);
    tree t = {0};
    int *ord = malloc(sizeof *ord * (size_t)s->nbones), nord = 0;
    char *b = NULL;
    size_t n = 0;
    FILE *f = NULL;
    int ret = ord ? tree_make(s, &t) : MR_ENOMEM;
    if (ret == MR_ESKEL)
        ret = mr_err_set(err, ret, name, 0, "a bone comes before its parent");
    else if (ret == 0 && !(f = open_memstream(&b, &n)))
        ret = MR_ENOMEM;
    if (ret == 0 && (ret = write_hierarchy(f, s, &t, ord, &nord, err, name)) == 0)
        ret = write_frames(f, m, ord, nord, err, name);
    if (f && (fclose(f) != 0 || !b) && ret == 0)
        ret = MR_ENOMEM;
    if (ret == MR_ENOMEM)
        mr_err_set(err, ret, name, 0, "out of memory formatting BVH");
    free(ord);
    free(t.child);
    free(t.sib);
    if (ret < 0) {
        free(b);
        return ret;
    }
    *buf = b;
    *len = n;
    return 0;
}

int bvh_save(const char *path, const mr_motion *m, mr_err *err)
{
    char *buf = NULL;
    size_t len = 0;
    int ret = bvh_format(m, &buf, &len, err);
    if (ret < 0)
        return ret;
    ret = fio_write_atomic(path, buf, len, err);
    free(buf);
    return ret;
}
