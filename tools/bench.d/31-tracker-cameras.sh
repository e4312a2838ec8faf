#!/usr/bin/env bash
# The tracker as a lab uses it, over the synthetic cameras of drl-track-cameras: calibrated
# and colour-sampled from one still frame with no intrinsics, then tracking a drive video and a
# video of random poses; once from the still frame alone and once with the camera's height given
# (--camera-height, as measured with a tape), and for the near-vertical wide cameras once with
# that height 5 cm off. Accuracy against the true poses; no target here
# fails the bench (the figures are for reading: host/track/README.md says what they mean).
set -euo pipefail
cd "$(dirname "$0")/../.."
: "${DRL_BUILD:=$PWD/build}"
export DRL_BUILD
PY=${DRL_PYTHON:-$PWD/.venv/bin/python}
[ -x "$PY" ] || { echo "31-tracker-cameras: no Python environment at $PY (make deps)" >&2; exit 1; }
echo "-- one still frame alone (no intrinsics, no height)"
"$PY" -m decrl.tools.track_cameras --frames 150
echo "-- one still frame and the camera's height (--camera-height)"
"$PY" -m decrl.tools.track_cameras --frames 150 --tape
echo "-- the near-vertical wide cameras with a tape height 5 cm short (--camera-height off by -5 cm)"
"$PY" -m decrl.tools.track_cameras --frames 150 --tape --tape-off -0.05 \
    --only vertical-wide vertical-offset lab-offset lab
