#!/usr/bin/env bash
# drl-camera and drl-track as programs: help, clear errors, video / image / LCM-log pipelines.
# usage: test_track_cli.sh BIN_DIR SOURCE_DIR
set -u
BIN=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fails=$((fails + 1)); }
# expect STATUS PATTERN -- command...: exit status and a pattern in stdout+stderr
expect() {
  local want=$1 pat=$2; shift 3
  local out st
  out=$("$@" 2>&1); st=$?
  if [ "$st" -eq "$want" ] && grep -qi -- "$pat" <<<"$out"; then ok "$*"
  else bad "$* (status $st, want $want, pattern '$pat'): $out"; fi
}
TRACK="$BIN/drl-track"
CAM="$BIN/drl-camera"
CFG="$SRC/config/track-sim.yml"

expect 0 "usage: drl-track" -- "$TRACK" --help
expect 0 "usage: drl-camera" -- "$CAM" --help
expect 2 "exactly one source" -- "$TRACK" --config "$CFG"
expect 2 "unknown option" -- "$TRACK" --bogus
expect 2 "--config FILE.yml is required" -- "$TRACK" --video x.avi
expect 1 "no such device: /dev/video97" -- "$TRACK" --config "$CFG" --device /dev/video97 --no-publish
expect 1 "not a video device" -- "$TRACK" --config "$CFG" --device "$CFG" --no-publish
echo "hello" > "$T/text.avi"
expect 1 "is not a video" -- "$TRACK" --config "$CFG" --video "$T/text.avi" --no-publish
expect 1 "no such file" -- "$TRACK" --config "$CFG" --video "$T/none.avi" --no-publish
printf '%%YAML:1.0\n---\nimage_width: 640\n' > "$T/bad.yml"
expect 1 "bad config" -- "$TRACK" --config "$T/bad.yml" --video "$T/text.avi" --no-publish
expect 1 "bad config" -- "$TRACK" --config "$T/missing.yml" --video "$T/text.avi" --no-publish

# Lossless video of the drive script: every frame tracked within 5 mm of the truth.
"$CAM" --script drive --frames 40 --codec ffv1 --out "$T/drive.mkv" --truth "$T/truth.csv" \
  || bad "drl-camera --out"
"$TRACK" --config "$CFG" --video "$T/drive.mkv" --print --no-publish > "$T/track.csv" 2> "$T/err" \
  || bad "drl-track --video: $(cat "$T/err")"
if paste -d, <(tail -n +2 "$T/truth.csv") "$T/track.csv" | awk -F, '
    { n++; if ($12 != 1 || $16 != 1) { miss++; next }
      dr = sqrt(($13-$4)^2 + ($14-$5)^2); db = sqrt(($17-$8)^2 + ($18-$9)^2);
      if (dr > mr) mr = dr; if (db > mb) mb = db }
    END { printf "video: %d frames, %d missed, worst robot %.2f mm, ball %.2f mm\n", n, miss, 1000*mr, 1000*mb;
          exit !(n == 40 && miss == 0 && mr < 0.005 && mb < 0.005) }'; then ok "video tracking"
else bad "video tracking"; fi
# MJPG as drl-camera writes by default: still tracked.
"$CAM" --script drive --frames 10 --out "$T/drive.avi" || bad "drl-camera MJPG"
expect 0 "10 frames processed" -- "$TRACK" --config "$CFG" --video "$T/drive.avi" --no-publish

# Calibration from a still of the empty field, then tracking with it.
"$CAM" --script empty --frames 1 --png "$T/empty.png" || bad "drl-camera --png"
expect 0 "wrote" -- "$TRACK" --calibrate "$T/cal.yml" --image "$T/empty.png" --camera-height 2.0
expect 0 "robot seen in 100.0%" -- "$TRACK" --config "$T/cal.yml" --video "$T/drive.mkv" --no-publish

# LCM log files in and out: images from drl-camera, tracks from drl-track.
"$CAM" --script drive --frames 12 --lcm "file://$T/cam.lcmlog?mode=w" || bad "drl-camera --lcm"
expect 0 "12 frames processed.*, 0 malformed, 0 dropped" -- "$TRACK" --config "$CFG" \
  --lcm-in "file://$T/cam.lcmlog?mode=r&speed=0" --lcm-out "file://$T/track.lcmlog?mode=w"
[ -s "$T/track.lcmlog" ] && ok "track log written" || bad "no track log"
"$CAM" --script drive --frames 5 --jpeg 90 --lcm "file://$T/jpg.lcmlog?mode=w" || bad "drl-camera --jpeg"
expect 0 "5 frames processed" -- "$TRACK" --config "$CFG" \
  --lcm-in "file://$T/jpg.lcmlog?mode=r&speed=0" --no-publish

echo "$fails failure(s)"
exit $((fails > 0))
