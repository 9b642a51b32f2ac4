/* cfg_table: the config schema, every section and key. See cfg_table.h for
 * what a row holds and how to add one; README.md's configuration reference
 * is generated from these rows (`mocaprender --config-reference`). */
#include "app/cfg_table.h"

#include <string.h>

#include "app/cfg.h"
#include "app/cfg_int.h"
#include "render/encoder.h"

#define C(field) offsetof(cfg, field)
#define M(field) offsetof(cfg_method, field)

static const char *const x264_presets[] = { ENC_PRESET_NAMES, NULL };

/* CFG_V_WORD rows store an int into these enum fields */
_Static_assert(sizeof(cfg_encoding) == sizeof(int) && sizeof(cfg_preimage) == sizeof(int),
               "word keys are stored as int");

static const char *const w_encodings[] = { "euler", "sincos", NULL };
static const char *const w_kernels[] = { "gaussian", "linear", NULL };
static const char *const w_kpca_pre[] = { "kwok_tsang", "fixed_point", "learned", NULL };
static const int v_kpca_pre[] = { CFG_PRE_KWOK_TSANG, CFG_PRE_FIXED_POINT, CFG_PRE_LEARNED };
static const char *const w_iso_pre[] = { "barycentric", "learned", NULL };
static const int v_iso_pre[] = { CFG_PRE_BARYCENTRIC, CFG_PRE_LEARNED };
/* in analysis/landmarks.h's enum landmarks_choice order */
static const char *const w_landmark_choice[] = { "random", "kmeans++", "farthest", NULL };
static const char *const w_camera[] = { "follow", "fixed", NULL };
/* in model/bvh.h's bvh_unit order, stored as 1 + the unit (0: not given) */
static const char *const w_bvh_units[] = { "cgspeed", "cm", "mm", "m", "inch", NULL };
static const int v_bvh_units[] = { 1, 2, 3, 4, 5 };

const cfg_section cfg_sections[] = {
    { "data", CFG_S_DATA, -1, "which motions", NULL,
      "The motion name used in outputs and in `[video] motion` is the file name without "
      "folder and extension (`07_01`). Two different files with the same name are an "
      "error, as is a file listed twice in `train` (or twice in `test`)." },
    { "features", CFG_S_FEATURES, -1, "how a pose becomes a feature vector", NULL,
      "With the CMU ASF skeleton (62 values per frame, 59 of them rotations) the feature "
      "count is 60 (`euler`), 62 (`euler`, `root_xz = true`) or 119 (`sincos`). A "
      "method's dims may not exceed the feature count; that is checked when the motions "
      "are loaded (also by `--dry-run`)." },
    { "pca", CFG_S_PCA, CFG_PCA, "principal component analysis",
      "Each method is one section. The section name is the method id used in the tables, "
      "file names and video panels; its type is the part before an optional `.suffix`: "
      "`[pca]`, `[kpca]`, `[isomap]`, `[kpca.fixed]`, `[isomap.learned]`, `[pca.var95]` "
      "… The suffix may hold letters, digits, `_` and `-`. Ids are unique; at least one "
      "method is required. Keys of one type are errors in another type's section; `dims` "
      "belongs to every type.",
      NULL },
    { "kpca", CFG_S_KPCA, CFG_KPCA, "kernel PCA",
      "A kernel PCA method: `[kpca]` or `[kpca.<suffix>]` (method ids as for `[pca]`).",
      NULL },
    { "isomap", CFG_S_ISOMAP, CFG_ISOMAP, "Isomap",
      "An Isomap method: `[isomap]` or `[isomap.<suffix>]` (method ids as for `[pca]`).",
      NULL },
    { "gplvm", CFG_S_GPLVM, CFG_GPLVM, "Gaussian-process latent variable model",
      "A GP-LVM method: `[gplvm]` or `[gplvm.<suffix>]` (method ids as for `[pca]`). Its "
      "coordinates are not nested, so each of its dims is a fit of its own (see \"GP-LVM\" "
      "in README.md).",
      NULL },
    { "study", CFG_S_STUDY, -1, "the leave-one-motion-out study",
      "A `[study]` section switches the run to the study mode (`configs/study.ini`): with "
      "`[data] leave_one_out = true`, every training motion in turn is held out, and for "
      "every encoding listed the three baselines (the mean training pose; the nearest "
      "training pose in feature space; the nearest training pose in joint-position space) "
      "and every method section at every one of its dims are measured on it. It needs at "
      "least 3 training motions.\n\n"
      "In study mode the method keys `sigma` (kpca), `neighbors` (isomap), `preimage_k` "
      "and `ridge` also accept `auto`: the value is then chosen for each fold and each "
      "dimension by an inner cross-validation on that fold's training motions only (they "
      "are split into `inner_folds` groups, motion i in group i mod K; each candidate of "
      "the grids below is scored by the mean position RMS of the inner held-out motions), "
      "and the chosen values are reported. One fit serves every dim and every pre-image "
      "parameter. A `[pca]` method needs fixed `dims` (no `var_fraction`).\n\n"
      "Outputs: `study.csv` (mean ± sample standard deviation over folds of position and "
      "angle RMS per encoding, method and dim, with the label of the method's parameters "
      "and the values chosen), `study_folds.csv` (one row per fold, with the parameters "
      "used), `study.json` (both) and `study_<encoding>.png` (error against dimension with "
      "±1 std bars, baselines as flat lines). The study writes no AMC files and no video "
      "(`[output] amc = false`, `[video] enabled = false` are required).",
      NULL },
    { "output", CFG_S_OUTPUT, -1, "files written", NULL,
      "Every file is written under a temporary name and renamed when complete, so a "
      "failed run leaves no half-written output." },
    { "video", CFG_S_VIDEO, -1, "the comparison video",
      "Without any method section a `[video]` section makes the run a video of the motions "
      "as they are: one panel per motion, each on its own skeleton, the video as long as the "
      "longest motion (shorter ones hold their last frame), every figure on the `motion`'s "
      "ground path; nothing else is written and no analysis runs.", NULL },
};
const int cfg_nsections = (int)(sizeof cfg_sections / sizeof cfg_sections[0]);

const cfg_key cfg_keys[] = {
    /* ---- [data] ---- */
    { .scope = CFG_S_DATA, .name = "skeleton", .type = CFG_V_CUSTOM,
      .parse = cfg_value_skeleton, .type_doc = "path or `auto`",
      .range_doc = "an `.asf` file, or `auto`",
      .help = "the ASF skeleton of every `.amc` motion that does not name its own "
              "(`train = 35/35_01.amc@35/35.asf`, the ASF after an `@`, relative to the "
              "config). `auto`: each `.amc` motion's `NN.asf` beside it in its own folder, "
              "`NN` being its file name up to the first `_` (`35/35_01.amc` -> "
              "`35/35.asf`), as CMU lays out its files. An `.amc` motion needs one of the "
              "three; `.bvh` motions carry their own skeleton. Every motion is measured, "
              "written and drawn on its own skeleton. Example: "
              "`skeleton = ../data/cmu/subjects/07/07.asf`" },
    { .scope = CFG_S_DATA, .name = "train", .type = CFG_V_CUSTOM, .flags = CFG_F_REPEAT,
      .off = C(train), .off_n = C(ntrain), .parse = cfg_value_files,
      .type_doc = "list of paths, repeatable",
      .range_doc = "`.amc` (optionally `@<file>.asf`) or `.bvh` files",
      .help = "the motions the pose space is learned from, in order. At least one is "
              "required (two with `leave_one_out`). An `.amc` file may name its own "
              "skeleton after an `@` (see `skeleton`). Example: `train = "
              "../data/cmu/subjects/07/07_02.amc ../data/cmu/subjects/07/07_03.amc`" },
    { .scope = CFG_S_DATA, .name = "test", .type = CFG_V_CUSTOM, .flags = CFG_F_REPEAT,
      .off = C(test), .off_n = C(ntest), .parse = cfg_value_files,
      .type_doc = "list of paths, repeatable",
      .range_doc = "`.amc` (optionally `@<file>.asf`) or `.bvh` files",
      .help = "the motions to reconstruct through the space learned on `train`. They may "
              "be held out (not in `train`) or also be training motions. Optional: without "
              "test motions (and without `leave_one_out`) the training motions themselves "
              "are reconstructed, in-sample." },
    { .scope = CFG_S_DATA, .name = "fps", .type = CFG_V_NUM, .lo = 0, .hi = 1000,
      .off = C(fps), .def = "0",
      .help = "analysis frame rate in frames/s: motions are resampled by time (linear, "
              "angles the short way round) before the motion matrix is built. `0` keeps the "
              "source rate (120 for CMU). All motions must end up at one rate. Example: "
              "`fps = 30`" },
    { .scope = CFG_S_DATA, .name = "leave_one_out", .type = CFG_V_BOOL,
      .off = C(leave_one_out), .def = "false",
      .help = "`true`: each training motion in turn is held out and reconstructed from a "
              "space learned on the others (one fold per training motion). The held-out "
              "motions are what is reconstructed; `test` motions are not used in this "
              "mode." },
    { .scope = CFG_S_DATA, .name = "allow_mixed_skeletons", .type = CFG_V_BOOL,
      .off = C(allow_mixed_skeletons), .def = "false",
      .help = "BVH motions on different skeletons (e.g. two BVH files, each with its own) "
              "are refused unless this is `true` and their DOF layouts match (same bone "
              "names, same DOFs in the same order). AMC motions on different ASF skeletons "
              "(several subjects) need no switch: they share the motion matrix whenever "
              "their DOF layouts match, as CMU's subjects' do. Each motion is decoded, "
              "measured, written and drawn on its own skeleton." },
    { .scope = CFG_S_DATA, .name = "bvh_units", .type = CFG_V_WORD, .words = w_bvh_units,
      .wvals = v_bvh_units, .off = C(bvh_units),
      .def_doc = "none: the height check",
      .help = "the length unit of every `.bvh` file's OFFSETs and root translation (BVH "
              "files do not say): `cgspeed` (the CMU cgspeed conversions, 1 unit = 1/0.45 "
              "inch = 5.644 cm), `cm`, `mm`, `m` or `inch`. Without it each BVH is read as "
              "`cgspeed` if its skeleton is then 100 to 230 cm tall (the rest pose's "
              "extent along its longest axis), and refused otherwise with the height "
              "under each unit. Example: `bvh_units = cm`" },

    /* ---- [features] ---- */
    { .scope = CFG_S_FEATURES, .name = "root_xz", .type = CFG_V_BOOL, .off = C(root_xz),
      .def = "false",
      .help = "`false`: the root's ground-plane translation (TX, TZ) is not a feature; it "
              "is carried alongside and put back into every reconstruction, so the "
              "reconstructed figure walks the original path and the error scores the pose. "
              "`true`: TX and TZ are features too." },
    { .scope = CFG_S_FEATURES, .name = "root_y", .type = CFG_V_BOOL, .off = C(root_y),
      .def = "true",
      .help = "`false`: the root's height (TY) is carried and put back like TX and TZ, so "
              "the whole root translation comes from the original and is not learned (the "
              "protocol of the scikit-learn study figures; `configs/study.ini`). Ignored "
              "with `root_xz = true`." },
    { .scope = CFG_S_FEATURES, .name = "encoding", .type = CFG_V_WORD, .words = w_encodings,
      .off = C(encoding), .def = "euler",
      .help = "`euler`: one column per DOF, angles in degrees. Each rotational channel is "
              "unwrapped over time within a motion (a step of more than 180° gets ±360 "
              "added) and the whole motion is then shifted by the multiple of 360 that "
              "brings its mean nearest the training set's, so one pose never appears as two "
              "far-apart values. `sincos`: each rotational DOF becomes a (sin, cos) pair (no "
              "wrap at all, twice the columns); translations stay plain." },

    /* ---- every method ---- */
    { .scope = CFG_S_METHODS, .name = "dims", .type = CFG_V_INT_LIST, .lo = 1, .hi = 100000,
      .off = M(dims), .off_n = M(ndims),
      .def_doc = "none: required (a `[pca]` may give `var_fraction` instead)",
      .help = "the target dimensions. Stored sorted ascending; each is fitted and "
              "reconstructed. Example: `dims = 2 5 10`" },

    /* ---- [pca] ---- */
    { .scope = CFG_S_PCA, .name = "var_fraction", .type = CFG_V_NUM, .lo = 0, .hi = 1,
      .off = M(var_fraction), .def = "0",
      .help = "if `> 0` (and `dims` is absent: giving both is an error) the dimension is "
              "the smallest that explains this fraction of the training variance. Not in "
              "study mode. Example: `var_fraction = 0.95`" },
    { .scope = CFG_S_PCA, .name = "center", .type = CFG_V_BOOL, .flags = CFG_F_NEGATE,
      .off = M(uncentered), .def = "true",
      .help = "`false`: uncentred PCA (the original study's formula: no mean "
              "subtracted)." },

    /* ---- [kpca] ---- */
    { .scope = CFG_S_KPCA, .name = "kernel", .type = CFG_V_WORD, .words = w_kernels,
      .off = M(kernel_linear), .def = "gaussian",
      .help = "the kernel. `linear` reproduces PCA (a check)." },
    { .scope = CFG_S_KPCA, .name = "sigma", .type = CFG_V_CUSTOM, .parse = cfg_value_sigma,
      .def = "median", .type_doc = "number, `median` or `auto`",
      .range_doc = "`> 0`, `median`, `<x> median` (x > 0), `auto`",
      .help = "width of the Gaussian kernel in feature units (degrees for `euler`); "
              "`median` takes the median pairwise distance of the training poses, "
              "`1.5 median` a multiple of it. `auto` (study mode, Gaussian kernel): a "
              "multiple of the median chosen from `[study] sigma_grid`." },
    { .scope = CFG_S_KPCA, .name = "preimage", .type = CFG_V_WORD, .flags = CFG_F_OWN_TYPE,
      .words = w_kpca_pre, .wvals = v_kpca_pre, .off = M(preimage), .def = "kwok_tsang",
      .help = "how a point in kernel space is mapped back to a pose: Kwok–Tsang (distance "
              "constraints to the nearest training poses), the fixed-point iteration, or a "
              "learned ridge regression from the embedding to poses." },
    { .scope = CFG_S_KPCA, .name = "preimage_k", .type = CFG_V_INT, .flags = CFG_F_AUTO,
      .lo = 1, .hi = 100000, .off = M(preimage_k), .off_auto = M(auto_k), .def = "10",
      .help = "neighbours used by the pre-image. `auto` (study mode): chosen from "
              "`[study] preimage_k_grid`." },
    { .scope = CFG_S_KPCA, .name = "max_iter", .type = CFG_V_INT, .lo = 1, .hi = 1000000,
      .off = M(max_iter), .def = "100",
      .help = "`fixed_point`: iteration cap." },
    { .scope = CFG_S_KPCA, .name = "tol", .type = CFG_V_NUM, .flags = CFG_F_LO_OPEN,
      .lo = 0, .hi = 1, .off = M(tol), .def = "1e-6",
      .help = "`fixed_point`: relative step size that stops the iteration." },
    { .scope = CFG_S_KPCA, .name = "ridge", .type = CFG_V_NUM, .flags = CFG_F_AUTO,
      .lo = 0, .hi = 1e6, .off = M(ridge), .off_auto = M(auto_ridge), .def = "0",
      .help = "`learned`: ridge (Tikhonov) weight λ added to the reduced-space Gram matrix; "
              "`0` means the method default, 1e-3. `auto` (study mode): chosen from "
              "`[study] ridge_grid`." },

    /* ---- [isomap] ---- */
    { .scope = CFG_S_ISOMAP, .name = "neighbors", .type = CFG_V_INT, .flags = CFG_F_AUTO,
      .lo = 1, .hi = 100000, .off = M(neighbors), .off_auto = M(auto_neighbors),
      .def = "10",
      .help = "k of the k-nearest-neighbour graph. A disconnected graph is an error at run "
              "time: raise it. `auto` (study mode): chosen from `[study] neighbors_grid` "
              "(a k whose graph is disconnected on an inner fold is dropped)." },
    { .scope = CFG_S_ISOMAP, .name = "preimage", .type = CFG_V_WORD, .flags = CFG_F_OWN_TYPE,
      .words = w_iso_pre, .wvals = v_iso_pre, .off = M(preimage), .def = "barycentric",
      .help = "back to poses: barycentric weights over the nearest training points in the "
              "embedding, or a learned ridge regression." },
    { .scope = CFG_S_ISOMAP, .name = "preimage_k", .type = CFG_V_INT, .flags = CFG_F_AUTO,
      .lo = 1, .hi = 100000, .off = M(preimage_k), .off_auto = M(auto_k), .def = "10",
      .help = "neighbours used by the pre-image. `auto` (study mode): chosen from "
              "`[study] preimage_k_grid`." },
    { .scope = CFG_S_ISOMAP, .name = "ridge", .type = CFG_V_NUM, .flags = CFG_F_AUTO,
      .lo = 0, .hi = 1e6, .off = M(ridge), .off_auto = M(auto_ridge), .def = "0",
      .help = "regulariser of the pre-image: `barycentric`: of the local Gram matrix, "
              "relative to its trace (`0` means 1e-2); `learned`: ridge weight (`0` means "
              "1e-3). `auto` (study mode): chosen from `[study] ridge_grid`." },

    { .scope = CFG_S_KPCA | CFG_S_ISOMAP, .name = "landmarks", .type = CFG_V_INT,
      .flags = CFG_F_AUTO, .lo = 0, .hi = 10000000, .off = M(landmarks),
      .off_auto = M(auto_landmarks), .def = "0",
      .help = "`0`: the exact method (an N × N kernel or geodesic matrix). `m`: m training "
              "poses (drawn at random with a fixed seed, or as `landmark_choice` says) are "
              "landmarks: Nyström kernel PCA (memory "
              "O(N·m), time O(N·m²)) or landmark Isomap (Dijkstra from the m landmarks only, "
              "MDS on them, the other poses triangulated; memory O(N·m)); `m` ≥ N takes every "
              "pose and gives the exact result. `auto` (any mode): exact up to 5,000 training "
              "poses, 2,000 landmarks above; the plan says which. See \"Methods and "
              "conventions\" in README.md. Example: `landmarks = 2000`" },
    { .scope = CFG_S_KPCA | CFG_S_ISOMAP, .name = "landmark_choice", .type = CFG_V_WORD,
      .words = w_landmark_choice, .off = M(landmark_choice), .def = "random",
      .help = "which training poses are the landmarks (with `landmarks` > 0; fixed seeds, so "
              "the same data give the same landmarks): `random` (uniform without "
              "replacement), `kmeans++` (k-means++ seeding: each next landmark drawn with "
              "probability proportional to its squared distance to the nearest so far) or "
              "`farthest` (farthest-point sampling from the pose farthest from the mean). The "
              "last two search at most 16 m poses drawn at random. Measured in "
              "bench/README.md, \"Scale\". Example: `landmark_choice = kmeans++`" },
    { .scope = CFG_S_KPCA | CFG_S_ISOMAP, .name = "memory_limit", .type = CFG_V_NUM,
      .flags = CFG_F_LO_OPEN, .lo = 0, .hi = 1e6, .off = M(memory_limit), .def = "4",
      .help = "gigabytes (10^9 bytes) the exact method's N × N matrices may take: kernel "
              "PCA holds 1.5 N² doubles (the kernel, and the distances its median sigma is "
              "chosen from; N² with a given sigma or the linear kernel), Isomap 2 N² (the "
              "geodesic and MDS matrices). Over it the run (and the dry run) stops before "
              "fitting, exit 2, saying what it would need. Example: `memory_limit = 0.5`" },

    /* ---- [gplvm] ---- */
    { .scope = CFG_S_GPLVM, .name = "inducing", .type = CFG_V_INT, .flags = CFG_F_AUTO,
      .lo = 0, .hi = 1000000, .off = M(inducing), .off_auto = M(auto_inducing), .def = "100",
      .help = "`m > 0`: the sparse model, Titsias' variational DTC bound with m inducing "
              "inputs (optimised with the latent points; time O(N·m²) per evaluation); `0`, "
              "or m ≥ N: the exact model (O(N³), N² doubles twice). The default was measured "
              "leave-one-out on the eleven walks (README.md, \"GP-LVM\"). Example: "
              "`inducing = 0`; `auto` (with `[study]`): chosen from `[study] inducing_grid`." },
    { .scope = CFG_S_GPLVM, .name = "iterations", .type = CFG_V_INT, .flags = CFG_F_AUTO,
      .lo = 1, .hi = 1000000, .off = M(iterations), .off_auto = M(auto_iterations),
      .def = "100",
      .help = "L-BFGS iteration cap of the fit (it stops earlier once the objective falls by "
              "less than 1e-7 of itself over 5 iterations). The default was measured like "
              "`inducing`'s. Example: `iterations = 300`; `auto` (with `[study]`): chosen from "
              "`[study] iterations_grid`." },

    /* ---- [study] ---- */
    { .scope = CFG_S_STUDY, .name = "encodings", .type = CFG_V_CUSTOM,
      .parse = cfg_value_encodings, .words = w_encodings,
      .def_doc = "the `[features] encoding`", .type_doc = "list of words",
      .help = "the encodings compared, each with all baselines and methods. Example: "
              "`encodings = euler sincos`" },
    { .scope = CFG_S_STUDY, .name = "inner_folds", .type = CFG_V_INT, .lo = 2, .hi = 1000,
      .off = C(study.inner_folds), .def = "3",
      .help = "groups of training motions in the inner cross-validation (at most the "
              "number of training motions per fold)." },
    { .scope = CFG_S_STUDY, .name = "inner_stride", .type = CFG_V_INT, .lo = 1, .hi = 1000,
      .off = C(study.inner_stride), .def = "1",
      .help = "the inner cross-validation scores every `inner_stride`-th frame of its "
              "held-out motions (they still train at every frame in the other inner "
              "folds); `2` halves the scoring work. The outer folds always measure every "
              "frame." },
    { .scope = CFG_S_STUDY, .name = "sigma_grid", .type = CFG_V_NUM_LIST, .hi = 1e6,
      .off = C(study.sigma_grid), .off_n = C(study.nsigma), .def = "0.5 0.75 1 1.5 2",
      .help = "kernel widths tried for `sigma = auto`, as multiples of the median pairwise "
              "distance of the inner training poses." },
    { .scope = CFG_S_STUDY, .name = "neighbors_grid", .type = CFG_V_INT_LIST, .lo = 1,
      .hi = 100000, .off = C(study.neighbors_grid), .off_n = C(study.nneighbors),
      .def = "6 8 10 12 16",
      .help = "Isomap graph sizes tried for `neighbors = auto`; a k whose graph is "
              "disconnected on an inner fold is dropped." },
    { .scope = CFG_S_STUDY, .name = "preimage_k_grid", .type = CFG_V_INT_LIST, .lo = 1,
      .hi = 100000, .off = C(study.k_grid), .off_n = C(study.nk), .def = "5 10 20",
      .help = "pre-image neighbours tried for `preimage_k = auto` (Kwok–Tsang, fixed "
              "point's start, barycentric)." },
    { .scope = CFG_S_STUDY, .name = "ridge_grid", .type = CFG_V_NUM_LIST, .hi = 1e6,
      .off = C(study.ridge_grid), .off_n = C(study.nridge), .def = "1e-4 1e-3 1e-2",
      .help = "pre-image regularisers tried for `ridge = auto` (learned, barycentric)." },
    { .scope = CFG_S_STUDY, .name = "inducing_grid", .type = CFG_V_INT_LIST, .lo = 0,
      .hi = 1000000, .off = C(study.inducing_grid), .off_n = C(study.ninducing),
      .def = "50 100 200",
      .help = "GP-LVM inducing inputs tried for `inducing = auto` (`0`: the exact model); "
              "each value is a fit of its own per dim and inner fold." },
    { .scope = CFG_S_STUDY, .name = "iterations_grid", .type = CFG_V_INT_LIST, .lo = 1,
      .hi = 1000000, .off = C(study.iterations_grid), .off_n = C(study.niterations),
      .def = "50 100 200",
      .help = "GP-LVM L-BFGS iteration caps tried for `iterations = auto`." },
    { .scope = CFG_S_STUDY, .name = "root_joint", .type = CFG_V_BOOL,
      .off = C(study.root_joint), .def = "true",
      .help = "`false`: the root joint is left out of the position errors (with the root "
              "translation taken from the original it has no error; the errors are then "
              "over the bone end points)." },
    { .scope = CFG_S_STUDY, .name = "baselines", .type = CFG_V_BOOL,
      .off = C(study.baselines), .def = "true",
      .help = "measure the mean pose and the two nearest-training-pose baselines." },
    { .scope = CFG_S_STUDY, .name = "threads", .type = CFG_V_INT, .lo = 1, .hi = 16,
      .off = C(study.threads), .def = "2",
      .help = "folds run at once, each on its own thread (BLAS then uses one thread per "
              "call). The numbers do not depend on it." },

    /* ---- [output] ---- */
    { .scope = CFG_S_OUTPUT, .name = "dir", .type = CFG_V_PATH, .off = C(out_dir),
      .def_doc = "`out/<config name>` (relative to the current folder)",
      .help = "output folder, created if needed. Relative to the config's folder when "
              "given. The command line's `-o DIR` overrides it. Example: "
              "`dir = ../out/walk_study`" },
    { .scope = CFG_S_OUTPUT, .name = "motions", .type = CFG_V_BOOL, .off = C(write_amc),
      .def = "true",
      .help = "write every reconstruction in its input's format: an `.amc` motion as "
              "`<dir>/amc/<motion>_<method>_r<dim>.amc` (on the ASF skeleton), a `.bvh` "
              "motion as `<dir>/bvh/<motion>_<method>_r<dim>.bvh` (the input's hierarchy, "
              "channel order and units, at the analysis frame rate). A folder is made only "
              "for a kind that is written." },
    { .scope = CFG_S_OUTPUT, .name = "amc", .type = CFG_V_BOOL, .off = C(write_amc),
      .def = "true",
      .help = "the earlier name of `motions`, still read: the same switch (give one of "
              "the two; with both, the later line wins)." },
    { .scope = CFG_S_OUTPUT, .name = "positions", .type = CFG_V_BOOL,
      .off = C(write_positions), .def = "false",
      .help = "`true`: joint positions as NumPy `.npy` files (float64, frames × joints × 3, "
              "cm, Y up, at the analysis frame rate): `<dir>/positions/<motion>.npy` for each "
              "reconstructed motion's original, `<dir>/positions/<motion>_<method>_r<dim>.npy` "
              "for each reconstruction (with the original's root path, the positions the "
              "errors are measured on), and `<dir>/positions/joints.json` naming, per file, "
              "the motion, method, dim, frame rate, skeleton, joint names and parent indices. "
              "Not in study mode." },
    { .scope = CFG_S_OUTPUT, .name = "table", .type = CFG_V_BOOL, .off = C(write_table),
      .def = "true",
      .help = "`<dir>/errors.csv` and `<dir>/errors.json`: one row per method, dimension, "
              "fold and motion with the RMS angle error (degrees), the RMS and mean "
              "per-joint position errors (cm, measured after FK with the original root "
              "path), the fit time and, for PCA, the explained variance; a held-out run "
              "adds the baselines' rows (`mean_pose`, `nn_feature`, `nn_position`) per "
              "fold and held-out motion." },
    { .scope = CFG_S_OUTPUT, .name = "plot", .type = CFG_V_BOOL, .off = C(write_plot),
      .def = "true",
      .help = "`<dir>/errors.png` and `errors_angle.png` (and the same as `.svg`): position "
              "and angle error against dimension, one line per method (per method and "
              "motion for 2 or 3 test motions; the mean with a \u00b11 std band for more, "
              "or leave-one-out)." },
    { .scope = CFG_S_OUTPUT, .name = "reproducible", .type = CFG_V_BOOL, .off = C(reproducible),
      .def = "false",
      .help = "`true` writes nothing that differs between two runs of the same config: the "
              "tables' seconds (`fit_s` of errors.csv and errors.json; `time_s` of study.csv, "
              "study_folds.csv and study.json) are left empty (no JSON key) and report.html "
              "names no date or machine. Then a merge of shards and a single run compare "
              "with `cmp`, and outputs kept in git show no noise." },
    { .scope = CFG_S_OUTPUT, .name = "report", .type = CFG_V_BOOL, .off = C(write_report),
      .def = "true",
      .help = "`<dir>/report.html`, a self-contained page that opens from disk: in a "
              "single run the provenance, the results table, the plot, the video, the stills "
              "and each panel's error over time, and `<dir>/results.xml`, the results as "
              "JUnit test cases (one per method, dimension, fold and motion; a failure for "
              "each regression against `--baseline`); in a study the summary table, the "
              "plots, every fold's rows and the provenance. Not without a method." },
    { .scope = CFG_S_OUTPUT, .name = "tolerance_abs", .type = CFG_V_NUM, .lo = 0, .hi = 1e6,
      .off = C(tol_abs), .def = "0.01",
      .help = "with `--baseline DIR`: a metric (`angle_rms_deg`, `pos_rms_cm`, `mpjpe_cm`) "
              "that grew by more than `tolerance_abs + tolerance_rel × its baseline value` "
              "is a regression (exit status 3). In the metric's unit (cm or degrees). "
              "The command line's `--tolerance ABS,REL` overrides both." },
    { .scope = CFG_S_OUTPUT, .name = "tolerance_rel", .type = CFG_V_NUM, .lo = 0, .hi = 1e6,
      .off = C(tol_rel), .def = "0.02",
      .help = "the relative part of the regression tolerance: a fraction of the "
              "baseline's value (`0.02` = 2 %)." },

    /* ---- [video] ---- */
    { .scope = CFG_S_VIDEO, .name = "enabled", .type = CFG_V_BOOL, .off = C(video.enabled),
      .def = "true", .help = "write the video." },
    { .scope = CFG_S_VIDEO, .name = "file", .type = CFG_V_CUSTOM,
      .parse = cfg_value_video_file, .off = C(video.file), .def = "comparison.mp4",
      .type_doc = "string", .range_doc = "ends in `.mp4`, relative, no `..`",
      .help = "file name inside the output folder; it may name a subfolder "
              "(`sub/x.mp4`, made by the run), but may not lead out of the folder: no "
              "`..` segment, and no symbolic link in the output folder on its way (the "
              "folder is replaced as a whole; checked before the run, `--dry-run` too)." },
    { .scope = CFG_S_VIDEO, .name = "motion", .type = CFG_V_STRING, .off = C(video.motion),
      .def_doc = "the first motion that is reconstructed",
      .range_doc = "a motion name (file stem)",
      .help = "which motion is shown. It must be one that is reconstructed: a test motion; "
              "with `leave_one_out` a training motion (shown from the fold that holds it "
              "out); with no test motions a training motion (in-sample). Example: "
              "`motion = 07_01`" },
    { .scope = CFG_S_VIDEO, .name = "panels", .type = CFG_V_CUSTOM, .flags = CFG_F_REPEAT,
      .parse = cfg_value_panels, .type_doc = "list, repeatable",
      .def_doc = "`original`, then each method at its largest dim; without a method "
                 "section one per motion (train, then test; the first 12)",
      .range_doc = "1 … 12 entries",
      .help = "one panel per entry, in reading order: `original`, `<method id>:<dim>` (the "
              "dim must be one of that method's dims), `<method id>` alone (its largest "
              "dim; for a `var_fraction` PCA, the chosen one), or `amc:<file>.amc` (a "
              "motion read back from an AMC file, relative to the config, e.g. an earlier "
              "run's `amc/` output; it is read on the shown motion's skeleton, which must "
              "be an ASF, or on the one named after an `@`: `amc:<file>.amc@<file>.asf`; "
              "it is read at the analysis frame rate and must have the shown motion's "
              "frame count; its label gives its error against the original). Without a "
              "method section a motion's name (file stem) is a panel too. Example: "
              "`panels = original pca:2 pca:5 pca:10 kpca:20 isomap:10`" },
    { .scope = CFG_S_VIDEO, .name = "rows", .type = CFG_V_INT, .lo = 0, .hi = CFG_MAX_PANELS,
      .off = C(video.rows), .def = "0",
      .help = "panel grid rows, `0` = automatic. With `rows` and `cols` both set, "
              "`rows × cols` must hold every panel." },
    { .scope = CFG_S_VIDEO, .name = "cols", .type = CFG_V_INT, .lo = 0, .hi = CFG_MAX_PANELS,
      .off = C(video.cols), .def = "0",
      .help = "panel grid columns, `0` = automatic." },
    { .scope = CFG_S_VIDEO, .name = "width", .type = CFG_V_INT, .flags = CFG_F_EVEN,
      .lo = 64, .hi = 7680, .off = C(video.width), .def = "1280",
      .help = "frame width in pixels (even for YUV 4:2:0)." },
    { .scope = CFG_S_VIDEO, .name = "height", .type = CFG_V_INT, .flags = CFG_F_EVEN,
      .lo = 64, .hi = 4320, .off = C(video.height), .def = "720",
      .help = "frame height in pixels (even for YUV 4:2:0)." },
    { .scope = CFG_S_VIDEO, .name = "fps", .type = CFG_V_NUM, .flags = CFG_F_LO_OPEN,
      .lo = 0, .hi = 240, .off = C(video.fps), .def = "30",
      .help = "video frame rate; the motion is resampled by time to it." },
    { .scope = CFG_S_VIDEO, .name = "crf", .type = CFG_V_INT, .lo = 1, .hi = 51,
      .off = C(video.crf), .def = "23",
      .help = "x264 constant rate factor: lower is better quality and bigger." },
    { .scope = CFG_S_VIDEO, .name = "preset", .type = CFG_V_WORD_STR, .words = x264_presets,
      .off = C(video.preset), .def = "superfast",
      .help = "x264 speed/size trade-off, fastest first." },
    { .scope = CFG_S_VIDEO, .name = "threads", .type = CFG_V_INT, .lo = 1, .hi = 16,
      .off = C(video.threads), .def = "2",
      .help = "encoder threads. Fixed rather than automatic because x264's output depends "
              "on its thread count: the same config gives byte-identical files on any "
              "machine." },
    { .scope = CFG_S_VIDEO, .name = "antialias", .type = CFG_V_BOOL,
      .off = C(video.antialias), .def = "true",
      .help = "antialiased figures: the figure shader writes each pixel's coverage of the "
              "outline (a ramp one pixel wide), so the edges are smooth at about the cost "
              "of hard ones; `false` gives hard edges. `bench_render` prints rendering with "
              "and without it." },
    { .scope = CFG_S_VIDEO, .name = "overlay", .type = CFG_V_BOOL, .off = C(video.overlay),
      .def = "false",
      .help = "`true`: each reconstruction panel also shows the original as a translucent "
              "ghost." },
    { .scope = CFG_S_VIDEO, .name = "joint_errors", .type = CFG_V_BOOL,
      .off = C(video.joint_errors), .def = "false",
      .help = "`true`: each joint of a reconstruction (and the bone to it) is coloured by its "
              "position error in that frame, from the panel's colour (0 cm) to red (15 cm "
              "or more)." },
    { .scope = CFG_S_VIDEO, .name = "camera", .type = CFG_V_WORD, .words = w_camera,
      .off = C(video.camera_fixed), .def = "follow",
      .help = "`follow`: the camera tracks the root on the ground plane; `fixed`: one view "
              "framing the whole motion." },
    { .scope = CFG_S_VIDEO, .name = "azimuth", .type = CFG_V_NUM, .lo = -360, .hi = 360,
      .off = C(video.azimuth), .def = "90",
      .help = "camera angle around the vertical axis, degrees (0 is a valid angle; 0 looks "
              "along -Z, 90 along -X). The default, 90, is the side view of the CMU walks, "
              "which go along Z: over 07_01 the joints' projected motion (each joint's "
              "extent across and up the image, summed) measured 699 cm at 0, 1151 at 30, "
              "1566 at 60, 1731 at 90 (the largest), 1642 at 120 and 899 at 180." },
    { .scope = CFG_S_VIDEO, .name = "elevation", .type = CFG_V_NUM, .lo = -89, .hi = 89,
      .off = C(video.elevation), .def = "12",
      .help = "camera angle above the ground plane, degrees." },
    { .scope = CFG_S_VIDEO, .name = "distance", .type = CFG_V_NUM, .lo = 0, .hi = 1e6,
      .off = C(video.distance), .def = "0",
      .help = "camera distance in centimetres; `0` frames the figure automatically." },
    { .scope = CFG_S_VIDEO, .name = "fov", .type = CFG_V_NUM, .lo = 5, .hi = 120,
      .off = C(video.fov), .def = "35",
      .help = "vertical field of view, degrees." },
    { .scope = CFG_S_VIDEO, .name = "stills", .type = CFG_V_INT_LIST, .lo = 1, .hi = 1e8,
      .off = C(video.stills), .off_n = C(video.nstills),
      .help = "output frame numbers (1-based) also written as PNG: "
              "`<dir>/stills/<file stem>_<n>.png`. Stored sorted. Example: "
              "`stills = 1 40`" },
};
const int cfg_nkeys = (int)(sizeof cfg_keys / sizeof cfg_keys[0]);

const cfg_key *cfg_key_find(unsigned scope, const char *name)
{
    for (int i = 0; i < cfg_nkeys; i++)
        if ((cfg_keys[i].scope & scope) && !strcmp(cfg_keys[i].name, name))
            return &cfg_keys[i];
    return NULL;
}

const cfg_section *cfg_section_find(const char *name)
{
    for (int i = 0; i < cfg_nsections; i++)
        if (cfg_sections[i].method < 0 && !strcmp(cfg_sections[i].name, name))
            return &cfg_sections[i];
    return NULL;
}

const cfg_section *cfg_section_of_method(int t)
{
    for (int i = 0; i < cfg_nsections; i++)
        if (cfg_sections[i].method == t)
            return &cfg_sections[i];
    return NULL;
}

const cfg_section *cfg_section_of_key(const cfg_key *k)
{
    for (int i = 0; i < cfg_nsections; i++)
        if (cfg_sections[i].scope & k->scope)
            return &cfg_sections[i];
    return NULL;
}

const char *cfg_method_type_name(cfg_method_type t)
{
    const cfg_section *s = cfg_section_of_method((int)t);
    return s ? s->name : "?";
}
