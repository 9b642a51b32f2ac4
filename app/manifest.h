/* manifest: the record a run leaves in its output folder, manifest.json:
 * every file the run wrote (its path relative to the output folder, size
 * and SHA-256), the config (path as given, SHA-256 of its text), the tool's
 * and the libraries' versions (app/versions.h), and the run's input files
 * (path as resolved, size and SHA-256). The next run into the folder reads
 * it back to tell its predecessor's files (replaced) from the user's
 * (kept, never overwritten): see app/stage.h and app/outputs.h.
 *
 *     // the run's files are all in the staging folder, nothing linked in yet
 *     if (manifest_write(st.dir, &cfg, &err) < 0) ...
 *     stage_commit(&st, &err);
 *
 *     strmap owned = {0}; int found;
 *     if (manifest_owned("out/walk", "out/walk", &owned, &found, &err) < 0) ...
 *     strmap_get(&owned, "amc/07_01_pca_r2.amc", 20) >= 0  // the earlier run's
 *
 * The text has no timestamp: two identical runs write identical manifests.
 * Keys come in a fixed order, files sorted by path (bytewise), inputs in
 * the config's order (manifest_inputs). SHA-256 is nettle's.
 *
 * Errors: MR_EIO (a file that cannot be read or written, named with
 * strerror), MR_ENOMEM, MR_ECONFIG (an earlier manifest that cannot be read
 * or is not one, named by its path). Nothing here prints or exits.
 */
#ifndef MR_MANIFEST_H
#define MR_MANIFEST_H

#include "app/cfg.h"
#include "core/err.h"
#include "core/strmap.h"

#define MANIFEST_NAME "manifest.json"
#define MANIFEST_FORMAT "mocaprender-manifest-1"

/* One input file of a run. */
typedef struct manifest_input {
    const char *role; /* "config", "skeleton", "train", "test", "panel" */
    const char *path; /* as the config resolved it; points into the cfg */
} manifest_input;

/* Every input file of the run configured by c, each path once (the first
 * role that names it wins), in this order: the config, [data] skeleton,
 * the train motions, the test motions, the `amc:` video panels. *out is a
 * new array of *n entries (caller frees; the strings belong to c). 0 or
 * MR_ENOMEM. The one place that knows which of the cfg's paths are inputs:
 * a new kind of input is one more line here. */
int manifest_inputs(const cfg *c, manifest_input **out, int *n);

/* SHA-256 of the file at path as 64 lowercase hex digits and a NUL into
 * hex, its size in bytes into *size. 0, or MR_EIO naming path. */
int manifest_sha256_file(const char *path, char hex[65], long long *size, mr_err *err);

/* Writes dir/manifest.json (through a temporary name) for the run of c:
 * every regular file under dir at the time of the call, manifest.json
 * excepted, with the inputs hashed now. dir is the staging folder, before
 * anything of the old output folder has been linked into it, so the list
 * is this run's files only. 0, MR_EIO or MR_ENOMEM. */
int manifest_write(const char *dir, const cfg *c, mr_err *err);

/* Reads dir/manifest.json, if there is one, into *owned: every file path
 * it lists (value 1), and "manifest.json" itself. *found is 1 when there
 * was a manifest, 0 (and *owned left empty) when there is none. shown is
 * the folder as the user names it, for the message: a manifest that is not
 * a regular file, cannot be read, is not JSON or not this format, or lists
 * a path that leaves the folder, is MR_ECONFIG naming shown/manifest.json.
 * On failure *owned is freed. */
int manifest_owned(const char *dir, const char *shown, strmap *owned, int *found, mr_err *err);

#endif
