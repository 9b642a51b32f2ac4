/* merge: the parts of a sharded run (app/part.h) checked and put together,
 * for `mocaprender merge CONFIG PART...`, whose outputs are then the very
 * bytes one `mocaprender CONFIG` writes (app/pipeline.c writes them from
 * the merged rows, with the same code).
 *
 * Each part folder must hold a manifest.json of this tool and version with
 * the same libraries, made from the same config text (SHA-256) and the
 * same input files (SHA-256, in the config's order; their paths may differ,
 * a cluster node sees other mount points), and every file it lists must
 * still have its size and SHA-256. Together the parts must hold every unit
 * of the config (app/units.h) exactly once. Every refusal is MR_ECONFIG
 * (exit status 2) naming the part folder and what to do; missing units
 * are listed with their shards and the command that reruns them.
 *
 *     part all;
 *     if (merge_read(&cfg, dirs, n, &all, &err) < 0) ... err.msg ...
 *     ... all.study or all.res ...; merge_copy_files(dirs, n, staging, &err); part_free(&all);
 */
#ifndef MR_MERGE_H
#define MR_MERGE_H

#include "core/err.h"
#include "app/cfg.h"
#include "app/part.h"

/* Checks the n part folders dirs against the config c and reads them into
 * *all (its units every unit once, ascending; its rows in unit order; its
 * seconds summed; k = 0, n = 1). part_free(all) also on failure. */
int merge_read(const cfg *c, const char *const *dirs, int n, part *all, mr_err *err);

/* Copies every file the parts' manifests list, but their part.tsv, into
 * dir (the staging folder), under the same relative path. A path two
 * parts both hold is MR_ECONFIG. 0, MR_EIO, MR_ENOMEM. */
int merge_copy_files(const char *const *dirs, int n, const char *dir, mr_err *err);

#endif
