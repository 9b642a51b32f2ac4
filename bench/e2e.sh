#!/bin/sh
# bench/e2e.sh: end-to-end wall time of the default example, and the same job
# in Python (bench/baseline.py: numpy + scikit-learn + matplotlib + ffmpeg).
#
#   sh bench/e2e.sh            (from the repository root, after `make`; also
#                               run by `make bench`)
#
# Times `mocaprender -q -o $MR_BENCH_TMP/e2e configs/walk_study.ini` (median
# of 5 runs, wall clock), then, if /usr/bin/python3 has sklearn and matplotlib
# and ffmpeg exists, bench/baseline.py (median of 3 runs when one run is under
# 30 s, else one run), and prints both totals, the speed-up with its target
# and the PCA r = 10 cross-check. Every figure printed is measured in this
# run. A MISS is reported on stdout; the exit status is 1 only when a run
# fails. Environment: MR_BIN (default out/bin/mocaprender), MR_BENCH_TMP
# (default out/bench-tmp), PYTHON (default /usr/bin/python3).

cd "$(dirname "$0")/.." || exit 1

BIN=${MR_BIN:-out/bin/mocaprender}
TMP=${MR_BENCH_TMP:-out/bench-tmp}
PY=${PYTHON:-/usr/bin/python3}
CFG=configs/walk_study.ini
OUT=$TMP/e2e
C_TARGET=1.5      # "about a second": PASS when the median is <= 1.5 s
RATIO_TARGET=10   # the Python job must take >= 10x as long

if [ ! -x "$BIN" ]; then
    echo "e2e: $BIN not found: run make first" >&2
    exit 1
fi
mkdir -p "$TMP" || exit 1

now() { date +%s.%N; }
# CPU seconds (user + sys) of all finished children of this shell: `times`
# must run in this shell (not in a $(...) subshell), so mark writes them to a
# file and cpu_read reads it back.
mark() { times >"$TMP/.e2e-times"; }
cpu_read() { awk 'NR == 2 { s = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); sub("s", "", a[2]); s += a[1] * 60 + a[2] } printf "%.3f", s }' "$TMP/.e2e-times"; }
# median of the numbers on stdin
median() { sort -n | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start"

# ---- C: median of 5 ----------------------------------------------------------
runs=""
cpus=""
i=1
while [ $i -le 5 ]; do
    mark
    u0=$(cpu_read)
    t0=$(now)
    if ! "$BIN" -q -o "$OUT" "$CFG"; then
        echo "e2e: $BIN -q -o $OUT $CFG failed" >&2
        exit 1
    fi
    t1=$(now)
    mark
    u1=$(cpu_read)
    runs="$runs $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')"
    cpus="$cpus $(awk -v a="$u0" -v b="$u1" 'BEGIN { printf "%.2f", b - a }')"
    i=$((i + 1))
done
c_med=$(printf '%s\n' $runs | median)
c_cpu=$(printf '%s\n' $cpus | median)
c_ok=$(awk -v m="$c_med" -v t="$C_TARGET" 'BEGIN { print (m <= t) ? "PASS" : "MISS" }')
echo "mocaprender $CFG end to end: median $c_med s of 5 runs (${runs# } s)"
echo "  CPU time (user + sys): median $c_cpu s (${cpus# } s)"
echo "  target: about 1 s (<= $C_TARGET s) $c_ok"

# ---- Python baseline ----------------------------------------------------------
if ! "$PY" -c 'import sklearn, matplotlib' >/dev/null 2>&1 || ! command -v ffmpeg >/dev/null 2>&1; then
    echo "python baseline: skipped (apt-get install python3-sklearn python3-matplotlib ffmpeg)"
    exit 0
fi

pruns=""
pcpus=""
py_run() { # $1: run number; appends wall and CPU time to pruns / pcpus,
           # keeps the report in $TMP/baseline-$1.txt
    mark
    u0=$(cpu_read)
    t0=$(now)
    if ! "$PY" bench/baseline.py -o "$TMP/baseline" >"$TMP/baseline-$1.txt" 2>&1; then
        cat "$TMP/baseline-$1.txt" >&2
        echo "e2e: bench/baseline.py failed" >&2
        return 1
    fi
    t1=$(now)
    mark
    u1=$(cpu_read)
    p_last=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
    pruns="$pruns $p_last"
    pcpus="$pcpus $(awk -v a="$u0" -v b="$u1" 'BEGIN { printf "%.2f", b - a }')"
}

py_run 1 || exit 1
if awk -v t="$p_last" 'BEGIN { exit !(t < 30) }'; then
    py_run 2 || exit 1
    py_run 3 || exit 1
fi
pruns=${pruns# }
p_med=$(printf '%s\n' $pruns | median)
p_cpu=$(printf '%s\n' $pcpus | median)
n_py=$(printf '%s\n' $pruns | wc -l)
# the report of the run whose time is the median
k=1
for t in $pruns; do
    [ "$t" = "$p_med" ] && break
    k=$((k + 1))
done
[ -f "$TMP/baseline-$k.txt" ] || k=1
echo "python baseline (bench/baseline.py) end to end: median $p_med s of $n_py run(s) ($pruns s)"
echo "  CPU time (user + sys): median $p_cpu s (${pcpus# } s)"
echo "  report of run $k:"
sed 's/^/    /' "$TMP/baseline-$k.txt"

ratio=$(awk -v p="$p_med" -v c="$c_med" 'BEGIN { printf "%.1f", p / c }')
r_ok=$(awk -v r="$ratio" -v t="$RATIO_TARGET" 'BEGIN { print (r >= t) ? "PASS" : "MISS" }')
echo "speed-up: python $p_med s / mocaprender $c_med s = ${ratio}x (target >= ${RATIO_TARGET}x) $r_ok"
echo "  in CPU time: python $p_cpu s / mocaprender $c_cpu s = $(awk -v p="$p_cpu" -v c="$c_cpu" 'BEGIN { printf "%.1f", p / c }')x (less sensitive to other load on the machine; no target)"

# ---- cross-check: PCA r = 10 joint-position RMS of 07_01 -----------------------
c_pca=$(awk -F, '$1 == "pca" && $4 == 10 && $6 == "07_01" { print $8; exit }' "$OUT/errors.csv")
p_pca=$(sed -n 's/^cross-check: PCA r=10 pos_rms_cm 07_01 = //p' "$TMP/baseline-$k.txt")
if [ -n "$c_pca" ] && [ -n "$p_pca" ]; then
    awk -v c="$c_pca" -v p="$p_pca" 'BEGIN {
        d = (p - c) / c * 100; if (d < 0) d = -d
        printf "cross-check PCA r=10 pos RMS 07_01: mocaprender %s cm, python %s cm, differ by %.4f %% %s\n",
               c, p, d, (d <= 1) ? "(agree)" : "(DIFFER: look at FK, resampling, features)" }'
else
    echo "cross-check PCA r=10: value missing (mocaprender '$c_pca', python '$p_pca')"
fi
exit 0
