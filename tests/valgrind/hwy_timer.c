/* Preloaded only under valgrind (tests/valgrind/memcheck.sh). libhwy, which
 * FFmpeg pulls in through libjxl, measures its timer in a static
 * initializer with RDTSCP, an instruction valgrind 3.19 (Debian 12) does not
 * emulate: the program would die of SIGILL before main. The initializer
 * calls hwy::platform::TimerResolution() through the PLT, so this
 * definition replaces it; the value (timer ticks) only feeds Highway's
 * benchmarking code, which mocaprender never uses. */
#include <stdint.h>

uint64_t _ZN3hwy8platform15TimerResolutionEv(void);

uint64_t _ZN3hwy8platform15TimerResolutionEv(void)
{
    return 1;
}
