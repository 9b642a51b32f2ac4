/* part: what one shard of a sharded run (`mocaprender --shard K/N`) leaves
 * in its part folder for the merge (app/merge.h): part.tsv, the rows its
 * units produced with every number as the run computed it, and the
 * folder's manifest.json (app/manifest.h: the config's and the inputs'
 * SHA-256, the tool's version, each file's SHA-256).
 *
 * part.tsv is text, one record a line, fields separated by tabs:
 *
 *     mocaprender-part-2
 *     shard   K  N                       this folder is shard K of N
 *     units   TOTAL  i j ...             the config's unit count, this part's units
 *     seconds S                          the shard's analysis time
 *     study   enc method dim fold motion frames ang pos mpjpe sigma
 *             sigma_scale neighbors k ridge sigma_used time_s
 *             inducing iterations                                 (a study row)
 *     result  method dim fold motion ang pos mpjpe fit_s evr      (a single run's row)
 *     features D                         a single run's feature count
 *     panel   p src dim err ang          a video panel this part reconstructed: its
 *                                        joint positions in part/panel-<src>.f64
 *                                        (src = p, or an earlier panel showing the
 *                                        same reconstruction)
 *
 * Numbers are written with 17 significant digits, so reading gives back
 * the very doubles written (and the merge's tables the same bytes as a
 * single run's); a method is its index in the config (baselines -1..-3),
 * a motion its name, which must be one of the config's.
 *
 *     part p = { .k = 0, .n = 4, .units = ids, .nunits = n, .study = rows };
 *     part_write(dir, &cfg, &p, &err);
 *     part q; part_read(dir, "out/x.shards/0-of-4", &cfg, &q, &err); ... part_free(&q);
 *
 * Errors: part_read: MR_ECONFIG at "<shown>/part.tsv:LINE" for a file that
 * is not a part of this config; MR_ENOENT when it is missing; MR_ENOMEM.
 */
#ifndef MR_PART_H
#define MR_PART_H

#include "core/err.h"
#include "app/cfg.h"
#include "app/results.h"
#include "app/study_table.h"

#define PART_NAME "part.tsv"
#define PART_DIR "part"   /* the part's other files only the merge reads */

/* A video panel a part reconstructed (show.h's show_panel, its positions
 * in PART_DIR/panel-<src>.f64: nframes x njoints x 3 doubles, as in memory). */
typedef struct part_panel {
    int p, src, dim;
    double err, ang;
    int from;   /* merge_read: the index of the part folder it came from */
} part_panel;

typedef struct part {
    int k, n;             /* shard k of n */
    int total;            /* part_read: the unit count the shard saw */
    int *units;           /* the shard's units, ascending */
    int nunits;
    double seconds;       /* the shard's analysis seconds */
    study_table study;    /* a study's rows */
    results res;          /* a single run's rows */
    int nfeatures;        /* a single run's feature columns */
    part_panel *panels;   /* the video panels it reconstructed */
    int npanels, cap_panels;
} part;

/* Writes dir/part.tsv for the part *p of the run of c. 0, MR_EIO or MR_ENOMEM. */
int part_write(const char *dir, const cfg *c, const part *p, mr_err *err);

/* Reads dir/part.tsv into *p (zeroed first; part_free it, also on
 * failure). shown names the folder in messages. Motion names point into c. */
int part_read(const char *dir, const char *shown, const cfg *c, part *p, mr_err *err);

void part_free(part *p);

#endif
