#!/usr/bin/env bash
# drl-link's robot path, end to end over LCM (udpm, inside a private network namespace):
#  - the stale stop: good tracks at 30 fps, then none; the time from the last one's
#    publication to "[s]" on the robot's line, 20 trials (goal: at most 100 ms, every trial);
#  - the robot's answer after a flood: drl-link onboard in front of the real AVR image in
#    drl-avrsim (a synthetic DRL policy flashed), 13 000 tracks with a NaN pose at 6500 Hz,
#    then good tracks; the time from the flood's end to the first command the robot answered
#    (goal: within 1 s).
# LINK_STALE_TRIALS (20; 0: none) and LINK_FLOOD (13000 tracks; 0: none) size the two parts
# (tests/link/link_flood_robot.sh runs the flood alone, smaller).
set -euo pipefail
STALE_TRIALS=${LINK_STALE_TRIALS:-20}
FLOOD=${LINK_FLOOD:-13000}
for v in "$STALE_TRIALS" "$FLOOD"; do
  case $v in ''|*[!0-9]*) echo "51-link-robot: LINK_STALE_TRIALS and LINK_FLOOD want integers >= 0, not '$v'" >&2; exit 2 ;; esac
done
: "${DRL_BUILD:=$PWD/build}"
BIN="$DRL_BUILD/bin"
ELF="$DRL_BUILD/firmware/atmega128-sim/drl-fw.elf"
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
for p in drl-link drl-link-bench drl-avrsim drl-flash drl-polgen drl-export; do
  [ -x "$BIN/$p" ] || { echo "51-link-robot: $BIN/$p not built" >&2; exit 1; }
done
[ -f "$ELF" ] || { echo "51-link-robot: $ELF not built (make firmware)" >&2; exit 1; }
. "$ROOT/tools/netns.sh"
rc=0
drl_netns_run 'B="$1"; ELF="$2"; STALE="$3"; FLOOD="$4"
[ "$STALE" -gt 0 ] && "$B/drl-link-bench" --bin "$B" --stale-trials "$STALE"
[ "$FLOOD" -gt 0 ] || exit 0
W=$(mktemp -d /tmp/drl-link-robot.XXXXXX)
AVR=
trap '\''[ -n "$AVR" ] && { kill "$AVR" 2>/dev/null; wait "$AVR" 2>/dev/null; }; rm -rf "$W"'\'' EXIT
"$B/drl-polgen" drl-ballpush 4 "$W/a.qtab" > /dev/null
"$B/drl-export" "$W/a.qtab" "$W/a.pol" > /dev/null
"$B/drl-avrsim" --quiet --link "$W/robot" "$ELF" > "$W/avrsim.log" 2>&1 &
AVR=$!
for _ in $(seq 300); do [ -e "$W/robot" ] && break; sleep 0.05; done
"$B/drl-flash" --quiet --port "$W/robot" "$W/a.pol" > /dev/null
"$B/drl-link-bench" --bin "$B" --flood "$FLOOD" --flood-rate 6500 --robot "$W/robot"
' "$BIN" "$ELF" "$STALE_TRIALS" "$FLOOD" || rc=$?
if [ "$rc" -eq 125 ]; then
  echo "51-link-robot: skipped: unshare --net is not permitted here (udpm needs a private network namespace)"
  exit 0
fi
exit "$rc"
