/* stage_keep: the part of app/stage.c's commit that brings the old output
 * folder's entries that are to stay (the user's files, see stage.h) into
 * the staging folder: hard links (or copies), folders recreated with their
 * modes and times, the earlier run's files (its manifest.json's list) left
 * out, and a folder that held only those left out too. Internal to the
 * stage module; allocates nothing (a commit works when memory has run out).
 * Errors: MR_EIO with the message naming the entry by its final name.
 */
#ifndef MR_STAGE_KEEP_H
#define MR_STAGE_KEEP_H

#include <stddef.h>

#include "app/stage.h"
#include "core/err.h"
#include "core/strmap.h"

/* The staging folders' tag: ".<name>" STAGE_TAG "<pid>". */
#define STAGE_TAG ".mocaprender.tmp-"

/* What keeping the old folder's entries needs to know. */
typedef struct stage_keep {
    const stage *st;
    size_t tlen;    /* strlen of the old folder's path: an old path's relative name follows */
    long delay_ms;  /* MR_TEST_COMMIT_DELAY, 0 without */
    const strmap *owned; /* the files the old folder's manifest lists: the
                            earlier run's, replaced (not kept) */
    int found;      /* 1: the old folder had a manifest */
    int late;       /* 1: the pass after the swap (nothing can be refused) */
} stage_keep;

/* a/b into buf (PATH_MAX bytes). 0, or -1 when too long. */
int stage_join(char *buf, const char *a, const char *b);

/* Brings into the staging folder neu every entry of the old folder old
 * that stays (recursively); fails on a folder where the run wrote a file
 * or the other way round, and (unless k->late) on a file of the user's
 * where the run wrote one. Changes nothing under old. */
int stage_keep_tree(const stage_keep *k, const char *old, const char *neu, mr_err *err);

#endif
