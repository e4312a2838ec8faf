#!/usr/bin/env bash
# The robot path after a flood, end to end: drl-link onboard over LCM (udpm, in a private
# network namespace) in front of the real AVR image in drl-avrsim with a policy flashed,
# 3000 tracks with a NaN pose at 6500 Hz, then good tracks: the robot must answer a command
# again within BOUND_S seconds (default 1) of the flood's end (it once stayed deaf for 18 s
# after such a flood, with a stop on the line for every bad track). The flood part of
# tools/bench.d/51-link-robot.sh, smaller. Exit 77 (CTest: skipped) without a namespace.
#   link_flood_robot.sh BUILD_DIR [BOUND_S]
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD=$1
BOUND_S=${2:-1}
. "$ROOT/tools/netns.sh"
if ! drl_netns_prefix > /dev/null; then
  echo "SKIP: unshare --net is not permitted here (udpm needs a private network namespace)"
  exit 77
fi
out=$(LINK_STALE_TRIALS=0 LINK_FLOOD=3000 DRL_BUILD="$BUILD" "$ROOT/tools/bench.d/51-link-robot.sh")
echo "$out"
ms=$(echo "$out" | sed -n 's/^flood .* answer_ms=\([0-9.]*\)$/\1/p')
[ -n "$ms" ] || { echo "FAIL: the robot did not answer after the flood"; exit 1; }
awk -v ms="$ms" -v b="$BOUND_S" 'BEGIN { exit !(ms <= b * 1000) }' ||
  { echo "FAIL: the robot answered $ms ms after the flood (bound $BOUND_S s)"; exit 1; }
echo "ok: answered $ms ms after the flood"
