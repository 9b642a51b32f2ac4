#!/bin/sh
# The CI step of docs/ci.md, also run by tests/app/test_report.c:
#
#     sh tools/ci_report.sh CONFIG OUT [BASELINE]
#
# Runs mocaprender quietly on CONFIG into the folder OUT (report.html,
# results.xml and the files they show end up there), compared with the
# earlier output folder BASELINE (its errors.csv) when one is given and it
# holds an errors.csv (a first run has none: it passes and becomes the
# baseline). Exits with mocaprender's status: 0 success, 1 runtime failure,
# 2 bad usage, config or input, 3 a regression against BASELINE (OUT is
# written all the same). $MR_BIN: the binary (default out/bin/mocaprender).
set -u
[ $# -ge 2 ] && [ $# -le 3 ] || { echo "usage: $0 CONFIG OUT [BASELINE]" >&2; exit 2; }
bin=${MR_BIN:-out/bin/mocaprender}
if [ $# -eq 3 ] && [ -f "$3/errors.csv" ]; then
    exec "$bin" -q -o "$2" --baseline "$3" "$1"
fi
[ $# -eq 3 ] && echo "ci_report: no $3/errors.csv yet: no baseline to compare with" >&2
exec "$bin" -q -o "$2" "$1"
