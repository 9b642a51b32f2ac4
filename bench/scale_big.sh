#!/bin/sh
# The scale benchmark of issue 15 (`make bench-scale`; not part of `make
# test` or `make bench`): PCA, landmark kernel PCA and landmark Isomap at
# N = 4k, 16k, 64k and every pose of ../shared/data/cmu-large at 120 fps
# but the held-out subjects (275,886), d = 60, r = 10; the same jobs in
# scikit-learn; exact against landmark fits at 16k; the landmark choices
# at 16k; a log-log plot of cost against N.
#
#   sh bench/scale_big.sh            # everything (about 40 min on 2 cores)
#   MR_SCALE_SIZES="4000 16000" sh bench/scale_big.sh    # fewer sizes
#
# Data: bench/scale_cfg.sh (training subsets by whole motions, round robin
# over the subjects; held out: subject 07's walks and subjects 09, 17:
# 10,799 poses). Each C job is one process, `mocaprender -v --shard 1/2`:
# the method's unit alone, without the held-out baselines' nearest-pose
# search (56 s at 275,886 poses, not the method's cost); its stage lines
# (fit, projection, reconstruction: app/timing.c), the process's wall
# seconds and peak RSS (GNU time %e, %M) and the held-out position RMS
# pooled over the 10,799 poses. Isomap's k: the smallest that connects the
# training poses' graph, found by the binary (a disconnected graph's error
# names it; the script then reruns with it) and printed.
#
# scikit-learn: bench/scale_sklearn.py on the same matrices (written once
# per N by the PCA run through MR_DEBUG_MATRICES), each job in its own
# process capped at $MR_SKLEARN_CAP seconds (default 600) and
# $MR_SKLEARN_GB GB of address space (default 8); Debian's python3-sklearn
# and python3-matplotlib are installed with apt-get when missing (as root;
# otherwise the command is printed and that side skipped).
#
# Writes out/bench-scale/ (results.tsv, scale.png and each run's files).
# $MR_BIN: the binary (default out/bin/mocaprender); $PYTHON: the Python
# (default /usr/bin/python3); $MR_CMU_LARGE: the archive's folder.
set -eu
BIN=${MR_BIN:-out/bin/mocaprender}
PY=${PYTHON:-/usr/bin/python3}
CAP=${MR_SKLEARN_CAP:-600}
SIZES=${MR_SCALE_SIZES:-"4000 16000 64000 all"}
T=out/bench-scale
KPCA_M=2000
ISO_M=${MR_SCALE_ISO_M:-300}
mkdir -p "$T"
rm -f "$T"/sk-failed-*
sh tools/cmu_large.sh
printf 'bench-scale: %s, commit %s, %s cores, load average %s\n' "$(date -u '+%Y-%m-%d %H:%M UTC')" \
    "$(git rev-parse --short HEAD 2>/dev/null || echo '?')" "$(nproc)" "$(cut -d' ' -f1-3 /proc/loadavg)"

sk=1
if ! "$PY" -c 'import sklearn, matplotlib' 2>/dev/null; then
    if [ "$(id -u)" = 0 ]; then
        echo "bench-scale: installing python3-sklearn python3-matplotlib"
        DEBIAN_FRONTEND=noninteractive apt-get install -y python3-sklearn python3-matplotlib > "$T/apt.log" 2>&1 || sk=0
    else
        sk=0
    fi
    [ $sk = 1 ] || echo "bench-scale: scikit-learn side skipped; install it with: apt-get install -y python3-sklearn python3-matplotlib"
fi

# frames of each held-out motion, for the pooled RMS
L=out/cmu-large
for f in data/cmu/subjects/07/07_*.amc "$L"/subjects/09/*.amc "$L"/subjects/17/*.amc; do
    printf '%s\t%d\n' "$(basename "$f" .amc)" "$(grep -c '^[0-9][0-9]*[[:space:]]*$' "$f")"
done > "$T/heldout.tsv"
pooled() {
    awk -F'\t' 'NR == FNR { n[$1] = $2; next } $1 == "result" && ($5 in n) {
        s += n[$5] * $7 * $7; t += n[$5] } END { if (t) printf "%.3f", sqrt(s / t); else printf "-" }' \
        "$T/heldout.tsv" "$1"
}

R=$T/results.tsv
printf 'side\tmethod\tn\tlandmarks\tk\tfit_s\tproj_s\trecon_s\tcost_s\twall_s\trss_mb\tpos_cm\tnote\n' > "$R"

# cjob NAME SIZE METHOD LANDMARKS K [KEY=VALUE ...]: one C run; a row of $R
cjob() {
    name=$1 size=$2 meth=$3 lm=$4 k=$5
    shift 5
    extra=
    [ "$meth" = pca ] || extra="landmarks=$lm"
    [ "$meth" != isomap ] || extra="$extra neighbors=$k"
    MR_SCALE_OUT=$(pwd)/$T/$name sh bench/scale_cfg.sh "$size" "$meth" $extra "$@" > "$T/$name.ini"
    rm -rf "$T/$name"
    if /usr/bin/time -f '%e %M' -o "$T/$name.time" env MR_DEBUG_MATRICES="${DUMP:-}" \
        "$BIN" -v --shard 1/2 -o "$T/$name" "$T/$name.ini" > /dev/null 2> "$T/$name.err"; then
        n=$(sed -n 's/.* training motions (\([0-9]*\) poses).*/\1/p' "$T/$name.err")
        set -- $(sed -n "s/^  $meth: fit \([0-9.]*\) s, projection \([0-9.]*\) s, reconstruction \([0-9.]*\) s.*/\1 \2 \3/p" "$T/$name.err")
        cost=$(echo "$1 $2 $3" | awk '{ printf "%.3f", $1 + $2 + $3 }')
        set -- "$1" "$2" "$3" $(tail -1 "$T/$name.time")
        printf 'C\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%d\t%s\t%s\n' "$meth" "$n" "$lm" "$k" "$1" "$2" "$3" \
            "$cost" "$4" $(($5 / 1024)) "$(pooled "$T/$name/part.tsv")" "${NOTE:-}" >> "$R"
        printf '  %-7s N %6s  m %4s  k %3s  fit %7.2f  proj %6.2f  recon %6.2f  = %7.2f s  (process %6.2f s, peak RSS %5d MB)  held-out pos RMS %s cm %s\n' \
            "$meth" "$n" "$lm" "$k" "$1" "$2" "$3" "$cost" "$4" $(($5 / 1024)) "$(pooled "$T/$name/part.tsv")" "${NOTE:-}"
        return 0
    fi
    msg=$(grep -m1 'error:' "$T/$name.err" || tail -1 "$T/$name.err")
    printf 'C\t%s\t%s\t%s\t%s\t-\t-\t-\t-\t-\t-\t-\t%s\n' "$meth" "$size" "$lm" "$k" "$msg" >> "$R"
    printf '  %-7s N %6s  m %4s  k %3s  failed: %s\n' "$meth" "$size" "$lm" "$k" "$msg"
    return 1
}

# isojob NAME SIZE LANDMARKS K [...]: cjob, rerun once with the k a
# disconnected graph's error names
isojob() {
    i_name=$1 i_size=$2 i_lm=$3 i_k=$4
    shift 4
    if ! cjob "$i_name" "$i_size" isomap "$i_lm" "$i_k" "$@"; then
        k2=$(sed -n 's/.*neighbors = \([0-9]*\) would connect it.*/\1/p' "$T/$i_name.err")
        [ -n "$k2" ] || return 0
        sed -i '$d' "$R"
        echo "  isomap  k = $i_k leaves the graph disconnected; k = $k2 connects it"
        cjob "$i_name" "$i_size" isomap "$i_lm" "$k2" "$@" || true
    fi
}
lastk() { awk -F'\t' '$2 == "isomap" && $6 != "-" { k = $5 } END { print k }' "$R"; }

# skjob METHOD SIZE K: one scikit-learn job on that size's matrices
# (not run at a larger N once it failed at a smaller one)
skjob() {
    [ $sk = 1 ] || return 0
    if [ -f "$T/sk-failed-$1" ]; then
        out="sklearn $1 n - failed: not run (failed at a smaller N: $(cat "$T/sk-failed-$1"))"
    else
        out=$(timeout "$CAP" "$PY" bench/scale_sklearn.py "$1" "$T/npy-$2" "$3" 2>"$T/sk-$1-$2.err") || true
        [ -n "$out" ] || out="sklearn $1 n - failed: $( [ -s "$T/sk-$1-$2.err" ] && tail -1 "$T/sk-$1-$2.err" || echo "time cap of $CAP s")"
        case $out in *failed:*) echo "$2" > "$T/sk-failed-$1" ;; esac
    fi
    echo "  $out"
    echo "$out" | awk -v k="$3" -v lm=- '{ if ($5 == "fit") printf "sklearn\t%s\t%s\t-\t%s\t%s\t-\t%s\t%.3f\t-\t%s\t-\t\n", $2, $4, ($2 == "isomap" ? k : "-"), $6, $8, $6 + $8, $10;
        else { sub(/^sklearn [a-z]* n [^ ]* failed: /, ""); printf "sklearn\t%s\t-\t-\t-\t-\t-\t-\t-\t-\t-\t-\t%s\n", m, $0 } }' m="$1" >> "$R"
}

# Isomap's k to try first per size: the smallest connecting k measured on
# these subsets (10 connects none of them); a wrong guess costs one run
# that fails with the right k.
kfirst() {
    case $1 in 4000) echo 363 ;; 16000) echo 343 ;; 64000) echo 128 ;; *) echo "${MR_SCALE_K:-10}" ;; esac
}
for size in $SIZES; do
    echo "== N = $size (120 fps, d = 60, r = 10)"
    mkdir -p "$T/npy-$size"
    DUMP=$(pwd)/$T/npy-$size
    cjob "pca-$size" "$size" pca 0 - || true
    DUMP=
    cjob "kpca-$size" "$size" kpca $KPCA_M - || true
    if [ "$size" = all ] && [ -z "${MR_SCALE_K:-}" ]; then
        # not run: see "Scale" in bench/README.md
        msg="not run: the k-NN graph of every pose connects only above k = 128 (set MR_SCALE_K to try one)"
        printf 'C\tisomap\tall\t%s\t-\t-\t-\t-\t-\t-\t-\t-\t%s\n' "$ISO_M" "$msg" >> "$R"
        echo "  isomap  N    all  $msg"
    else
        isojob "iso-$size" "$size" "$ISO_M" "$(kfirst "$size")"
    fi
    k=$(lastk)
    skjob pca "$size" "$k"
    skjob kpca "$size" "$k"
    skjob isomap "$size" "$k"
done

if [ "${MR_SCALE_EXTRA:-1}" = 1 ]; then
    echo "== accuracy: exact against landmark fits (held-out position RMS, 10,799 poses)"
    NOTE=exact
    cjob kpca-exact-16000 16000 kpca 0 - || true
    isojob iso-exact-4000 4000 0 363
    echo "== landmark choice at N = 16000 (kpca m = $KPCA_M; isomap m = $ISO_M, k = 343)"
    for ch in kmeans++ farthest; do
        c=$(echo "$ch" | tr -d +)
        NOTE=$ch
        cjob "kpca-$c-16000" 16000 kpca $KPCA_M - landmark_choice=$ch || true
        isojob "iso-$c-16000" 16000 "$ISO_M" 343 landmark_choice=$ch
    done
    NOTE=
fi
echo "== targets"
awk -F'\t' 'NR > 1 {
    key = $2 SUBSEP $3
    if ($1 == "C" && $13 == "" && $9 != "-") { c[key] = $9; if ($3 + 0 > nmax) nmax = $3 + 0; rss[key] = $11; wall[key] = $10 }
    if ($1 == "C" && $13 == "exact" && $12 != "-") { ex[$2] = $12; exn[$2] = $3 }
    if ($1 == "sklearn" && $9 != "-" && $9 != "") sk[key] = $9
    if ($1 == "C" && $13 == "" && $12 != "-") pos[key] = $12
}
function verdict(ok) { return ok ? "PASS" : "MISS" }
END {
    split("pca 5 kpca 60 isomap 120", t, " ")
    for (i = 1; i <= 5; i += 2) {
        m = t[i]; key = m SUBSEP nmax
        if (key in c)
            printf "  %-6s N = %d: fit + reconstruct %.2f s (process %.2f s), target < %d s: %s; peak RSS %d MB, target < 3000 MB: %s\n",
                m, nmax, c[key], wall[key], t[i + 1], verdict(c[key] < t[i + 1]), rss[key], verdict(rss[key] < 3000)
        else
            printf "  %-6s N = %d: no result: MISS\n", m, nmax
        best = 0
        for (k in sk) { split(k, p, SUBSEP); if (p[1] == m && ((m, p[2]) in c) && p[2] + 0 > best) best = p[2] + 0 }
        if (best) {
            key = m SUBSEP best
            printf "  %-6s scikit-learn at its largest N = %d: %.2f s against %.2f s: %.1fx, target >= 10x: %s\n",
                m, best, sk[key], c[key], sk[key] / c[key], verdict(sk[key] / c[key] >= 10)
        }
        if ((m in ex) && ((m, exn[m]) in pos)) {
            r = pos[m SUBSEP exn[m]] / ex[m] - 1
            printf "  %-6s N = %d: landmark %.3f cm against exact %.3f cm: %+.1f %%, target within 3 %%: %s\n",
                m, exn[m], pos[m SUBSEP exn[m]], ex[m], 100 * r, verdict(r <= 0.03)
        }
    }
}' "$R"
[ $sk = 0 ] || { "$PY" bench/scale_plot.py "$R" "$T/scale.png" && echo "plot: $T/scale.png"; }
echo "table: $R"
