/* stage: a run's outputs written into a hidden staging folder beside the
 * output folder and swapped in for it as a whole when the run has
 * succeeded, so that a reader of the output folder sees the old set of
 * files before the swap and the new set after it, never a mix; a failed,
 * interrupted or killed run changes nothing in the output folder.
 *
 *     stage st;
 *     if (stage_open("out/walk_study", &st, &err) < 0) ...  // nothing created
 *     ... write files under st.dir (subfolders allowed) ...
 *     ret = stage_commit(&st, &err);   // one rename swaps st.dir in
 *     stage_close(&st);                // removes st.dir (by then the old tree
 *                                      // after a commit) and the folders
 *                                      // stage_open created if still empty
 *
 * st.dir is "<parent>/.<name>.mocaprender.tmp-<pid>" for the output folder
 * <parent>/<name>: on the same file system, so the swap is one
 * renameat2(RENAME_EXCHANGE). stage_commit first puts into st.dir a hard
 * link (or, where linking is refused, a copy) of every file of the output
 * folder that is the user's, recreating its subfolders with their modes and
 * times, so a user's own files stay as they are (the same inodes, mostly).
 * What is the user's: every file the output folder's manifest.json (the
 * earlier run's, app/manifest.h, read under the commit lock) does not list.
 * The files it lists are the earlier run's and go with the old set, unless
 * one is an input of this run (stage_keep_inputs); a folder that held only
 * such files goes too. A file of the user's where the run writes one is
 * refused, never overwritten (app/outputs.c refuses it before the run; this
 * catches one made during it). Every check that can fail (a folder where
 * the run puts a file, a file of the user's there, a file it cannot keep, a
 * manifest it cannot read, ...) fails before the swap.
 * When the output folder does not exist yet, a plain rename puts st.dir in
 * its place; stage_open creates only the missing parents.
 *
 * While the run lives it holds an flock on st.dir. stage_open removes the
 * staging folders of the same output folder whose process is gone and
 * whose lock is free (left by SIGKILL, a crash, ...); a live run's folder
 * is never touched. Two runs into one output folder commit one after the
 * other (an flock on the output folder), the later run's set last.
 *
 * Test hook: MR_TEST_COMMIT_DELAY=<ms> (1..1000) makes stage_commit sleep
 * that long before keeping each entry of the old folder, so a test can kill
 * a run in the middle of its commit. It only slows the commit down.
 *
 * Errors: MR_EIO (message names the folder and strerror), MR_ENOMEM,
 * MR_EINTR (a signal while waiting for another run's commit), MR_ECONFIG (a
 * manifest.json in the output folder that cannot be read, named). Nothing
 * here prints or exits.
 */
#ifndef MR_STAGE_H
#define MR_STAGE_H

#include <sys/types.h>

#include "core/err.h"

typedef struct stage {
    char *final_dir;  /* the output folder, as given (for messages) */
    char *target;     /* the folder the swap replaces: final_dir, or its real
                         path when that ends in a symbolic link, "." or ".." */
    char *dir;        /* the staging folder beside it: write here */
    char **made;      /* parent folders stage_open created, outermost first */
    int nmade;
    int lock_fd;      /* holds the flock on dir, -1 when none (only while
                         dir is set: a zeroed stage has none) */
    int existed;      /* 1 when the output folder existed at stage_open */
    int committed;    /* 1 after a successful stage_commit */
    struct stage_id { dev_t dev; ino_t ino; } *inputs; /* stage_keep_inputs' files */
    int ninputs;
} stage;

/* Creates the missing parents of dir (mkdir -p) and the staging folder
 * beside dir, after removing stale staging folders of dir. Fails when dir
 * exists and is not a folder or is a mount point (it cannot be swapped),
 * or when its file system cannot exchange two folders (RENAME_EXCHANGE).
 * On failure removes whatever it created, leaves *st zeroed and returns
 * MR_EIO or MR_ENOMEM. publish (NULL: none) gets a copy of the staging
 * folder's path, NUL-terminated, BEFORE the folder is made, its first byte
 * written last (so a signal handler reading it never sees half a path, and
 * never misses a folder that exists); left as it was when the path does not
 * fit in cap bytes. */
int stage_open(const char *dir, stage *st, char *publish, size_t cap, mr_err *err);

/* Names the run's input files (paths), which stage_commit never drops
 * from the output folder even when the earlier run's manifest lists them
 * (an earlier run's AMC file shown in a panel): compared by device and
 * inode. A path that cannot be stat'ed is skipped. 0 or MR_ENOMEM. */
int stage_keep_inputs(stage *st, const char *const *paths, int n, mr_err *err);

/* Makes st->dir the output folder: the old folder's entries the run did not
 * write are linked in (see above), then one rename swaps the two folders
 * and the old tree (now under st->dir's name) is removed. Returns 0, or
 * MR_EIO with the output folder unchanged (a folder where the run writes a
 * file or the other way round: "cannot move 'dir/x' into place: Is a
 * directory"; the output folder disappeared during the run; a file that
 * cannot be linked or copied; the swap refused), or MR_EINTR. */
int stage_commit(stage *st, mr_err *err);

/* Removes the staging folder with everything still in it (unless the
 * stage was committed: the old tree was removed then), releases its
 * lock, and, unless the stage was committed, removes the folders stage_open
 * created when they are empty. Frees and zeroes *st. NULL or a zeroed stage
 * is a no-op. */
void stage_close(stage *st);

/* Rewrites *err so that it names the run's outputs by their final names:
 * every mention of the staging folder st->dir (in err->file and err->msg)
 * becomes the output folder st->final_dir, so "out/amc/x.amc: error: ..."
 * rather than a staging path that is gone once the run has failed. NULL st,
 * err or a zeroed stage: nothing changes. */
void stage_err_final(const stage *st, mr_err *err);

#endif
