#!/bin/sh
# Writes one config of the scale benchmark (bench/scale_big.sh) to stdout.
#
#   sh bench/scale_cfg.sh N METHOD [KEY=VALUE ...]
#
# Training: whole motions of out/cmu-large/ at 120 fps, without subjects 09
# and 17 (held out): the motions taken one subject at a time in turn
# (folders in the order `ls` sorts their paths: excerpts/subjects/06, 08, ...
# then subjects/02, 03, 05, 127, 135, 14, ...; each one's motions in name order), until N poses are reached or passed;
# N = all takes the whole pool (275,886 poses). Held out (never in
# training): subject 07's eleven vendored walks (data/cmu/subjects/07,
# 4,106 poses) and subjects 09 and 17 of the set (6,693): 10,799 poses.
# METHOD: pca, kpca or isomap, one [METHOD] section with dims = 10; each
# KEY=VALUE is a line of it. $MR_SCALE_OUT: the output folder.
set -eu
n=$1 method=$2
shift 2
L=$(pwd)/out/cmu-large
# the pool in round-robin order, with frame counts; cached
pool=out/bench-scale/pool.txt
if [ ! -s "$pool" ]; then
    mkdir -p out/bench-scale
    for d in $(ls -d "$L"/subjects/* "$L"/excerpts/subjects/* | grep -v '/subjects/0*9$' | grep -v '/subjects/17$'); do
        i=0
        for f in $(ls "$d"/*.amc | sort); do
            i=$((i + 1))
            printf '%d %s %s %d\n' "$i" "$(basename "$d")" "$f" "$(grep -c '^[0-9][0-9]*[[:space:]]*$' "$f")"
        done
    done | sort -k1,1n -s > "$pool"
fi
printf '[data]\nskeleton = auto\nfps = 120\n'
awk -v n="$n" '{ if (n != "all" && tot >= n + 0) exit; print "train = " $3; tot += $4 }' "$pool"
for f in data/cmu/subjects/07/07_*.amc "$L"/subjects/09/*.amc "$L"/subjects/17/*.amc; do
    case $f in /*) echo "test = $f" ;; *) echo "test = $(pwd)/$f" ;; esac
done
printf '\n[features]\nroot_xz = false\nencoding = euler\n\n[%s]\ndims = 10\n' "$method"
for kv in "$@"; do echo "${kv%%=*} = ${kv#*=}"; done
printf '\n[output]\ndir = %s\namc = false\ntable = true\nplot = false\n' "${MR_SCALE_OUT:-$(pwd)/out/bench-scale/run}"
