#!/bin/sh
# Checks that a change of code leaves what the program writes unchanged: runs
# every config in configs/ with the binary of revision REV (built in a git
# worktree under out/) and with the working tree's binary, then compares the
# two output folders file by file (MP4s, stills, plots, AMC files, CSV, JSON).
#
#   tools/same_outputs.sh REV [CONFIG...]
#
# REV is any git revision (e.g. the last commit before a restructure);
# CONFIG defaults to every configs/*.ini. Exit 0 when every file is
# byte-identical and both binaries succeed on the same configs; 1 otherwise,
# naming each file that differs or is missing on one side. Run it from the
# repository root; it uses out/same-outputs/.
set -eu

[ $# -ge 1 ] || { echo "usage: tools/same_outputs.sh REV [CONFIG...]" >&2; exit 2; }
rev=$(git rev-parse --verify "$1^{commit}")
shift
[ $# -gt 0 ] || set -- configs/*.ini

work=out/same-outputs
tree=$work/tree-$rev
mkdir -p "$work"
if [ ! -d "$tree" ]; then
    git worktree add --detach "$tree" "$rev" >/dev/null
fi
echo "building $rev and the working tree" >&2
make -s -C "$tree" -j2 out/bin/mocaprender >/dev/null
make -s -j2 out/bin/mocaprender >/dev/null

run_all() {   # run_all BIN DEST
    rm -rf "$2"
    mkdir -p "$2"
    for cfg in $configs; do
        name=$(basename "$cfg" .ini)
        if "$1" -q -o "$2/$name" "$cfg" 2>"$2/$name.stderr"; then
            echo "$name 0" >>"$2/status"
        else
            echo "$name $?" >>"$2/status"
        fi
    done
}

configs="$*"
run_all "$tree/out/bin/mocaprender" "$work/before"
run_all out/bin/mocaprender "$work/after"

bad=0
if ! cmp -s "$work/before/status" "$work/after/status"; then
    echo "exit statuses differ:" >&2
    diff "$work/before/status" "$work/after/status" >&2 || true
    bad=1
fi
# Every output file, both directions; stderr is compared too (messages are
# output) except for the binary's own path.
(cd "$work/before" && find . -type f ! -name status | sort) >"$work/list.before"
(cd "$work/after" && find . -type f ! -name status | sort) >"$work/list.after"
if ! cmp -s "$work/list.before" "$work/list.after"; then
    echo "the sets of files differ (< before, > after):" >&2
    diff "$work/list.before" "$work/list.after" >&2 || true
    bad=1
fi
n=0
while read -r f; do
    n=$((n + 1))
    [ -f "$work/after/$f" ] || continue
    if ! cmp -s "$work/before/$f" "$work/after/$f"; then
        echo "differs: $f" >&2
        bad=1
    fi
done <"$work/list.before"
if [ $bad = 0 ]; then
    echo "same outputs: $n files identical over $(wc -l <"$work/after/status") configs ($rev vs working tree)"
fi
exit $bad
