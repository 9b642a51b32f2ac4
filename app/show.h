/* show: the motion the comparison video shows, the reconstructions of it
 * that its panels ask for (collected while the folds run), and the video
 * made from them: [video] file and its stills.
 *
 *     show s = {0};
 *     if (show_init(&s, &cfg, motion, fps, &err) < 0 ||
 *         show_prepare(&s, &cfg, motions, &err) < 0) ...   // before the analysis
 *     ... for each reconstruction: show_take(&s, &cfg, name, method, rank, &recon);
 *     show_write_video(&s, &cfg, dir, progress_log, cancel, &err);
 *     show_free(&s);
 *
 * The show does not own the motion or the config: keep both alive as long.
 * Errors: 0 or a negative MR_E* code with *err filled (MR_ECONFIG for a
 * panel that cannot be shown, MR_ERANGE for a still past the last frame,
 * the renderer's and encoder's errors).
 */
#ifndef MR_SHOW_H
#define MR_SHOW_H

#include <signal.h>
#include <stdio.h>

#include "core/err.h"
#include "render/video_desc.h"
#include "app/cfg.h"
#include "app/fold.h"
#include "model/motion.h"

/* One panel's reconstruction, once taken. */
typedef struct show_panel {
    double *pos;  /* joint positions (nframes x njoints x 3, cm), or NULL until taken */
    double err;   /* position RMS (cm), for the label */
    double ang;   /* angle RMS (degrees) */
    int dim;      /* the dimension shown */
    int shared;   /* 1: pos is an earlier panel's (the same reconstruction twice) */
    struct mr_skel *own_asf; /* `amc:<file>.amc@<file>.asf`: that ASF (owned), else NULL */
    int nframes;  /* frames in pos as read (an `amc:` or motion panel), before the video's
                     length is reached by holding the last one */
    const mr_motion *motion; /* a motion panel's motion (no method section), else NULL */
} show_panel;

typedef struct show {
    const mr_motion *motion; /* the original shown motion */
    const mr_skel *skel;
    double fps;              /* its frame rate, the analysis rate */
    int nframes, njoints;
    double *orig;            /* nframes x njoints x 3, cm */
    show_panel *panel;       /* one per config panel */
    int npanels;
    video_stats stats;       /* show_write_video: where the video's time went */
} show;

/* Sets up the show of motion m (the config's video motion) at frame rate
 * fps: its original joint positions and one empty slot per panel. */
int show_init(show *s, const cfg *c, const mr_motion *m, double fps, mr_err *err);

/* What the video needs besides the reconstructions, checked and read before
 * the analysis (in a dry run too): the stills within the video's frames, the
 * `amc:` panels, read on the shown motion's skeleton (or the panel's own
 * `@<file>.asf`) and measured, and without a method section (c->render_only)
 * the motion panels: motions holds every motion, train then test (as
 * cfg_panel.motion counts them; NULL is fine with methods). Without a
 * method the video runs to the longest panel (shorter ones hold their last
 * frame) and every motion panel follows the shown motion's ground path. MR_ERANGE, MR_ECONFIG (a panel whose
 * motion has another frame count), MR_ESKEL (a panel ASF with other bones)
 * or the ASF and AMC readers' errors. */
int show_prepare(show *s, const cfg *c, const mr_motion *const *motions, mr_err *err);

/* The method's readable name and parameters, as the video's labels and the
 * plots' legends show them: "PCA", "Kernel PCA (σ = 1.5 × median, Kwok–Tsang)",
 * "Isomap (k = 10, barycentric)"; with dim > 0 " r = <dim>" follows the
 * name ("PCA r = 2"). UTF-8, cut to cap bytes. */
void show_method_label(const cfg_method *cm, int dim, char *buf, size_t cap);

/* The errors of panel positions pos (nframes x njoints x 3, cm) against the
 * original s->orig, per frame (the position RMS over joints, cm) into
 * fe[nframes] and, when je is non-NULL, per joint (cm) into
 * je[nframes * njoints]: what the video's error strips and the report's
 * timelines show. */
void show_frame_errors(const show *s, const double *pos, double *fe, double *je);

/* A panel's second label line: "pos RMS 7.32 cm · angle 5.3°". */
void show_error_label(double pos_cm, double ang_deg, char *buf, size_t cap);

/* 1 when skeletons a and b can be drawn as one figure topology: the same
 * DOF layout (mmat_layout_diff) and the same parent of every bone. */
int show_same_topology(const mr_skel *a, const mr_skel *b);

/* Offers the reconstruction r of motion `motion` by config method `method`
 * (fitted at rank components: a panel without a dim shows that one). Every
 * panel of that method and dim still empty takes r's positions and errors:
 * the first one owns them (r->pos becomes NULL), the others share them. Nothing when the video is off or `motion` is not
 * the shown one. */
void show_take(show *s, const cfg *c, const char *motion, int method, int rank, fold_recon *r);

/* Renders the video into dir: the original, the taken reconstructions and
 * the `amc:` panels (show_prepare read them); stills into dir/stills.
 * progress: where the progress line goes, or NULL; cancel: as in
 * pipeline_opts. */
int show_write_video(show *s, const cfg *c, const char *dir,
                     FILE *progress, const volatile sig_atomic_t *cancel, mr_err *err);

/* Frees what the show holds and zeroes *s; a zeroed show is fine. */
void show_free(show *s);

#endif
