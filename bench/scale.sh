#!/bin/sh
# Scale: fit time and peak memory of exact against landmark (Nystroem)
# kernel PCA, each method alone in its own run of the binary.
#
#   sh bench/scale.sh            # the vendored walks at 120 fps (N = 3,790)
#   sh bench/scale.sh large      # also subject 14 of ../shared/data/cmu-large
#                                # at 30 fps (N = 23,3xx; unpacked into out/)
#   sh bench/scale.sh big        # issue 15's benchmark instead (make
#                                # bench-scale): bench/scale_big.sh
#
# Prints one line per run: the case, N, the method's landmarks, its fit
# seconds (errors.csv's fit_s), the process's peak RSS (GNU time's %M) and
# the held-out motion's position RMS at 10 dims; a refused exact fit prints
# its message instead. Uses out/bench-scale/. $MR_BIN: the binary
# (default out/bin/mocaprender). Not part of `make test`.
set -eu
[ "${1:-}" != big ] || exec sh bench/scale_big.sh
BIN=${MR_BIN:-out/bin/mocaprender}
T=out/bench-scale
mkdir -p "$T"
ROOT=$(pwd)

# run NAME DATA-LINES TEST-MOTION LANDMARKS
run() {
    name=$1 data=$2 test=$3 lm=$4
    cfg="$T/$name-$lm.ini"
    printf '[data]\n%s\nfps = %s\n\n[kpca]\ndims = 10\nlandmarks = %s\n\n' "$data" "$FPS" "$lm" > "$cfg"
    printf '[output]\ndir = %s/%s-%s\namc = false\ntable = true\nplot = false\n' "$ROOT/$T" "$name" "$lm" >> "$cfg"
    if /usr/bin/time -f '%M' -o "$T/rss" "$BIN" "$cfg" > "$T/out" 2> "$T/err"; then
        n=$(sed -n 's/.*training motions (\([0-9]*\) poses).*/\1/p' "$T/err")
        fit=$(awk -F, -v m="$test" '$1 == "kpca" && $4 == 10 && $6 == m { print $10 }' "$T/$name-$lm/errors.csv")
        pos=$(awk -F, -v m="$test" '$1 == "kpca" && $4 == 10 && $6 == m { print $8 }' "$T/$name-$lm/errors.csv")
        printf '%-8s N %6s  landmarks %5s  fit %7.2f s  peak RSS %5d MB  pos RMS %s cm\n' \
            "$name" "$n" "$lm" "$fit" $(( $(tail -1 "$T/rss") / 1024 )) "$pos"
    else
        printf '%-8s landmarks %5s  refused: %s\n' "$name" "$lm" "$(tail -1 "$T/err")"
    fi
}

W=data/cmu/subjects/07
walks="skeleton = $ROOT/$W/07.asf"
for i in 02 03 04 05 06 07 08 09 10 11; do walks="$walks
train = $ROOT/$W/07_$i.amc"; done
walks="$walks
test = $ROOT/$W/07_01.amc"
FPS=120
for lm in 0 500 1000 2000; do run walks "$walks" 07_01 "$lm"; done

if [ "${1:-}" = large ]; then
    L=out/cmu-large
    [ -d "$L/subjects/14" ] || { mkdir -p "$L" && tar xJf ../shared/data/cmu-large/cmu-large.tar.xz -C "$L"; }
    s14="skeleton = $ROOT/$L/subjects/14/14.asf"
    for f in "$L"/subjects/14/14_*.amc; do
        case $f in *14_02.amc) continue ;; esac
        s14="$s14
train = $ROOT/$f"
    done
    s14="$s14
test = $ROOT/$L/subjects/14/14_02.amc"
    FPS=30
    for lm in 0 1000 2000; do run subj14 "$s14" 14_02 "$lm"; done
fi
