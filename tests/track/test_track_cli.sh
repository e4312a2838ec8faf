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
[ "$(head -1 "$T/track.csv")" = "seq,utime,robot_seen,x,y,theta,ball_seen,ball_x,ball_y" ] \
  && ok "--print header" || bad "--print header: $(head -1 "$T/track.csv")"
if paste -d, <(tail -n +2 "$T/truth.csv") <(tail -n +2 "$T/track.csv") | awk -F, '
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

# CLI conventions: --help to stdout with no files, unknown options and bad numbers exit 2.
for p in "$TRACK" "$CAM" "$BIN/drl-track-bench"; do
  name=$(basename "$p")
  (cd "$T" && mkdir -p help && cd help && "$p" --help > ../help.out 2> ../help.err); st=$?
  if [ $st -eq 0 ] && grep -q "usage: $name" "$T/help.out" && [ ! -s "$T/help.err" ] \
     && [ -z "$(ls -A "$T/help")" ]; then ok "$name --help"; else bad "$name --help (status $st)"; fi
  "$p" -h > /dev/null 2>&1 && ok "$name -h" || bad "$name -h"
  "$p" --no-such-option > "$T/u.out" 2> "$T/u.err"; st=$?
  if [ $st -eq 2 ] && grep -q "usage:" "$T/u.err" && [ ! -s "$T/u.out" ]; then ok "$name unknown option"
  else bad "$name unknown option (status $st)"; fi
done
expect 2 "threads.*1..64" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --threads 100000
expect 2 "threads" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --threads 2x
expect 2 "camera-height.*0.2..20" -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --camera-height nan
expect 2 "camera-height" -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --camera-height inf
expect 2 "max-frames" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --max-frames -1
expect 2 "max-frames" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --max-frames 99999999999999999999
expect 2 "output directory '$T/nodir' does not exist" -- "$TRACK" --calibrate "$T/nodir/c.yml" --image "$T/empty.png"
expect 2 "output directory" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --csv "$T/nodir/x.csv"
expect 2 "corners" -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --corners 1,2,3
expect 2 "frames.*1..1000000" -- "$CAM" --frames 0 --png "$T/x.png"
expect 2 "k1.*-0.9..0.9" -- "$CAM" --k1 5 --png "$T/x.png"
expect 2 "front-bgr" -- "$CAM" --front-bgr 1,2 --png "$T/x.png"
expect 2 "output directory" -- "$CAM" --png "$T/nodir/x.png"
expect 2 "frames" -- "$BIN/drl-track-bench" --frames abc
expect 2 "preset" -- "$BIN/drl-track-bench" --preset nope

# A lab camera: barrel lens, soft shadow, MJPG, yellow and azure patches. Calibrate and sample
# colours from one still frame, check it, then track a motion-blurred video.
LAB="--k1 -0.1 --k2 0.01 --focal 560 --shadow 0.45 --shadow-at 0.35,0.45 --front-bgr 30,200,230 --back-bgr 210,140,0"
"$CAM" --script still --frames 1 --png "$T/still.png" $LAB --mjpg-quality 80 || bad "drl-camera still"
expect 0 "self-calibrated" -- "$TRACK" --calibrate "$T/lab.yml" --image "$T/still.png" --sample-colours
expect 0 "off their lines by 0\.[0-9]* mm RMS" -- "$TRACK" --check "$T/lab.yml" "$T/still.png" --png "$T/check.png"
[ -s "$T/check.png" ] && ok "--check PNG" || bad "--check PNG missing"
"$CAM" --script drive --frames 30 --exposure 0.016 --codec ffv1 --out "$T/lab.mkv" --truth "$T/labtruth.csv" $LAB \
  || bad "drl-camera lab video"
"$TRACK" --config "$T/lab.yml" --video "$T/lab.mkv" --no-publish --csv "$T/lab.csv" 2> "$T/err" \
  || bad "drl-track lab video: $(cat "$T/err")"
if paste -d, <(tail -n +2 "$T/labtruth.csv") <(tail -n +2 "$T/lab.csv") | awk -F, '
    { n++; if ($15 != 1 || $18 != 1) { miss++; next }
      dr = sqrt(($12-$4)^2 + ($13-$5)^2); db = sqrt(($16-$8)^2 + ($17-$9)^2);
      if (dr > mr) mr = dr; if (db > mb) mb = db }
    END { printf "lab video: %d frames, %d missed, worst robot %.2f mm, ball %.2f mm\n", n, miss, 1000*mr, 1000*mb;
          exit !(n == 30 && miss == 0 && mr < 0.005 && mb < 0.005) }'; then ok "lab video tracking (csv)"
else bad "lab video tracking"; fi
# Intrinsics in both formats are accepted by --calibrate.
printf 'image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [560, 0, 319.5, 0, 560, 239.5, 0, 0, 1]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.1, 0.01, 0, 0, 0]\n' > "$T/ros.yaml"
expect 0 "from --intrinsics" -- "$TRACK" --calibrate "$T/lab2.yml" --image "$T/still.png" --intrinsics "$T/ros.yaml"
expect 1 "bad intrinsics" -- "$TRACK" --calibrate "$T/lab3.yml" --image "$T/still.png" --intrinsics "$CFG"

echo "$fails failure(s)"
exit $((fails > 0))
