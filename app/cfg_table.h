/* cfg_table: the config schema, one row per key, from which the parser, the
 * defaults, the range checks, the unknown-key messages and the reference
 * (`mocaprender --config-reference`, README.md) all come.
 *
 *     const cfg_key *k = cfg_key_find(CFG_S_VIDEO, "crf");
 *     // k->type == CFG_V_INT, k->lo == 1, k->hi == 51, k->def == "23",
 *     // k->off == offsetof(cfg, video.crf)
 *
 * A row names where its key may appear (a bit per plain section and per
 * method type), how the value is read (cfg_vtype and flags), where it is
 * stored (offsetof into `cfg` for plain sections, into `cfg_method` for
 * method sections), its default as config text (read by the same parser, so
 * a default is written once, here, and reads exactly like a user's value)
 * and the words of the reference. Keys whose form is not one of the plain
 * types (train/test files, panels, sigma, [study] encodings, [video] file)
 * name a typed parser of cfg_value.c in `parse`.
 *
 * How defaults apply: every plain-section row with a `def` when parsing
 * starts; every method row with a `def` when its section starts, the rows
 * of other method types first (so a field its type does not use still
 * holds the documented value) unless the row is CFG_F_OWN_TYPE, then the
 * rows of its own type. A NULL `def` means no default or one derived from
 * other keys after parsing (cfg_check.c); `def_doc` then says which.
 *
 * Adding a key: add a row to cfg_keys[] in cfg_table.c (and a field to
 * `cfg` or `cfg_method` if it needs one; a rule between keys goes into
 * cfg_check.c), then paste the new output of `mocaprender
 * --config-reference` between the markers in README.md, with one blank line
 * after the first marker and one before the second (the test
 * tests/app/test_cfg_reference.c fails until they agree).
 *
 * The tables are constant data: no state, nothing to free.
 */
#ifndef MR_CFG_TABLE_H
#define MR_CFG_TABLE_H

#include <stddef.h>

/* At most this many video panels. */
#define CFG_MAX_PANELS 12

/* Where a key may appear: one bit per plain section and per method type. */
enum cfg_scope {
    CFG_S_DATA = 1 << 0,
    CFG_S_FEATURES = 1 << 1,
    CFG_S_PCA = 1 << 2,
    CFG_S_KPCA = 1 << 3,
    CFG_S_ISOMAP = 1 << 4,
    CFG_S_STUDY = 1 << 5,
    CFG_S_OUTPUT = 1 << 6,
    CFG_S_VIDEO = 1 << 7,
    CFG_S_GPLVM = 1 << 8,
    CFG_S_METHODS = CFG_S_PCA | CFG_S_KPCA | CFG_S_ISOMAP | CFG_S_GPLVM
};

/* How a value is read and stored at `off`. */
typedef enum cfg_vtype {
    CFG_V_BOOL,     /* int 0/1: true false yes no on off 1 0, any case */
    CFG_V_INT,      /* int, whole number in lo .. hi */
    CFG_V_NUM,      /* double, finite, in [lo, hi] ((lo, hi] with CFG_F_LO_OPEN) */
    CFG_V_WORD,     /* int: the index of the value in `words`, or wvals[index] */
    CFG_V_WORD_STR, /* char *: a copy of the value, one of `words` */
    CFG_V_STRING,   /* char *: the value, not empty */
    CFG_V_PATH,     /* char *: the value resolved against the config's folder */
    CFG_V_INT_LIST, /* int * (count: int at off_n): whole numbers in lo .. hi,
                       stored ascending, no repeats */
    CFG_V_NUM_LIST, /* double * (count at off_n): numbers in (0, hi], ascending,
                       no repeats */
    CFG_V_CUSTOM    /* `parse` reads and stores it */
} cfg_vtype;

enum cfg_key_flags {
    CFG_F_REPEAT = 1 << 0,   /* a list key that may repeat: each line appends */
    CFG_F_LO_OPEN = 1 << 1,  /* CFG_V_NUM: lo itself is out of range */
    CFG_F_EVEN = 1 << 2,     /* CFG_V_INT: must be even */
    CFG_F_NEGATE = 1 << 3,   /* CFG_V_BOOL: stored negated (`center` -> uncentered) */
    CFG_F_AUTO = 1 << 4,     /* also takes `auto` (chosen by the study): sets the
                                int at off_auto to 1, the value keeps its default */
    CFG_F_OWN_TYPE = 1 << 5  /* method row: its default applies to its own type only */
};

struct cfg_pstate; /* the parser's state (cfg_int.h) */
typedef struct cfg_key cfg_key;

/* A typed parser: reads val (the value as inih hands it, never NULL) for
 * key k of section sec into base (the cfg, or the cfg_method of a method
 * section). Returns 0, or a negative MR_E* code after reporting it. */
typedef int (*cfg_parse_fn)(struct cfg_pstate *p, const cfg_key *k, void *base,
                            const char *sec, const char *val);

struct cfg_key {
    unsigned scope;           /* cfg_scope bits */
    const char *name;         /* the key */
    cfg_vtype type;
    unsigned flags;           /* cfg_key_flags */
    double lo, hi;            /* range of CFG_V_INT, CFG_V_NUM and the lists */
    const char *const *words; /* CFG_V_WORD(_STR): the values, NULL-terminated */
    const int *wvals;         /* CFG_V_WORD: value stored per word; NULL: its index */
    size_t off;               /* where the value goes, in cfg or cfg_method */
    size_t off_n;             /* lists: where the count goes */
    size_t off_auto;          /* CFG_F_AUTO: the flag `auto` sets */
    cfg_parse_fn parse;       /* CFG_V_CUSTOM: the typed parser */
    const char *def;          /* the default as config text; NULL: none or derived */
    const char *def_doc;      /* reference: the default column when not `def` */
    const char *type_doc;     /* reference: the type column when not the type's name */
    const char *range_doc;    /* reference: the range column when not generated */
    const char *help;         /* reference: what the key means */
};

/* One section of the reference: a plain section, or a method type (whose
 * sections are named by the type with an optional ".suffix"). */
typedef struct cfg_section {
    const char *name;  /* "data", ..., "pca", "kpca", "isomap" */
    unsigned scope;    /* its cfg_scope bit */
    int method;        /* its cfg_method_type, -1 for a plain section */
    const char *title; /* the heading's short description */
    const char *intro; /* prose before the key table ("\n\n" between paragraphs), or NULL */
    const char *notes; /* prose after it, or NULL */
} cfg_section;

/* The rows, in reference order (within a section, the order of the
 * reference and of the unknown-key messages). */
extern const cfg_key cfg_keys[];
extern const int cfg_nkeys;

/* The sections in reference order: data, features, pca, kpca, isomap,
 * study, output, video. */
extern const cfg_section cfg_sections[];
extern const int cfg_nsections;

/* The row of key `name` in a section of the given scope bit, or NULL. */
const cfg_key *cfg_key_find(unsigned scope, const char *name);

/* The plain section called name, or NULL (method sections: see
 * cfg_section_of_method). */
const cfg_section *cfg_section_find(const char *name);

/* The section of method type t (a cfg_method_type). */
const cfg_section *cfg_section_of_method(int t);

/* The first section whose scope bit the row has (the one its messages name). */
const cfg_section *cfg_section_of_key(const cfg_key *k);

#endif
