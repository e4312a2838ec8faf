#!/usr/bin/env bash
# The evaluator's assembly against its C on the chip: runs the self-test image
# (firmware/profile/qeval_selftest.c) in drl-avrprof and passes if the simulation stopped in
# selftest_passed, not in selftest_failed (or anywhere else).
# usage: avr_selftest.sh BIN ELF WORKDIR
set -euo pipefail
BIN=$1 ELF=$2 W=$3
mkdir -p "$W"
# in a sanitizer build: libsimavr's own leftovers suppressed (lsan-simavr.supp), the rest checked
out=$(LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$(dirname "$0")/lsan-simavr.supp" \
    "$BIN/drl-avrprof" "$ELF" "$W/selftest.tsv")
echo "$out"
pc=$(sed -n 's/.*stopped at pc 0x\([0-9a-fA-F]*\).*/\1/p' <<< "$out")
[[ -n $pc ]] || { echo "avr_selftest: no stop address in drl-avrprof's output"; exit 1; }
pc=$((16#$pc))
where=
while read -r addr size _ name; do
    a=$((16#$addr)) s=$((16#$size))
    if (( pc >= a && pc < a + s )); then where=$name; fi
done < <(avr-nm -S "$ELF" | awk '$4 ~ /^selftest_(passed|failed)$/')
case $where in
    selftest_passed) echo "avr_selftest: passed" ;;
    selftest_failed)
        echo "avr_selftest: qeval_fix_all differs from qeval_fix_from_f32 on the chip"
        exit 1 ;;
    *) echo "avr_selftest: stopped at 0x$(printf %x "$pc"), in neither selftest function"; exit 1 ;;
esac
