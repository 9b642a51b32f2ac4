# mocaprender: build, tests, benchmarks.
#
#   make            build out/bin/mocaprender (installs missing packages first)
#   make demo       render the default example (configs/walk_study.ini) into out/
#   make test       build and run every cmocka test binary
#   make check      the tests again under AddressSanitizer + UBSan (out/san/)
#   make memcheck   valgrind memcheck of the demo config (shorter video)
#                   (CI=1 make test runs check and memcheck too)
#   make bench      build and run the benchmarks; they print their figures
#   make bench-shards  the study whole and as 4 shards: CPU seconds, same bytes
#   make bench-video   x264 preset x CRF: quality, size, encoding time
#   make bench-scale   issue 15's scale benchmark, N = 4k ... 275,886 at 120 fps, and
#                   scikit-learn on the same data (bench/scale_big.sh; ~40 min)
#   make cmu-large  unpack ../shared/data/cmu-large into out/cmu-large (checked)
#                   and run configs/cmu_large.ini (70,724 poses; minutes)
#   make fuzz       fuzz the ASF, AMC, BVH and config parsers (clang + libFuzzer),
#                   FUZZ_SECONDS each
#   make deps       install the Debian packages the build needs (as root), or
#                   print the apt-get command to run
#   make install PREFIX=/usr/local
#   make clean
#
# Variables: O (output folder, default out), OPT (optimisation/debug flags),
# SAN (extra sanitizer flags), CI (non-empty: warnings are errors).

O      ?= out
PREFIX ?= /usr/local
CC     ?= cc
OPT    ?= -O2 -g
SAN    ?=
FUZZ_SECONDS ?= 20

WARN := -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
ifneq ($(CI),)
WARN += -Werror
endif

# pkg-config names, per wing (core/ and model/ need libc only). The flags are
# read once into $(O)/pkg.mk, after tools/deps.sh has made sure the packages
# are installed.
PKG_APP      := inih libcjson nettle
PKG_ANALYSIS := openblas lapacke flann
PKG_VIDEO    := osmesa libavcodec libavformat libavutil libswscale
PKG_PLOT     := cairo libpng
PKG_RENDER   := $(PKG_VIDEO) $(PKG_PLOT)
PKG_TEST     := cmocka

.DEFAULT_GOAL := all
NODEPS_GOALS := clean deps help
ifeq ($(filter $(NODEPS_GOALS),$(MAKECMDGOALS)),)
-include $(O)/pkg.mk
endif

$(O)/pkg.mk: Makefile tools/deps.sh
	@sh tools/deps.sh
	@mkdir -p $(@D)
	@{ for w in APP ANALYSIS RENDER PLOT TEST; do \
	     case $$w in APP) p="$(PKG_APP)";; ANALYSIS) p="$(PKG_ANALYSIS)";; \
	                 RENDER) p="$(PKG_RENDER)";; PLOT) p="$(PKG_PLOT)";; \
	                 TEST) p="$(PKG_TEST)";; esac; \
	     echo "PC_CFLAGS_$$w := $$(pkg-config --cflags $$p)"; \
	     echo "PC_LIBS_$$w := $$(pkg-config --libs $$p)"; \
	   done; \
	   echo "PC_INIH_VERSION := $$(pkg-config --modversion inih)"; } > $@.tmp && mv $@.tmp $@

# inih has no version call: app/versions.c gets pkg-config's at build time.
CFLAGS_ALL = -std=c11 -D_DEFAULT_SOURCE $(WARN) $(OPT) $(SAN) -I. -MMD -MP \
             -DMR_INIH_VERSION='"$(PC_INIH_VERSION)"' \
             $(PC_CFLAGS_APP) $(PC_CFLAGS_ANALYSIS) $(PC_CFLAGS_RENDER) $(PC_CFLAGS_TEST)
LDFLAGS_ALL = $(SAN)

# ---- sources, per wing ----------------------------------------------------
# core/ below everything; model/, analysis/ and render/ beside each other,
# each seeing only core/; app/ above them all (see the README's Architecture).
CORE_C     := $(wildcard core/*.c)
MODEL_C    := $(wildcard model/*.c)
ANALYSIS_C := $(wildcard analysis/*.c)
RENDER_C   := $(wildcard render/*.c)
APP_C      := $(filter-out app/main.c,$(wildcard app/*.c))

obj = $(patsubst %.c,$(O)/obj/%.o,$(1))

LIB_CORE     := $(O)/lib/libmr_core.a
LIB_MODEL    := $(O)/lib/libmr_model.a
LIB_ANALYSIS := $(O)/lib/libmr_analysis.a
LIB_RENDER   := $(O)/lib/libmr_render.a
LIB_APP      := $(O)/lib/libmr_app.a

LIBS_MODEL    = -lm
# libLBFGS (analysis/gplvm.c) has no pkg-config file: linked by name.
LIBS_ANALYSIS = $(PC_LIBS_ANALYSIS) -llbfgs -lm
LIBS_RENDER   = $(PC_LIBS_RENDER) -lpthread -lm
LIBS_ALL      = $(PC_LIBS_APP) $(PC_LIBS_ANALYSIS) $(PC_LIBS_RENDER) -llbfgs -lpthread -lm
# The program links render/ without OSMesa and FFmpeg (the plots need
# cairo and libpng only): it loads the video module when a run draws a
# video (render/video_module.h, app/video_lib.c).
LIBS_BIN      = $(PC_LIBS_APP) $(PC_LIBS_ANALYSIS) $(PC_LIBS_PLOT) -llbfgs -ldl -lpthread -lm
# Everything else that links app/ (the tests, the fault-injection binary,
# the benchmarks) takes the video part in statically instead: this pulls
# render/video_module.o, and app/video_lib.c then uses it and loads nothing.
LINK_VIDEO    = -Wl,--undefined=video_module_get

# The video module: all of render/ and core/ compiled again as
# position-independent code, linked with OSMesa and FFmpeg into a shared
# object that exports video_module_get alone (-fvisibility=hidden; the
# header marks that one default), at ../lib/mocaprender/ from the binary.
VIDEO_MOD := $(O)/lib/mocaprender/video.so
pic = $(patsubst %.c,$(O)/pic/%.o,$(1))

BIN := $(O)/bin/mocaprender
# The same program linked with tests/fault/fault_hooks.c, whose wrappers
# fail the n-th allocation or inject NaN on request (test-only; see there).
FAULT_BIN := $(O)/bin/mocaprender-fault
FAULT_WRAP := -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=strdup,--wrap=strndup \
              -Wl,--wrap=aligned_alloc,--wrap=metrics_positions,--wrap=reducer_reconstruct

.PHONY: all test check memcheck bench bench-shards bench-video bench-scale cmu-large fuzz demo deps install clean help headers
all: $(BIN)

$(O)/obj/%.o: %.c $(O)/pkg.mk
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(LIB_CORE): $(call obj,$(CORE_C))
$(LIB_MODEL): $(call obj,$(MODEL_C))
$(LIB_ANALYSIS): $(call obj,$(ANALYSIS_C))
$(LIB_RENDER): $(call obj,$(RENDER_C))
$(LIB_APP): $(call obj,$(APP_C))
$(O)/lib/%.a:
	@mkdir -p $(@D)
	@rm -f $@
	ar rcs $@ $^

$(O)/pic/%.o: %.c $(O)/pkg.mk
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -fPIC -fvisibility=hidden -c $< -o $@
$(VIDEO_MOD): $(call pic,$(RENDER_C) $(CORE_C))
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) -shared -Wl,-Bsymbolic -Wl,-z,defs -o $@ $^ $(PC_LIBS_RENDER) -lpthread -lm

ALL_LIBS = $(LIB_APP) $(LIB_MODEL) $(LIB_ANALYSIS) $(LIB_RENDER) $(LIB_CORE)

$(BIN): $(call obj,app/main.c) $(ALL_LIBS) | $(VIDEO_MOD)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS_BIN)

$(FAULT_BIN): $(call obj,app/main.c) $(call obj,tests/fault/fault_hooks.c) $(ALL_LIBS)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) $(FAULT_WRAP) $(LINK_VIDEO) -o $@ $^ $(LIBS_ALL)

# ---- tests: tests/<wing>/test_*.c, one binary per module -----------------
# A test of one wing links that wing and core/ only, so the wings stay
# independent; tests/app/ links everything.
TESTS_CORE     := $(patsubst %.c,$(O)/%,$(wildcard tests/core/test_*.c))
TESTS_MODEL    := $(patsubst %.c,$(O)/%,$(wildcard tests/model/test_*.c))
TESTS_ANALYSIS := $(patsubst %.c,$(O)/%,$(wildcard tests/analysis/test_*.c))
TESTS_RENDER   := $(patsubst %.c,$(O)/%,$(wildcard tests/render/test_*.c))
TESTS_APP      := $(patsubst %.c,$(O)/%,$(wildcard tests/app/test_*.c))
TESTS := $(TESTS_CORE) $(TESTS_MODEL) $(TESTS_ANALYSIS) $(TESTS_RENDER) $(TESTS_APP)
TEST_HELPERS_C := $(wildcard tests/common/*.c)

$(TESTS_CORE): $(O)/tests/core/%: $(O)/obj/tests/core/%.o $(call obj,$(TEST_HELPERS_C)) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) -o $@ $^ -lpthread -lm $(PC_LIBS_TEST)
$(TESTS_MODEL): $(O)/tests/model/%: $(O)/obj/tests/model/%.o $(call obj,$(TEST_HELPERS_C)) $(LIB_MODEL) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS_MODEL) $(PC_LIBS_TEST)
$(TESTS_ANALYSIS): $(O)/tests/analysis/%: $(O)/obj/tests/analysis/%.o $(call obj,$(TEST_HELPERS_C)) $(LIB_ANALYSIS) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS_ANALYSIS) $(PC_LIBS_TEST)
$(TESTS_RENDER): $(O)/tests/render/%: $(O)/obj/tests/render/%.o $(call obj,$(TEST_HELPERS_C)) $(LIB_RENDER) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS_RENDER) $(PC_LIBS_TEST)
$(TESTS_APP): $(O)/tests/app/%: $(O)/obj/tests/app/%.o $(call obj,$(TEST_HELPERS_C)) $(ALL_LIBS) | $(BIN)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) $(LINK_VIDEO) -o $@ $^ $(LIBS_ALL) $(PC_LIBS_TEST)

# Every public header compiles on its own, and includes point only down the
# wings (tools/check_layers.sh).
HEADERS := $(wildcard core/*.h model/*.h analysis/*.h render/*.h app/*.h)
HEADER_STAMPS := $(patsubst %.h,$(O)/hdr/%.ok,$(HEADERS))
$(O)/hdr/%.ok: %.h $(O)/pkg.mk
	@mkdir -p $(@D)
	@printf '#include "%s"\n' $< | $(CC) $(CFLAGS_ALL) -MF /dev/null -x c -fsyntax-only - && touch $@
headers: $(HEADER_STAMPS)
	@sh tools/check_layers.sh

# In CI the allocation-failure sweep without video runs once, under the
# sanitizers (make check), not twice.
ALLOC_VIDEO_ONLY := $(if $(CI),$(if $(SAN),0,1),0)

# Tests run from the repository root (they read data/cmu/), each binary with
# its own scratch folder $(O)/test-tmp/<wing>/<name>/ and its output kept in
# $(O)/test-log/<wing>/<name>.log; MR_TEST_BIN tells the pipeline tests where
# the binary is. `make test` and `make check` build and run TEST_JOBS at a
# time (a -jN of yours wins), the slowest binaries first; each binary's output
# is printed whole when it ends, followed by its seconds.
TEST_JOBS ?= 2
ifeq ($(MAKELEVEL),0)
ifneq ($(filter test check,$(MAKECMDGOALS)),)
MAKEFLAGS += -j$(TEST_JOBS)
endif
endif
# (by make check's seconds, where test_faults's sweep is half the run;
# test_commit waits more than it computes, test_ulimit is slow in the plain
# run only)
TEST_SLOW := app/test_faults app/test_slurm app/test_badinput app/test_shards app/test_paths app/test_commit \
             app/test_messages app/test_ulimit app/test_manifest app/test_pipeline \
             app/test_report app/test_subjects app/test_study_mode
TEST_ORDER := $(foreach t,$(TEST_SLOW),$(filter $(O)/tests/$(t),$(TESTS))) \
              $(filter-out $(addprefix $(O)/tests/,$(TEST_SLOW)),$(TESTS))
TEST_RCS := $(patsubst $(O)/tests/%,$(O)/test-log/%.rc,$(TEST_ORDER))

test: $(TESTS) $(BIN) $(FAULT_BIN) headers
	@rm -rf $(O)/test-log
	@$(MAKE) --no-print-directory -k -Otarget $(TEST_RCS); \
	 bad=; for r in $(TEST_RCS); do [ "$$(cat $$r 2>/dev/null)" = 0 ] || bad="$$bad $$r"; done; \
	 if [ -z "$$bad" ]; then echo "all tests passed"; \
	 else echo "SOME TESTS FAILED:$$bad" | sed 's|$(O)/test-log/\([^ ]*\)\.rc|\1|g'; exit 1; fi
	@if [ -n "$(CI)" ] && [ -z "$(SAN)" ]; then \
	   $(MAKE) --no-print-directory check memcheck; fi

# One test binary's run: its exit status into the .rc file, its output into
# the .log beside it, then printed with its wall-clock seconds and the CPU
# seconds (user + system) of it and every process it ran (the shell's
# `times`), which a loaded machine does not inflate.
$(O)/test-log/%.rc:
	@mkdir -p $(@D) $(O)/test-tmp/$*
	@s=$$(date +%s); \
	 MR_TEST_BIN=$(BIN) MR_TEST_FAULT_BIN=$(FAULT_BIN) MR_TEST_TMP=$(O)/test-tmp/$* \
	 MR_TEST_ALLOC_VIDEO_ONLY=$(ALLOC_VIDEO_ONLY) ./$(O)/tests/$* > $(@:.rc=.log) 2>&1; rc=$$?; \
	 times > $(@:.rc=.cpu); w=$$(($$(date +%s) - s)); \
	 cpu=$$(awk 'NR == 2 { n = 0; for (i = 1; i <= 2; i++) { split($$i, a, "m"); n += a[1] * 60 + a[2] }; \
	                      printf "%.1f", n }' $(@:.rc=.cpu)); \
	 echo "== $(O)/tests/$*"; cat $(@:.rc=.log); \
	 echo "== $(O)/tests/$*: $$w s, cpu $$cpu s$$([ $$rc = 0 ] || echo ", FAILED (exit $$rc)")"; \
	 echo $$rc > $@

# In CI (CI non-empty) `make test` goes on with `make check` and `make memcheck`
# (side by side: valgrind runs one thread on one of the TEST_JOBS).
check:
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 MR_TEST_VIDEO_STRIDE=4 \
	$(MAKE) O=$(O)/san OPT="-O1 -g" SAN="-fsanitize=address,undefined -fno-omit-frame-pointer" test

# valgrind memcheck of the demo config with a shorter video (see the script).
memcheck: $(BIN)
	@sh tests/valgrind/memcheck.sh $(BIN) $(O)/test-tmp

# ---- benchmarks: bench/bench_*.c, link everything, print their figures ----
BENCHES := $(patsubst %.c,$(O)/%,$(wildcard bench/bench_*.c))
$(BENCHES): $(O)/bench/%: $(O)/obj/bench/%.o $(ALL_LIBS)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS_ALL) $(LINK_VIDEO) -o $@ $^ $(LIBS_ALL)
bench: $(BENCHES) $(BIN)
	@mkdir -p $(O)/bench-tmp
	@for b in $(BENCHES); do echo "== $$b"; MR_BENCH_TMP=$(O)/bench-tmp MR_BIN=$(BIN) ./$$b || exit 1; done
	@if [ -f bench/e2e.sh ]; then echo "== bench/e2e.sh"; MR_BENCH_TMP=$(O)/bench-tmp MR_BIN=$(BIN) sh bench/e2e.sh; fi

# What splitting into shards costs: the study whole and as 4 shards, CPU
# seconds of each and the merged files against the single run's (minutes).
bench-shards: $(BIN)
	@mkdir -p $(O)/bench-tmp
	@MR_BENCH_TMP=$(O)/bench-tmp MR_BIN=$(BIN) MR_BENCH_ROUNDS=$${MR_BENCH_ROUNDS:-3} sh bench/shards.sh configs/study.ini 4

# The video's encoder settings: x264 preset x CRF against SSIM/PSNR, size
# and encoding time on the default example's frames (a minute or two).
bench-video: $(BIN)
	@mkdir -p $(O)/bench-tmp
	@MR_BENCH_TMP=$(O)/bench-tmp MR_BIN=$(BIN) sh bench/video_quality.sh

# Scale (issue 15): PCA, landmark kernel PCA and landmark Isomap from 4,000
# to 275,886 training poses, scikit-learn beside them, a log-log plot
# (bench/scale_big.sh; out/bench-scale/; about 40 minutes on 2 cores).
bench-scale: $(BIN)
	@MR_BIN=$(BIN) sh bench/scale.sh big

# ---- fuzzing: tests/fuzz/fuzz_*.c, libFuzzer entry points -----------------
FUZZ_C := $(wildcard tests/fuzz/fuzz_*.c)
fuzz: $(O)/pkg.mk
	@mkdir -p $(O)/fuzz
	@for f in $(FUZZ_C); do n=$$(basename $$f .c); \
	   clang -std=c11 -D_DEFAULT_SOURCE -g -O1 -I. -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
	     $(PC_CFLAGS_APP) -o $(O)/fuzz/$$n $$f $(MODEL_C) $(CORE_C) $(wildcard app/cfg*.c) $(PC_LIBS_APP) -lpthread -lm || exit 1; \
	   mkdir -p $(O)/fuzz/$$n.corpus; \
	   case $$n in fuzz_cfg) seeds=configs;; *) seeds=tests/fuzz/seeds;; esac; \
	   ./$(O)/fuzz/$$n -max_total_time=$(FUZZ_SECONDS) $(O)/fuzz/$$n.corpus $$seeds || exit 1; \
	 done

demo: $(BIN)
	./$(BIN) configs/walk_study.ini

# The large CMU set (tools/cmu_large.sh: unpack once, check SHA256SUMS) and
# the config that learns from all of it, under GNU time (wall, CPU, peak RSS).
cmu-large: $(BIN)
	@sh tools/cmu_large.sh
	@if [ -x /usr/bin/time ]; then /usr/bin/time -v ./$(BIN) configs/cmu_large.ini; \
	 else ./$(BIN) configs/cmu_large.ini; fi

deps:
	@sh tools/deps.sh

install: $(BIN)
	install -d $(DESTDIR)$(PREFIX)/bin
	install -m 755 $(BIN) $(DESTDIR)$(PREFIX)/bin/mocaprender
	install -d $(DESTDIR)$(PREFIX)/lib/mocaprender
	install -m 644 $(VIDEO_MOD) $(DESTDIR)$(PREFIX)/lib/mocaprender/video.so

clean:
	rm -rf $(O)

help:
	@sed -n '2,24p' Makefile | sed 's/^# \{0,1\}//'

-include $(shell find $(O)/obj $(O)/pic -name '*.d' 2>/dev/null)
