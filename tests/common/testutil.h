/* testutil: what the cmocka tests of every wing share: scratch folders,
 * small file helpers, running a program with its output in files, and
 * waiting (by polling with a deadline, never a fixed sleep) for a file, a
 * condition or a child process.
 *
 *     char dir[600];
 *     assert_non_null(scratch_dir("faults", dir, sizeof dir)); // fresh, absolute
 *     write_file(cfg, "[data]\n...");
 *     pid_t pid = spawn(&(spawn_desc){ .prog = bin, .args = args,
 *                                     .out = log, .err = log });
 *     assert_true(wait_for_path(staging, 60));
 *     kill(pid, SIGINT);
 *     assert_int_equal(wait_exit(pid, 60), 130);
 *     char *text = slurp(log, NULL);                         // caller frees
 *
 * Linked into every test binary (the Makefile's TEST_HELPERS_C); it needs
 * libc, POSIX and cmocka only, no wing of the program. Helpers that cannot
 * go on where the test could not either (write_file, spawn, wait_exit) fail
 * the running test with a message; the others return NULL, 0 or -1 as said
 * below. Paths are used as given unless a function says it makes them
 * absolute. */
#ifndef MR_TESTS_TESTUTIL_H
#define MR_TESTS_TESTUTIL_H

#include <stddef.h>
#include <sys/types.h>

/* ---- folders and files ---------------------------------------------------- */

/* The tests' scratch root: $MR_TEST_TMP, or out/test-tmp when unset or
 * empty, as given (relative to the repository root the tests run from).
 * Created (mkdir -p) on the first call. Never NULL. */
const char *tmpdir(void);

/* path made absolute against the working directory (unchanged when it
 * already is), in buf (cap bytes). Returns buf, or NULL when it does not
 * fit or the working directory cannot be read. */
char *abs_path(const char *path, char *buf, size_t cap);

/* abs_path of $var, or of dflt when the variable is unset or empty: where
 * the Makefile says the binaries are (MR_TEST_BIN, MR_TEST_FAULT_BIN). */
char *env_path(const char *var, const char *dflt, char *buf, size_t cap);

/* A test's own scratch folder: the absolute path of <tmpdir()>/<name> in buf
 * (cap bytes), removed with all it held and created again, empty. Returns
 * buf, or NULL when it does not fit or cannot be made. */
char *scratch_dir(const char *name, char *buf, size_t cap);

/* mkdir -p (mode 0777 & ~umask); an existing folder is fine. 0 or -1. */
int make_dirs(const char *path);

/* rm -rf without following symbolic links; a missing path is fine. Returns
 * 0 when path is gone, -1 otherwise. */
int remove_tree(const char *path);

/* 1 when path names anything stat() can see, else 0. */
int file_exists(const char *path);

/* Writes text to path (created or truncated). Fails the test when it
 * cannot. */
void write_file(const char *path, const char *text);

/* The whole file in a new buffer with one NUL appended (not counted), so
 * text can be used as a string; its size in *len unless len is NULL.
 * void * so the bytes can go to a char * or an unsigned char *. Caller
 * frees. NULL (and *len 0) when the file cannot be read. */
void *slurp(const char *path, size_t *len);

/* The names in dir, "." and ".." included, sorted (alphasort) and each
 * followed by '/': "./../errors.csv/". "" when dir cannot be read (it does
 * not exist yet, or no longer does). Caller frees. */
char *list_dir(const char *dir);

/* ---- running programs ----------------------------------------------------- */

/* What spawn starts; zero fields mean "as the test process has it". */
typedef struct spawn_desc {
    const char *prog;           /* the program's path (argv[0] too) */
    const char *const *args;    /* its arguments, NULL-terminated; or NULL: */
    const char *argline;        /* its arguments as one string split at spaces
                                   (no quoting; "" or NULL: none) */
    const char *const *env;     /* "NAME=value" entries added to the
                                   environment, NULL-terminated, or NULL */
    const char *out;            /* file for stdout (created or truncated) */
    const char *err;            /* file for stderr; the same path as out puts
                                   both streams into that one file, in order */
    const char *cwd;            /* folder to run in */
} spawn_desc;

/* Starts the program and returns its pid without waiting. When the
 * redirection, the change of folder or the exec fails, the child exits
 * with 126 (redirection, folder) or 127 (exec). Fails the test when fork
 * does. */
pid_t spawn(const spawn_desc *d);

/* wait_exit's result for a child a signal killed: WAIT_SIGNALED + the
 * signal number (128 + signal as a shell shows it, plus 1000 so it is never
 * mistaken for an exit status: 1134 abort, 1139 segfault). */
#define WAIT_SIGNALED 1128
/* wait_exit's result when the deadline passed (the child is then killed
 * with SIGKILL and reaped). */
#define WAIT_TIMEOUT (-1)

/* Waits for the child pid to end, at most timeout_s seconds (<= 0: as long
 * as it takes), and reaps it. Returns its exit status, WAIT_SIGNALED + the
 * signal, or WAIT_TIMEOUT. Fails the test when pid is not a child of this
 * process. */
int wait_exit(pid_t pid, double timeout_s);

/* spawn then wait_exit(pid, timeout_s). */
int spawn_wait(const spawn_desc *d, double timeout_s);

/* ---- waiting -------------------------------------------------------------- */

/* Calls cond(arg) every 10 ms until it returns non-zero (then returns 1) or
 * timeout_s seconds have passed on the monotonic clock (then returns 0
 * after one last try). */
int wait_until(int (*cond)(void *arg), void *arg, double timeout_s);

/* wait_until the path exists: 1 when it appeared in time, else 0. */
int wait_for_path(const char *path, double timeout_s);

#endif
