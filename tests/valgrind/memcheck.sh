#!/bin/sh
# valgrind memcheck of the demo config, configs/walk_study.ini, with a
# shorter video: the same data, methods, panels and stills folder, but the
# video at 320x180 and 5 fps (13 frames instead of 79 at 1280x720), because
# llvmpipe under valgrind renders a 1280x720 frame in seconds. Fails on any
# invalid access, use of uninitialised memory or leak (definite, indirect,
# possible) outside the library-internal allocations of tests/valgrind.supp.
#
#   sh tests/valgrind/memcheck.sh BIN TMPDIR      (make memcheck; CI runs it)
set -eu
bin=$1
mkdir -p "$2"
dir=$(cd "$2" && pwd)/memcheck   # absolute: the config resolves paths from its folder
root=$(pwd)
rm -rf "$dir"
mkdir -p "$dir"
if ! command -v valgrind >/dev/null 2>&1; then
    echo "memcheck: valgrind is not installed (tools/deps.sh installs it)" >&2
    exit 1
fi
cfg=$dir/walk_study_short.ini
sed -e "s|\.\./data/|$root/data/|g" -e "s|^dir = .*|dir = $dir/out|" \
    -e "s|^width = .*|width = 320|" -e "s|^height = .*|height = 180|" \
    -e "/^\[video\]/,\$s|^fps = .*|fps = 5|" -e "s|^stills = .*|stills = 1 10|" \
    configs/walk_study.ini > "$cfg"
# libhwy (FFmpeg -> libjxl) runs RDTSCP in a static initializer, which
# valgrind 3.19 cannot execute; tests/valgrind/hwy_timer.c replaces it.
# FFmpeg comes with the video module, which the binary loads (app/video_lib.c).
preload=
module=$(dirname "$bin")/../lib/mocaprender/video.so
if { ldd "$bin"; [ ! -f "$module" ] || ldd "$module"; } | grep -q libhwy; then
    cc -shared -fPIC -O2 -o "$dir/hwy_timer.so" tests/valgrind/hwy_timer.c
    preload=$dir/hwy_timer.so
fi
log=$dir/valgrind.log
start=$(date +%s)
if ! LD_PRELOAD=$preload valgrind --error-exitcode=99 --leak-check=full \
        --show-leak-kinds=definite,indirect,possible \
        --errors-for-leak-kinds=definite,indirect,possible \
        --suppressions=tests/valgrind.supp --num-callers=40 \
        "$bin" -q "$cfg" > "$log" 2>&1; then
    grep -v "^==[0-9]*== *$" "$log" | tail -80 >&2
    echo "memcheck: FAILED (full log: $log)" >&2
    exit 1
fi
for f in comparison.mp4 errors.csv errors.json errors.png stills/comparison_1.png \
         amc/07_01_pca_r10.amc; do
    [ -s "$dir/out/$f" ] || { echo "memcheck: $f was not written" >&2; exit 1; }
done
grep -E "ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|suppressed:" "$log" \
    | sed 's/^==[0-9]*== */memcheck: /'
echo "memcheck: clean ($(($(date +%s) - start)) s wall)"
