/* cfg_int: what the config's files share among themselves: cfg_load.c (the
 * line reader, sections, the inih handler, cfg_parse/cfg_load), cfg.c (error
 * reporting, arrays, lookups: the helpers below the others), cfg_value.c (the
 * typed value parsers the table names), cfg_check.c (the cross-key rules and
 * derived defaults after parsing) and cfg_table.c (the schema). Not a public
 * API: only app/cfg*.c include it. Errors follow cfg.h: the first one is
 * reported through cfg_perr and kept; later ones are ignored.
 */
#ifndef MR_CFG_INT_H
#define MR_CFG_INT_H

#include <stddef.h>

#include "app/cfg.h"
#include "app/cfg_table.h"
#include "core/err.h"

/* A scalar key already given, with its line (duplicates are errors). */
typedef struct cfg_seen {
    char *section;
    char *key;
    int line;
} cfg_seen;

/* A `panels =` entry as written; resolved once every method is known. */
typedef struct cfg_raw_panel {
    char *tok;
    int line;
} cfg_raw_panel;

typedef struct cfg_pstate {
    cfg *c;
    const char *name;      /* config name for messages */
    const char *base;      /* base dir for paths, may be NULL */
    mr_err *err;
    int code;              /* first error's code, 0 while none */
    int errline;           /* first error's line */

    /* the line reader */
    const char *text;
    size_t len, pos;
    int line;              /* physical line last handed to inih */
    int indented;          /* that line starts with whitespace (inih: a continuation) */

    cfg_seen *seen; int nseen;
    cfg_raw_panel *panels; int npanels;
    int video_line;        /* line of the first [video] header, 0 if none */
} cfg_pstate;

/* Reports an error at line (0: none) unless one was reported already;
 * returns the first error's code. */
int cfg_perr(cfg_pstate *p, int code, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Reports running out of memory; returns MR_ENOMEM (or the first error). */
int cfg_oom(cfg_pstate *p);

/* Room for element n of *(T **)pp, an array that only grows through here
 * (its capacity follows from n: 8, 16, 32, ...). Returns 0 or -1 (out of
 * memory, the array unchanged). */
int cfg_append_room(void *pp, int n, size_t size);

/* The line of scalar key `key` in section `section` (the method id for a
 * method section), 0 if it was not given. */
int cfg_seen_line(const cfg_pstate *p, const char *section, const char *key);

/* The index of the method section called id, or -1. */
int cfg_find_method(const cfg *c, const char *id);

/* ---- cfg_value.c: values ----------------------------------------------- */

/* Strict whole number: the whole token, in int range. 0 or -1. */
int cfg_parse_int(const char *s, int *out);

/* 1 when s ends in suffix, ignoring case. */
int cfg_ends_with_ci(const char *s, const char *suffix);

/* Reads val as row k's value into base (the cfg or the cfg_method) and
 * checks it: type, range, the row's typed parser. Does not check for
 * duplicates (the handler does). Also reads the defaults. Returns 0 or the
 * reported error's code. */
int cfg_value_set(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                  const char *val);

/* Cuts tok at its last '@' and returns what follows it ("" when the '@'
 * ends tok), or NULL (tok unchanged) when it has none: a motion's own ASF
 * in "<file.amc>@<file.asf>". */
char *cfg_split_asf(char *tok);

/* The typed parsers the table names (see cfg_table.h's cfg_parse_fn). */
int cfg_value_files(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                    const char *val);   /* [data] train, test: .amc/.bvh, appended */
int cfg_value_skeleton(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                       const char *val);  /* [data] skeleton: auto or an .asf path */
int cfg_value_panels(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                     const char *val);  /* [video] panels: kept raw for cfg_check */
int cfg_value_sigma(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                    const char *val);   /* kpca sigma: x, median, x median, auto */
int cfg_value_encodings(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                        const char *val); /* [study] encodings */
int cfg_value_video_file(cfg_pstate *p, const cfg_key *k, void *base, const char *sec,
                         const char *val); /* [video] file: relative, .mp4 */

/* ---- cfg_check.c: after the last line ---------------------------------- */

/* The cross-key rules (files, methods, study, video) and the defaults
 * derived from other keys (key lines, panels, the video motion, the
 * study's encodings, the output folder). Returns 0 or the reported error's
 * code. */
int cfg_check(cfg_pstate *p);

#endif
