#!/usr/bin/env bash
# A trained DRL-Lenient ball-pushing policy (a short drl-train run; the greedy policy has the
# same form as DRL-Independent's) through drl-export and drl-flash into the real AVR firmware
# in drl-avrsim: e2e_avrsim checks the robot's decisions against the host fixed-point
# evaluator and the float policy, the scheme name it reports, the safe uploads and the watchdog.
#   e2e_coord.sh BIN_DIR TEST_BIN_DIR FIRMWARE.elf WORK_DIR
set -euo pipefail
BIN=$1 TBIN=$2 ELF=$3 W=$4
rm -rf "$W"
mkdir -p "$W"
"$BIN/drl-train" --problem ballpush --scheme drl-lenient --runs 1 --episodes 40 --jobs 1 \
    --quiet --log "$W/train.lcmlog" --policy-dir "$W/policies" > "$W/train.txt"
grep -q 'coordination memory cells' "$W/train.txt"
"$TBIN/e2e_avrsim" "$BIN" "$ELF" "$W" 150 "$W/policies/drl-lenient-run00.qtab"
