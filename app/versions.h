/* versions: the tool's version and those of the libraries the binary runs
 * with, gathered from the wings that link them (render/ for OSMesa, FFmpeg,
 * libx264 and cairo, analysis/la.c for OpenBLAS and LAPACK, app/ for inih,
 * cJSON and nettle). One list for `--version` (app/cli.c) and for the
 * manifest a run writes (app/manifest.c).
 *
 *     version_entry v[VERSIONS_N];
 *     versions_get(v);
 *     for (int i = 0; i < VERSIONS_N; i++)
 *         printf("%s %s%s\n", v[i].name, v[i].version, v[i].runtime ? "" : " (build time)");
 *
 * A version is the library's own run-time answer where it has one
 * (avcodec_version(), cairo_version_string(), cJSON_Version(),
 * openblas_get_config(), LAPACKE_ilaver(), nettle_version_major/minor(),
 * the soname of the loaded libx264), else the one the program was built
 * against (OSMesa's header, inih's pkg-config version), with `runtime` 0
 * and `how` saying where it came from. The video libraries' (OSMesa,
 * libavcodec, libavformat, libx264) are VERSIONS_NOT_LOADED unless the
 * video module is loaded (app/video_lib.h): a run that draws no video or
 * still does not load them, and its manifest does not pretend it used them.
 * Nothing here fails or allocates.
 */
#ifndef MR_VERSIONS_H
#define MR_VERSIONS_H

#include <stdio.h>

#define VERSIONS_N 10

/* The version of a library the run did not load. */
#define VERSIONS_NOT_LOADED "not loaded (no video or still in this run)"

typedef struct version_entry {
    const char *name;  /* "OSMesa", "libavcodec", ... */
    char version[128]; /* "1.16.0", "build 164 (libx264.so.164)", ... */
    int runtime;       /* 1: asked of the library the process runs with */
    const char *how;   /* where the version comes from: "cairo_version_string()", ... */
} version_entry;

/* Fills v[0 .. VERSIONS_N - 1], always in the same order. */
void versions_get(version_entry v[VERSIONS_N]);

/* Prints the tool's version line and one line per library to f, loading
 * the video module first (a line says why when it cannot):
 * "  cairo        1.16.0" or "  inih         r55 (build time: pkg-config)". */
void versions_print(FILE *f);

#endif
