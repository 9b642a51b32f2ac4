#!/bin/sh
# Unpacks ../shared/data/cmu-large/cmu-large.tar.xz (200 CMU motions of 18
# subjects, see its README) into out/cmu-large/ and checks every unpacked file
# against the archive's SHA256SUMS. Idempotent: when out/cmu-large/.checked
# exists (written after a successful check) it does nothing. Run it from the
# repository root. $MR_CMU_LARGE: the archive's folder (default
# ../shared/data/cmu-large). Exit 0 when the tree is there and checked, 1
# when the archive is missing or a file does not match.
set -eu
src=${MR_CMU_LARGE:-../shared/data/cmu-large}
dst=out/cmu-large
[ -f "$dst/.checked" ] && exit 0
[ -f "$src/cmu-large.tar.xz" ] || { echo "cmu_large: $src/cmu-large.tar.xz: not found" >&2; exit 1; }
sums=$(cd "$src" && pwd)/SHA256SUMS
mkdir -p "$dst"
echo "cmu_large: unpacking $src/cmu-large.tar.xz into $dst" >&2
tar xJf "$src/cmu-large.tar.xz" -C "$dst"
(cd "$dst" && sha256sum --quiet -c "$sums") || { echo "cmu_large: $dst: files differ from $sums" >&2; exit 1; }
touch "$dst/.checked"
