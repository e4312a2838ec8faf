#!/usr/bin/env bash
# drl-track --video of a still image under a video's name (a PNG renamed .avi): OpenCV's reader
# gives its position as -3.7e23 ms; the frame is tracked with time 0, not stamped with a value
# converted out of int64's range (UBSan's float-cast-overflow in the sanitizer tree; in Release
# it printed -9223372036854775808).
#   video_still.sh BIN_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
BIN=$1 SRC=$2 W=$3
rm -rf "$W"
mkdir -p "$W"
"$BIN/drl-camera" --script drive --frames 1 --png "$W/still.png" > /dev/null
cp "$W/still.png" "$W/still.avi"
"$BIN/drl-track" --config "$SRC/config/track-sim.yml" --video "$W/still.avi" --print \
    --no-publish > "$W/track.csv" 2> "$W/err" || { echo "FAIL: drl-track: $(cat "$W/err")"; exit 1; }
[ "$(wc -l < "$W/track.csv")" -eq 2 ] || { echo "FAIL: $(cat "$W/track.csv")"; exit 1; }
utime=$(tail -1 "$W/track.csv" | cut -d, -f2)
[ "$utime" = 0 ] || { echo "FAIL: the still frame's time is $utime, expected 0"; exit 1; }
echo "video_still OK"
