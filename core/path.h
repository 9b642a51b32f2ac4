/* path: path names built and taken apart. New strings are the caller's to
 * free; NULL means out of memory.
 */
#ifndef MR_PATH_H
#define MR_PATH_H

/* The file stem of a path: "data/x/07_01.amc" -> "07_01", as a new string
 * (caller frees; NULL on allocation failure; NULL path -> ""). */
char *path_stem(const char *path);

/* "dir/name" (dir as given, one '/' between), NULL when out of memory. */
char *path_join(const char *dir, const char *name);

/* rel resolved against base (rel kept as it is when absolute or base is
 * NULL or empty), normalised lightly: "." and empty segments go, "x/.."
 * pairs collapse, "/.." is "/", and an empty result is ".". Leading ".."
 * segments of a relative result stay. NULL when out of memory. */
char *path_join_norm(const char *base, const char *rel);

#endif
