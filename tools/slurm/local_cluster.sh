#!/bin/sh
# A single-node Slurm on this machine, for the tests and for trying
# tools/slurm/submit.sh without a real cluster.
#
#     sh tools/slurm/local_cluster.sh start DIR   # prints the export line
#     export SLURM_CONF=DIR/slurm.conf            # clients use this cluster
#     sbatch --array=0-7 --wrap='sleep 1'; squeue
#     sh tools/slurm/local_cluster.sh stop DIR    # kills it, removes DIR
#
# Needs root and Debian's slurmctld, slurmd, slurm-client and munge
# (tools/deps.sh). Everything lives under DIR: slurm.conf, a munge key of
# its own and munged's socket (so a system munged, if any, is not used or
# disturbed), the controller's state, slurmd's spool, logs and the PIDs of
# the daemons it started. Daemons talk on 127.0.0.1 only (free TCP ports
# chosen at start). No systemd needed: munged runs as the munge user, then
# slurmctld (it drops to the slurm user), then `slurmd -N localhost`; start
# waits until sinfo shows the node idle (at most $SLURM_START_WAIT s, 90 by
# default) and on timeout prints the logs' tails, stops what it started and
# exits 1. stop kills the daemons it recorded, by PID (TERM, then KILL),
# after cancelling the cluster's jobs, waits for them to exit and removes
# DIR. DIR must be reachable by the munge and slurm users (not under a
# 0700 /root) and short enough for munged's socket path (107 bytes); start
# says so otherwise. Exit codes: 0 ok, 1 failure, 2 bad usage.
set -eu

usage() {
    echo "usage: $0 start|stop DIR" >&2
    exit 2
}
[ $# = 2 ] || usage
cmd=$1
case $2 in
    /*) dir=$2 ;;
    *) dir=$(pwd)/$2 ;;
esac
conf=$dir/slurm.conf
run=$dir/run            # the PIDs this script recorded, one file a daemon
DAEMONS="slurmd slurmctld munged"   # the order stop kills them in

die() {
    echo "local_cluster: $*" >&2
    exit 1
}

# 1 when the PID in run/NAME.pid is alive and still that daemon.
alive() {
    pid=$(cat "$run/$1.pid" 2>/dev/null) || return 1
    [ -n "$pid" ] && [ "$(cat /proc/"$pid"/comm 2>/dev/null)" = "$1" ]
}

# A TCP port nothing on this machine has bound (per /proc/net/tcp*),
# searched from $1 up.
free_port() {
    p=$1
    while [ "$p" -lt 65000 ]; do
        hex=$(printf '%04X' "$p")
        if ! cat /proc/net/tcp /proc/net/tcp6 2>/dev/null |
                awk '{ print $2 }' | grep -q ":$hex\$"; then
            echo "$p"
            return 0
        fi
        p=$((p + 1))
    done
    die "no free TCP port"
}

write_conf() {
    # Ports from a start that differs per process, so two clusters started
    # at once (two test runs) are unlikely to pick the same ones.
    base=$((20000 + ($$ * 37) % 30000))
    ctld_port=$(free_port "$base")
    slurmd_port=$(free_port $((ctld_port + 1)))
    cpus=$(nproc)
    [ "$cpus" -gt 2 ] && cpus=2
    mem=$(awk '/^MemTotal:/ { print int($2 / 1024) }' /proc/meminfo)
    [ "$mem" -gt 2000 ] && mem=2000
    cat > "$conf" <<EOF
# Written by tools/slurm/local_cluster.sh: a one-node cluster on 127.0.0.1.
ClusterName=ci
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
MailProg=/bin/true
KillWait=5
StateSaveLocation=$dir/ctld/state
SlurmctldPidFile=$dir/ctld/slurmctld.pid
SlurmctldLogFile=$dir/ctld/slurmctld.log
SlurmdSpoolDir=$dir/slurmd/spool
SlurmdPidFile=$dir/slurmd/slurmd.pid
SlurmdLogFile=$dir/slurmd/slurmd.log
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
}

# launch NAME CMD...: starts CMD in the background, its output in
# DIR/log/NAME.out, and records its PID as run/NAME.pid. NAME is the
# daemon's program name; CMD execs it (setpriv execs too), so $! is the
# daemon itself.
launch() {
    name=$1
    shift
    "$@" < /dev/null > "$dir/log/$name.out" 2>&1 &
    echo $! > "$run/$name.pid"
    # Until the exec chain (setpriv) reaches the daemon, comm differs.
    n=0
    until alive "$name"; do
        if ! kill -0 $! 2>/dev/null || [ $n -ge 100 ]; then break; fi
        sleep 0.05
        n=$((n + 1))
    done
}

logs_tail() {
    for f in "$dir"/munge/munged.log "$dir"/ctld/slurmctld.log \
             "$dir"/slurmd/slurmd.log "$dir"/log/*.out; do
        [ -s "$f" ] || continue
        echo "--- $f (last lines)" >&2
        tail -n 15 "$f" >&2
    done
}

start() {
    [ "$(id -u)" = 0 ] || die "start needs root (slurmd runs jobs as their users)"
    for p in munged mungekey slurmctld slurmd sinfo; do
        command -v "$p" > /dev/null || [ -x "/usr/sbin/$p" ] ||
            die "$p is not installed (sh tools/deps.sh installs it)"
    done
    for d in $DAEMONS; do
        alive "$d" && die "$dir already runs a cluster ($d is PID $(cat "$run/$d.pid"))"
    done
    PATH=$PATH:/usr/sbin:/sbin
    sock=$dir/munge/munge.socket.2
    [ ${#sock} -lt 108 ] ||
        die "$sock is too long for a socket path (at most 107 bytes): use a shorter DIR"
    mkdir -p "$dir"
    chmod 0755 "$dir"         # munge and slurm reach their folders in it
    for u in munge slurm; do
        setpriv --reuid=$u --regid=$u --clear-groups test -x "$dir" ||
            die "the $u user cannot reach $dir (a folder above it is not searchable by all, as /root often is): use a DIR under /tmp"
    done
    mkdir -p "$run" "$dir/log" "$dir/munge" "$dir/ctld/state" "$dir/slurmd/spool"
    write_conf
    chown munge:munge "$dir/munge"
    chmod 0755 "$dir/munge"   # clients (slurm user, job users) reach the socket
    chown -R slurm:slurm "$dir/ctld"

    # munge: a key of its own, made by the munge user so it owns it.
    setpriv --reuid=munge --regid=munge --init-groups \
        mungekey --create --force --keyfile="$dir/munge/munge.key" ||
        die "mungekey failed"
    launch munged setpriv --reuid=munge --regid=munge --init-groups -- \
        munged --foreground --force --socket="$sock" \
        --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
        --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed"
    waited=0
    until [ -S "$sock" ]; do
        if ! alive munged || [ $waited -ge 300 ]; then
            logs_tail
            stop_daemons
            die "munged did not start"
        fi
        sleep 0.1
        waited=$((waited + 1))
    done

    launch slurmctld slurmctld -D -f "$conf"
    launch slurmd slurmd -D -N localhost -f "$conf"

    export SLURM_CONF="$conf"
    limit=${SLURM_START_WAIT:-90}
    t0=$(date +%s)
    until [ "$(sinfo -h -n localhost -o %T 2>/dev/null)" = idle ]; do
        for d in $DAEMONS; do
            if ! alive "$d"; then
                logs_tail
                stop_daemons
                die "$d exited during start"
            fi
        done
        if [ $(($(date +%s) - t0)) -ge "$limit" ]; then
            echo "local_cluster: node not idle after $limit s; sinfo says:" >&2
            sinfo >&2 || true
            logs_tail
            stop_daemons
            die "start timed out"
        fi
        sleep 0.5
    done
    echo "local_cluster: up (slurmctld on 127.0.0.1:$(sed -n 's/^SlurmctldPort=//p' "$conf")); use it with:"
    echo "export SLURM_CONF=$conf"
}

# Slurm's per-job step daemons of this cluster (slurmstepd processes that
# hold a file under DIR/slurmd/ open: its log or spool; they outlive a
# killed slurmd) and every process below them (the jobs), as PIDs.
stepds() {
    for p in $(pgrep -x slurmstepd 2>/dev/null || true); do
        for fd in /proc/"$p"/fd/*; do
            case $(readlink "$fd" 2>/dev/null) in
                "$dir/slurmd/"*) tree "$p"; break ;;
            esac
        done
    done
}
tree() {
    echo "$1"
    for c in $(pgrep -P "$1" 2>/dev/null || true); do
        tree "$c"
    done
}

# signal_wait NAME SIGNAL TENTHS: sends SIGNAL to the recorded daemon NAME
# and waits up to TENTHS tenths of a second for it to go; 0 when it went.
signal_wait() {
    kill -"$2" "$(cat "$run/$1.pid")" 2>/dev/null || true
    n=0
    while alive "$1"; do
        [ $n -lt "$3" ] || return 1
        sleep 0.1
        n=$((n + 1))
    done
}

# Kills the recorded daemons (TERM, up to 20 s, then KILL) and waits.
stop_daemons() {
    for d in $DAEMONS; do
        alive "$d" || continue
        pid=$(cat "$run/$d.pid")
        signal_wait "$d" TERM 200 && continue
        echo "local_cluster: $d (PID $pid) ignored TERM; killing it" >&2
        signal_wait "$d" KILL 50 || die "$d (PID $pid) would not exit"
    done
    for p in $(stepds); do
        kill -KILL "$p" 2>/dev/null || true
    done
    return 0
}

stop() {
    [ -d "$dir" ] || return 0
    if [ -f "$conf" ] && alive slurmctld; then
        # Jobs first, so no job of the cluster is left running.
        export SLURM_CONF="$conf"
        jobs=$(squeue -h -o %A 2>/dev/null || true)
        [ -n "$jobs" ] && scancel --full --quiet $jobs 2>/dev/null || true
        n=0
        while [ -n "$(squeue -h -o %i 2>/dev/null)" ] && [ $n -lt 100 ]; do
            sleep 0.2
            n=$((n + 1))
        done
    fi
    stop_daemons
    rm -rf "$dir"
}

case $cmd in
    start) start ;;
    stop) stop ;;
    *) usage ;;
esac
