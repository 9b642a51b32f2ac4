/* Bad input through the real binary, one table for every kind of input:
 * ASF, AMC, BVH, INI config and command-line arguments. Each bad input is
 * built at test time from a real vendored file (data/cmu/) or the base
 * config below: truncated at structural points, garbage injected, CRLF and
 * mixed endings, overlong lines and names, unknown and duplicate bones, a
 * bone missing from a frame, wrong value counts, non-numeric, NaN, infinite
 * and absurd values, frame gaps and repeats, a motion for another skeleton;
 * for configs unknown keys, wrong types, r <= 0, r > d, sigma <= 0, k >= N,
 * panels naming results the run does not compute, missing and unreadable
 * files, an output folder that cannot be written.
 *
 * Every case asserts exit status 2, a message "<file>:<line>: error: ..."
 * (the bad file and the line of the problem; command-line mistakes have no
 * file and say "mocaprender: error: ...") containing what the problem is,
 * and that the case's folder holds exactly the files the test put there
 * afterwards: no output folder, no output file, no temporary file.
 *
 * Scratch files: $MR_TEST_TMP/badinput/<case>/. Runs from the repository
 * root; the binary is $MR_TEST_BIN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fileio.h"
#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 400];
static char bin[sizeof root + 512];

#define ASF07 "data/cmu/subjects/07/07.asf"
#define AMC0702 "data/cmu/subjects/07/07_02.amc"
#define BVH13101 "data/cmu/bvh/131_01.bvh"

/* What a case feeds the program. */
enum kind { K_ASF, K_AMC, K_BVH, K_INI, K_CLI };

/* How the case's file is made from its source (lines are 1-based). */
enum op {
    OP_EMPTY,      /* a file of 0 bytes */
    OP_KEEP,       /* the first `line` - 1 lines, then `arg` bytes of line `line` */
    OP_REPLACE,    /* line `line` becomes `text` */
    OP_INSERT,     /* `text` is inserted before line `line` */
    OP_DELETE,     /* line `line` is removed */
    OP_GARBAGE,    /* `arg` bytes 0x00..0xff replace line `line` */
    OP_LONGLINE,   /* line `line` becomes `text` (a printf format) with `arg`
                      copies of `unit` in place of its %s */
    OP_SOURCE,     /* the source file unchanged (the problem is elsewhere) */
};

/* Line endings the file is written with. */
enum eol { EOL_SOURCE, EOL_CRLF, EOL_MIXED, EOL_CR };

typedef struct bad {
    const char *name;
    enum kind kind;
    const char *src;      /* source file (repository-relative); NULL for K_INI = the base config */
    enum op op;
    int line, arg;
    const char *text;
    enum eol eol;
    int want_line;        /* line in the message; 0 = no line (file or program only) */
    const char *want;     /* part of the message that names the problem */
    const char *ini_extra;/* K_ASF/K_AMC/K_BVH: replaces the config's method sections;
                             K_CLI: the arguments (%s = the good config) */
    const char *unit;     /* OP_LONGLINE: the repeated unit */
} bad;

/* The base config: every case of kind K_INI is a mutation of these lines.
 * {ASF}, {TRAIN}, {TEST} are replaced by the case's files (K_ASF, K_AMC,
 * K_BVH) or the real ones; {METHODS} by the case's method sections. */
static const char *const base_ini[] = {
    /*  1 */ "[data]",
    /*  2 */ "skeleton = {ASF}",
    /*  3 */ "train = {TRAIN}",
    /*  4 */ "test = {TEST}",
    /*  5 */ "fps = 30",
    /*  6 */ "{METHODS}",
    /*  7 */ "[output]",
    /*  8 */ "dir = out",
    /*  9 */ "[video]",
    /* 10 */ "enabled = false",
};
#define NBASE ((int)(sizeof base_ini / sizeof base_ini[0]))

/* Method sections of the INI cases: lines 6-13 once expanded. */
#define INI_METHODS "[pca]\ndims = 2 5\n[kpca]\ndims = 2\nsigma = median\n[isomap]\ndims = 2\nneighbors = 8"
#define VIDEO_ON "enabled = true\npanels = original pca:2\nwidth = 160\nheight = 90"

static const bad cases[] = {
    /* ---- ASF (07.asf: 338 lines; :bonedata at 17, first bone 18-24, lfemur 25-35,
     *      :hierarchy at 312, its end at 338) ---- */
    {"asf_empty", K_ASF, ASF07, OP_EMPTY, 0, 0, NULL, 0, 0, "empty file", NULL, NULL},
    {"asf_trunc_header", K_ASF, ASF07, OP_KEEP, 4, 0, NULL, 0, 1, "no :root or :bonedata section", NULL, NULL},
    {"asf_trunc_units", K_ASF, ASF07, OP_KEEP, 7, 0, NULL, 0, 1, "no :root or :bonedata section", NULL, NULL},
    {"asf_trunc_root", K_ASF, ASF07, OP_KEEP, 14, 0, NULL, 0, 13, "no bones: the :bonedata section is missing", NULL, NULL},
    {"asf_trunc_bonedata", K_ASF, ASF07, OP_KEEP, 18, 0, NULL, 0, 17, "no bones: the :bonedata section is empty", NULL, NULL},
    {"asf_trunc_begin", K_ASF, ASF07, OP_KEEP, 19, 0, NULL, 0, 18, "input ends inside a bone block", NULL, NULL},
    {"asf_trunc_in_bone", K_ASF, ASF07, OP_KEEP, 22, 0, NULL, 0, 21, "input ends inside a bone block", NULL, NULL},
    {"asf_trunc_mid_number", K_ASF, ASF07, OP_KEEP, 21, 20, NULL, 0, 21, "direction needs 3 values, found 1", NULL, NULL},
    {"asf_trunc_limits", K_ASF, ASF07, OP_KEEP, 33, 0, NULL, 0, 32, "input ends inside a bone block", NULL, NULL},
    {"asf_trunc_after_bones", K_ASF, ASF07, OP_KEEP, 312, 0, NULL, 0, 18, "bone 'lhipjoint' has no parent in :hierarchy", NULL, NULL},
    {"asf_trunc_hierarchy", K_ASF, ASF07, OP_KEEP, 320, 0, NULL, 0, 319, "input ends inside :hierarchy", NULL, NULL},
    {"asf_garbage", K_ASF, ASF07, OP_GARBAGE, 30, 256, NULL, 0, 30, "binary data (byte 0x00", NULL, NULL},
    {"asf_crlf_bad_number", K_ASF, ASF07, OP_REPLACE, 22, 0, "     length 6.9x", EOL_CRLF, 22, "'6.9x' is not a number", NULL, NULL},
    {"asf_mixed_bad_number", K_ASF, ASF07, OP_REPLACE, 29, 0, "     length two", EOL_MIXED, 29, "'two' is not a number", NULL, NULL},
    {"asf_cr_bad_number", K_ASF, ASF07, OP_REPLACE, 29, 0, "     length 1 2", EOL_CR, 29, "unexpected '2' after bone key", NULL, NULL},
    {"asf_long_line", K_ASF, ASF07, OP_LONGLINE, 22, 100000, "     length %s", 0, 22, "length: 'xxxxxxxx", NULL, "x"},
    {"asf_long_name", K_ASF, ASF07, OP_LONGLINE, 20, 5000, "     name %s", 0, 314, "hierarchy names unknown bone 'lhipjoint'", NULL, "n"},
    {"asf_duplicate_bone", K_ASF, ASF07, OP_REPLACE, 27, 0, "     name lhipjoint", 0, 27, "bone 'lhipjoint' defined twice", NULL, NULL},
    {"asf_unknown_bone_in_hierarchy", K_ASF, ASF07, OP_REPLACE, 315, 0, "    lhipjoint nosuchbone", 0, 315, "unknown bone 'nosuchbone'", NULL, NULL},
    {"asf_bone_without_parent", K_ASF, ASF07, OP_DELETE, 316, 0, NULL, 0, 36, "bone 'ltibia' has no parent in :hierarchy", NULL, NULL},
    {"asf_nan", K_ASF, ASF07, OP_REPLACE, 22, 0, "     length nan", 0, 22, "not finite", NULL, NULL},
    {"asf_inf", K_ASF, ASF07, OP_REPLACE, 21, 0, "     direction inf 0 0", 0, 21, "not finite", NULL, NULL},
    {"asf_absurd_length", K_ASF, ASF07, OP_REPLACE, 22, 0, "     length 1e300", 0, 22, "absurd magnitude", NULL, NULL},
    {"asf_wrong_count", K_ASF, ASF07, OP_REPLACE, 21, 0, "     direction 0.69 -0.64", 0, 21, "direction needs 3 values, found 2", NULL, NULL},
    {"asf_limits_count", K_ASF, ASF07, OP_REPLACE, 32, 0, "    limits (-160.0)", 0, 32, "limits of bone 'lfemur'", NULL, NULL},
    {"asf_unknown_dof", K_ASF, ASF07, OP_REPLACE, 31, 0, "    dof rx ry rw", 0, 31, "unknown dof 'rw'", NULL, NULL},

    /* ---- AMC (07_02.amc: 3 header lines, then per frame its number and 29
     *      bone lines; frame 1 at line 4, frame 2 at 34, frame 3 at 64) ---- */
    {"amc_empty", K_AMC, AMC0702, OP_EMPTY, 0, 0, NULL, 0, 0, "empty file", NULL, NULL},
    {"amc_trunc_header", K_AMC, AMC0702, OP_KEEP, 3, 0, NULL, 0, 0, "no frames", NULL, NULL},
    {"amc_trunc_no_frames", K_AMC, AMC0702, OP_KEEP, 4, 0, NULL, 0, 0, "no frames", NULL, NULL},
    {"amc_trunc_after_frame_number", K_AMC, AMC0702, OP_KEEP, 65, 0, NULL, 0, 64, "input ends inside frame 3 (line 64): no line for bone 'root'", NULL, NULL},
    {"amc_trunc_after_bone_name", K_AMC, AMC0702, OP_KEEP, 66, 5, NULL, 0, 66, "unknown bone 'lower'", NULL, NULL},
    {"amc_trunc_mid_frame", K_AMC, AMC0702, OP_KEEP, 80, 0, NULL, 0, 79, "input ends inside frame 3 (line 64)", NULL, NULL},
    {"amc_trunc_mid_values", K_AMC, AMC0702, OP_KEEP, 67, 20, NULL, 0, 67, "'-' is not a number", NULL, NULL},
    {"amc_garbage", K_AMC, AMC0702, OP_GARBAGE, 40, 200, NULL, 0, 40, "binary data (byte 0x00", NULL, NULL},
    {"amc_crlf_bad_count", K_AMC, AMC0702, OP_REPLACE, 40, 0, "lfemur 1 2", EOL_CRLF, 40, "'lfemur' has 2 values", NULL, NULL},
    {"amc_mixed_bad_count", K_AMC, AMC0702, OP_REPLACE, 70, 0, "lfemur 1 2 3 4", EOL_MIXED, 70, "'lfemur' has 4 values", NULL, NULL},
    {"amc_cr_bad_count", K_AMC, AMC0702, OP_REPLACE, 70, 0, "lfemur 1 2", EOL_CR, 70, "'lfemur' has 2 values", NULL, NULL},
    {"amc_long_line", K_AMC, AMC0702, OP_LONGLINE, 40, 100000, "lfemur %s", 0, 40, "has 100000 values", NULL, "1 "},
    {"amc_long_name", K_AMC, AMC0702, OP_LONGLINE, 40, 5000, "%s 1 2 3", 0, 40, "unknown bone", NULL, "b"},
    {"amc_unknown_bone", K_AMC, AMC0702, OP_REPLACE, 40, 0, "tail 1 2 3", 0, 40, "unknown bone 'tail'", NULL, NULL},
    {"amc_duplicate_bone", K_AMC, AMC0702, OP_INSERT, 40, 0, "thorax 1 2 3", 0, 40, "bone 'thorax' appears twice in frame 2", NULL, NULL},
    {"amc_missing_bone", K_AMC, AMC0702, OP_DELETE, 40, 0, NULL, 0, 34, "frame 2 has no line for bone 'upperneck'", NULL, NULL},
    {"amc_not_numeric", K_AMC, AMC0702, OP_REPLACE, 40, 0, "lfemur 1 x2 3", 0, 40, "'x2' is not a number", NULL, NULL},
    {"amc_nan", K_AMC, AMC0702, OP_REPLACE, 40, 0, "lfemur 1 nan 3", 0, 40, "not finite", NULL, NULL},
    {"amc_inf", K_AMC, AMC0702, OP_REPLACE, 40, 0, "lfemur -inf 2 3", 0, 40, "not finite", NULL, NULL},
    {"amc_absurd", K_AMC, AMC0702, OP_REPLACE, 40, 0, "lfemur 1e300 2 3", 0, 40, "absurd magnitude", NULL, NULL},
    {"amc_frame_gap", K_AMC, AMC0702, OP_REPLACE, 34, 0, "3", 0, 34, "frame 3 follows frame 1 (expected 2)", NULL, NULL},
    {"amc_frame_repeat", K_AMC, AMC0702, OP_REPLACE, 64, 0, "2", 0, 64, "frame 2 follows frame 2 (expected 3)", NULL, NULL},
    {"amc_frame_not_number", K_AMC, AMC0702, OP_REPLACE, 34, 0, "2x", 0, 34, "'2x'", NULL, NULL},
    {"amc_is_bvh", K_AMC, "data/cmu/bvh/131_01.bvh", OP_SOURCE, 0, 0, NULL, 0, 1, "'HIERARCHY' before the first frame number", NULL, NULL},
    {"amc_other_skeleton_dofs", K_AMC, AMC0702, OP_REPLACE, 40, 0, "lhipjoint 1 2 3", 0, 40, "bone 'lhipjoint' has 3 values, its dof line declares 0", NULL, NULL},

    /* ---- BVH (131_01.bvh: CRLF and LF mixed as published; MOTION at 185,
     *      Frames at 186, Frame Time at 187, frame 1 at 188) ---- */
    {"bvh_empty", K_BVH, BVH13101, OP_EMPTY, 0, 0, NULL, 0, 0, "empty file", NULL, NULL},
    {"bvh_trunc_hierarchy", K_BVH, BVH13101, OP_KEEP, 2, 0, NULL, 0, 2, "input ends where 'ROOT' was expected", NULL, NULL},
    {"bvh_trunc_in_joint", K_BVH, BVH13101, OP_KEEP, 12, 0, NULL, 0, 12, "input ends inside the hierarchy", NULL, NULL},
    {"bvh_trunc_mid_offset", K_BVH, BVH13101, OP_KEEP, 12, 12, NULL, 0, 12, "input ends inside OFFSET", NULL, NULL},
    {"bvh_trunc_before_motion", K_BVH, BVH13101, OP_KEEP, 185, 0, NULL, 0, 185, "input ends where 'MOTION' was expected", NULL, NULL},
    {"bvh_trunc_frames_line", K_BVH, BVH13101, OP_KEEP, 187, 0, NULL, 0, 187, "input ends where 'Frame' was expected", NULL, NULL},
    {"bvh_trunc_motion_data", K_BVH, BVH13101, OP_KEEP, 300, 0, NULL, 0, 300, "Frames: declares 994 frames, the file has 112", NULL, NULL},
    {"bvh_trunc_mid_frame", K_BVH, BVH13101, OP_KEEP, 190, 100, NULL, 0, 190, "input ends inside frame 3 (14 of 96 values)", NULL, NULL},
    {"bvh_garbage", K_BVH, BVH13101, OP_GARBAGE, 20, 256, NULL, 0, 20, "binary data (byte 0x00", NULL, NULL},
    {"bvh_crlf_bad_number", K_BVH, BVH13101, OP_REPLACE, 12, 0, "OFFSET 1.2 x 0.7", EOL_CRLF, 12, "'x' is not a number", NULL, NULL},
    {"bvh_lf_bad_number", K_BVH, BVH13101, OP_REPLACE, 12, 0, "OFFSET 1.2 y 0.7", EOL_SOURCE, 12, "'y' is not a number", NULL, NULL},
    {"bvh_cr_bad_number", K_BVH, BVH13101, OP_REPLACE, 12, 0, "OFFSET 1.2 z 0.7", EOL_CR, 12, "'z' is not a number", NULL, NULL},
    {"bvh_long_line", K_BVH, BVH13101, OP_LONGLINE, 190, 100000, "%s", 0, 190, "frame 3 has 100000 values, the hierarchy declares 96 channels", NULL, "0 "},
    {"bvh_long_name", K_BVH, BVH13101, OP_LONGLINE, 6, 5000, "\t%s", 0, 6, "unexpected 'nnnnnnnn", NULL, "n"},
    {"bvh_duplicate_joint", K_BVH, BVH13101, OP_REPLACE, 10, 0, "\t\tJOINT LHipJoint", 0, 10, "joint 'LHipJoint' appears twice", NULL, NULL},
    {"bvh_channel_unknown", K_BVH, BVH13101, OP_REPLACE, 9, 0, "\t\tCHANNELS 3 Zrotation Yrotation Wrotation", 0, 9, "unknown channel 'Wrotation'", NULL, NULL},
    {"bvh_channel_count", K_BVH, BVH13101, OP_REPLACE, 9, 0, "\t\tCHANNELS 9 Zrotation Yrotation Xrotation", 0, 9, "CHANNELS count 9 is not 0..6", NULL, NULL},
    {"bvh_wrong_count", K_BVH, BVH13101, OP_REPLACE, 190, 0, "1 2 3", 0, 190, "frame 3 has 3 values, the hierarchy declares 96 channels", NULL, NULL},
    {"bvh_not_numeric", K_BVH, BVH13101, OP_REPLACE, 186, 0, "Frames: many", 0, 186, "Frames: 'many' is not a number", NULL, NULL},
    {"bvh_nan", K_BVH, BVH13101, OP_REPLACE, 4, 0, "\tOFFSET nan 0 0", 0, 4, "not finite", NULL, NULL},
    {"bvh_inf_frame", K_BVH, BVH13101, OP_REPLACE, 187, 0, "Frame Time: inf", 0, 187, "not finite", NULL, NULL},
    {"bvh_absurd", K_BVH, BVH13101, OP_REPLACE, 4, 0, "\tOFFSET 1e300 0 0", 0, 4, "absurd magnitude", NULL, NULL},
    {"bvh_frame_count_more", K_BVH, BVH13101, OP_REPLACE, 186, 0, "Frames: 995", 0, 1182, "Frames: declares 995 frames, the file has 994", NULL, NULL},
    {"bvh_frame_count_less", K_BVH, BVH13101, OP_REPLACE, 186, 0, "Frames: 993", 0, 1181, "more motion lines than the 993 frames declared", NULL, NULL},
    {"bvh_other_skeleton", K_BVH, BVH13101, OP_SOURCE, 0, 0, NULL, 0, 4, "a motion for another skeleton",
     "[pca]\ndims = 2", NULL},

    /* ---- INI config: mutations of the base config (lines 6-13 are
     *      INI_METHODS: [pca] 6, dims 7, [kpca] 8, dims 9, sigma 10,
     *      [isomap] 11, dims 12, neighbors 13; [output] 14, dir 15,
     *      [video] 16, enabled 17) ---- */
    {"ini_empty", K_INI, NULL, OP_EMPTY, 0, 0, NULL, 0, 0, "no training motions", NULL, NULL},
    {"ini_trunc_section", K_INI, NULL, OP_KEEP, 6, 3, NULL, 0, 6, "syntax error", NULL, NULL},
    {"ini_trunc_key", K_INI, NULL, OP_KEEP, 5, 4, NULL, 0, 5, "syntax error", NULL, NULL},
    {"ini_trunc_data_only", K_INI, NULL, OP_KEEP, 6, 0, NULL, 0, 0, "no method sections", NULL, NULL},
    {"ini_garbage", K_INI, NULL, OP_GARBAGE, 5, 256, NULL, 0, 5, "NUL byte in the configuration", NULL, NULL},
    {"ini_crlf_bad_type", K_INI, NULL, OP_REPLACE, 5, 0, "fps = fast", EOL_CRLF, 5, "'fast' is not a number", NULL, NULL},
    {"ini_mixed_bad_type", K_INI, NULL, OP_REPLACE, 7, 0, "dims = two", EOL_MIXED, 7, "[pca] dims: 'two' is not a whole number", NULL, NULL},
    {"ini_cr_bad_type", K_INI, NULL, OP_REPLACE, 5, 0, "fps = fast", EOL_CR, 5, "'fast' is not a number", NULL, NULL},
    {"ini_long_line", K_INI, NULL, OP_LONGLINE, 5, 100000, "%s = 1", 0, 5, "line too long: 100004 characters", NULL, "x"},
    {"ini_long_section", K_INI, NULL, OP_LONGLINE, 6, 5000, "[%s]", 0, 6, "line too long", NULL, "n"},
    {"ini_unknown_key", K_INI, NULL, OP_INSERT, 5, 0, "speed = 3", 0, 5, "unknown key 'speed' in [data]", NULL, NULL},
    {"ini_unknown_section", K_INI, NULL, OP_INSERT, 14, 0, "[lda]", 0, 14, "unknown section '[lda]'", NULL, NULL},
    {"ini_duplicate_key", K_INI, NULL, OP_INSERT, 6, 0, "fps = 60", 0, 6, "[data] fps given twice (first on line 5)", NULL, NULL},
    {"ini_wrong_type_bool", K_INI, NULL, OP_REPLACE, 17, 0, "enabled = maybe", 0, 17, "'maybe' is not a boolean", NULL, NULL},
    {"ini_wrong_type_int", K_INI, NULL, OP_REPLACE, 13, 0, "neighbors = 8.5", 0, 13, "'8.5' is not a whole number", NULL, NULL},
    {"ini_not_numeric", K_INI, NULL, OP_REPLACE, 7, 0, "dims = 2 five", 0, 7, "'five' is not a whole number", NULL, NULL},
    {"ini_nan", K_INI, NULL, OP_REPLACE, 5, 0, "fps = nan", 0, 5, "[data] fps: 'nan' is not a number", NULL, NULL},
    {"ini_inf", K_INI, NULL, OP_REPLACE, 10, 0, "sigma = inf", 0, 10, "[kpca] sigma: 'inf' is not a number", NULL, NULL},
    {"ini_absurd", K_INI, NULL, OP_REPLACE, 5, 0, "fps = 1e300", 0, 5, "[data] fps = 1e300 is out of range", NULL, NULL},
    {"ini_r_zero", K_INI, NULL, OP_REPLACE, 7, 0, "dims = 0 2", 0, 7, "[pca] dims: 0 is out of range", NULL, NULL},
    {"ini_r_negative", K_INI, NULL, OP_REPLACE, 9, 0, "dims = -3", 0, 9, "[kpca] dims: -3 is out of range", NULL, NULL},
    {"ini_r_above_d", K_INI, NULL, OP_REPLACE, 7, 0, "dims = 2 61", 0, 6, "61 exceeds the 60 features", NULL, NULL},
    {"ini_sigma_zero", K_INI, NULL, OP_REPLACE, 10, 0, "sigma = 0", 0, 10, "[kpca] sigma = 0 must be positive", NULL, NULL},
    {"ini_sigma_negative", K_INI, NULL, OP_REPLACE, 10, 0, "sigma = -1.5", 0, 10, "[kpca] sigma = -1.5 must be positive", NULL, NULL},
    {"ini_k_above_n", K_INI, NULL, OP_REPLACE, 13, 0, "neighbors = 5000", 0, 11, "[isomap] neighbors: 5000, but there are only 83 training poses (k must be smaller than N)", NULL, NULL},
    {"ini_panel_not_computed_dim", K_INI, NULL, OP_REPLACE, 17, 0, VIDEO_ON "\npanels = original pca:3", 0, 21, "'pca:3': 3 is not one of [pca] dims", NULL, NULL},
    {"ini_panel_unknown_method", K_INI, NULL, OP_REPLACE, 17, 0, "enabled = true\npanels = original lle:2", 0, 18, "'lle:2' names no configured method", NULL, NULL},
    {"ini_panel_unknown_motion", K_INI, NULL, OP_REPLACE, 17, 0, "enabled = true\nmotion = 07_09\npanels = original pca:2", 0, 18, "'07_09' is not a test motion", NULL, NULL},
    {"ini_missing_skeleton", K_INI, NULL, OP_REPLACE, 2, 0, "skeleton = nothere.asf", 0, 2, "nothere.asf': No such file or directory", NULL, NULL},
    {"ini_missing_motion", K_INI, NULL, OP_REPLACE, 4, 0, "test = nothere.amc", 0, 4, "nothere.amc': No such file or directory", NULL, NULL},
    {"ini_unreadable_motion", K_INI, NULL, OP_REPLACE, 4, 0, "test = adir.amc", 0, 4, "adir.amc' is not a file", NULL, NULL}, /* a folder */
    {"ini_output_not_writable", K_INI, NULL, OP_REPLACE, 15, 0, "dir = blocker/out", 0, 15, "[output] dir: cannot create", NULL, NULL},
    {"ini_no_method", K_INI, NULL, OP_DELETE, 6, 0, NULL, 0, 6, "unknown key 'dims' in [data]", NULL, NULL},

    /* ---- command-line arguments (%s: a good config) ---- */
    {"cli_no_args", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "no config file given", "", NULL},
    {"cli_unknown_option", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "unknown option '--frobnicate'", "--frobnicate %s", NULL},
    {"cli_unknown_short", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "unknown option '-x'", "-x %s", NULL},
    {"cli_output_no_value", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "option '-o' needs a folder", "%s -o", NULL},
    {"cli_output_empty", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "option '--output' needs a folder", "--output= %s", NULL},
    {"cli_two_configs", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "more than one config file", "%s %s", NULL},
    {"cli_missing_config", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "cannot open the configuration: No such file", "nothere.ini", NULL},
    {"cli_config_is_folder", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "cannot read the configuration: it is a directory, not a file", "adir.amc", NULL},
    {"cli_output_not_writable", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "-o: cannot create", "-o blocker/x %s", NULL},
    {"cli_option_with_value", K_CLI, NULL, OP_SOURCE, 0, 0, NULL, 0, 0, "unknown option '--dry-run=yes'", "--dry-run=yes %s", NULL},
};
#define NCASES ((int)(sizeof cases / sizeof cases[0]))

/* ---- building the files ------------------------------------------------ */

typedef struct lines {
    char **s;   /* line text without terminator */
    char **t;   /* its terminator as in the source ("\n", "\r\n", "") */
    int n;
    int cap;    /* entries allocated in s and t */
} lines;

/* The arrays grow by doubling: one realloc per line made splitting an AMC
 * file of 10,000 lines quadratic, seconds per case under ASan (whose
 * realloc always copies). */
static void lines_add(lines *L, const char *s, size_t n, const char *t)
{
    if (L->n == L->cap) {
        L->cap = L->cap ? 2 * L->cap : 256;
        L->s = realloc(L->s, sizeof *L->s * (size_t)L->cap);
        L->t = realloc(L->t, sizeof *L->t * (size_t)L->cap);
        assert_non_null(L->s);
        assert_non_null(L->t);
    }
    L->s[L->n] = strndup(s, n);
    L->t[L->n] = strdup(t);
    L->n++;
}

/* Splits text at LF (keeping CR as part of the terminator). */
static void lines_split(lines *L, const char *text, size_t len)
{
    const char *p = text, *end = text + len;
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *le = nl ? nl : end;
        int cr = le > p && le[-1] == '\r';
        lines_add(L, p, (size_t)(le - p - cr), nl ? (cr ? "\r\n" : "\n") : "");
        p = nl ? nl + 1 : end;
    }
}

static void lines_free(lines *L)
{
    for (int i = 0; i < L->n; i++) {
        free(L->s[i]);
        free(L->t[i]);
    }
    free(L->s);
    free(L->t);
    memset(L, 0, sizeof *L);
}

/* Inserts a line (terminator "\n") before index i (0-based). */
static void lines_insert(lines *L, int i, const char *s)
{
    lines_add(L, "", 0, "\n");
    free(L->s[L->n - 1]);
    free(L->t[L->n - 1]);
    memmove(L->s + i + 1, L->s + i, sizeof *L->s * (size_t)(L->n - 1 - i));
    memmove(L->t + i + 1, L->t + i, sizeof *L->t * (size_t)(L->n - 1 - i));
    L->s[i] = strdup(s);
    L->t[i] = strdup("\n");
}

static void lines_delete(lines *L, int i)
{
    free(L->s[i]);
    free(L->t[i]);
    memmove(L->s + i, L->s + i + 1, sizeof *L->s * (size_t)(L->n - 1 - i));
    memmove(L->t + i, L->t + i + 1, sizeof *L->t * (size_t)(L->n - 1 - i));
    L->n--;
}

static char *repeat(const char *unit, int times)
{
    size_t u = strlen(unit);
    char *s = malloc(u * (size_t)times + 1);
    assert_non_null(s);
    for (int i = 0; i < times; i++)
        memcpy(s + u * (size_t)i, unit, u);
    s[u * (size_t)times] = 0;
    return s;
}

/* Writes the case's mutation of L to path. */
static void write_mutation(const bad *bc, lines *L, const char *path)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    if (bc->op == OP_EMPTY) {
        fclose(f);
        return;
    }
    int i = bc->line - 1;
    switch (bc->op) {
    case OP_REPLACE:
        free(L->s[i]);
        L->s[i] = strdup(bc->text);
        break;
    case OP_INSERT:
        lines_insert(L, i, bc->text);
        break;
    case OP_DELETE:
        lines_delete(L, i);
        break;
    case OP_LONGLINE: {
        char *r = repeat(bc->unit, bc->arg);
        size_t cap = strlen(r) + strlen(bc->text) + 1;
        char *l = malloc(cap);
        assert_non_null(l);
        snprintf(l, cap, bc->text, r);
        free(r);
        free(L->s[i]);
        L->s[i] = l;
        break;
    }
    case OP_GARBAGE: {
        char *g = malloc((size_t)bc->arg);
        assert_non_null(g);
        for (int k = 0; k < bc->arg; k++)
            g[k] = (char)(k == '\n' ? 0 : k);
        for (int k = 0; k < i; k++)
            fprintf(f, "%s%s", L->s[k], L->t[k]);
        fwrite(g, 1, (size_t)bc->arg, f);
        fputc('\n', f);
        for (int k = i + 1; k < L->n; k++)
            fprintf(f, "%s%s", L->s[k], L->t[k]);
        free(g);
        fclose(f);
        return;
    }
    default:
        break;
    }
    int n = L->n;
    if (bc->op == OP_KEEP)
        n = i;
    for (int k = 0; k < n; k++) {
        const char *t = L->t[k];
        if (bc->eol == EOL_CRLF)
            t = "\r\n";
        else if (bc->eol == EOL_MIXED)
            t = k % 2 ? "\r\n" : "\n";
        else if (bc->eol == EOL_CR)
            t = "\r";
        fprintf(f, "%s%s", L->s[k], k == L->n - 1 && !*L->t[k] ? "" : t);
    }
    if (bc->op == OP_KEEP && i < L->n)
        fwrite(L->s[i], 1, strlen(L->s[i]) < (size_t)bc->arg ? strlen(L->s[i]) : (size_t)bc->arg, f);
    fclose(f);
}

/* The base config expanded: {ASF}, {TRAIN}, {TEST}, {METHODS}. */
static char *expand_base(const char *asf, const char *train, const char *test, const char *methods)
{
    size_t cap = 1 << 16;
    char *s = malloc(cap);
    assert_non_null(s);
    size_t n = 0;
    for (int i = 0; i < NBASE; i++) {
        const char *l = base_ini[i];
        if (strstr(l, "{ASF}")) {
            if (!asf)
                continue;
            n += (size_t)snprintf(s + n, cap - n, "skeleton = %s\n", asf);
        } else if (strstr(l, "{TRAIN}"))
            n += (size_t)snprintf(s + n, cap - n, "train = %s\n", train);
        else if (strstr(l, "{TEST}")) {
            if (test)
                n += (size_t)snprintf(s + n, cap - n, "test = %s\n", test);
        } else if (strstr(l, "{METHODS}"))
            n += (size_t)snprintf(s + n, cap - n, "%s\n", methods);
        else
            n += (size_t)snprintf(s + n, cap - n, "%s\n", l);
    }
    return s;
}

/* ---- running ------------------------------------------------------------ */

static int run_case(const bad *bc)
{
    char dir[sizeof tmp + 100], path[sizeof dir + 100], cfgp[sizeof dir + 100], args[3000], logp[sizeof dir + 8];
    snprintf(dir, sizeof dir, "%s/%s", tmp, bc->name);
    mkdir(dir, 0777);
    /* helpers every case may name: a folder where a file is expected, and a
     * file where a folder is expected */
    snprintf(path, sizeof path, "%s/adir.amc", dir);
    mkdir(path, 0777);
    snprintf(path, sizeof path, "%s/blocker", dir);
    write_file(path, "a file, not a folder\n");

    char asf[sizeof root + 64], amc[sizeof root + 64], bvh[sizeof root + 64], amc01[sizeof root + 64];
    snprintf(asf, sizeof asf, "%s/" ASF07, root);
    snprintf(amc, sizeof amc, "%s/" AMC0702, root);
    snprintf(amc01, sizeof amc01, "%s/data/cmu/subjects/07/07_01.amc", root);
    snprintf(bvh, sizeof bvh, "%s/data/cmu/bvh/131_03.bvh", root);
    const char *bad_file = NULL;
    char bad_path[sizeof dir + 16];
    lines L = {0};
    if (bc->kind != K_CLI) {
        char *buf = NULL;
        size_t len = 0;
        if (bc->kind == K_INI) {
            char *b = expand_base(asf, amc, amc01, INI_METHODS);
            lines_split(&L, b, strlen(b));
            free(b);
        } else {
            char src[700];
            snprintf(src, sizeof src, "%s/%s", root, bc->src);
            assert_int_equal(fio_read_file(src, &buf, &len, NULL), 0);
            lines_split(&L, buf, len);
            free(buf);
        }
        const char *ext = bc->kind == K_ASF ? "asf" : bc->kind == K_AMC ? "amc"
                        : bc->kind == K_BVH ? "bvh" : "ini";
        snprintf(bad_path, sizeof bad_path, "%s/bad.%s", dir, ext);
        write_mutation(bc, &L, bad_path);
        lines_free(&L);
        bad_file = bad_path;
    }
    const char *methods = bc->kind != K_CLI && bc->ini_extra ? bc->ini_extra : "[pca]\ndims = 2";
    snprintf(cfgp, sizeof cfgp, "%s/run.ini", dir);
    char *text = NULL;
    switch (bc->kind) {
    case K_ASF: text = expand_base(bad_file, amc, NULL, methods); break;
    case K_AMC: text = expand_base(asf, bad_file, NULL, methods); break;
    case K_BVH:
        /* the other-skeleton case mixes a BVH with an ASF/AMC motion */
        text = bc->op == OP_SOURCE ? expand_base(asf, bad_file, amc01, methods)
                                   : expand_base(NULL, bad_file, bvh, methods);
        break;
    case K_INI: snprintf(cfgp, sizeof cfgp, "%s", bad_file); break;
    case K_CLI: text = expand_base(asf, amc, amc01, methods); break;
    }
    if (text) {
        write_file(cfgp, text);
        free(text);
    }
    if (bc->kind == K_CLI) {
        char a[1400];
        snprintf(a, sizeof a, bc->ini_extra, cfgp, cfgp);
        snprintf(args, sizeof args, "%s", a);
    } else {
        snprintf(args, sizeof args, "%s", cfgp);
    }

    char *before = list_dir(dir);
    snprintf(logp, sizeof logp, "%s.log", dir);
    int code = spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .cwd = dir, .out = logp,
                                         .err = logp }, 0);
    char *out = slurp(logp, NULL);
    assert_non_null(out);
    char *after = list_dir(dir);

    /* the location: the bad file (the case's file, or for the INI kind the
     * config; for CLI cases the program) */
    char want[sizeof cfgp + 64];
    const char *where = bc->kind == K_CLI ? "mocaprender" : bad_file;
    if (bc->kind == K_BVH && bc->op == OP_SOURCE)
        where = cfgp; /* mixing skeletons is the config's mistake */
    if (bc->kind == K_AMC && bc->op == OP_SOURCE)
        where = bad_file;
    if (bc->kind == K_CLI && !strncmp(bc->ini_extra, "nothere", 7))
        where = "nothere.ini"; /* the config itself cannot be read */
    if (bc->kind == K_CLI && !strncmp(bc->ini_extra, "adir", 4))
        where = "adir.amc";
    if (bc->want_line > 0)
        snprintf(want, sizeof want, "%s:%d: error: ", where, bc->want_line);
    else
        snprintf(want, sizeof want, "%s", where);
    /* the message sits on the last line of stderr */
    const char *msg = strstr(out, want);
    const char *prob = msg ? strstr(msg, "error: ") : NULL; /* the problem, after the location */
    int ok = code == 2 && prob && strstr(prob, bc->want) &&
             !strcmp(before, after);
    if (!ok)
        fprintf(stderr, "case %s: exit %d, expected 2 and '%s' ... '%s'; files before '%s', after "
                      "'%s'; output:\n%.2000s\n",
                      bc->name, code, want, bc->want, before, after, out);
    free(before);
    free(after);
    free(out);
    return ok;
}

static int failures;

static void test_table(void **state)
{
    (void)state;
    int nkind[5] = {0};
    for (int i = 0; i < NCASES; i++) {
        nkind[cases[i].kind]++;
        /* every case runs even when one fails, so one run lists them all */
        if (!run_case(&cases[i])) {
            print_message("FAILED: %s\n", cases[i].name);
            failures++;
        }
    }
    print_message("bad-input table: %d cases (ASF %d, AMC %d, BVH %d, INI %d, CLI %d), %d failed\n",
                  NCASES, nkind[K_ASF], nkind[K_AMC], nkind[K_BVH], nkind[K_INI], nkind[K_CLI],
                  failures);
    assert_int_equal(failures, 0);
}

int main(void)
{
    /* absolute: each case runs in its own folder */
    if (!getcwd(root, sizeof root) || !scratch_dir("badinput", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
