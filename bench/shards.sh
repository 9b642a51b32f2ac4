#!/bin/sh
# What splitting a run into shards costs: runs CONFIG once whole and then as
# N shards one after another (each a process of its own, as on a cluster:
# its start-up, loading and checks included), merges the parts, and prints
# the CPU seconds (user + system) of the single run, of each shard and
# their sum, and of the merge, and whether the merged files are the single
# run's byte for byte. The config is run as a copy with `[output] reproducible =
# true` (the only difference), so that the files can be compared.
#
#   sh bench/shards.sh [CONFIG [N]]      (default configs/study.ini, 4)
#
# MR_BENCH_ROUNDS=R repeats the pair R times, interleaved, and prints the
# median ratio: on this 2-core VM one run of the study varies by +-20 %
# from one run to the next (238, 243 and 299 s CPU within 15 minutes on an
# idle machine), more than the effect to be measured.
#
# MR_BIN: the binary (default out/bin/mocaprender); MR_BENCH_TMP: scratch
# (default out/bench-tmp). Run from the repository root.
set -eu
cfg=${1:-configs/study.ini}
n=${2:-4}
rounds=${MR_BENCH_ROUNDS:-1}
bin=${MR_BIN:-out/bin/mocaprender}
tmp=${MR_BENCH_TMP:-out/bench-tmp}/shards
rm -rf "$tmp"
mkdir -p "$tmp"
# the copy sits beside the original, so that its relative paths still hold
copy=$(dirname "$cfg")/.bench-shards-$$.ini
trap 'rm -f "$copy"' EXIT
if grep -q '^reproducible[[:space:]]*=' "$cfg"; then
    sed 's/^reproducible[[:space:]]*=.*/reproducible = true/' "$cfg" >"$copy"
else
    sed 's/^\[output\][[:space:]]*$/[output]\nreproducible = true/' "$cfg" >"$copy"
fi
grep -q '^reproducible = true' "$copy" || printf '\n[output]\nreproducible = true\n' >>"$copy"

cpu() {   # cpu LABEL CMD...: runs CMD, prints and returns (in $secs) its CPU seconds
    label=$1
    shift
    /usr/bin/time -f "%U %S %e" -o "$tmp/time" "$@" >/dev/null 2>"$tmp/err" ||
        { cat "$tmp/err" >&2; exit 1; }
    secs=$(awk '{ printf "%.2f", $1 + $2 }' "$tmp/time")
    printf "  %-28s %8s s CPU (%s s user, %s s system; %s s wall)\n" "$label" "$secs" \
        "$(cut -d' ' -f1 "$tmp/time")" "$(cut -d' ' -f2 "$tmp/time")" "$(cut -d' ' -f3 "$tmp/time")"
}

echo "shards: $cfg, whole and as $n shards ($(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)), $rounds round(s)"
ratios=""
r=1
while [ "$r" -le "$rounds" ]; do
    [ "$rounds" -gt 1 ] && echo " round $r"
    rm -rf "$tmp/single" "$tmp"/part-* "$tmp/merged"
    cpu "single run" "$bin" -q -o "$tmp/single" "$copy"
    single=$secs
    sum=0
    k=0
    while [ "$k" -lt "$n" ]; do
        cpu "shard $k/$n" "$bin" -q --shard "$k/$n" -o "$tmp/part-$k" "$copy"
        sum=$(awk -v a="$sum" -v b="$secs" 'BEGIN { printf "%.2f", a + b }')
        k=$((k + 1))
    done
    cpu "merge" "$bin" merge -q -o "$tmp/merged" "$copy" "$tmp"/part-*
    merge=$secs
    awk -v s="$single" -v t="$sum" -v m="$merge" 'BEGIN {
        printf "  shards summed %.2f s CPU = %.1f %% of the single run (%+.1f %%); with the merge %.1f %%\n",
               t, 100 * t / s, 100 * (t - s) / s, 100 * (t + m) / s }'
    ratios="$ratios $(awk -v s="$single" -v t="$sum" 'BEGIN { printf "%.4f", t / s }')"
    if diff -r "$tmp/single" "$tmp/merged" >/dev/null; then
        echo "  merged outputs: the single run's, byte for byte ($(find "$tmp/merged" -type f | wc -l) files)"
    else
        echo "  merged outputs DIFFER from the single run's:" >&2
        diff -rq "$tmp/single" "$tmp/merged" >&2
        exit 1
    fi
    r=$((r + 1))
done
if [ "$rounds" -gt 1 ]; then
    echo "$ratios" | tr ' ' '\n' | sed '/^$/d' | sort -n | awk '{ v[NR] = $1 } END {
        m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
        printf "  median over %d rounds: shards = %.1f %% of the single run (rounds from %.1f to %.1f %%)\n",
               NR, 100 * m, 100 * v[1], 100 * v[NR] }'
fi
