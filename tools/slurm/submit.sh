#!/bin/sh
# Submits a mocaprender config to Slurm as a job array of shards plus a
# merge that runs when every shard has succeeded.
#
#     sh tools/slurm/submit.sh [-n SHARDS] [-p PARTITION] [--bin PATH]
#                              [--parts DIR] config.ini [OUT]
#
# Task K of the array (0 <= K < SHARDS) runs
#     mocaprender -q --shard K/SHARDS -o PARTS/K-of-SHARDS config.ini
# and the merge job (sbatch --dependency=afterok:<array job>) runs
#     mocaprender merge -o OUT config.ini PARTS/*-of-SHARDS
# OUT: the config's [output] dir unless given; PARTS: OUT.shards unless
# --parts says; SHARDS: the config's unit count (--list-units), at most 16,
# unless -n says. --bin: the mocaprender to run (default: the one on PATH,
# else this checkout's out/bin/mocaprender); the nodes must see it, the
# config, its data and PARTS at the same paths (a shared file system).
# The two job scripts and their Slurm logs are written under PARTS/slurm/;
# the scripts carry their sbatch options (#SBATCH lines), so a task can be
# resubmitted alone with `sbatch --array=K PARTS/slurm/shard.sh` (printed
# at the end with the ids). Other sbatch options come from Slurm's own
# SBATCH_* environment variables. Exit codes: 0 submitted, 1 sbatch
# failed, 2 bad usage; a failed --list-units passes its status on (2 for a
# bad config).
set -eu

usage() {
    echo "usage: $0 [-n SHARDS] [-p PARTITION] [--bin PATH] [--parts DIR] config.ini [OUT]" >&2
    exit 2
}
bad() {
    echo "submit: $*" >&2
    exit 2
}

# $1 made absolute against the current folder, "dir/../" steps resolved
# (the folder need not exist yet).
absolute() {
    realpath -m -- "$1" 2>/dev/null || case $1 in
        /*) echo "$1" ;;
        *) echo "$(pwd)/$1" ;;
    esac
}

# The config's [output] dir as the program resolves it: relative to the
# config's folder when given, else out/<config name> under the current one.
output_dir() {
    d=$(awk '
        /^[ \t]*\[/ { sec = $0; gsub(/[ \t\[\]]/, "", sec); next }
        sec == "output" && /^[ \t]*dir[ \t]*[=:]/ {
            v = $0; sub(/^[ \t]*dir[ \t]*[=:][ \t]*/, "", v)
            sub(/[ \t]+;.*$/, "", v); sub(/[ \t]+$/, "", v); print v; exit
        }' "$1")
    if [ -z "$d" ]; then
        name=$(basename "$1")
        absolute "out/${name%.*}"
    else
        case $d in
            /*) echo "$d" ;;
            *) absolute "$(dirname "$1")/$d" ;;
        esac
    fi
}

shards='' partition='' bin='' parts=''
while [ $# -gt 0 ]; do
    case $1 in
        -n) [ $# -ge 2 ] || usage; shards=$2; shift 2 ;;
        -p) [ $# -ge 2 ] || usage; partition=$2; shift 2 ;;
        --bin) [ $# -ge 2 ] || usage; bin=$2; shift 2 ;;
        --parts) [ $# -ge 2 ] || usage; parts=$2; shift 2 ;;
        -h|--help) usage ;;
        -*) bad "unknown option '$1'" ;;
        *) break ;;
    esac
done
[ $# = 1 ] || [ $# = 2 ] || usage
case ${shards:-1} in
    *[!0-9]*|0*) bad "-n wants a whole number >= 1, not '$shards'" ;;
esac
[ -f "$1" ] && [ -r "$1" ] || bad "cannot read config '$1'"
# The config as given: the jobs run in this folder (--chdir), so the
# manifests name it as a run of `mocaprender config.ini` here would.
config=$1
here=$(pwd)
if [ -z "$bin" ]; then
    bin=$(command -v mocaprender 2>/dev/null ||
          echo "$(cd "$(dirname "$0")/../.." && pwd)/out/bin/mocaprender")
fi
bin=$(absolute "$bin")
[ -x "$bin" ] || bad "no mocaprender at '$bin' (build it, or give --bin PATH)"
if [ $# = 2 ]; then out=$(absolute "$2"); else out=$(output_dir "$config"); fi
parts=$(absolute "${parts:-$out.shards}")

if [ -z "$shards" ]; then
    list=$("$bin" --list-units "$config") ||
        { rc=$?; echo "submit: $bin --list-units failed" >&2; exit $rc; }
    shards=$(printf '%s\n' "$list" | grep -c .) || true
    [ "$shards" -gt 16 ] && shards=16
    [ "$shards" -ge 1 ] || bad "the config has no units of work"
fi

jobs=$parts/slurm
mkdir -p "$jobs"
popt=
[ -n "$partition" ] && popt="#SBATCH --partition=$partition"

cat > "$jobs/shard.sh" <<EOF
#!/bin/sh
# Task K of mocaprender's $shards shards of $config (tools/slurm/submit.sh).
# Resubmit one task alone: sbatch --array=K $jobs/shard.sh
#SBATCH --job-name=mr-shard
#SBATCH --array=0-$((shards - 1))
#SBATCH --output=$jobs/shard-%A_%a.out
#SBATCH --chdir=$here
$popt
set -eu
k=\$SLURM_ARRAY_TASK_ID
exec "$bin" -q --shard "\$k/$shards" -o "$parts/\$k-of-$shards" "$config"
EOF
cat > "$jobs/merge.sh" <<EOF
#!/bin/sh
# The merge of mocaprender's $shards shards of $config (tools/slurm/submit.sh).
# Rerun it alone: sbatch $jobs/merge.sh
#SBATCH --job-name=mr-merge
#SBATCH --output=$jobs/merge-%j.out
#SBATCH --chdir=$here
$popt
exec "$bin" merge -o "$out" "$config" "$parts"/*-of-$shards
EOF

array=$(sbatch --parsable "$jobs/shard.sh") ||
    { echo "submit: sbatch of the shards failed" >&2; exit 1; }
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" "$jobs/merge.sh") ||
    { echo "submit: sbatch of the merge failed (shards are job $array)" >&2; exit 1; }
merge=${merge%%;*}

echo "shards: job $array (array 0-$((shards - 1)), $shards tasks) -> $parts/K-of-$shards"
echo "merge: job $merge (after every shard succeeded) -> $out"
echo "logs: $jobs/"
echo "rerun task K alone, then the merge after it (scancel $merge first if it is still pending):"
echo "  id=\$(sbatch --parsable --array=K $jobs/shard.sh) && sbatch --dependency=afterok:\${id%%;*} $jobs/merge.sh"
echo "rerun the merge alone: sbatch $jobs/merge.sh"
