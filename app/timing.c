/* timing: the -v stage lines. See timing.h. */
#include "app/timing.h"

void timing_fit(FILE *log, const char *id, int preimages, const fold_times *t)
{
    if (!log)
        return;
    fprintf(log, "  %s: fit %.3f s, projection %.3f s, reconstruction %.3f s%s, decoding + FK + "
            "metrics %.3f s (%d reconstruction%s)\n", id, t->fit_s, t->project_s,
            t->reconstruct_s, preimages ? " (pre-images)" : "", t->measure_s, t->nrecon,
            t->nrecon == 1 ? "" : "s");
}

void timing_video(FILE *log, const video_stats *s)
{
    if (!log || s->frames < 1)
        return;
    double n = s->frames;
    fprintf(log, "video: set-up %.2f s; %d frames: drawn %.2f s (%.1f ms each), converted "
            "%.2f s (%.1f ms), encoded %.2f s (%.1f ms, on the encode thread); flush %.2f s; "
            "%.2f s in all\n", s->setup_s, s->frames, s->draw_s, 1e3 * s->draw_s / n,
            s->convert_s, 1e3 * s->convert_s / n, s->encode_s, 1e3 * s->encode_s / n,
            s->flush_s, s->wall_s);
}
