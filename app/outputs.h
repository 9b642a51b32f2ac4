/* outputs: every file a run will write, named before anything runs, and the
 * checks that keep them where they belong. Each output must land inside the
 * output folder: no symbolic link in it that leads out where a subfolder or
 * the file goes, no file where a subfolder goes, no folder where a file
 * goes. And no output may replace one of the same run's inputs (the config,
 * the skeleton, a training or test motion, an `amc:` panel), compared by
 * device and inode, not by name, so another spelling, a hard link or a
 * symbolic link to the same file counts too. And no output may replace a
 * file of the user's: an existing file at an output's name must be one the
 * folder's manifest.json lists (the earlier run's, app/manifest.h); without
 * a manifest every file there is the user's. A manifest that cannot be
 * read is an error too.
 *
 *     if (outputs_check(&cfg, "out/walk", 0, &err) < 0) ... // exit 2, nothing written
 *
 * The pipeline calls it first, in a dry run too. The names are those that
 * app/pipeline.c (amc/), app/results.c (errors.*), app/show.c (the video and
 * stills/) and app/study_table.c (study*) write: change them together. The
 * check sees the folder as it is before the run; it does not guard against
 * links made while the run goes on.
 *
 * Errors: MR_ECONFIG (exit status 2) with the config line of the key at
 * fault: the input's key ([data] train, [video] panels, ...) for an output
 * that would replace it, [video] file for the video's own path, otherwise
 * [output] dir (or "-o" when the folder came from the command line); a
 * corrupt manifest is MR_ECONFIG naming it; MR_ENOMEM. Nothing here prints, writes or creates anything.
 */
#ifndef MR_OUTPUTS_H
#define MR_OUTPUTS_H

#include "app/cfg.h"
#include "core/err.h"

/* Checks every path the run configured by c will write into out_dir (the
 * final output folder, which need not exist yet; from_cli: it was given
 * with -o). Returns 0, MR_ECONFIG or MR_ENOMEM with *err filled. */
int outputs_check(const cfg *c, const char *out_dir, int from_cli, mr_err *err);

#endif
