#!/bin/sh
# The allocation sites one run of the fault binary reaches: what an
# allocation-failure sweep along that run (test_faults.c) fails, one
# allocation at a time. Runs FAULT_BIN -q -o DIR/out CONFIG with
# MR_FAULT_SITES (tests/fault/fault_hooks.c), then prints
#
#   allocations N, sites S, stacks K
#   COUNT  function file:line [<- inlined into ...]     (one line per site)
#
# a site being the caller of the allocator (the inlining chain addr2line
# gives for it) and a stack the whole call chain to it. Two configs cover
# the same sites when their site lists are equal (compare with diff).
#
#   sh tests/fault/sites.sh FAULT_BIN CONFIG DIR
set -eu
bin=$1
cfg=$2
dir=$3
mkdir -p "$dir"
rm -rf "$dir/out"
MR_FAULT_SITES="$dir/sites.txt" "$bin" -q -o "$dir/out" "$cfg" > "$dir/log" 2>&1 ||
    { echo "sites.sh: the run failed:" >&2; cat "$dir/log" >&2; exit 1; }
n=$(wc -l < "$dir/sites.txt")
s=$(awk '{ print $2 }' "$dir/sites.txt" | sort -u | wc -l)
k=$(awk '{ print $3 }' "$dir/sites.txt" | sort -u | wc -l)
echo "allocations $n, sites $s, stacks $k"
# module+0xoffset -> the inlining chain at that address (addr2line -i), one
# line per address; the binary's own addresses only (the others are not
# mocaprender's code)
root=$(pwd)/   # run from the repository root: its paths shortened
awk '{ print $2 }' "$dir/sites.txt" | sort | uniq -c | while read -r c a; do
    m=${a%+0x*}
    echo "$c $m ${a##*+}"
done > "$dir/sites.count"
awk '{ print $3 }' "$dir/sites.count" | addr2line -f -i -a -e "$bin" |
    awk -v root="$root" '/^0x/ { if (l != "") print l; l = ""; next }
         { f = $0; getline loc; sub(root, "", loc); sub(/ \(discriminator [0-9]+\)/, "", loc)
           l = l == "" ? f " " loc : l " <- " f " " loc }
         END { if (l != "") print l }' > "$dir/sites.names"
awk '{ print $1 }' "$dir/sites.count" | paste -d' ' - "$dir/sites.names" | sort -k2
