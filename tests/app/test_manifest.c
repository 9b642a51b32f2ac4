/* A run's manifest.json and what it owns, through the real binary
 * (app/manifest.c, app/stage.c, app/outputs.c, app/versions.c):
 *
 *   - the manifest lists every file the run wrote, with its size and a
 *     SHA-256 equal to sha256sum's, and nothing else; its inputs are the
 *     config, the skeleton and every motion, with their hashes;
 *   - `--version` names every library with a version.
 *
 * $MR_TEST_BIN: the binary; scratch files under $MR_TEST_TMP/manifest. Runs
 * from the repository root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cJSON.h>

#include "tests/common/testutil.h"

static char root[512];
static char tmp[sizeof root + 200];
static char bin[sizeof root + 200];

#define PATHCAP (sizeof tmp + 300)

/* A PCA-only config of the 07 walks (train 07_02, test 07_01) with the
 * given dims, writing AMC files, the table and the plot into tmp/<out>;
 * with stills (non-NULL, e.g. "2"), a small video too, with those stills. */
static void write_cfg(const char *path, const char *dims, const char *stills, const char *out)
{
    char text[4096], video[256];
    if (stills)
        snprintf(video, sizeof video, "enabled = true\npanels = original pca:%.*s\nwidth = 128\n"
                 "height = 64\nfps = 5\nstills = %s\n", (int)strcspn(dims, " "), dims, stills);
    else
        snprintf(video, sizeof video, "enabled = false\n");
    snprintf(text, sizeof text,
             "[data]\nskeleton = %s/data/cmu/subjects/07/07.asf\n"
             "train = %s/data/cmu/subjects/07/07_02.amc\n"
             "test = %s/data/cmu/subjects/07/07_01.amc\nfps = 30\n"
             "[pca]\ndims = %s\n[output]\ndir = %s/%s\n[video]\n%s",
             root, root, root, dims, tmp, out, video);
    write_file(path, text);
}

/* tmp/name into buf (PATHCAP). */
static char *in_tmp(char *buf, const char *name)
{
    snprintf(buf, PATHCAP, "%s/%s", tmp, name);
    return buf;
}

/* Runs the binary with args (one string, split at spaces), stdout and
 * stderr into log: its exit status. */
static int run(const char *args, const char *log)
{
    return spawn_wait(&(spawn_desc){ .prog = bin, .argline = args, .out = log, .err = log }, 180);
}

/* Runs the config quietly: its exit status. */
static int run_cfg(const char *cfgp, const char *log)
{
    char args[PATHCAP + 8];
    snprintf(args, sizeof args, "-q %s", cfgp);
    return run(args, log);
}

/* sha256sum's hex digest of path into hex (65 bytes). */
static void sha256sum(const char *path, char *hex)
{
    char cmd[PATHCAP + 64];
    snprintf(cmd, sizeof cmd, "sha256sum -b '%s'", path);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    assert_int_equal(fscanf(p, "%64s", hex), 1);
    assert_int_equal(pclose(p), 0);
    assert_int_equal(strlen(hex), 64);
}

/* The output folder's manifest, parsed (caller deletes). */
static cJSON *read_manifest(const char *outd)
{
    char p[PATHCAP + 32];
    snprintf(p, sizeof p, "%s/manifest.json", outd);
    char *text = slurp(p, NULL);
    assert_non_null(text);
    cJSON *m = cJSON_Parse(text);
    free(text);
    assert_non_null(m);
    return m;
}

/* The entry's "path" (a string). */
static const char *entry_path(const cJSON *e)
{
    const cJSON *p = cJSON_GetObjectItemCaseSensitive(e, "path");
    assert_true(cJSON_IsString(p));
    return p->valuestring;
}

/* The entry's size and sha256 are those of the file at path. */
static void expect_hashed(const cJSON *e, const char *path)
{
    struct stat sb;
    char hex[65];
    assert_int_equal(stat(path, &sb), 0);
    sha256sum(path, hex);
    const cJSON *size = cJSON_GetObjectItemCaseSensitive(e, "size");
    const cJSON *sha = cJSON_GetObjectItemCaseSensitive(e, "sha256");
    assert_true(cJSON_IsNumber(size) && cJSON_IsString(sha));
    if (strcmp(sha->valuestring, hex) || size->valuedouble != (double)sb.st_size)
        fail_msg("%s: manifest says %s, %.0f bytes; sha256sum %s, stat %lld bytes", path,
                 sha->valuestring, size->valuedouble, hex, (long long)sb.st_size);
}

/* Appends to f every regular file under dir, relative to it ("rel" so far),
 * one a line, sorted. */
static void walk(FILE *f, const char *dir, const char *rel)
{
    struct dirent **names;
    int n = scandir(dir, &names, NULL, alphasort);
    for (int i = 0; i < n; i++) {
        const char *nm = names[i]->d_name;
        char p[PATHCAP + 300], r[PATHCAP + 300];
        struct stat sb;
        snprintf(p, sizeof p, "%s/%s", dir, nm);
        snprintf(r, sizeof r, "%s%s%s", rel, *rel ? "/" : "", nm);
        if (strcmp(nm, ".") && strcmp(nm, "..") && lstat(p, &sb) == 0) {
            if (S_ISDIR(sb.st_mode))
                walk(f, p, r);
            else
                fprintf(f, "%s\n", r);
        }
        free(names[i]);
    }
    if (n >= 0)
        free(names);
}

/* Every file under dir, one a line (see walk), into buf (cap bytes). */
static char *files_of(const char *dir, char *buf, size_t cap)
{
    FILE *f = fmemopen(buf, cap, "w");
    assert_non_null(f);
    walk(f, dir, "");
    fclose(f);
    return buf;
}

/* The manifest's "files" paths, one a line, in its order. */
static char *listed(const cJSON *m)
{
    char *s = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&s, &len);
    assert_non_null(f);
    const cJSON *e;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "files"))
        fprintf(f, "%s\n", entry_path(e));
    fclose(f);
    return s;
}

/* ---- the manifest's content --------------------------------------------- */

static void test_hashes(void **state)
{
    (void)state;
    char c[PATHCAP], log[PATHCAP], outd[PATHCAP], p[PATHCAP + 300];
    write_cfg(in_tmp(c, "hash.ini"), "2 5", "2 3", "hash_out");
    assert_int_equal(run_cfg(c, in_tmp(log, "hash.log")), 0);
    cJSON *m = read_manifest(in_tmp(outd, "hash_out"));

    /* every file of the fresh folder but the manifest, sorted, and no other */
    char all[1 << 14], want_list[1 << 14], *names = listed(m);
    files_of(outd, all, sizeof all);
    const char *at = strstr(all, "manifest.json\n");
    assert_non_null(at);
    size_t before = (size_t)(at - all);
    snprintf(want_list, sizeof want_list, "%.*s%s", (int)before, all, all + before + 14);
    assert_string_equal(names, want_list);
    assert_non_null(strstr(names, "amc/07_01_pca_r2.amc\n"));
    assert_non_null(strstr(names, "stills/"));
    const cJSON *e;
    int nfiles = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "files")) {
        snprintf(p, sizeof p, "%s/%s", outd, entry_path(e));
        expect_hashed(e, p);
        nfiles++;
    }
    assert_true(nfiles >= 8); /* 2 AMC, errors.{csv,json,png}, the video, 2 stills */

    /* the config, then every input in the config's order, with their hashes */
    const char *want[][2] = {
        {"config", c},
        {"skeleton", "data/cmu/subjects/07/07.asf"},
        {"train", "data/cmu/subjects/07/07_02.amc"},
        {"test", "data/cmu/subjects/07/07_01.amc"},
    };
    const cJSON *config = cJSON_GetObjectItemCaseSensitive(m, "config");
    assert_string_equal(entry_path(config), c);
    char hex[65];
    sha256sum(c, hex);
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(config, "sha256")->valuestring, hex);
    int i = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "inputs")) {
        assert_true(i < 4);
        assert_string_equal(cJSON_GetObjectItemCaseSensitive(e, "role")->valuestring, want[i][0]);
        const char *path = entry_path(e);
        if (i == 0) {
            assert_string_equal(path, c);
        } else { /* resolved: absolute here, as the config gave them */
            snprintf(p, sizeof p, "%s/%s", root, want[i][1]);
            assert_string_equal(path, p);
        }
        expect_hashed(e, path);
        i++;
    }
    assert_int_equal(i, 4);

    /* the tool and every library with a version */
    assert_string_equal(cJSON_GetObjectItemCaseSensitive(m, "tool")->valuestring, "mocaprender");
    assert_true(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(m, "version")));
    int nlibs = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(m, "libraries")) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(e, "version");
        assert_true(cJSON_IsString(v) && strpbrk(v->valuestring, "0123456789"));
        nlibs++;
    }
    assert_true(nlibs >= 9);
    free(names);
    cJSON_Delete(m);
}

/* ---- --version ------------------------------------------------------------ */

static void test_version(void **state)
{
    (void)state;
    char log[PATHCAP];
    assert_int_equal(run("--version", in_tmp(log, "version.log")), 0);
    char *text = slurp(log, NULL);
    assert_non_null(text);
    assert_int_equal(strncmp(text, "mocaprender ", 12), 0);
    const char *libs[] = {"OSMesa", "libavcodec", "libavformat", "libx264", "OpenBLAS",
                          "LAPACK", "cairo", "inih", "cJSON", NULL};
    for (int i = 0; libs[i]; i++) {
        char key[64];
        snprintf(key, sizeof key, "\n  %s ", libs[i]);
        const char *at = strstr(text, key);
        if (!at)
            fail_msg("--version does not name %s:\n%s", libs[i], text);
        /* a version: a digit on the line after the name */
        at += strlen(key);
        size_t eol = strcspn(at, "\n");
        size_t digit = strcspn(at, "0123456789");
        if (digit >= eol)
            fail_msg("--version gives %s no version:\n%s", libs[i], text);
    }
    free(text);
}

int main(void)
{
    if (!getcwd(root, sizeof root) ||
        !env_path("MR_TEST_BIN", "out/bin/mocaprender", bin, sizeof bin) ||
        !scratch_dir("manifest", tmp, sizeof tmp))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hashes),
        cmocka_unit_test(test_version),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
