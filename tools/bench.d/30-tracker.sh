#!/usr/bin/env bash
# Tracker speed (frames per second on one core, 640 x 480) and synthetic-camera rendering speed,
# plus the tracker's accuracy on the same rendered frames; then drl-track end to end on a video.
set -euo pipefail
: "${DRL_BUILD:=$PWD/build}"
BIN="$DRL_BUILD/bin"
for p in drl-track-bench drl-camera drl-track; do
  [ -x "$BIN/$p" ] || { echo "30-tracker: $BIN/$p not built" >&2; exit 1; }
done
echo "-- tracker on rendered frames (config from the camera's exact projection)"
"$BIN/drl-track-bench" --frames 300 --passes 10
echo "-- tracker with a config from --calibrate on an empty frame"
"$BIN/drl-track-bench" --frames 300 --passes 3 --calibrated | grep -v '^render_fps'
for preset in wide lab; do
  for calib in intrinsics self; do
    echo "-- preset $preset, config from --calib $calib"
    "$BIN/drl-track-bench" --frames 200 --passes 2 --preset "$preset" --calib "$calib" | grep -v '^render_fps'
  done
done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$BIN/drl-camera" --script drive --frames 300 --out "$T/drive.avi"
echo "-- drl-track end to end on a 300-frame MJPG video (includes decoding; FFV1 decodes at ~40 ms/frame here)"
"$BIN/drl-track" --config "$(cd "$(dirname "$0")/../.." && pwd)/config/track-sim.yml" --video "$T/drive.avi" \
  --no-publish 2>&1 | sed 's/^drl-track: /drl-track --video: /'
# Targets, one core at 640 x 480: 500 frames/s from raw BGR, 300 including MJPG decoding. Each
# figure is the fastest of 5 passes over the same 100 frames (best-of-N: the least disturbed by
# other work on a shared machine); the mean over the passes is printed beside it.
speeds=$("$BIN/drl-track-bench" --frames 100 --passes 5)
grep -E '^tracker_(mjpg_)?fps_per_core' <<< "$speeds"
fail=0
for row in "tracker_fps_per_core 500" "tracker_mjpg_fps_per_core 300"; do
  set -- $row
  fps=$(awk -v k="$1:" '$1 == k {sub(/.*fastest pass /, ""); print int($0)}' <<< "$speeds")
  if [ -n "$fps" ] && [ "$fps" -ge "$2" ]; then
    echo "$1 $fps (fastest pass) >= target $2: ok"
  else
    echo "$1 ${fps:-missing} (fastest pass) < target $2 (a loaded machine measures less: see uptime)" >&2
    fail=1
  fi
done
exit $fail
