#!/usr/bin/env bash
# 3-D mountain car training speed: environment steps per second per core for each scheme
# (25 runs x 300 episodes, the paper's experiment), and the wall time of all three on this
# machine's cores. Target: all three in under 60 s on 2 cores.
set -euo pipefail
bin=${DRL_BUILD:?}/bin
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
total_start=$(date +%s.%N)
for scheme in drl crl5 crl9; do
  "$bin/drl-train" --problem mcar3d --scheme "$scheme" --quiet --log "$tmp/$scheme.lcmlog" \
      > "$tmp/$scheme.txt"
  steps=$(sed -n 's/.*environment steps: \([0-9]*\) (\([0-9]*\) steps\/s per core).*/\1 \2/p' "$tmp/$scheme.txt")
  wall=$(sed -n 's/.*wall time: \([0-9.]*\) s.*/\1/p' "$tmp/$scheme.txt")
  set -- $steps
  printf 'mcar3d %-5s %9d env steps  %7d steps/s per core  %6.2f s wall\n' "$scheme" "$1" "$2" "$wall"
done
total_end=$(date +%s.%N)
awk -v a="$total_start" -v b="$total_end" -v n="$(nproc)" \
    'BEGIN { printf "mcar3d all three schemes x 25 runs x 300 episodes: %.1f s wall on %d cores (target < 60 s on 2)\n", b - a, n }'
