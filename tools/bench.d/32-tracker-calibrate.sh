#!/usr/bin/env bash
# drl-track --calibrate on one still frame (no --corners: the border found by line fitting,
# then the camera model fitted and the colours sampled), wall time on one core, for the
# project's field and for two styled ones (narrow lines, no centre marks, a goal of bars over
# a net, carpet pile, a lamp's hot spot, a pole's shadow, round patches). Target: under 2 s each
# of CPU time (user + system: on a shared machine wall time measures the other work too; the
# fastest of 3 runs, wall time printed beside it).
set -euo pipefail
: "${DRL_BUILD:=$PWD/build}"
BIN="$DRL_BUILD/bin"
for p in drl-camera drl-track; do
  [ -x "$BIN/$p" ] || { echo "32-tracker-calibrate: $BIN/$p not built" >&2; exit 1; }
done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
STYLED="--line-width 0.012 --no-centre-marks --carpet-margin 0.3 --floor-bgr 130,130,135 --goal-style bars --carpet-texture 10 --round-patches"
declare -A FIELD=(
  [project]=""
  [bars-lamp]="$STYLED --k1 -0.1 --k2 0.01 --focal 560 --hot-spot 0.7 --hot-spot-at 0.62,0.3 --vignette 0.3"
  [bars-pole]="$STYLED --tilt 5 --k1 -0.15 --k2 0.03 --focal 520 --height 1.8 --pole-shadow 0.5 --pole-at 0.2,0.8 --pole-dir -40 --mjpg-quality 80"
)
fail=0
for name in project bars-lamp bars-pole; do
  # shellcheck disable=SC2086  # the options are words
  "$BIN/drl-camera" --script still --frames 1 --png "$T/$name.png" ${FIELD[$name]}
  best= wall=
  for run in 1 2 3; do
    TIMEFORMAT="%U %S %R"
    { time "$BIN/drl-track" --calibrate "$T/$name.yml" --image "$T/$name.png" --sample-colours \
        > "$T/out" 2>&1 || { echo "32-tracker-calibrate: $name: $(cat "$T/out")" >&2; exit 1; }; } 2> "$T/time"
    read -r u s r < "$T/time"
    if [ -z "$best" ] || awk -v a="$u" -v b="$s" -v m="$best" 'BEGIN { exit !(a + b < m) }'; then
      best=$(awk -v a="$u" -v b="$s" 'BEGIN { print a + b }') wall=$r
    fi
  done
  if awk -v b="$best" 'BEGIN { exit !(b < 2.0) }'; then
    printf 'calibrate_cpu_s %-10s %.3f (fastest of 3; wall %s s) < target 2 s: ok\n' "$name" "$best" "$wall"
  else
    printf 'calibrate_cpu_s %-10s %.3f (fastest of 3; wall %s s) >= target 2 s\n' "$name" "$best" "$wall" >&2
    fail=1
  fi
done
exit $fail
