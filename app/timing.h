/* timing: the verbose (-v) lines that say where a run's time went, one
 * stage at a time, so that a slow nightly run shows what to look at:
 *
 *     pca: fit 0.004 s, projection 0.000 s, reconstruction 0.001 s, decoding + FK + metrics 0.021 s (3 reconstructions)
 *     video: set-up 0.31 s; 79 frames: drawn 0.38 s (4.8 ms each), converted 0.20 s (2.5 ms),
 *            encoded 0.95 s (12.0 ms, on the encode thread); flush 0.04 s; 1.25 s in all
 *
 * Nothing here measures: the figures come from fold_times (app/fold.h) and
 * video_stats (render/video_desc.h), filled where the work is done.
 */
#ifndef MR_TIMING_H
#define MR_TIMING_H

#include <stdio.h>

#include "render/video_desc.h"
#include "app/fold.h"

/* "  <id>: fit ..., projection ..., reconstruction ... (pre-images when
 * preimages), decoding + FK + metrics ... (n reconstructions)" on log. */
void timing_fit(FILE *log, const char *id, int preimages, const fold_times *t);

/* The video's stages on log. */
void timing_video(FILE *log, const video_stats *s);

#endif
