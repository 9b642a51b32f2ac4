/* pipeline_plan: the plan a run prints before its analysis (and a dry run
 * instead of it): what will be read, fitted and written. See
 * app/pipeline_int.h. */
#include <stdio.h>

#include "app/fold.h"
#include "app/manifest.h"
#include "app/motion_out.h"
#include "app/part.h"
#include "app/pipeline_int.h"
#include "app/report.h"
#include "app/units.h"

void pipeline_print_plan(const run *R)
{
    const cfg *c = R->c;
    FILE *L = R->o->log;
    if (!L || R->o->verbosity < 0)
        return;
    int ntrf = 0, ntef = 0;
    for (int i = 0; i < R->ntrain; i++)
        ntrf += R->train[i].m.nframes;
    for (int i = 0; i < R->ntest; i++)
        ntef += R->test[i].m.nframes;
    if (c->render_only)
        fprintf(L, "%s: %d motions (%d poses), %g fps, no method: the motions as they are\n",
                c->path, R->ntrain + R->ntest, ntrf + ntef, R->fps);
    else
        fprintf(L, "%s: %d training motions (%d poses), %d test motions (%d poses), %g fps, "
                "%d features%s\n", c->path, R->ntrain, ntrf, R->ntest, ntef, R->fps,
                R->nfeatures, c->leave_one_out ? ", leave-one-motion-out" : "");
    for (int mi = 0; mi < c->nmethods; mi++) {
        const cfg_method *cm = &c->methods[mi];
        fprintf(L, "  method %-12s %-6s dims", cm->id, cfg_method_type_name(cm->type));
        for (int d = 0; d < cm->ndims; d++)
            fprintf(L, " %d", cm->dims[d]);
        if (!cm->ndims)
            fprintf(L, " (by variance %.3g)", cm->var_fraction);
        char note[160];
        fold_method_note(cm, ntrf, note, sizeof note);
        fprintf(L, "%s\n", note);
    }
    fprintf(L, "%s %s/:\n", R->o->dry_run ? "would write into" : "writing into", R->final_dir);
    fprintf(L, "  " MANIFEST_NAME " (every file written, with its SHA-256, and the inputs)\n");
    if (R->o->shard_n) { /* app/part.h */
        int n = 0, t = units_count(c);
        for (int i = 0; i < t; i++)
            n += units_in_shard(i, R->o->shard_k, R->o->shard_n);
        fprintf(L, "  " PART_NAME " (shard %d/%d: %d of the %d units, for `mocaprender merge`)\n",
                R->o->shard_k, R->o->shard_n, n, t);
        return;
    }
    if (c->study.enabled) { /* app/study_table.h */
        if (c->write_table)
            fprintf(L, "  study.csv, study_folds.csv, study.json\n");
        if (c->write_plot)
            fprintf(L, "  study_<encoding>.png\n");
        if (c->write_report)
            fprintf(L, "  " REPORT_HTML "\n");
        return;
    }
    motion_out_plan(c, L);
    if (c->write_table)
        fprintf(L, "  errors.csv, errors.json\n");
    if (c->write_plot)
        fprintf(L, "  errors.png, errors.svg, errors_angle.png, errors_angle.svg\n");
    if (c->video.enabled)
        fprintf(L, "  %s (%d panels, %dx%d, %g fps, motion %s)\n", c->video.file,
                c->video.npanels, c->video.width, c->video.height, c->video.fps, c->video.motion);
    if (report_wanted(c))
        fprintf(L, "  " REPORT_HTML ", " REPORT_XML "\n");
    if (R->o->baseline)
        fprintf(L, "compared with %s/errors.csv (exit status 3 on a regression)\n",
                R->o->baseline);
}

