#!/usr/bin/env bash
# End-to-end smoke test of the HIL loop: drl-field, drl-track, drl-link and the robot emulator
# over udpm:// in a private network namespace, 1 start pose x 1 trial with a synthetic policy.
# Exit 77 (CTest: skipped) when no network namespace can be made here.
set -euo pipefail
BIN="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
if ! unshare --net true 2>/dev/null && ! unshare --net --map-root-user true 2>/dev/null; then
  echo "SKIP: unshare --net is not permitted here; the HIL smoke test needs a private network namespace"
  exit 77
fi
"$BIN/drl-polgen" drl-ballpush 11 "$T/p.qtab" >/dev/null
set +e
timeout 90 "$BIN/drl-hil" --drl "$T/p.qtab" --firmware emu --out "$T/out" --poses 0 --trials 1 \
  --trial-s 6 --no-plot
rc=$?
set -e
[ $rc -eq 77 ] && { echo "SKIP: drl-hil could not make a network namespace"; exit 77; }
[ $rc -eq 0 ] || { echo "drl-hil failed ($rc)"; cat "$T"/out/logs/*.err 2>/dev/null; exit 1; }
test -s "$T/out/table3-real.md"
test -s "$T/out/hil.lcmlog"
n=$(tail -n +2 "$T/out/trials-drl.csv" | wc -l)
[ "$n" -eq 1 ] || { echo "expected 1 trial, got $n"; exit 1; }
# the link decided and the firmware answered, without errors
grep -E "decisions [1-9][0-9]*," "$T/out/logs/link-drl.err"
grep -E "replies [1-9][0-9]* \(missing [0-9]+, bad 0\)" "$T/out/logs/link-drl.err"
grep -E "malformed 0" "$T/out/logs/link-drl.err"
# the firmware's wheel commands reached the field
grep -E "[1-9][0-9]* wheel lines" "$T/out/logs/field-drl.err"
echo "HIL smoke test ok"
