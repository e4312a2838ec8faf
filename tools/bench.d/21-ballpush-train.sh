#!/usr/bin/env bash
# Ball-pushing training speed: both schemes x 25 runs x 1000 episodes (the paper's experiment),
# wall time on this machine's cores. Target: under 2 minutes on 2 cores.
set -euo pipefail
bin=${DRL_BUILD:?}/bin
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
t0=$(date +%s.%N)
for scheme in drl crl; do
  "$bin/drl-train" --problem ballpush --scheme "$scheme" --quiet --log "$tmp/$scheme.lcmlog" \
      > "$tmp/$scheme.txt"
  sed -n "s/.*environment steps: \([0-9]*\) (\([0-9]*\) steps\/s per core).*/ballpush $scheme: \1 env steps, \2 steps\/s per core/p" "$tmp/$scheme.txt"
  grep "Q memory cells" "$tmp/$scheme.txt" | sed "s/^ */ballpush $scheme: /"
done
t1=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" -v n="$(nproc)" \
    'BEGIN { printf "ballpush both schemes x 25 runs x 1000 episodes: %.1f s wall on %d cores (target < 120 s on 2)\n", b - a, n }'
