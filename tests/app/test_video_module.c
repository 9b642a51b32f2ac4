/* The video module (render/video_module.h, app/video_lib.c) through the
 * real binary: OSMesa and FFmpeg are loaded only by runs that draw a video.
 *
 *   - a copy of the binary with no lib/mocaprender/video.so beside it runs
 *     a config without a video to the end (so the program itself needs
 *     none of the video libraries), and its manifest names OSMesa,
 *     libavcodec, libavformat and libx264 as not loaded;
 *   - the same copy refuses a config with a video, exit 1, with a message
 *     that names the module's path and what to do, and writes no output
 *     folder;
 *   - the built binary (its module beside it) draws the video and its
 *     manifest gives every library a version;
 *   - the program's own ELF needs none of the video libraries (its dynamic
 *     section, read with the ELF structures of <elf.h>).
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/video_module.
 * Runs from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <elf.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cJSON.h>

#include "tests/common/testutil.h"

#define CAP 2048
#define S07 "data/cmu/subjects/07/"
#define DEADLINE_S 120

static char root[512], tmp[768], bin[1024], lone[1024];

static const char *const video_libs[] = {"OSMesa", "libavcodec", "libavformat", "libx264", NULL};

/* A config training on 07_02 and testing 07_01 into <tmp>/<name>_out, with
 * a small video or none; its path in cfg, the output folder in out. */
static void make_case(const char *name, int video, char *cfg, char *out)
{
    char body[4 * CAP];
    snprintf(cfg, CAP, "%s/%s.ini", tmp, name);
    snprintf(out, CAP, "%s/%s_out", tmp, name);
    remove_tree(out);
    snprintf(body, sizeof body,
             "[data]\nskeleton = %s/" S07 "07.asf\ntrain = %s/" S07 "07_02.amc\n"
             "test = %s/" S07 "07_01.amc\nfps = 30\n[pca]\ndims = 2 5\n[video]\n%s\n"
             "[output]\ndir = %s\nmotions = false\n",
             root, root, root,
             video ? "enabled = true\npanels = original pca:5\nwidth = 320\nheight = 180\nfps = 10"
                   : "enabled = false",
             out);
    write_file(cfg, body);
}

static int run(const char *prog, const char *cfg, const char *log)
{
    const char *args[] = {"-q", cfg, NULL};
    return spawn_wait(&(spawn_desc){.prog = prog, .args = args, .out = log, .err = log},
                      DEADLINE_S);
}

static int setup(void **state)
{
    (void)state;
    if (!getcwd(root, sizeof root) || !scratch_dir("video_module", tmp, sizeof tmp) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin))
        return -1;
    /* the binary alone: <tmp>/lone/bin/mocaprender, no ../lib/ */
    char dir[800];
    snprintf(dir, sizeof dir, "%s/lone/bin", tmp);
    snprintf(lone, sizeof lone, "%s/mocaprender", dir);
    size_t n = 0;
    void *bytes = slurp(bin, &n);
    if (!bytes || make_dirs(dir) < 0)
        return -1;
    FILE *f = fopen(lone, "wb");
    int ok = f && fwrite(bytes, 1, n, f) == n;
    if (f && fclose(f) != 0)
        ok = 0;
    free(bytes);
    return ok && chmod(lone, 0755) == 0 ? 0 : -1;
}

/* The version manifest.json in out gives library name. */
static char *lib_version(const char *out, const char *name)
{
    char p[CAP + 32];
    snprintf(p, sizeof p, "%s/manifest.json", out);
    char *text = slurp(p, NULL);
    assert_non_null(text);
    cJSON *m = cJSON_Parse(text);
    free(text);
    assert_non_null(m);
    char *v = NULL;
    const cJSON *e;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "libraries")) {
        const cJSON *nm = cJSON_GetObjectItemCaseSensitive(e, "name");
        const cJSON *ver = cJSON_GetObjectItemCaseSensitive(e, "version");
        if (cJSON_IsString(nm) && cJSON_IsString(ver) && !strcmp(nm->valuestring, name))
            v = strdup(ver->valuestring);
    }
    cJSON_Delete(m);
    if (!v)
        fail_msg("%s/manifest.json names no %s", out, name);
    return v;
}

static void test_analysis_without_module(void **state)
{
    (void)state;
    char cfg[CAP], out[CAP], log[CAP + 16];
    make_case("novideo", 0, cfg, out);
    snprintf(log, sizeof log, "%s/novideo.log", tmp);
    int st = run(lone, cfg, log);
    if (st != 0) {
        char *text = slurp(log, NULL);
        fail_msg("the binary without its video module: exit %d on a config without video:\n%s",
                 st, text ? text : "");
    }
    assert_true(file_exists(out));
    for (int i = 0; video_libs[i]; i++) {
        char *v = lib_version(out, video_libs[i]);
        assert_string_equal(v, "not loaded (no video or still in this run)");
        free(v);
    }
    char *v = lib_version(out, "OpenBLAS"); /* the others still answer */
    assert_non_null(strpbrk(v, "0123456789"));
    free(v);
}

static void test_video_without_module(void **state)
{
    (void)state;
    char cfg[CAP], out[CAP], log[CAP + 16], want[CAP];
    make_case("video_lone", 1, cfg, out);
    snprintf(log, sizeof log, "%s/video_lone.log", tmp);
    assert_int_equal(run(lone, cfg, log), 1);
    char *text = slurp(log, NULL);
    assert_non_null(text);
    snprintf(want, sizeof want, "error: the video module %s/lone/bin/../lib/mocaprender/video.so "
             "is missing: build it (make) or reinstall (make install), or set [video] enabled "
             "= false", tmp);
    if (!strstr(text, want))
        fail_msg("expected \"%s\" in:\n%s", want, text);
    free(text);
    assert_false(file_exists(out)); /* nothing written */
}

static void test_video_with_module(void **state)
{
    (void)state;
    char cfg[CAP], out[CAP], log[CAP + 16], mp4[CAP + 32];
    make_case("video", 1, cfg, out);
    snprintf(log, sizeof log, "%s/video.log", tmp);
    assert_int_equal(run(bin, cfg, log), 0);
    snprintf(mp4, sizeof mp4, "%s/comparison.mp4", out);
    assert_true(file_exists(mp4));
    for (int i = 0; video_libs[i]; i++) {
        char *v = lib_version(out, video_libs[i]);
        if (!strpbrk(v, "0123456789") || strstr(v, "not loaded"))
            fail_msg("a run with a video gives %s \"%s\"", video_libs[i], v);
        free(v);
    }
}

/* The DT_NEEDED entries of the ELF file at path, each followed by '\n'. */
static char *needed(const char *path)
{
    size_t n = 0;
    unsigned char *b = slurp(path, &n);
    assert_non_null(b);
    assert_true(n > sizeof(Elf64_Ehdr) && !memcmp(b, ELFMAG, SELFMAG) &&
                b[EI_CLASS] == ELFCLASS64);
    const Elf64_Ehdr *eh = (const Elf64_Ehdr *)b;
    assert_true(eh->e_shoff + (size_t)eh->e_shnum * sizeof(Elf64_Shdr) <= n);
    const Elf64_Shdr *sh = (const Elf64_Shdr *)(b + eh->e_shoff);
    char *list = calloc(1, 1);
    size_t len = 0;
    for (int i = 0; i < eh->e_shnum; i++) {
        if (sh[i].sh_type != SHT_DYNAMIC)
            continue;
        const Elf64_Shdr *str = &sh[sh[i].sh_link];
        assert_true(sh[i].sh_offset + sh[i].sh_size <= n && str->sh_offset + str->sh_size <= n);
        const Elf64_Dyn *d = (const Elf64_Dyn *)(b + sh[i].sh_offset);
        for (size_t k = 0; k < sh[i].sh_size / sizeof *d && d[k].d_tag != DT_NULL; k++) {
            if (d[k].d_tag != DT_NEEDED || d[k].d_un.d_val >= str->sh_size)
                continue;
            const char *name = (const char *)b + str->sh_offset + d[k].d_un.d_val;
            list = realloc(list, len + strlen(name) + 2);
            assert_non_null(list);
            len += (size_t)sprintf(list + len, "%s\n", name);
        }
    }
    free(b);
    return list;
}

static void test_binary_needs_no_video_library(void **state)
{
    (void)state;
    char *list = needed(bin);
    assert_non_null(strstr(list, "libopenblas")); /* the list was read */
    const char *video[] = {"libOSMesa", "libavcodec", "libavformat", "libswscale", "libavutil",
                           NULL};
    for (int i = 0; video[i]; i++)
        if (strstr(list, video[i]))
            fail_msg("%s needs %s:\n%s", bin, video[i], list);
    free(list);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_analysis_without_module),
        cmocka_unit_test(test_video_without_module),
        cmocka_unit_test(test_video_with_module),
        cmocka_unit_test(test_binary_needs_no_video_library),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
