#!/bin/sh
# Checks that a change of code leaves what the program writes unchanged: runs
# every config in configs/ with the binary of revision REV (built in a git
# worktree under out/) and with the working tree's binary, then compares the
# two output folders file by file: MP4s, stills, plots and AMC files byte for
# byte, CSV and JSON files too except for the run's timings (CSV columns and
# JSON keys whose names end in "_s", such as fit_s and time_s), which no two
# runs share (report.html and results.xml, which also carry the date and the
# machine, are only checked to exist on both sides), and so for the sizes and
# hashes manifest.json gives the CSV and
# JSON files.
#
#   tools/same_outputs.sh REV [CONFIG...]
#   tools/same_outputs.sh --before DIR [CONFIG...]
#
# REV is any git revision (e.g. the last commit before a restructure);
# --before DIR reuses the outputs of an earlier run of this script
# (out/same-outputs/before) instead of building a revision. CONFIG defaults
# to every configs/*.ini. Exit 0 when every file is the same and both
# binaries exit alike on every config; 1 otherwise, naming each file that
# differs or is missing on one side. Run it from the repository root; it
# uses out/same-outputs/.
set -eu

usage="usage: tools/same_outputs.sh REV|--before DIR [CONFIG...]"
[ $# -ge 1 ] || { echo "$usage" >&2; exit 2; }
work=out/same-outputs
before=""
if [ "$1" = --before ]; then
    [ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }
    before=$2
    shift 2
    [ -f "$before/status" ] || { echo "$before: no status file: not a before folder" >&2; exit 2; }
    rev="the outputs in $before"
else
    rev=$(git rev-parse --verify "$1^{commit}")
    shift
fi
[ $# -gt 0 ] || set -- configs/*.ini
# configs/cmu_large.ini needs the large CMU set unpacked (make cmu-large,
# minutes of CPU): skipped without out/cmu-large.
if [ ! -d out/cmu-large ]; then
    for c in "$@"; do
        shift
        case $c in */cmu_large.ini) echo "skipping $c: no out/cmu-large (make cmu-large)" >&2 ;; *) set -- "$@" "$c" ;; esac
    done
fi

mkdir -p "$work"
if [ -z "$before" ]; then
    tree=$work/tree-$rev
    if [ ! -d "$tree" ]; then
        git worktree add --detach "$tree" "$rev" >/dev/null
    fi
    echo "building $rev" >&2
    make -s -C "$tree" -j2 out/bin/mocaprender >/dev/null
fi
echo "building the working tree" >&2
make -s -j2 out/bin/mocaprender >/dev/null

run_all() {   # run_all BIN DEST
    rm -rf "$2"
    mkdir -p "$2"
    : >"$2/status"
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
if [ -z "$before" ]; then
    before=$work/before
    run_all "$tree/out/bin/mocaprender" "$before"
fi
run_all out/bin/mocaprender "$work/after"

# The configs run this time, from the before side too (a --before folder may
# hold more).
names=$(cut -d' ' -f1 "$work/after/status")
bad=0
for nm in $names; do
    b=$(grep "^$nm " "$before/status" || echo "$nm missing")
    a=$(grep "^$nm " "$work/after/status")
    if [ "$b" != "$a" ]; then
        echo "exit status differs: before '$b', after '$a'" >&2
        bad=1
    fi
done
# Every output file of those configs, both directions, stderr included.
list() {   # list DIR
    for nm in $names; do
        (cd "$1" && find "./$nm" "./$nm.stderr" -type f 2>/dev/null)
    done | sort
}
list "$before" >"$work/list.before"
list "$work/after" >"$work/list.after"
if ! cmp -s "$work/list.before" "$work/list.after"; then
    echo "the sets of files differ (< before, > after):" >&2
    diff "$work/list.before" "$work/list.after" >&2 || true
    bad=1
fi
n=0
while read -r f; do
    [ -f "$work/after/$f" ] || continue
    n=$((n + 1))
    case $f in
    *.csv|*.json)
        same=0
        python3 - "$before/$f" "$work/after/$f" <<'PY' && same=1
import csv, json, sys
def timeless(path):
    if path.endswith('.json'):
        def strip(v):
            if isinstance(v, dict):
                return {k: strip(x) for k, x in v.items() if not k.endswith('_s')}
            if isinstance(v, list):
                return [strip(x) for x in v]
            return v
        with open(path) as f:
            v = strip(json.load(f))
        if path.endswith('/manifest.json'):
            # the sizes and hashes of the run's tables change with their
            # timings; their contents are compared without them above
            for e in v.get('files', []):
                if e.get('path', '').endswith(('.csv', '.json', '.html', '.xml')):
                    e.pop('size', None)
                    e.pop('sha256', None)
        return v
    with open(path, newline='') as f:
        rows = list(csv.reader(f))
    keep = [i for i, h in enumerate(rows[0]) if not h.endswith('_s')] if rows else []
    return [[r[i] if i < len(r) else None for i in keep] for r in rows]
sys.exit(0 if timeless(sys.argv[1]) == timeless(sys.argv[2]) else 1)
PY
        ;;
    *.html|*.xml) same=1 ;; # report.html, results.xml: the date, the machine and the
                            # timings; their numbers are errors.csv's, compared above
    *) same=0; cmp -s "$before/$f" "$work/after/$f" && same=1 ;;
    esac
    if [ $same = 0 ]; then
        echo "differs: $f" >&2
        bad=1
    fi
done <"$work/list.before"
if [ $bad = 0 ]; then
    echo "same outputs: $n files over $(echo $names | wc -w) configs ($rev vs the working tree)"
fi
exit $bad
