#!/bin/sh
# Checks that includes only point down the wings (README, Architecture):
# core/ includes only core/; model/, analysis/ and render/ include only core/
# and their own folder; app/ may include any wing. Prints each include that
# breaks the rule as `file:line: error: ...` and exits 1; exits 0 when none
# does. Run from the repository root (make test runs it).
set -eu

bad=0
for wing in core model analysis render; do
    case $wing in
    core) allowed="core" ;;
    *) allowed="core $wing" ;;
    esac
    for f in "$wing"/*.c "$wing"/*.h; do
        [ -f "$f" ] || continue
        grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"[a-z_]*/' "$f" | while IFS= read -r hit; do
            line=${hit%%:*}
            target=$(printf '%s\n' "$hit" | sed 's/.*include[[:space:]]*"\([a-z_]*\)\/.*/\1/')
            ok=0
            for a in $allowed; do [ "$target" = "$a" ] && ok=1; done
            if [ $ok = 0 ]; then
                echo "$f:$line: error: $wing/ may include only $(echo $allowed | sed 's# #/ and #')/, not $target/"
            fi
        done
    done
done >"${TMPDIR:-/tmp}/check_layers.$$"
if [ -s "${TMPDIR:-/tmp}/check_layers.$$" ]; then
    cat "${TMPDIR:-/tmp}/check_layers.$$" >&2
    bad=1
fi
rm -f "${TMPDIR:-/tmp}/check_layers.$$"
exit $bad
