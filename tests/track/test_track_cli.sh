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
# tracked_within_5mm TRUTH TRACKED N NAME RSEEN RX RY BSEEN BX BY: all N frames of TRACKED (a
# --print or --csv file; the columns of its seen flags and positions) have robot and ball seen
# within 5 mm of TRUTH (drl-camera --truth); ROBOT_MM and BALL_MM, if set, replace the 5 mm.
tracked_within_5mm() {
  local truth=$1 tracked=$2 n=$3 name=$4 rmax=${ROBOT_MM:-5} bmax=${BALL_MM:-5}; shift 4
  # Columns of TRACKED after pasting it to the 9 of TRUTH.
  local c=() k; for k in "$@"; do c+=($((k + 9))); done
  if paste -d, <(tail -n +2 "$truth") <(tail -n +2 "$tracked") | awk -F, -v n="$n" -v name="$name" \
       -v rmax="$rmax" -v bmax="$bmax" \
       -v rs="${c[0]}" -v rx="${c[1]}" -v ry="${c[2]}" -v bs="${c[3]}" -v bx="${c[4]}" -v by="${c[5]}" '
      { m++; if ($rs != 1 || $bs != 1) { miss++; next }
        dr = sqrt(($rx-$4)^2 + ($ry-$5)^2); db = sqrt(($bx-$8)^2 + ($by-$9)^2);
        if (dr > mr) mr = dr; if (db > mb) mb = db }
      END { printf "%s: %d frames, %d missed, worst robot %.2f mm, ball %.2f mm\n", name, m, miss, 1000*mr, 1000*mb;
            exit !(m == n && miss == 0 && 1000*mr < rmax && 1000*mb < bmax) }'; then ok "$name tracking"
  else bad "$name tracking"; fi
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
# --print: seq,utime,robot_seen,x,y,theta,ball_seen,ball_x,ball_y
tracked_within_5mm "$T/truth.csv" "$T/track.csv" 40 video 3 4 5 7 8 9
# MJPG as drl-camera writes by default: still tracked.
"$CAM" --script drive --frames 10 --out "$T/drive.avi" || bad "drl-camera MJPG"
expect 0 "10 frames processed" -- "$TRACK" --config "$CFG" --video "$T/drive.avi" --no-publish

# Calibration from a still of the empty field, then tracking with it.
"$CAM" --script empty --frames 1 --png "$T/empty.png" || bad "drl-camera --png"
expect 0 "wrote" -- "$TRACK" --calibrate "$T/cal.yml" --image "$T/empty.png" --camera-height 2.0
# config/track-sim.yml is current: the command in its "Made by" comment (config/README.md), run
# on the renderer's empty frame, writes the same keys in the same order, and the same numbers
# to 1e-3 relative (1e-4 absolute; a machine's rounding may differ, a stale file by far more).
made_by=$(sed -n 's/^# Made by: drl-track //p' "$CFG")
[ "$made_by" = "--calibrate config/track-sim.yml --image empty.png --camera-height 2.0" ] &&
  ok "track-sim.yml: made by the documented command" || bad "track-sim.yml made by: '$made_by'"
(cd "$T" && mkdir -p config && "$TRACK" $made_by > /dev/null 2>&1) || bad "remaking track-sim.yml"
shape() { grep -v '^#' "$1" | sed -E 's/-?[0-9][0-9.e+-]*/N/g'; }
numbers() { grep -v '^#' "$1" | grep -oE -- '-?[0-9][0-9.e+-]*'; }
if [ -s "$T/config/track-sim.yml" ] && [ "$(shape "$CFG")" = "$(shape "$T/config/track-sim.yml")" ] &&
   paste <(numbers "$CFG") <(numbers "$T/config/track-sim.yml") | awk '
     { d = $1 - $2; if (d < 0) d = -d; a = $1 < 0 ? -$1 : $1; if (d > 1e-3 * a + 1e-4) { bad++; print "  " $1 " vs " $2 } }
     END { exit bad > 0 }'; then ok "track-sim.yml: the same as the command writes today"
else bad "config/track-sim.yml differs from what its command writes now (config/README.md says how to remake it)"; fi
expect 0 "off their lines by 0\.[01][0-9]* mm RMS" -- "$TRACK" --check "$CFG" "$T/empty.png"
expect 0 "robot seen in 100.0%" -- "$TRACK" --config "$T/cal.yml" --video "$T/drive.mkv" --no-publish

# A config is read strictly: unknown and repeated keys, a whole number given as a fraction, a
# value that is not finite and a camera model half given are refused, naming the key.
bad_cfg() { # NAME SED-SCRIPT: config/track-sim.yml edited
  sed -e "$2" "$CFG" > "$T/bad-$1.yml"; echo "$T/bad-$1.yml"; }
expect 1 "morf_px: unknown key (did you mean morph_px?)" -- "$TRACK" --check \
  "$(bad_cfg unknown 's/^morph_px:/morf_px:/')" "$T/empty.png"
expect 1 "ball_fit: given twice" -- "$TRACK" --check \
  "$(bad_cfg twice '$a ball_fit: 0')" "$T/empty.png"
expect 1 "image_width: want a whole number" -- "$TRACK" --check \
  "$(bad_cfg width 's/^image_width: 640/image_width: 640.5/')" "$T/empty.png"
expect 1 "robot_top_height_m: want a finite number" -- "$TRACK" --check \
  "$(bad_cfg nan 's/^robot_top_height_m: .*/robot_top_height_m: .nan/')" "$T/empty.png"
expect 1 "morph_px: want a whole number" -- "$TRACK" --check \
  "$(bad_cfg frac 's/^morph_px: 3/morph_px: 2.5/')" "$T/empty.png"
expect 1 "but no camera_matrix: a camera model half given" -- "$TRACK" --check \
  "$(bad_cfg half '/^camera_matrix:/,/^   data:.*/{/^camera_matrix:/d;/^   /d};/^       7.0/d')" \
  "$T/empty.png"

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
expect 2 "threads 100000: out of range; wants an integer in 1..64" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --threads 100000
expect 2 "threads" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --threads 2x
expect 2 "camera-height nan: not a number; wants a number in .0.2, 20." -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --camera-height nan
expect 2 "camera-height" -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --camera-height inf
expect 2 "centred-principal go with --calibrate" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --tangential
expect 2 "centred-principal go with --calibrate" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --centred-principal
expect 2 "centred-principal is for self-calibration" -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --centred-principal --intrinsics "$T/none.yml"
expect 2 "tangential is for self-calibration" -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --tangential --intrinsics "$T/none.yml"
expect 2 "max-frames" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --max-frames -1
expect 2 "max-frames" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --max-frames 99999999999999999999
expect 2 "corners 1,2,3: 3 values; wants 8 comma-separated numbers" -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --corners 1,2,3
expect 2 "corners 1,2,3,4,5,6,7,x: value 8 'x' is not a number" -- "$TRACK" --calibrate "$T/c.yml" --image "$T/empty.png" --corners 1,2,3,4,5,6,7,x
expect 2 "frames 0: out of range; wants an integer in 1..1000000" -- "$CAM" --frames 0 --png "$T/x.png"
expect 2 "k1 5: out of range; wants a number in .-0.9, 0.9." -- "$CAM" --k1 5 --png "$T/x.png"
expect 2 "front-bgr 1,2: 2 values; wants 3 comma-separated numbers in .0, 255." -- "$CAM" --front-bgr 1,2 --png "$T/x.png"
expect 2 "script walk: not one of: drive, random, empty, still" -- "$CAM" --script walk --png "$T/x.png"
expect 2 "codec h264: not one of: mjpg, ffv1" -- "$CAM" --codec h264 --out "$T/x.avi"
expect 2 "shadow-at 0.3,nan: value 2 'nan' is not a number" -- "$CAM" --shadow-at 0.3,nan --png "$T/x.png"
expect 2 "frames abc: not an integer" -- "$BIN/drl-track-bench" --frames abc
expect 2 "preset nope: not one of: default, wide, lab, harsh" -- "$BIN/drl-track-bench" --preset nope
expect 2 "needs a value" -- "$TRACK" --config
# A usage error writes nothing, not even the folder of an output.
expect 2 "exactly one source" -- "$TRACK" --config "$CFG" --csv "$T/never/x.csv"
[ ! -e "$T/never" ] && ok "no folder on a usage error" || bad "a usage error made $T/never"

# A missing output folder is created, and said; one that cannot be made is an error naming it.
expect 0 "drl-track: created directory $T/new/cal for --calibrate" -- "$TRACK" --calibrate "$T/new/cal/c.yml" --image "$T/empty.png" --camera-height 2.0
[ -s "$T/new/cal/c.yml" ] && ok "--calibrate into a new folder" || bad "no $T/new/cal/c.yml"
expect 0 "drl-track: created directory $T/new/csv for --csv" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --no-publish --csv "$T/new/csv/x.csv"
[ "$(head -1 "$T/new/csv/x.csv" | cut -d, -f1)" = frame ] && ok "--csv into a new folder" || bad "no $T/new/csv/x.csv"
"$TRACK" --config "$CFG" --image "$T/empty.png" --no-publish --csv "$T/new/csv/x.csv" > "$T/out" 2>&1
grep -q "created directory" "$T/out" && bad "said 'created' for a folder that exists" || ok "silent for a folder that exists"
expect 0 "drl-camera: created directory $T/new/png for --png" -- "$CAM" --script empty --frames 1 --png "$T/new/png/x.png"
expect 0 "drl-camera: created directory $T/new/truth for --truth" -- "$CAM" --script drive --frames 2 --truth "$T/new/truth/t.csv"
[ -s "$T/new/png/x.png" ] && [ "$(wc -l < "$T/new/truth/t.csv")" -eq 3 ] && ok "drl-camera into new folders" || bad "drl-camera outputs missing"
: > "$T/afile"
expect 1 "$T/afile exists and is not a directory" -- "$TRACK" --config "$CFG" --image "$T/empty.png" --no-publish --csv "$T/afile/x.csv"
expect 1 "cannot create directory $T/afile/sub" -- "$CAM" --script empty --frames 1 --png "$T/afile/sub/x.png"

# A lab camera: barrel lens, soft shadow, MJPG, yellow and azure patches. Calibrate and sample
# colours from one still frame, check it, then track a motion-blurred video.
LAB="--k1 -0.1 --k2 0.01 --focal 560 --shadow 0.45 --shadow-at 0.35,0.45 --front-bgr 30,200,230 --back-bgr 210,140,0"
"$CAM" --script still --frames 1 --png "$T/still.png" $LAB --mjpg-quality 80 || bad "drl-camera still"
expect 0 "self-calibrated" -- "$TRACK" --calibrate "$T/lab.yml" --image "$T/still.png" --sample-colours
expect 0 "goal end told by the white goal-box lines" -- "$TRACK" --calibrate "$T/lab0.yml" --image "$T/still.png"
# --colours-at: the pixels the search found give the same windows; the two patches given the
# other way round give the two windows swapped (the user's word decides, not the heading).
"$TRACK" --calibrate "$T/labs.yml" --image "$T/still.png" --sample-colours > "$T/labs.out" 2>&1 || bad "sample colours"
at() { grep -o "$1 at ([0-9.]*, [0-9.]*) px" "$T/labs.out" | tr -d '(),' | awk '{print $(NF-2) "," $(NF-1)}'; }
fp=$(at "front patch") bp=$(at "back patch") bl=$(at "ball")
win() { grep -o "^$1: \[[^]]*\]" "$2"; }
expect 0 "patch distance" -- "$TRACK" --calibrate "$T/at.yml" --image "$T/still.png" --colours-at "$fp,$bp,$bl"
expect 0 "patch distance" -- "$TRACK" --calibrate "$T/sw.yml" --image "$T/still.png" --colours-at "$bp,$fp,$bl"
[ -n "$(win hsv_front "$T/labs.yml")" ] && [ "$(win hsv_front "$T/at.yml")" = "$(win hsv_front "$T/labs.yml")" ] &&
  [ "$(win hsv_ball "$T/at.yml")" = "$(win hsv_ball "$T/labs.yml")" ] && ok "--colours-at: the search's windows" ||
  bad "--colours-at windows differ: $(win hsv_front "$T/at.yml") / $(win hsv_front "$T/labs.yml")"
[ "$(win hsv_front "$T/sw.yml" | cut -d' ' -f2-)" = "$(win hsv_back "$T/labs.yml" | cut -d' ' -f2-)" ] &&
  ok "--colours-at: patches given swapped, windows swapped" || bad "--colours-at swapped: $(win hsv_front "$T/sw.yml")"
expect 1 "no coloured blob at (5, 5) px for the ball" -- "$TRACK" --calibrate "$T/x.yml" --image "$T/still.png" --colours-at "$fp,$bp,5,5"
expect 2 "colours-at 1,2,3: 3 values; wants 6" -- "$TRACK" --calibrate "$T/x.yml" --image "$T/still.png" --colours-at 1,2,3
expect 2 "choose one" -- "$TRACK" --calibrate "$T/x.yml" --image "$T/still.png" --colours-at "$fp,$bp,$bl" --click-colours
expect 1 "click-colours needs a display" -- env -u DISPLAY -u WAYLAND_DISPLAY "$TRACK" --calibrate "$T/x.yml" --image "$T/still.png" --click-colours
"$CAM" --script still --frames 1 --png "$T/far.png" --height 3 --focal 420 || bad "drl-camera far still"
expect 0 "warning: the field is small in this image: a patch of the robot is 3[0-9] px" -- "$TRACK" --calibrate "$T/far.yml" --image "$T/far.png"
"$CAM" --script still --frames 1 --png "$T/plain.png" $LAB --goal-style plain || bad "drl-camera --goal-style plain"
expect 0 "goal end told by the goal's colour beyond the field" -- "$TRACK" --calibrate "$T/plain.yml" --image "$T/plain.png"
expect 2 "goal-style round: not one of: lined, plain, open" -- "$CAM" --script still --frames 1 --png "$T/x.png" --goal-style round
expect 0 "off their lines by 0\.[0-9]* mm RMS" -- "$TRACK" --check "$T/lab.yml" "$T/still.png" --png "$T/check.png"
[ -s "$T/check.png" ] && ok "--check PNG" || bad "--check PNG missing"
"$CAM" --script drive --frames 30 --exposure 0.016 --codec ffv1 --out "$T/lab.mkv" --truth "$T/labtruth.csv" $LAB \
  || bad "drl-camera lab video"
"$TRACK" --config "$T/lab.yml" --video "$T/lab.mkv" --no-publish --csv "$T/lab.csv" 2> "$T/err" \
  || bad "drl-track lab video: $(cat "$T/err")"
# --csv: frame,utime,robot_x,robot_y,robot_theta,robot_seen,ball_x,ball_y,ball_seen,...
# The robot pushes the ball here, so the ball is partly under the robot's top in the last ten
# frames and is placed by a circle fit to its visible outline, which moves with the robot's
# estimated outline: worst 6.4 mm measured (4.8 mm before the patch centroids came from the
# colour-mixing model, which brought the robot's worst from 2.7 to 2.1 mm and its error in the
# pushing frames from 1-2.7 mm to 0.1-1.0 mm). Hence 3 mm for the robot and 7 mm for the ball.
# (The ball while pushed, partly hidden by the robot's top and smeared by motion blur: 7.2 mm
# worst here, 1.9 mm mean over the pushing frames of six such videos: host/track/README.md.
# Since its radius is held at the clear balls' when a short visible arc cannot fix it: 2.3 mm
# worst here, 1.7 mm on the MJPG video below; hence 4 mm.)
ROBOT_MM=3 BALL_MM=4 tracked_within_5mm "$T/labtruth.csv" "$T/lab.csv" 30 "lab video (csv)" 6 3 4 9 7 8
# The same video as MJPG, as a lab's camera records it: drl-track reads its compressed frames and
# decodes them with libjpeg (track_jpeg_decode), not with FFmpeg's decoder.
"$CAM" --script drive --frames 30 --exposure 0.016 --out "$T/lab.avi" $LAB || bad "drl-camera lab MJPG video"
"$TRACK" --config "$T/lab.yml" --video "$T/lab.avi" --no-publish --csv "$T/labm.csv" 2> "$T/err" \
  || bad "drl-track lab MJPG video: $(cat "$T/err")"
ROBOT_MM=3 BALL_MM=4 tracked_within_5mm "$T/labtruth.csv" "$T/labm.csv" 30 "lab MJPG video (csv)" 6 3 4 9 7 8
# Its frames carry the video's times: the camera's (frame k at k / 30 s, drl-camera --truth).
if cmp -s <(cut -d, -f1,2 "$T/labtruth.csv") <(cut -d, -f1,2 "$T/labm.csv"); then ok "MJPG video: frame times"
else bad "MJPG video frame times: $(sed -n 2,4p "$T/labm.csv" | cut -d, -f1,2 | tr '\n' ' ') (truth $(sed -n 2,4p "$T/labtruth.csv" | cut -d, -f1,2 | tr '\n' ' '))"; fi
# In a Matroska file (another fourcc for the same MJPG frames) the frames are the same JPEGs and
# are decoded the same way: the same poses.
"$CAM" --script drive --frames 30 --exposure 0.016 --out "$T/labm.mkv" $LAB || bad "drl-camera lab MJPG mkv"
"$TRACK" --config "$T/lab.yml" --video "$T/labm.mkv" --no-publish --csv "$T/labk.csv" 2> "$T/err" \
  || bad "drl-track lab MJPG mkv: $(cat "$T/err")"
if cmp -s <(cut -d, -f1,3- "$T/labm.csv") <(cut -d, -f1,3- "$T/labk.csv"); then ok "MJPG in AVI and MKV: the same poses"
else bad "MJPG in AVI and MKV differ: $(diff <(cut -d, -f1,3- "$T/labm.csv") <(cut -d, -f1,3- "$T/labk.csv") | head -4)"; fi
# A damaged frame in an MJPG video (a restart marker written into frame 10's image data) is
# dropped and counted; the frames around it are tracked.
mapfile -t soi < <(LC_ALL=C grep -obUaP '\xff\xd8\xff' "$T/lab.avi" | cut -d: -f1)
cp "$T/lab.avi" "$T/damaged.avi"
printf '\xff\xd3' | dd of="$T/damaged.avi" bs=1 seek=$(( (soi[10] + soi[11]) / 2 )) conv=notrunc status=none
expect 0 "29 frames processed .* 1 malformed" -- "$TRACK" --config "$T/lab.yml" --video "$T/damaged.avi" --no-publish
expect 0 "dropped a malformed frame: corrupt JPEG data" -- "$TRACK" --config "$T/lab.yml" --video "$T/damaged.avi" --no-publish
# Intrinsics in both formats are accepted by --calibrate.
printf 'image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [560, 0, 319.5, 0, 560, 239.5, 0, 0, 1]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.1, 0.01, 0, 0, 0]\n' > "$T/ros.yaml"
expect 0 "from --intrinsics" -- "$TRACK" --calibrate "$T/lab2.yml" --image "$T/still.png" --intrinsics "$T/ros.yaml"
# An older corners-only drl-track config holds no intrinsics.
printf '%%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\nfield_corners_px: [21, 419, 549, 424, 553, 78, 30, 65]\ncamera_position_m: [0.02, -0.015, 2.0]\n' > "$T/corners-only.yml"
expect 1 "bad intrinsics" -- "$TRACK" --calibrate "$T/lab3.yml" --image "$T/still.png" --intrinsics "$T/corners-only.yml"

echo "$fails failure(s)"
exit $((fails > 0))
