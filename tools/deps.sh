#!/bin/sh
# Installs the Debian packages mocaprender needs, when any is missing.
# Idempotent: with everything present it only checks and exits 0. As root it
# runs apt-get; otherwise it prints the exact command and fails.
set -eu

PACKAGES="pkg-config libosmesa6-dev libavcodec-dev libavformat-dev libavutil-dev
libswscale-dev libopenblas-dev liblapacke-dev libcmocka-dev libinih-dev
libcairo2-dev libpng-dev libfreetype-dev libcjson-dev nettle-dev fonts-dejavu-core
valgrind
libflann-dev liblbfgs-dev
chromium
slurmctld slurmd slurm-client munge parallel"
# chromium: for the tests only (tests/app/test_report.c opens report.html in
# headless Chromium; Debian's plays the H.264 MP4s); the program never runs it.
# slurmctld slurmd slurm-client munge parallel: for the tests and tools/slurm
# only (tests/app/test_slurm.c runs a one-node Slurm, tools/slurm/
# local_cluster.sh); the program never needs them.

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
    # Debian's scripts may start the daemons they install (where policy-rc.d
    # lets them): stop those; tools/slurm/local_cluster.sh runs its own.
    for s in munge slurmctld slurmd; do
        case " $missing " in *" $s "*) ;; *) continue ;; esac
        [ -x "/etc/init.d/$s" ] && "/etc/init.d/$s" stop > /dev/null 2>&1 || true
    done
else
    echo "deps: run as root:  apt-get install -y$missing" >&2
    exit 1
fi
