/* Every input a fuzz target ever crashed on (tests/fuzz/regressions/<target>/)
 * replayed through that target's own checks (the fuzz_*.c files are compiled
 * in here under other names), so a crash found once stays fixed:
 *
 *   amc/radians_magnitude_roundtrip.amc  (fuzz_amc, 60 s run): an AMC in
 *   :RADIANS whose angle passed the absurd-magnitude bound in radians but
 *   not once converted to degrees, so the written AMC did not parse back.
 *
 * A target that finds a problem traps, which fails this test. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"

#define LLVMFuzzerTestOneInput fuzz_amc_one
#include "tests/fuzz/fuzz_amc.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_asf_one
#include "tests/fuzz/fuzz_asf.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_bvh_one
#include "tests/fuzz/fuzz_bvh.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_cfg_one
#include "tests/fuzz/fuzz_cfg.c"
#undef LLVMFuzzerTestOneInput

/* Replays every file of tests/fuzz/regressions/<dir>; returns how many. */
static int replay(const char *dir, int (*one)(const uint8_t *, size_t))
{
    char path[512];
    snprintf(path, sizeof path, "tests/fuzz/regressions/%s", dir);
    DIR *d = opendir(path);
    assert_non_null(d);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));) {
        if (e->d_name[0] == '.')
            continue;
        char f[1024];
        snprintf(f, sizeof f, "%s/%s", path, e->d_name);
        char *buf;
        size_t len;
        assert_int_equal(fio_read_file(f, &buf, &len, NULL), 0);
        print_message("replaying %s\n", f);
        one((const uint8_t *)buf, len);
        free(buf);
        n++;
    }
    closedir(d);
    return n;
}

static void test_replay(void **state)
{
    (void)state;
    int n = replay("amc", fuzz_amc_one) + replay("asf", fuzz_asf_one) +
            replay("bvh", fuzz_bvh_one) + replay("cfg", fuzz_cfg_one);
    /* the seeds too: every target must accept its own corpus without trapping */
    n += replay("../seeds", fuzz_amc_one) + replay("../seeds", fuzz_asf_one) +
         replay("../seeds", fuzz_bvh_one);
    assert_true(n >= 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_replay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
