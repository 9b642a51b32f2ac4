#!/bin/sh
# bench/e2e.sh: the default example end to end against the same job in
# Python (bench/baseline.py: numpy + scikit-learn + matplotlib + ffmpeg),
# side by side in interleaved pairs, and the same without a video.
#
#   sh bench/e2e.sh            (from the repository root, after `make`; also
#                               run by `make bench`)
#
# 1. analysis only: `mocaprender -q configs/walk_study.ini` with `[video]
#    enabled = false` (a copy of the config), median of 5 wall-clock runs;
#    target < 0.25 s (such a run loads no video library: app/video_lib.c).
# 2. the default example, 30 fps (953 training poses): MR_E2E_PAIRS pairs
#    (default 5), each mocaprender then baseline.py; the medians, their
#    ratio (target >= 10x) and mocaprender's against about 1 s (PASS when
#    <= 1.5 s).
# 3. the same job at the captures' 120 fps (3,790 training poses: the copy
#    with `[data] fps = 120`, baseline.py --fps 120; the video at 30 fps on
#    both sides): MR_E2E_PAIRS_120 pairs (default 3), ratio target >= 10x.
# Then the PCA r = 10 error of both sides, which must agree. Every figure
# printed is measured in this run, with the load average before each part.
# The Python side needs python3-sklearn, python3-matplotlib and ffmpeg:
# installed here when missing and run as root, else the command is printed
# and the comparison skipped. A MISS is reported on stdout; the exit status
# is 1 only when a run fails. Environment: MR_BIN (default
# out/bin/mocaprender), MR_BENCH_TMP (default out/bench-tmp), PYTHON
# (default /usr/bin/python3).

cd "$(dirname "$0")/.." || exit 1

BIN=${MR_BIN:-out/bin/mocaprender}
TMP=${MR_BENCH_TMP:-out/bench-tmp}
PY=${PYTHON:-/usr/bin/python3}
PAIRS=${MR_E2E_PAIRS:-5}
PAIRS120=${MR_E2E_PAIRS_120:-3}
CFG=configs/walk_study.ini
OUT=$TMP/e2e
C_TARGET=1.5      # "about a second": PASS when the median is <= 1.5 s
NOVIDEO_TARGET=0.25
RATIO_TARGET=10   # the Python job must take >= 10x as long

if [ ! -x "$BIN" ]; then
    echo "e2e: $BIN not found: run make first" >&2
    exit 1
fi
mkdir -p "$TMP" || exit 1

# the variants sit beside the original, so that its relative paths hold
NOVIDEO=configs/.e2e-novideo-$$.ini
FPS120=configs/.e2e-fps120-$$.ini
trap 'rm -f "$NOVIDEO" "$FPS120"' EXIT
awk '/^\[/ { sec = $0 } sec == "[video]" && /^enabled[ \t]*=/ { $0 = "enabled = false" } { print }' \
    "$CFG" > "$NOVIDEO"
awk '/^\[/ { sec = $0 } sec == "[data]" && /^fps[ \t]*=/ { $0 = "fps = 120" } { print }' \
    "$CFG" > "$FPS120"
grep -q '^enabled = false' "$NOVIDEO" && grep -q '^fps = 120' "$FPS120" ||
    { echo "e2e: could not make the variants of $CFG" >&2; exit 1; }

now() { date +%s.%N; }
# CPU seconds (user + sys) of all finished children of this shell: `times`
# must run in this shell (not in a $(...) subshell), so mark writes them to a
# file and cpu_read reads it back.
mark() { times >"$TMP/.e2e-times"; }
cpu_read() { awk 'NR == 2 { s = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); sub("s", "", a[2]); s += a[1] * 60 + a[2] } printf "%.3f", s }' "$TMP/.e2e-times"; }
# median of the numbers on stdin
median() { sort -n | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
load() { cut -d' ' -f1-3 /proc/loadavg; }
diff_s() { awk -v a="$1" -v b="$2" -v f="$3" 'BEGIN { printf f, b - a }'; }

# timed LABEL CMD...: runs CMD (output into $TMP/LABEL.txt); its wall and
# CPU seconds into $wall and $cpu. (sh has no local variables: the names
# here are its own.)
timed() {
    tlabel=$1
    shift
    mark
    u0=$(cpu_read)
    t0=$(now)
    if ! "$@" >"$TMP/$tlabel.txt" 2>&1; then
        cat "$TMP/$tlabel.txt" >&2
        echo "e2e: $* failed" >&2
        exit 1
    fi
    t1=$(now)
    mark
    wall=$(diff_s "$t0" "$t1" "%.3f")
    cpu=$(diff_s "$u0" "$(cpu_read)" "%.2f")
}

echo "machine: $(nproc) cores"

# ---- 1. analysis only ---------------------------------------------------------
echo "analysis only ($CFG with [video] enabled = false), load average $(load):"
runs=""
i=1
while [ "$i" -le 5 ]; do
    timed novideo "$BIN" -q -o "$OUT-novideo" "$NOVIDEO"
    runs="$runs $wall"
    i=$((i + 1))
done
n_med=$(printf '%s\n' $runs | median)
echo "  median $n_med s of 5 runs (${runs# } s); target < $NOVIDEO_TARGET s" \
     "$(awk -v m="$n_med" -v t="$NOVIDEO_TARGET" 'BEGIN { print (m < t) ? "PASS" : "MISS" }')"

# ---- the Python side's packages -------------------------------------------------
have_py() { "$PY" -c 'import sklearn, matplotlib' >/dev/null 2>&1 && command -v ffmpeg >/dev/null 2>&1; }
if ! have_py; then
    if [ "$(id -u)" = 0 ]; then
        echo "e2e: installing python3-sklearn python3-matplotlib ffmpeg for the Python side"
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
            python3-sklearn python3-matplotlib ffmpeg >/dev/null 2>&1 || true
    fi
    if ! have_py; then
        echo "python baseline: skipped (as root: apt-get install python3-sklearn python3-matplotlib ffmpeg)"
        exit 0
    fi
fi

# pairs N LABEL CONFIG PY-ARGS...: N interleaved pairs; prints both medians
# and their ratio; the median Python run's report stays in
# $TMP/py-LABEL-median.txt, mocaprender's outputs in $OUT-LABEL.
pairs() {
    n=$1 label=$2 cfg=$3
    shift 3
    cw="" cc="" pw="" pc=""
    k=1
    while [ "$k" -le "$n" ]; do
        timed "c-$label" "$BIN" -q -o "$OUT-$label" "$cfg"
        cw="$cw $wall"
        cc="$cc $cpu"
        timed "py-$label-$k" "$PY" bench/baseline.py -o "$TMP/baseline-$label" "$@"
        pw="$pw $wall"
        pc="$pc $cpu"
        k=$((k + 1))
    done
    c_med=$(printf '%s\n' $cw | median)
    p_med=$(printf '%s\n' $pw | median)
    k=1
    for t in $pw; do
        [ "$t" = "$p_med" ] && break
        k=$((k + 1))
    done
    [ -f "$TMP/py-$label-$k.txt" ] || k=1
    cp "$TMP/py-$label-$k.txt" "$TMP/py-$label-median.txt"
    echo "  mocaprender: median $c_med s wall (${cw# } s), CPU $(printf '%s\n' $cc | median) s (${cc# } s)"
    echo "  python:      median $p_med s wall (${pw# } s), CPU $(printf '%s\n' $pc | median) s (${pc# } s)"
    ratio=$(awk -v p="$p_med" -v c="$c_med" 'BEGIN { printf "%.1f", p / c }')
    echo "  speed-up: ${ratio}x (ratio of the medians; target >= ${RATIO_TARGET}x)" \
         "$(awk -v r="$ratio" -v t="$RATIO_TARGET" 'BEGIN { print (r >= t) ? "PASS" : "MISS" }')"
    echo "  stage times of the median Python run (s):" \
         "$(sed -n '/^stage times/,/^total/p' "$TMP/py-$label-median.txt" | sed '1d;$d' | tr -s ' ' | tr '\n' ';')"
}

# ---- 2. the default example, side by side ------------------------------------------
echo "the default example ($CFG, 30 fps), $PAIRS interleaved pairs, load average $(load):"
pairs "$PAIRS" 30 "$CFG"
echo "  mocaprender's median against about 1 s (<= $C_TARGET s):" \
     "$(awk -v m="$c_med" -v t="$C_TARGET" 'BEGIN { print (m <= t) ? "PASS" : "MISS" }')"
"$BIN" -v -o "$OUT-30" "$CFG" 2>&1 >/dev/null | grep -E '^(analysis|video:|  (pca|kpca|isomap): fit)' |
    sed 's/^ */  where the time goes (one more run, -v): /'

# ---- 3. the same job at 120 fps -----------------------------------------------------
echo "the same job at 120 fps ([data] fps = 120; baseline.py --fps 120), $PAIRS120 interleaved pairs, load average $(load):"
pairs "$PAIRS120" 120 "$FPS120" --fps 120

# ---- cross-check: PCA r = 10 joint-position RMS of 07_01 -----------------------
for label in 30 120; do
    c_pca=$(awk -F, '$1 == "pca" && $4 == 10 && $6 == "07_01" { print $8; exit }' "$OUT-$label/errors.csv")
    p_pca=$(sed -n 's/^cross-check: PCA r=10 pos_rms_cm 07_01 = //p' "$TMP/py-$label-median.txt")
    if [ -n "$c_pca" ] && [ -n "$p_pca" ]; then
        awk -v c="$c_pca" -v p="$p_pca" -v l="$label" 'BEGIN {
            d = (p - c) / c * 100; if (d < 0) d = -d
            printf "cross-check at %s fps, PCA r=10 pos RMS 07_01: mocaprender %s cm, python %s cm, differ by %.4f %% %s\n",
                   l, c, p, d, (d <= 1) ? "(agree)" : "(DIFFER: look at FK, resampling, features)" }'
    else
        echo "cross-check at $label fps, PCA r=10: value missing (mocaprender '$c_pca', python '$p_pca')"
    fi
done
echo "load average at the end: $(load)"
exit 0
