#!/usr/bin/env bash
# A trained compact-support DRL ball-pushing policy (a short drl-train run with --features
# compact, support 1) through drl-export (format version 3) and drl-flash into the real AVR
# firmware in drl-avrsim: e2e_avrsim checks the robot's decisions, which go through the AVR's
# own compact grid pass (qeval_compact_list in mac_avr.S), against the host fixed-point
# evaluator and the float policy, then the safe uploads and the watchdog.
#   e2e_compact.sh BIN_DIR TEST_BIN_DIR FIRMWARE.elf WORK_DIR
set -euo pipefail
BIN=$1 TBIN=$2 ELF=$3 W=$4
rm -rf "$W"
mkdir -p "$W"
"$BIN/drl-train" --problem ballpush --scheme drl --features compact --runs 1 --episodes 40 \
    --jobs 1 --quiet --log "$W/train.lcmlog" --policy-dir "$W/policies" > "$W/train.txt"
"$TBIN/e2e_avrsim" "$BIN" "$ELF" "$W" 300 "$W/policies/drl-run00.qtab"
