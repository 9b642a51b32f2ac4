/* cfg: the study configuration, an INI file read through inih into one plain
 * struct with every default filled in.
 *
 *     cfg c;
 *     mr_err err = {0};
 *     if (cfg_load("configs/walk_study.ini", &c, &err) < 0) {
 *         fprintf(stderr, "%s\n", err.msg);     // configs/walk_study.ini:12: error: ...
 *         return mr_err_exit_status(err.code);  // 2
 *     }
 *     ... c.train[i].path, c.methods[j].dims ...
 *     cfg_free(&c);
 *
 * The schema (sections [data], [features], one section per method named
 * pca / kpca / isomap with an optional ".suffix", [study], [output],
 * [video]) is one table, app/cfg_table.c: every key's type, range, default
 * and meaning. The parser, the defaults, the messages and the reference
 * (cfg_write_reference, `mocaprender --config-reference`, README.md's
 * "Configuration reference") all come from it.
 *
 * Paths: every file path in the INI is relative to the config file's folder
 * (absolute paths are kept); cfg stores them joined with that folder and
 * lightly normalised ("configs/../data/x" -> "data/x"), so they are valid
 * relative to the current directory. video.file stays relative to out_dir.
 *
 * Errors: MR_ECONFIG (syntax, unknown section or key, duplicate scalar key,
 * bad type or value, cross-key rule), MR_ERANGE (number out of range),
 * MR_ENOENT (config or referenced file missing, cfg_load only), MR_ENOMEM.
 * The message names the config path as given and the line of the offending
 * key: "configs/x.ini:7: error: [data] fps: 'fast' is not a number". Only the
 * first error in the file is reported. On failure *out is left zeroed (all
 * memory freed), so cfg_free on it is harmless.
 *
 * Ownership: the cfg owns every string and array it points to; cfg_free
 * releases them. No globals: parsing is reentrant (inih's own settings are
 * only read, never changed).
 */
#ifndef MR_CFG_H
#define MR_CFG_H

#include <stddef.h>
#include <stdio.h>

#include "core/err.h"

typedef enum cfg_method_type { CFG_PCA, CFG_KPCA, CFG_ISOMAP, CFG_GPLVM } cfg_method_type;

/* Pre-image method. After cfg_parse a kpca method never holds
 * CFG_PRE_DEFAULT (it becomes KWOK_TSANG) and an isomap method neither (it
 * becomes BARYCENTRIC); pca keeps CFG_PRE_DEFAULT (its inverse is linear). */
typedef enum cfg_preimage {
    CFG_PRE_DEFAULT = 0,
    CFG_PRE_KWOK_TSANG,
    CFG_PRE_FIXED_POINT,
    CFG_PRE_LEARNED,
    CFG_PRE_BARYCENTRIC
} cfg_preimage;

/* Feature encoding of rotational DOFs (same values as mmat's MMAT_EULER /
 * MMAT_SINCOS). */
typedef enum cfg_encoding { CFG_ENC_EULER = 0, CFG_ENC_SINCOS } cfg_encoding;

/* Where an AMC motion's skeleton path came from (cfg_file.skeleton_from). */
typedef enum cfg_skel_from {
    CFG_SKEL_NONE = 0, /* a BVH motion: it carries its own skeleton */
    CFG_SKEL_NAMED,    /* the motion's own `file.amc@file.asf` */
    CFG_SKEL_AUTO,     /* [data] skeleton = auto: NN.asf beside NN_MM.amc */
    CFG_SKEL_DATA      /* [data] skeleton = <file.asf> */
} cfg_skel_from;

/* One motion file named in [data] train / test. */
typedef struct cfg_file {
    char *path;   /* resolved: relative to the current directory (or absolute) */
    char *stem;   /* file name without folder and extension: "07_01" */
    int line;     /* config line of the key that named it */
    int is_bvh;   /* 1: ".bvh" (carries its own skeleton), 0: ".amc" */
    char *skeleton;     /* AMC: the motion's ASF, resolved like path (never NULL
                           after parsing); BVH: NULL */
    int skeleton_line;  /* config line of the key that named the ASF: the
                           motion's own line (`@`, auto) or [data] skeleton's */
    cfg_skel_from skeleton_from; /* which rule gave skeleton */
} cfg_file;

/* One [pca], [kpca], [isomap], [gplvm] or [<type>.<suffix>] section. Fields that do
 * not apply to the type keep their defaults and are to be ignored. The
 * defaults of every field are in the table (app/cfg_table.c). */
typedef struct cfg_method {
    char *id;              /* the section name: "pca", "kpca.fixed" (unique) */
    cfg_method_type type;  /* from the name before the '.' */
    int line;              /* line of the [section] header */
    int *dims;             /* ndims target dimensions, positive, unique, ascending */
    int ndims;             /* >= 1, except 0 for a pca method with var_fraction > 0 */
    double var_fraction;   /* pca: 0, or in (0, 1]: pick the smallest dimension
                              explaining this fraction of the variance (dims absent) */
    int uncentered;        /* pca: 1 = `center = false` (uncentred PCA) */
    int kernel_linear;     /* kpca: 1 = linear kernel, 0 = Gaussian */
    double sigma;          /* kpca Gaussian width in feature units; 0 = median-based:
                              sigma_scale x the median pairwise training distance */
    double sigma_scale;    /* kpca: multiple of the median; used when sigma == 0 */
    cfg_preimage preimage; /* see cfg_preimage */
    int preimage_k;        /* kpca/isomap: neighbours used by the pre-image */
    int max_iter;          /* kpca fixed_point: iteration cap */
    double tol;            /* kpca fixed_point: relative step tolerance */
    double ridge;          /* pre-image regulariser; 0 = the method default (analysis/reducer.h) */
    int neighbors;         /* isomap: k of the k-nearest-neighbour graph */
    int landmarks;         /* kpca/isomap: 0 exact, m > 0 landmark (Nystroem) kernel PCA or
                              landmark Isomap */
    int auto_landmarks;    /* kpca/isomap: landmarks = auto (exact up to 5,000 poses, else 2,000) */
    int landmark_choice;   /* kpca/isomap: enum landmarks_choice (analysis/landmarks.h) */
    double memory_limit;   /* kpca/isomap: GB (1e9 bytes) the exact method's n x n
                              matrices may take; over it the run stops before fitting */
    /* `auto` values (study mode only): chosen per fold and dimension by inner
     * cross-validation over the [study] grids; the plain field is then unused */
    int auto_sigma;        /* kpca: sigma = auto (a multiple of the median, sigma_grid) */
    int auto_neighbors;    /* isomap: neighbors = auto (neighbors_grid) */
    int auto_k;            /* kpca/isomap: preimage_k = auto (preimage_k_grid) */
    int auto_ridge;        /* kpca/isomap: ridge = auto (ridge_grid) */
    int auto_inducing;     /* gplvm: inducing = auto (inducing_grid) */
    int auto_iterations;   /* gplvm: iterations = auto (iterations_grid) */
    int inducing;          /* gplvm: inducing inputs of the sparse (variational DTC) model;
                              0 = the exact model */
    int iterations;        /* gplvm: L-BFGS iteration cap of the fit */
} cfg_method;

/* One video panel: the original motion or a reconstruction. */
#define CFG_PANEL_AMC (-2) /* cfg_panel.method of a panel read from an AMC file */
typedef struct cfg_panel {
    int method; /* index into cfg.methods, -1 = the original motion,
                   CFG_PANEL_AMC = the motion in amc_path */
    char *amc_path; /* `amc:<file>` panels: resolved path, else NULL */
    char *asf_path; /* `amc:<file>.amc@<file>.asf`: the ASF it is read against,
                       resolved; NULL: the shown motion's own skeleton */
    int dim;    /* one of that method's dims; 0 for the original, and 0 for a
                   var_fraction pca method given without a dim (the pipeline
                   uses the dimension it chose) */
    int line;   /* config line of the `panels =` key ([video]'s for default panels) */
    int motion; /* original panels without a method section (cfg.render_only): the
                   motion shown, an index into train then test (train[motion], or
                   test[motion - ntrain]); -1: the [video] motion */
} cfg_panel;

typedef struct cfg {
    char *path;          /* the config path as given (for messages) */
    char *base_dir;      /* folder relative paths were resolved against ("." if none) */

    /* [data] */
    char *skeleton;      /* [data] skeleton = <file.asf>: resolved ASF path for every
                            AMC motion without its own, NULL if not given or auto */
    int skeleton_auto;   /* 1: [data] skeleton = auto (NN.asf beside NN_MM.amc) */
    int skeleton_line;   /* 0 if not given */
    cfg_file *train; int ntrain;  /* in the order given; ntrain >= 1 */
    cfg_file *test;  int ntest;   /* may be 0 */
    double fps;                   /* analysis frame rate, 0 = keep source rate */
    int leave_one_out;            /* 1: every training motion is held out in turn */
    int allow_mixed_skeletons;    /* 1: motions on different (layout-identical) BVH
                                     skeletons may mix (ASF skeletons always may) */
    int bvh_units;                /* [data] bvh_units: 0 = not given (the loader then checks
                                     the cgspeed height), else 1 + a bvh_unit (model/bvh.h) */

    /* [features] */
    int root_xz;                  /* 1: root TX, TZ are features too */
    int root_y;                   /* 1: root TY is a feature; 0: carried like TX, TZ
                                     (ignored with root_xz) */
    cfg_encoding encoding;

    /* method sections, in file order */
    cfg_method *methods; int nmethods;   /* nmethods >= 1, or 0 with render_only */
    int render_only;              /* 1: no method section, a [video] section: the
                                     motions are only rendered (no analysis; no
                                     AMC, table or plot: write_* are 0) */

    /* [output] */
    char *out_dir;                /* resolved; default "out/<config stem>" (cwd-relative) */
    int out_dir_line;             /* line of [output] dir, 0 if not given */
    int write_amc, write_table, write_plot; /* write_amc: [output] motions (alias amc) */
    int write_positions;          /* [output] positions: joint positions as .npy (app/positions.h) */
    int write_report;             /* [output] report: report.html and results.xml (app/report.h) */
    int reproducible;             /* [output] reproducible: 1 writes no seconds, date or machine
                                     name, so two runs of the config write the same bytes */
    double tol_abs, tol_rel;      /* [output] tolerance_abs (cm or degrees), tolerance_rel (a
                                     fraction): a metric worse than the --baseline's by more
                                     than tol_abs + tol_rel x the baseline's is a regression */

    /* [study]: leave-one-motion-out study with baselines and inner-CV parameter choice */
    struct {
        int enabled;              /* 1: a [study] section is present (needs leave_one_out) */
        int line;                 /* its header line */
        cfg_encoding encodings[2]; int nencodings; /* default: the [features] encoding */
        int inner_folds;          /* inner CV folds over the training motions */
        int inner_stride;         /* inner CV scores every inner_stride-th frame */
        /* the grids hold their defaults unless given (with or without [study]) */
        double *sigma_grid; int nsigma;    /* multiples of the median distance */
        int *neighbors_grid; int nneighbors;
        int *k_grid; int nk;               /* pre-image neighbours */
        double *ridge_grid; int nridge;    /* pre-image regularisers */
        int *inducing_grid; int ninducing; /* GP-LVM inducing inputs (0: exact) */
        int *iterations_grid; int niterations; /* GP-LVM L-BFGS iteration caps */
        int root_joint;           /* 1: the root counts as a joint in position errors */
        int baselines;            /* 1: mean pose, nearest training poses */
        int threads;              /* folds run at once on their own threads (BLAS
                                     and the analysis then use one thread each) */
    } study;

    /* [video] */
    struct {
        int enabled;
        char *file;               /* relative to out_dir, ends in ".mp4", no ".." segment */
        int file_line;            /* line of [video] file, 0 if not given */
        char *motion;             /* stem of the motion shown (never NULL after parsing) */
        int motion_test;          /* its index in test[], or -1 (render_only: any
                                     motion, in train[] or test[]) */
        int motion_train;         /* its index in train[], or -1: with leave_one_out
                                     (held out in turn), or without test motions
                                     (reconstructed in-sample) */
        cfg_panel *panels; int npanels;  /* 1..12 */
        int rows, cols;           /* 0 = automatic */
        int grid_line;            /* the line to change when the grid does not fit the frame:
                                     [video] rows, cols, width, height or panels, the first
                                     given; 0 if none */
        int width, height;        /* even pixels */
        double fps;               /* video frame rate (frames/s) */
        int crf;                  /* 1..51 */
        char *preset;             /* x264 preset name */
        int threads;              /* encoder threads, 1..16 */
        int antialias;
        int overlay;              /* 1: ghost of the original in reconstruction panels */
        int joint_errors;         /* 1: reconstruction joints coloured by their error */
        int camera_fixed;         /* 0 follow the root, 1 fixed */
        double azimuth, elevation;/* degrees */
        double distance;          /* cm, 0 = automatic framing */
        double fov;               /* vertical field of view, degrees */
        int *stills; int nstills; /* 1-based output frame numbers, ascending, unique */
        int stills_line;          /* line of [video] stills, 0 if not given */
    } video;
} cfg;

/* Parses an INI text of len bytes (need not be NUL-terminated). `name` is
 * the name used in messages (the config path as given); base_dir is the
 * folder relative paths are resolved against (NULL or "" = leave them as
 * they are). Validates every key and the cross-key rules, but does not touch
 * the file system. On success fills *out (caller frees with cfg_free) and
 * returns 0; on failure returns a negative MR_E* code, fills *err, and
 * leaves *out zeroed. */
int cfg_parse(const char *text, size_t len, const char *name,
              const char *base_dir, cfg *out, mr_err *err);

/* Reads the file at path, parses it with base_dir = its folder, then checks
 * that every motion file and every AMC motion's skeleton can be opened for
 * reading (MR_ENOENT naming the key's line, and for a skeleton the rule
 * that gave its path). Same result rules as cfg_parse. */
int cfg_load(const char *path, cfg *out, mr_err *err);

/* Frees everything *c owns and zeroes it. NULL is a no-op. */
void cfg_free(cfg *c);

/* Writes the configuration reference, every section and key with its
 * type, default, range and meaning, as Markdown (what README.md holds
 * between its config-reference markers). Returns 0, or MR_EIO when writing
 * or the final fflush fails (errno says why). */
int cfg_write_reference(FILE *f);

/* The method id's type name ("pca", "kpca", "isomap"). */
const char *cfg_method_type_name(cfg_method_type t);

/* The pre-image's config name ("kwok_tsang", ...; "default" for DEFAULT). */
const char *cfg_preimage_name(cfg_preimage p);

/* 0 when s is UTF-8 text; else -1. Either way s into buf (cap bytes), each
 * byte that is not part of a UTF-8 character written as \xHH, so that a
 * message quoting it is text. */
int cfg_utf8_check(const char *s, char *buf, size_t cap);

#endif
