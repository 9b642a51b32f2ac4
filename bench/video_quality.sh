#!/bin/sh
# bench/video_quality.sh: the comparison video's encoder settings measured:
# x264 preset x CRF against quality, file size and encoding cost, on the
# default example's own frames (configs/walk_study.ini: 79 frames,
# 1280x720, six panels).
#
#   sh bench/video_quality.sh        (from the repository root, after make;
#                                     `make bench-video`; needs ffmpeg's CLI
#                                     for the SSIM and PSNR filters, installed
#                                     here when missing and run as root)
#
# Each setting is a copy of the config with `[video] preset` and `crf`
# changed (the frames drawn are the same bytes every time: rendering is
# deterministic), run with -v. Quality: SSIM and PSNR (luma and chroma,
# ffmpeg's ssim and psnr filters, averaged over the frames) against a
# reference encoded at CRF 1, preset medium (near lossless of the very same
# yuv420p frames, so what is measured is the encoder's loss alone). Cost:
# the encode thread's seconds (`-v`'s "encoded ... on the encode thread")
# and the run's CPU seconds (user + system); the frame rate the video
# stage reached. MR_VQ_PRESETS and MR_VQ_CRFS override the grid. Prints
# one table; the choice of the default is argued in bench/README.md.
# Environment: MR_BIN (default out/bin/mocaprender), MR_BENCH_TMP (default
# out/bench-tmp).
set -eu
cd "$(dirname "$0")/.."
BIN=${MR_BIN:-out/bin/mocaprender}
TMP=${MR_BENCH_TMP:-out/bench-tmp}/video-quality
PRESETS=${MR_VQ_PRESETS:-ultrafast superfast veryfast faster medium}
CRFS=${MR_VQ_CRFS:-18 20 23 26}
CFG=configs/walk_study.ini
[ -x "$BIN" ] || { echo "video_quality: $BIN not found: run make first" >&2; exit 1; }
if ! command -v ffmpeg >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ]; then
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends ffmpeg >/dev/null 2>&1 || true
    fi
    command -v ffmpeg >/dev/null 2>&1 ||
        { echo "video_quality: needs ffmpeg (as root: apt-get install ffmpeg)" >&2; exit 1; }
fi
rm -rf "$TMP"
mkdir -p "$TMP"
copy=configs/.video-quality-$$.ini   # beside the original: its relative paths hold
trap 'rm -f "$copy"' EXIT

# run PRESET CRF NAME: the config with that encoder into $TMP/NAME; sets
# $enc (encode-thread seconds), $cpu (run CPU seconds), $fps (video stage)
run() {
    awk -v p="$1" -v c="$2" '/^\[/ { sec = $0 }
        sec == "[video]" && /^preset[ \t]*=/ { $0 = "preset = " p }
        sec == "[video]" && /^crf[ \t]*=/ { $0 = "crf = " c }
        sec == "[output]" && /^amc[ \t]*=/ { $0 = "amc = false" } { print }' "$CFG" > "$copy"
    /usr/bin/time -f "%U %S" -o "$TMP/$3.time" "$BIN" -v -o "$TMP/$3" "$copy" >/dev/null 2>"$TMP/$3.log" ||
        { cat "$TMP/$3.log" >&2; exit 1; }
    cpu=$(awk '{ printf "%.2f", $1 + $2 }' "$TMP/$3.time")
    enc=$(sed -n 's/.*encoded \([0-9.]*\) s.*/\1/p' "$TMP/$3.log")
    fps=$(awk '/^video:/ { for (i = 1; i <= NF; i++) if ($i == "frames:") n = $(i - 1);
                           for (i = 1; i <= NF; i++) if ($i == "all") t = $(i - 3) }
               END { if (t > 0) printf "%.0f", n / t }' "$TMP/$3.log")
}

echo "video_quality: $CFG's video, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
run medium 1 ref
ref=$TMP/ref/comparison.mp4
echo "reference: preset medium, CRF 1: $(stat -c %s "$ref") bytes"
printf '%-10s %4s %10s %8s %8s %9s %9s %8s %6s\n' preset crf bytes SSIM-Y SSIM-all PSNR-Y "enc (s)" "CPU (s)" fps
for p in $PRESETS; do
    for c in $CRFS; do
        name=$p-$c
        run "$p" "$c" "$name"
        mp4=$TMP/$name/comparison.mp4
        ffmpeg -hide_banner -nostats -i "$mp4" -i "$ref" -lavfi "[0:v][1:v]ssim;[0:v][1:v]psnr" \
            -f null - > "$TMP/$name.q" 2>&1 || { cat "$TMP/$name.q" >&2; exit 1; }
        ssim_y=$(sed -n 's/.*SSIM Y:\([0-9.]*\).*/\1/p' "$TMP/$name.q")
        ssim_a=$(sed -n 's/.*SSIM .* All:\([0-9.]*\).*/\1/p' "$TMP/$name.q")
        psnr_y=$(sed -n 's/.*PSNR y:\([0-9.inf]*\).*/\1/p' "$TMP/$name.q")
        printf '%-10s %4s %10s %8s %8s %9s %9s %8s %6s\n' "$p" "$c" "$(stat -c %s "$mp4")" \
            "$ssim_y" "$ssim_a" "$psnr_y" "$enc" "$cpu" "$fps"
    done
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
