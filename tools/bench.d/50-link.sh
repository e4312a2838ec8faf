#!/usr/bin/env bash
# drl-link latency: from a frame's publication on LCM (udpm, inside a private network
# namespace) to the command bytes on the robot's serial line (a pty), median and 99th
# percentile. Three paths: DRL_TRACK -> drl-link onboard (STATE frame), DRL_TRACK -> drl-link
# host mode ([=l,r], policy evaluated on the host), and DRL_IMAGE (raw 640x480 BGR) -> drl-track
# -> DRL_TRACK -> drl-link onboard. drl-link runs with --period 0 (a decision per frame).
set -euo pipefail
: "${DRL_BUILD:=$PWD/build}"
BIN="$DRL_BUILD/bin"
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
for p in drl-link drl-link-bench drl-track; do
  [ -x "$BIN/$p" ] || { echo "50-link: $BIN/$p not built" >&2; exit 1; }
done
. "$ROOT/tools/netns.sh"
rc=0
drl_netns_run 'B="$1"; CFG="$2"
"$B/drl-link-bench" --bin "$B" --source track --mode onboard --frames 1000 --rate 100
"$B/drl-link-bench" --bin "$B" --source track --mode host --frames 1000 --rate 100
# 921 KB frames: a receive buffer as large as the kernel allows (net.core.rmem_max here: 4 MB)
"$B/drl-link-bench" --bin "$B" --source image --mode onboard --frames 300 --rate 30 --config "$CFG" \
  --lcm "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
' "$BIN" "$ROOT/config/track-sim.yml" || rc=$?
if [ "$rc" -eq 125 ]; then
  echo "50-link: skipped: unshare --net is not permitted here (udpm needs a private network namespace)"
  exit 0
fi
exit "$rc"
