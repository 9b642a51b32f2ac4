#!/bin/sh
# Installs the Debian packages mocaprender needs, when any is missing.
# Idempotent: with everything present it only checks and exits 0. As root it
# runs apt-get; otherwise it prints the exact command and fails.
set -eu

PACKAGES="pkg-config libosmesa6-dev libavcodec-dev libavformat-dev libavutil-dev
libswscale-dev libopenblas-dev liblapacke-dev libcmocka-dev libinih-dev
libcairo2-dev libpng-dev libfreetype-dev libcjson-dev nettle-dev fonts-dejavu-core
valgrind
libflann-dev
chromium"
# chromium: for the tests only (tests/app/test_report.c opens report.html in
# headless Chromium; Debian's plays the H.264 MP4s); the program never runs it.

missing=""
for p in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
        missing="$missing $p"
    fi
done
[ -z "$missing" ] && exit 0

echo "deps: missing Debian packages:$missing" >&2
if [ "$(id -u)" = 0 ]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $missing
else
    echo "deps: run as root:  apt-get install -y$missing" >&2
    exit 1
fi
