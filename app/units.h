/* units: the work a config describes, cut into numbered units that run
 * anywhere in any order (a shard of a cluster job, app/shard.h) and are
 * put together again by a merge. The numbering depends on the config
 * alone, so it is the same on every machine:
 *
 *   study:       item x encoding x outer fold
 *   single run:  item x fold (one fold without leave_one_out)
 *
 * where the items are the baselines (a study with [study] baselines; a
 * single run's held-out folds) and then every method section in file
 * order. Unit i is item i / (encodings * folds), encoding i / folds %
 * encodings, fold i % folds: items outermost, so that the shards of
 * `--shard K/N` (every N-th unit) each get a share of every method (a
 * method's folds are consecutive units) rather than one method each. A
 * unit is the smallest piece
 * that repeats nothing: a method's fit serves all of its dims (and its inner
 * search runs inside the unit), so units of one fold share only the
 * loading.
 *
 *     int n = units_count(&cfg);
 *     for (int i = 0; i < n; i++)
 *         if (units_in_shard(i, k, nshards)) { unit u = units_get(&cfg, i); ... }
 */
#ifndef MR_UNITS_H
#define MR_UNITS_H

#include <stddef.h>
#include <stdio.h>

#include "app/cfg.h"

/* Item number UNIT_BASELINES: the fold's baselines. */
enum { UNIT_BASELINES = -1 };

typedef struct unit {
    int enc;    /* study: index into c->study.encodings; single run: 0 */
    int fold;   /* 0-based fold: the held-out training motion with leave_one_out */
    int item;   /* UNIT_BASELINES or an index into c->methods */
} unit;

/* The config's unit count (0 without a method: nothing to cut). */
int units_count(const cfg *c);

/* The folds of c: ntrain with leave_one_out, else 1. */
int units_folds(const cfg *c);

/* 1 when the folds of c carry a baselines item. */
int units_has_baselines(const cfg *c);

/* Unit i (0 <= i < units_count(c)). */
unit units_get(const cfg *c, int i);

/* The number of the unit u (the inverse of units_get). */
int units_index(const cfg *c, unit u);

/* 1 when unit i belongs to shard k of n: units k, k + n, k + 2n, ... */
static inline int units_in_shard(int i, int k, int n) { return i % n == k; }

/* "euler, fold 3 (holding out 07_03), kpca.fixed" or "fold 1 (07_01 held
 * out), baselines" or "pca" into buf. */
void units_describe(const cfg *c, int i, char *buf, size_t cap);

/* Every unit on f, one a line: "<number>\t<description>". */
void units_print(const cfg *c, FILE *f);

#endif
