/* fold: one fold of an evaluation, the step the single run (app/pipeline.c)
 * and the study (app/study*.c) share: the motion matrices and reducer
 * settings the config asks for, and one method evaluated on them: a reducer
 * fitted on the training matrix, the held-out poses projected and
 * reconstructed at each of the method's dims, decoded back to motions, put
 * through forward kinematics and measured against the originals.
 *
 *     fold_ctx x = { .c = &cfg, .encoding = (int)cfg.encoding, .check = 1 };
 *     mmat tr = {0}, te = {0};
 *     double **pos = fold_fk_all(test, ntest);           // the originals, cm
 *     fold_matrices(&x, train, ntrain, test, ntest, &tr, &te, &err);
 *     fold_job j = { .cm = cm, .desc = fold_method_desc(cm, r), .train = &tr,
 *                    .test = &te, .motions = test, .pos = pos,
 *                    .on_recon = keep, .ud = &mine };
 *     fold_eval(&x, &j, &err);   // keep() sees every (dim, motion)
 *
 * Errors: every int function returns 0 or a negative MR_E* code with *err
 * filled: the analysis' and the model's errors, MR_ERANGE for dims the
 * training set cannot support (naming the method's config line), and with
 * fold_ctx.check the non-finite values (MR_ENUMERIC). Nothing here prints or
 * exits.
 */
#ifndef MR_FOLD_H
#define MR_FOLD_H

#include "core/err.h"
#include "analysis/reducer.h"
#include "model/mmat.h"
#include "model/motion.h"
#include "app/cfg.h"

/* What stays the same over the folds of a run. */
typedef struct fold_ctx {
    const cfg *c;
    int encoding;   /* cfg_encoding of the motion matrices */
    int skip_root;  /* 1: position errors leave out joint 0 (the root) */
    int threads;    /* analysis threads per fit (0: the reducer's default) */
    int check;      /* 1: a projection, reconstruction or error that is not finite is an
                       MR_ENUMERIC naming the method's config section, and the analysis'
                       numerical errors are reported at that section too (the single run);
                       0: the analysis' errors as they come (the study) */
} fold_ctx;

/* The errors of one reconstructed motion against its original. */
typedef struct fold_meas {
    double ang;    /* degrees, RMS over every rotational DOF */
    double pos;    /* cm, RMS over frames and joints of |p - p^| */
    double mpjpe;  /* cm, mean over frames and joints of |p - p^| */
} fold_meas;

/* A pre-image setting tried without refitting (see reducer_reconstruct_pre). */
typedef struct fold_pre {
    int k;         /* pre-image neighbours */
    double ridge;  /* pre-image regulariser (0: the method's default) */
} fold_pre;

/* One reconstructed held-out motion, as fold_eval hands it to on_recon. */
typedef struct fold_recon {
    int pre;        /* index into fold_job.pre (0 without) */
    int di;         /* index into the method's dims (0 when it has none) */
    int dim;        /* the dimension r */
    int motion;     /* index into the test matrix's motions */
    mr_motion rec;  /* the decoded reconstruction, named <motion>_<method>_r<dim> */
    double *pos;    /* its joint positions (nframes x nbones x 3, cm) with the
                       original's root path; on_recon may keep it and set pos to NULL */
    fold_meas m;
} fold_recon;

/* One method on one fold. */
/* Where a fold_eval's time went, seconds, added to (fold_job.times). */
typedef struct fold_times {
    double fit_s, project_s;  /* the fit; the test poses projected */
    double reconstruct_s;     /* back to features: the linear map or the pre-images */
    double measure_s;         /* decoding, FK and the metrics of every reconstruction */
    int nrecon;               /* reconstructions measured (dims x motions x pre-images) */
} fold_times;

typedef struct fold_job {
    const cfg_method *cm;          /* the method: its dims (none: the fit's rank), and the
                                      section errors name */
    reducer_desc desc;             /* its settings (fold_method_desc), fitted at desc.r */
    const mmat *train, *test;      /* from fold_matrices */
    const mr_motion *const *motions; /* the test matrix's motions, in its order */
    double *const *pos;            /* their joint positions (fold_fk_all) */
    const fold_pre *pre; int npre; /* pre-image settings to reconstruct with; npre 0: the
                                      fit's own (reducer_reconstruct) */
    const unsigned char *need;     /* NULL: every (pre, dim); else only those with
                                      need[pre * ndims + di] set */
    /* after the fit (fit_s: its seconds); NULL: nothing. A negative return
     * stops the evaluation with that code. */
    int (*on_fit)(void *ud, const reducer *rd, double fit_s, mr_err *err);
    /* every measured reconstruction, dims in order, motions within a dim */
    int (*on_recon)(void *ud, fold_recon *r, mr_err *err);
    void *ud;
    fold_times *times;             /* non-NULL: the stages' seconds are added to it */
} fold_job;

/* The motion matrix options the config asks for, in the given encoding
 * (cfg.encoding for a plain run, each [study] encoding in turn). */
mmat_desc fold_matrix_desc(const cfg *c, int encoding);

/* The reducer settings of config method cm, fitted at dimension r. */
reducer_desc fold_method_desc(const cfg_method *cm, int r);

/* For the plan: how kernel PCA method cm fits n training poses when it has
 * landmarks set (", 2000 landmarks (landmarks = auto: ...)"), else "". */
void fold_method_note(const cfg_method *cm, int n, char *buf, size_t cap);

/* 1 when cm's pre-image reads neighbours k (preimage_k), resp. a
 * regulariser (ridge); PCA and the linear kernel read neither. */
int fold_uses_k(const cfg_method *cm);
int fold_uses_ridge(const cfg_method *cm);

/* Builds the training matrix of tr and, when nte > 0, the test matrix of te
 * in the same columns. On failure both are freed (zeroed). */
int fold_matrices(const fold_ctx *x, const mr_motion *const *tr, int ntr,
                  const mr_motion *const *te, int nte, mmat *mtr, mmat *mte, mr_err *err);

/* MR_ERANGE naming cm's dims when r is more components than the d
 * features; 0 otherwise. */
int fold_check_features(const fold_ctx *x, const cfg_method *cm, int r, int d, mr_err *err);

/* MR_ERANGE naming cm's dims when a fit at r cannot be made on mtr (more
 * components than features, or not fewer than poses); 0 when it can. */
int fold_check_r(const fold_ctx *x, const cfg_method *cm, int r, const mmat *mtr, mr_err *err);

/* MR_ECONFIG at the config's [data] train when the training poses of mtr
 * are all one pose (nothing to learn); 0 otherwise. fold_eval checks it;
 * a dry run calls it without a fit. */
int fold_check_poses(const fold_ctx *x, const mmat *mtr, mr_err *err);

/* What a fit of cm on mtr needs and can be checked without fitting, in
 * the order a run meets it: cm's largest dim against mtr (fold_check_r),
 * Isomap's neighbors and the pre-image's preimage_k against mtr's poses
 * (MR_ERANGE at cm's section), an exact kernel PCA or Isomap whose N x N
 * matrices pass its memory_limit (MR_ERANGE), poses that are all one
 * (fold_check_poses). */
int fold_check_method(const fold_ctx *x, const cfg_method *cm, const mmat *mtr, mr_err *err);

/* One fold checked without fitting, as a dry run does: its matrices built
 * (skeleton layouts; the training matrix's feature count into *nfeatures)
 * and fold_check_method for every method of the config. */
int fold_check(const fold_ctx *x, const mr_motion *const *tr, int ntr,
               const mr_motion *const *te, int nte, int *nfeatures, mr_err *err);

/* Joint positions of each of the n motions (motion_fk, cm), as a new array
 * of new arrays; NULL when out of memory. Free with fold_fk_free. */
double **fold_fk_all(const mr_motion *const *m, int n);
void fold_fk_free(double **p, int n);

/* Evaluates job j (see fold_job): checks j->desc.r against the training
 * matrix, fits, projects the test poses, and for every (pre-image setting,
 * dim) reconstructs, decodes, measures each test motion and hands it to
 * j->on_recon. A dim above the fitted rank is MR_ERANGE. */
int fold_eval(const fold_ctx *x, const fold_job *j, mr_err *err);

/* Decodes motion t of the test matrix mte from Xhat (leading dimension ldx)
 * into r->rec (named name; NULL: the motion's name), its joint positions
 * with orig's root path into r->pos, and its errors against orig (positions
 * pos_o) into r->m. Free r with fold_recon_free, after a failure too. */
int fold_measure(const fold_ctx *x, const mmat *mte, int t, const double *Xhat, int ldx,
                 const char *name, const mr_motion *orig, const double *pos_o, fold_recon *r,
                 mr_err *err);
void fold_recon_free(fold_recon *r);

/* Re-reports the message in *err (without its "error: " or location prefix)
 * at file:line with code and a prefix ("[kpca] ", "-o: "), so that a failure
 * deep in a library names the config entry or option to change. Returns
 * code. */
int fold_err_at(mr_err *err, int code, const char *file, int line, const char *prefix);

#endif
