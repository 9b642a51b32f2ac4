/* stage: a run's outputs written into a hidden staging folder and moved into
 * the output folder together when the run has succeeded, so that a failed or
 * interrupted run leaves nothing behind (not even a complete AMC of a run
 * that later failed) and earlier outputs in the folder stay untouched.
 *
 *     stage st;
 *     if (stage_open("out/walk_study", &st, &err) < 0) ...  // nothing created
 *     ... write files under st.dir (subfolders allowed) ...
 *     ret = stage_commit(&st, &err);   // renames every file into place
 *     stage_close(&st);                // removes what is left of st.dir and the
 *                                      // folders stage_open created if still empty
 *
 * st.dir is "<dir>/.mocaprender.tmp-<pid>", inside the output folder, so the
 * final renames never cross a file system. stage_open creates the output
 * folder and its missing parents and remembers which it created; when the
 * run fails, stage_close removes them again if they are empty.
 *
 * Errors: MR_EIO (message names the folder and strerror), MR_ENOMEM. Nothing
 * here prints or exits.
 */
#ifndef MR_STAGE_H
#define MR_STAGE_H

#include "core/err.h"

typedef struct stage {
    char *final_dir;  /* the output folder, as given */
    char *dir;        /* the staging folder inside it: write here */
    char **made;      /* folders stage_open created, outermost first */
    int nmade;
    int committed;    /* 1 after a successful stage_commit */
} stage;

/* Creates dir (mkdir -p) and the staging folder inside it. On failure
 * removes whatever it created, leaves *st zeroed and returns MR_EIO (the
 * folder cannot be created or written) or MR_ENOMEM. */
int stage_open(const char *dir, stage *st, mr_err *err);

/* Moves every file of st->dir into the output folder under the same
 * relative name (creating subfolders), replacing files of earlier runs.
 * Returns 0, or MR_EIO when a folder cannot be made or a rename fails (for
 * instance when the output folder disappeared during the run). */
int stage_commit(stage *st, mr_err *err);

/* Removes the staging folder with everything still in it, and, unless the
 * stage was committed, the folders stage_open created when they are empty.
 * Frees and zeroes *st. NULL or a zeroed stage is a no-op. */
void stage_close(stage *st);

#endif
