/* fileio: whole-file reads, atomic writes, mkdir -p.
 *
 *     char *buf; size_t len;
 *     if (fio_read_file(path, &buf, &len, &err) < 0) ...   // caller frees buf
 *     fio_write_atomic("out/a.amc", text, n, &err);         // temp + rename
 *
 * Every output of the program is written under a temporary name in the same
 * folder (fio_temp_name: ".<name>.tmp-<pid>") and renamed over its final
 * name when complete, so a failed run never leaves a half-written file under
 * its final name. Nothing here prints or exits.
 */
#ifndef MR_FILEIO_H
#define MR_FILEIO_H

#include <stddef.h>

#include "core/err.h"

/* The largest input file read: 1 GiB for a motion or skeleton file
 * (fio_read_file; the largest CMU AMC is a few MB), 16 MiB for a
 * configuration (cfg_load). A bigger file is refused before any of it is
 * read, so a mistyped path cannot exhaust memory. */
#define FIO_MAX_INPUT ((size_t)1 << 30)
#define FIO_MAX_CONFIG ((size_t)16 << 20)

/* Reads the whole file at path into a new buffer (*buf, *len bytes; one
 * extra NUL is appended but not counted). Caller frees *buf. The path,
 * symbolic links followed, must name a regular file of at most max bytes
 * (max below SIZE_MAX / 2): a directory, FIFO, device or socket is refused
 * without reading from it (opened with O_NONBLOCK, so a FIFO without a
 * writer does not block either; the flag is cleared before reading), and so
 * is a file over max, by its size or, when the size says less (a /proc
 * file), by what was read. Messages name path and say what it is:
 * "z.ini: error: cannot read the configuration: it is a character device,
 * not a file", "big.amc: error: cannot read: it is 3221225472 bytes
 * (3072.0 MiB), over the 1 GiB limit". what ("the configuration") goes
 * after "cannot open"/"cannot read"; NULL for none.
 * Returns 0; MR_ENOENT when the file is missing, unreadable or not a
 * regular file; MR_ERANGE when it is over max; MR_EIO on a read error;
 * MR_ENOMEM. On failure *buf is NULL and *len 0. */
int fio_read_input(const char *path, const char *what, size_t max, char **buf, size_t *len,
                   mr_err *err);

/* fio_read_input(path, NULL, FIO_MAX_INPUT, ...): every ASF, AMC and BVH
 * file is read through it. */
int fio_read_file(const char *path, char **buf, size_t *len, mr_err *err);

/* The temporary name of path, the one rule for every output: the same
 * folder, a hidden name ".<base>.tmp-<pid>" ("out/a/b.mp4" ->
 * "out/a/.b.mp4.tmp-1234"), so that the final rename never crosses a file
 * system and a listing of the folder does not show it. Writes it into buf
 * (n bytes); returns 0, or -1 when it does not fit. */
int fio_temp_name(const char *path, char *buf, size_t n);

/* Writes buf to fio_temp_name(path) (no fsync) and renames it over path. On
 * failure the temporary file is removed and path is left untouched.
 * Returns 0 or MR_EIO (message names the path and strerror). */
int fio_write_atomic(const char *path, const void *buf, size_t len, mr_err *err);

/* mkdir -p: creates dir and its missing parents (mode 0777 & ~umask). An
 * existing directory is fine. Returns 0 or MR_EIO. */
int fio_mkdirs(const char *dir, mr_err *err);

#endif
