/* versions: see versions.h. */
#include "app/versions.h"

#include <stdio.h>
#include <string.h>

#include <cJSON.h>
#include <ini.h>
#include <nettle/version.h>

#include "analysis/la.h"
#include "app/cli.h"
#include "app/video_lib.h"
#include "render/text.h"

/* inih has no version call: the Makefile passes pkg-config's. */
#ifndef MR_INIH_VERSION
#define MR_INIH_VERSION "unknown"
#endif

static void set(version_entry *e, const char *name, int runtime, const char *how,
                const char *version)
{
    e->name = name;
    e->runtime = runtime;
    e->how = how;
    snprintf(e->version, sizeof e->version, "%s", version ? version : "unknown");
}

void versions_get(version_entry v[VERSIONS_N])
{
    char b[128];
    int i = 0;
    /* The video libraries answer only once the video module is loaded
     * (app/video_lib.h): a run without a video or a still names none. */
    const video_module *vm = video_lib_loaded();
    set(&v[i++], "OSMesa", 0, "OSMESA_*_VERSION of GL/osmesa.h",
        vm ? vm->osmesa_version() : VERSIONS_NOT_LOADED);
    if (vm)
        vm->avcodec_version(b, sizeof b);
    set(&v[i++], "libavcodec", 1, "avcodec_version(), av_version_info()",
        vm ? b : VERSIONS_NOT_LOADED);
    if (vm)
        vm->avformat_version(b, sizeof b);
    set(&v[i++], "libavformat", 1, "avformat_version()", vm ? b : VERSIONS_NOT_LOADED);
    if (vm)
        vm->x264_version(b, sizeof b);
    set(&v[i++], "libx264", 1, "the soname of the loaded libx264 (X264_BUILD)",
        vm ? b : VERSIONS_NOT_LOADED);
    const char *blas = la_blas_version();
    if (!strncmp(blas, "OpenBLAS ", 9)) /* the name is in the entry's name */
        blas += 9;
    set(&v[i++], "OpenBLAS", 1, "openblas_get_config()", blas);
    la_lapack_version(b, sizeof b);
    set(&v[i++], "LAPACK", 1, "LAPACKE_ilaver()", b);
    set(&v[i++], "cairo", 1, "cairo_version_string()", text_cairo_version());
    snprintf(b, sizeof b, "r%s (line buffer %d bytes)", MR_INIH_VERSION, ini_max_line);
    set(&v[i++], "inih", 0, "pkg-config --modversion inih", b);
    set(&v[i++], "cJSON", 1, "cJSON_Version()", cJSON_Version());
    snprintf(b, sizeof b, "%d.%d", nettle_version_major(), nettle_version_minor());
    set(&v[i++], "nettle", 1, "nettle_version_major(), nettle_version_minor()", b);
}

void versions_print(FILE *f)
{
    version_entry v[VERSIONS_N];
    mr_err err = {0};
    if (!video_lib_get(&err)) /* the video module's libraries too */
        fprintf(f, "(%s)\n", err.msg);
    versions_get(v);
    fprintf(f, "mocaprender " MR_VERSION "\nlibraries (as run, unless marked build time):\n");
    for (int i = 0; i < VERSIONS_N; i++)
        fprintf(f, "  %-12s %s%s%s%s\n", v[i].name, v[i].version, v[i].runtime ? "" : " (build time: ",
                v[i].runtime ? "" : v[i].how, v[i].runtime ? "" : ")");
}
